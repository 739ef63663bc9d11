// fuzzy.system (any Mamdani/Sugeno rule base, inline or from a .fis/.fll file) and
// fuzzy.pid_gains (seed 000 §4.1 gain scheduler with the incremental update of eq (28)).
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/blocks/fuzzy/pid_gains.hpp"

namespace plcrt::fuzzy {
namespace {

std::string port_name(const std::string& v) {
  std::string s = v;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "v_" + s;
  return s;
}

bool load_spec(const ParamSet& p, const BlockContext& c, Diagnostics& d, FisSpec& spec) {
  const std::string& file = p.text("file");
  const bool has_tree = p.has("fis") && p.tree("fis").is_map() && !p.tree("fis").entries().empty();
  if (file.empty() == !has_tree) {
    d.error(c.mark, blk::where(c) + ": " +
                        (has_tree ? std::string("both 'fis' and 'file' are given") : std::string("no rule base")) +
                        "; expected exactly one of 'fis' (inline rule base) or 'file' (.fis or .fll path)");
    return false;
  }
  if (has_tree) return read_fis_tree(p.tree("fis"), spec, d);
  std::filesystem::path path(file);
  if (path.is_relative() && !p.base_dir.empty()) path = std::filesystem::path(p.base_dir) / path;
  return read_rule_base_file(path.string(), spec, d, p.mark("file"));
}

class FuzzySystem final : public Block {
 public:
  FuzzySystem(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    if (!load_spec(p, c, d, spec_)) return;
    // 'auto': a MATLAB .fis file gives MATLAB's answer (evalfis samples 101 points); an inline or
    // .fll rule base is plcrt's own and gets the exact integrals.
    const std::string& m = p.text("defuzz_mode");
    const std::string& file = p.text("file");
    const bool fis_file = file.size() >= 4 && file.compare(file.size() - 4, 4, ".fis") == 0;
    const bool matlab = m == "matlab" || (m == "auto" && fis_file);
    const long long res = p.integer("resolution");
    if (res != 0 && res < 3) {
      d.error(p.mark("resolution"), blk::where(c) + ": 'resolution' = " + std::to_string(res) +
                                        "; expected 0 (the mode's default) or at least 3 samples");
      return;
    }
    engine_ = Engine(spec_, res != 0 ? static_cast<int>(res) : matlab ? Engine::kMatlabSamples : 1001,
                     matlab ? Engine::Mode::Matlab : Engine::Mode::Exact);
    for (const auto& v : spec_.inputs) add_input(port_name(v.name), 1, {}, "input variable '" + v.name + "'");
    for (const auto& v : spec_.outputs) add_output(port_name(v.name), 1, {}, "output variable '" + v.name + "'");
    declare_work(static_cast<int>(engine_.work_size()) + engine_.inputs() + engine_.outputs());
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double> work) const override {
    const int ni = engine_.inputs(), no = engine_.outputs();
    double* in = work.data();
    double* out = in + ni;
    bool finite = true;
    for (int i = 0; i < ni; ++i) {
      in[i] = u[static_cast<std::size_t>(i)][0];
      finite = finite && std::isfinite(in[i]);
    }
    if (!finite) {
      for (int o = 0; o < no; ++o)
        y[static_cast<std::size_t>(o)][0] =
            0.5 * (spec_.outputs[static_cast<std::size_t>(o)].lo + spec_.outputs[static_cast<std::size_t>(o)].hi);
      return BlockStatus::NonFiniteInput;
    }
    engine_.evaluate(in, out, work.subspan(static_cast<std::size_t>(ni + no)));
    for (int o = 0; o < no; ++o) y[static_cast<std::size_t>(o)][0] = out[o];
    return BlockStatus::Ok;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    std::vector<std::pair<std::string, std::string>> v = {
        {"type", name_of(spec_.type)}, {"rules", std::to_string(spec_.rules.size())},
        {"defuzz", name_of(spec_.defuzz)},
        {"defuzz_mode", engine_.mode() == Engine::Mode::Matlab ? "matlab" : "exact"},
        {"samples", std::to_string(engine_.resolution())}};
    for (int o = 0; o < engine_.outputs(); ++o)
      v.emplace_back("exact." + spec_.outputs[static_cast<std::size_t>(o)].name, engine_.exact(o) ? "true" : "false");
    return v;
  }

 private:
  FisSpec spec_;
  Engine engine_;
};

// Seed 000 §4.1: e and de are normalised (ge e, gde de) and saturated to the [-3, 3] universe;
// the scheduler gives (dKp, dKi, dKd) in [-1, 1] scaled by dkp_max etc. Eq (28) is incremental,
// K(t) = dK(t) + K(t-1): the gains are state, starting at kp0..kd0, clamped to their ranges each
// scan (the bound keeps the accumulated gains from running away). mode 'absolute' gives the
// common non-accumulating variant K = K0 + dK, also clamped.
class PidGains final : public Block {
 public:
  PidGains(const ParamSet& p, const BlockContext& c, Diagnostics& d) : engine_(pid_gain_fis()) {
    ge_ = p.real("ge");
    gde_ = p.real("gde");
    incremental_ = p.text("mode") == "incremental";
    const char* names[3] = {"kp", "ki", "kd"};
    for (int k = 0; k < 3; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const std::string n = names[k];
      k0_[uk] = p.real(n + "0");
      dmax_[uk] = p.real("d" + n + "_max");
      const auto& r = p.vec(n + "_range");
      if (r.size() != 2 || !(r[0] <= r[1])) {
        d.error(p.mark(n + "_range"), blk::where(c) + ": '" + n + "_range' must be [min, max] with min <= max");
        continue;
      }
      lo_[uk] = r[0];
      hi_[uk] = r[1];
      if (k0_[uk] < lo_[uk] || k0_[uk] > hi_[uk])
        d.error(p.mark(n + "0"), blk::where(c) + ": '" + n + "0' = " + std::to_string(k0_[uk]) + " lies outside '" + n +
                                     "_range' [" + std::to_string(lo_[uk]) + ", " + std::to_string(hi_[uk]) + "]");
    }
    add_input("e", 1, {}, "control error");
    add_input("de", 1, {}, "rate of the control error");
    add_output("kp", 1, {}, "proportional gain");
    add_output("ki", 1, {}, "integral gain");
    add_output("kd", 1, {}, "derivative gain");
    declare_state({{"gains", 3}});  // kp, ki, kd of the last scan (incremental mode)
    declare_work(static_cast<int>(engine_.work_size()));
  }
  void initialize(State s) const override {
    for (std::size_t k = 0; k < 3; ++k) s.x[k] = k0_[k];
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double> work) const override {
    double g[3];
    const bool ok = gains(u, x.x, work, g);
    for (std::size_t k = 0; k < 3; ++k) y[k][0] = ok ? g[k] : (incremental_ ? x.x[k] : k0_[k]);
    return ok ? BlockStatus::Ok : BlockStatus::NonFiniteInput;
  }
  // Incremental mode (seed 000 eq 28): the next scan starts from the gains this one output, so
  // they are taken from the outputs rather than evaluated a second time (a forced gain included:
  // releasing the force is bumpless).
  void update_with_outputs(const ScanInfo&, In, In y, State x) const override {
    if (!incremental_) return;
    for (std::size_t k = 0; k < 3; ++k) x.x[k] = y[k][0];
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    return {{"rules", "49"}, {"mode", incremental_ ? "incremental (seed 000 eq 28)" : "absolute"}};
  }

 private:
  bool gains(In u, std::span<const double> prev, std::span<double> work, double g[3]) const {
    const double e = u[0][0], de = u[1][0];
    if (!std::isfinite(e) || !std::isfinite(de)) return false;
    const double in[2] = {std::clamp(ge_ * e, -3.0, 3.0), std::clamp(gde_ * de, -3.0, 3.0)};
    double dk[3];
    engine_.evaluate(in, dk, work);
    for (std::size_t k = 0; k < 3; ++k) {
      const double base = incremental_ ? prev[k] : k0_[k];
      g[k] = std::clamp(base + dmax_[k] * dk[k], lo_[k], hi_[k]);
    }
    return true;
  }
  Engine engine_;
  double ge_ = 1, gde_ = 1;
  bool incremental_ = true;
  std::array<double, 3> k0_{}, dmax_{}, lo_{}, hi_{};
};

}  // namespace

void register_fuzzy_system_blocks(Registry& r) {
  r.add({.name = "fuzzy.system",
         .summary = "Mamdani or Takagi-Sugeno fuzzy inference system with MATLAB evalfis semantics.",
         .doc = "One input port per input variable and one output port per output variable (names from the rule "
                "base; characters other than letters, digits and '_' become '_'). Membership functions trimf, "
                "trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, smf, zmf, pimf (MATLAB definitions); "
                "Sugeno constant/linear consequents. AND min|prod, OR max|probor, implication min|prod, "
                "aggregation max|sum|probor, rule weights, NOT clauses. Defuzzification centroid, bisector, mom, "
                "som, lom (MATLAB's som/lom: smallest/largest |x| of the maximisers), wtaver, wtsum. defuzz_mode "
                "matlab: the output range is sampled at 'resolution' points (default 101, evalfis' default) with "
                "MATLAB's discrete formulas, MATLAB's answer for every term kind; exact: centroid, bisector and the "
                "maxima are the continuous ones, analytic when every term of the output is trimf/trapmf (linear "
                "pieces) or also smf/zmf/pimf (quadratic pieces, Simpson's rule exact on each) and aggregation is "
                "max or sum (zero-width terms are singletons), otherwise sampled at 'resolution' points (default "
                "1001); auto: matlab for a .fis file, exact for an inline or .fll rule base "
                "(docs/fuzzy.md). Only the rules that can fire are evaluated. When no rule fires "
                "the output is the midpoint of its range (MATLAB). Inputs are not clamped to their ranges. A "
                "non-finite input raises NonFiniteInput and drives the outputs to their range midpoints. The rule "
                "base is compiled to flat arrays at load time; a scan allocates nothing.",
         .reference = "MATLAB Fuzzy Logic Toolbox evalfis/defuzz; Mamdani & Assilian 1975; Takagi & Sugeno 1985; "
                      "seed 002 §3.3 (Mamdani min/max centroid with spline terms)",
         .params = {tree_param("fis", "inline rule base (schema: blocks/include/plcrt/blocks/fuzzy/fis_io.hpp)").def("{}"),
                    string_param("file", "rule-base file, .fis (MATLAB) or .fll (fuzzylite), relative to the diagram")
                        .def("''"),
                    enum_param("defuzz_mode", {"auto", "matlab", "exact"},
                               "matlab = evalfis' sampled answer, exact = the continuous integrals, auto = matlab for "
                               "a .fis file")
                        .def("auto"),
                    int_param("resolution", "samples of the output range for the sampled defuzzification (0 = 101 "
                                            "in matlab mode, 1001 in exact mode)")
                        .def("0")
                        .at_least(0)},
         .example = {{"file", "diagrams/examples/fuzzy/seed002_position.fis"}},
         .factory = blk::factory<FuzzySystem>()});

  r.add({.name = "fuzzy.pid_gains",
         .summary = "Fuzzy gain scheduler for a PID (seed 000 §4.1): kp, ki, kd from e and de.",
         .doc = "e_n = clamp(ge e, -3, 3), de_n = clamp(gde de, -3, 3); (dKp, dKi, dKd) = Mamdani min/max/centroid "
                "(exact) of the 49-rule tables of seed 000 Tables 2-4 (defective cells decided as documented in "
                "blocks/src/fuzzy/pid_gains.cpp), on a [-1, 1] universe scaled by dkp_max, dki_max, dkd_max. "
                "mode incremental (seed 000 eq 28): K(t) = clamp(K(t-1) + dK(t)), K(-1) = K0, gains kept as state "
                "(K(t-1) is the gain output, a forced one included, so releasing a force is bumpless); "
                "mode absolute: K = clamp(K0 + dK). Feed kp/ki/kd into control.pid's gain ports; de is an input "
                "(differentiate e upstream, e.g. with a filtered difference). A non-finite input raises "
                "NonFiniteInput and holds the previous gains. The tables export as a MATLAB .fis file and draw as "
                "surfaces: plcrt fuzzy export fuzzy.pid_gains, plcrt fuzzy surface fuzzy.pid_gains --output 1|2|3.",
         .reference = "seed 000 §4.1, eq (28), Tables 2-4; classic fuzzy self-tuning PID tables (Liu Jinkun)",
         .params = {real_param("kp0", "1", "initial / base proportional gain").def("1"),
                    real_param("ki0", "1", "initial / base integral gain").def("0"),
                    real_param("kd0", "1", "initial / base derivative gain").def("0"),
                    real_param("ge", "1", "normalisation gain of e onto [-3, 3]").def("1").tune(),
                    real_param("gde", "1", "normalisation gain of de onto [-3, 3]").def("1").tune(),
                    real_param("dkp_max", "1", "dKp at the edge of the output universe").def("0.1").at_least(0),
                    real_param("dki_max", "1", "dKi at the edge of the output universe").def("0.01").at_least(0),
                    real_param("dkd_max", "1", "dKd at the edge of the output universe").def("0.01").at_least(0),
                    vector_param("kp_range", "1", "[min, max] bound of kp").def("[0, 10]"),
                    vector_param("ki_range", "1", "[min, max] bound of ki").def("[0, 10]"),
                    vector_param("kd_range", "1", "[min, max] bound of kd").def("[0, 10]"),
                    enum_param("mode", {"incremental", "absolute"}, "incremental = seed 000 eq (28)").def("incremental")},
         .example = {{"kp0", "2"}, {"ki0", "0.5"}, {"kd0", "0.1"}},
         .factory = blk::factory<PidGains>()});
}

}  // namespace plcrt::fuzzy
