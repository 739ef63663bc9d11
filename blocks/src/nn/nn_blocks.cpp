// nn.mlp, nn.nnpc, nn.linear_precomp: the neural-network pre-compensation of seed 000 §4.2. The
// network math lives in plcrt/blocks/math/mlp.hpp; these classes are thin block adapters.
#include <algorithm>
#include <cmath>

#include "nn_blocks.hpp"
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/math/mlp.hpp"

namespace plcrt::nnblk {
namespace {

constexpr std::size_t us(int i) { return static_cast<std::size_t>(i); }

// Reads the `net` tree parameter, reporting with the marks of the tree's nodes.
bool load_net(const ParamSet& p, const BlockContext& c, Diagnostics& d, nn::Mlp& net) {
  return nn::read_mlp(p.tree("net"), net, d, blk::where(c) + " 'net'");
}

// dTarget and d2Target from the reference position (seed 000 eq (27) and eq (30)):
//   dTarget(t)  = rho(t) - rho(t - Ts)                      [m per scan, a difference, not a rate]
//   d2Target(t) = (dTarget(t) - dTarget(t - Ts)) / Ts       [m/s]
// State x = {rho(t - Ts), dTarget(t - Ts)}, w = {primed}. On the first scan there is no previous
// reference: rho(t - Ts) = rho(t) and dTarget(t - Ts) = 0, so both start at 0 instead of a jump
// from a zero-initialised state.
struct Differences {
  double d1 = 0.0, d2 = 0.0;
  static Differences of(double rho, ConstState x, double ts) {
    Differences r;
    if (x.w[0] == 0) return r;
    r.d1 = rho - x.x[0];
    r.d2 = (r.d1 - x.x[1]) / ts;
    return r;
  }
  static void store(double rho, State x, double ts) {
    const ConstState cx{x.x, x.w};
    const Differences r = of(rho, cx, ts);
    x.x[0] = rho;
    x.x[1] = r.d1;
    x.w[0] = 1;
  }
};

enum class Source { Target, Differences };

Source source_of(const ParamSet& p) { return p.text("source") == "differences" ? Source::Differences : Source::Target; }

double period_of(const BlockContext& c, Diagnostics& d) {
  if (!(c.period > 0.0)) d.error(c.mark, blk::where(c) + ": needs a positive task period to form eq (30)'s rate");
  return c.period;
}

// ---------------------------------------------------------------------------------------------

class MlpBlock final : public Block {
 public:
  MlpBlock(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    if (!load_net(p, c, d, net_)) return;
    add_input("x", net_.inputs(), "", "network inputs, in the units the network was trained with");
    add_output("y", net_.outputs(), "", "network outputs");
    declare_work(net_.work_size());
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double> work) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    net_.forward(u[0], y[0], work);
    return BlockStatus::Ok;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    std::string sizes = std::to_string(net_.inputs());
    for (const auto& l : net_.layers) sizes += "-" + std::to_string(l.W.rows());
    return {{"layers", sizes}, {"parameters", std::to_string(net_.parameter_count())}};
  }

 private:
  nn::Mlp net_;
};

// ---------------------------------------------------------------------------------------------

class Nnpc final : public Block {
 public:
  Nnpc(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : source_(source_of(p)), vmin_(p.real("v_min")), vmax_(p.real("v_max")) {
    if (!(vmin_ < vmax_))
      d.error(p.mark("v_max"), blk::where(c) + ": 'v_max' must be above 'v_min' (the valve's command range)");
    if (load_net(p, c, d, net_) && (net_.inputs() != 3 || net_.outputs() != 1))
      d.error(p.mark("net"), blk::where(c) + ": 'net' has " + std::to_string(net_.inputs()) + " inputs and " +
                                 std::to_string(net_.outputs()) +
                                 " outputs; the NNPC needs 3 inputs (temperature, dTarget, d2Target) and 1 output "
                                 "(seed 000 §4.2)");
    if (p.boolean("clamp_temperature")) {
      // The training range is the one the network's input normalization was fitted on
      // (mapminmax of the samples, as `plcrt nn train` writes it).
      if (!net_.input_map || net_.input_map->size() < 1) {
        d.error(p.mark("clamp_temperature"), blk::where(c) +
                                                 ": clamp_temperature needs the network's input normalization (its "
                                                 "'input: {xmin, xmax}', the range it was trained on); this 'net' has none");
      } else {
        clamp_ = true;
        tmin_ = net_.input_map->xmin[0];
        tmax_ = net_.input_map->xmax[0];
      }
    }
    add_input("temperature", 1, "", "ambient temperature, in the unit the network was trained with (seed 000: degC)");
    if (source_ == Source::Target) {
      ts_ = period_of(c, d);
      add_input("target", 1, "m", "reference position rho_i(t)");
      declare_state({{"rho_prev", 1}, {"dtarget_prev", 1}}, {{"primed", 1}});
    } else {
      add_input("dtarget", 1, "m", "dTarget(t) = rho(t) - rho(t - Ts), seed 000 eq (27)");
      add_input("d2target", 1, "m/s", "d2Target(t), seed 000 eq (30)");
    }
    add_output("v", 1, "V", "pre-compensation voltage V_NNPC(t)");
    declare_work(net_.work_size() > 0 ? net_.work_size() : 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double> work) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    double in[3];
    in[0] = clamp_ ? std::clamp(u[0][0], tmin_, tmax_) : u[0][0];
    if (source_ == Source::Target) {
      const Differences dd = Differences::of(u[1][0], x, ts_);
      in[1] = dd.d1;
      in[2] = dd.d2;
    } else {
      in[1] = u[1][0];
      in[2] = u[2][0];
    }
    double v = 0.0;
    net_.forward(std::span<const double>(in, 3), std::span<double>(&v, 1), work);
    y[0][0] = std::clamp(v, vmin_, vmax_);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (source_ != Source::Target || !all_finite(u)) return;
    Differences::store(u[1][0], x, ts_);
  }

 private:
  nn::Mlp net_;
  Source source_;
  double vmin_, vmax_, ts_ = 0.0;
  bool clamp_ = false;
  double tmin_ = 0.0, tmax_ = 0.0;
};

// ---------------------------------------------------------------------------------------------

// Seed 000 eq (31): V_PC = K1F dT + K2F d2T + VoF if dT > 0, K1N dT + K2N d2T + VoN if dT < 0.
// The paper leaves dT = 0 open; at_rest = median gives v_rest (the valve's centre, no flow),
// at_rest = hold keeps the branch of the last motion (v_rest until the first motion).
class LinearPrecomp final : public Block {
 public:
  LinearPrecomp(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : source_(source_of(p)),
        hold_(p.text("at_rest") == "hold"),
        vrest_(p.real("v_rest")),
        vmin_(p.real("v_min")),
        vmax_(p.real("v_max")) {
    for (const char* k : {"k1_f", "k2_f", "vo_f", "k1_n", "k2_n", "vo_n"}) set(k, p.real(k));
    if (!(vmin_ < vmax_))
      d.error(p.mark("v_max"), blk::where(c) + ": 'v_max' must be above 'v_min' (the valve's command range)");
    // Seed 000 §4.2: forward motion needs V above the median voltage, backward below it. Not an
    // error (another valve may be wired the other way round), but worth saying.
    if (!(g_.vo_f > vrest_))
      d.warning(p.mark("vo_f"), blk::where(c) + ": 'vo_f' is not above 'v_rest'; seed 000 §4.2 expects Vo,F > the median voltage");
    if (!(g_.vo_n < vrest_))
      d.warning(p.mark("vo_n"), blk::where(c) + ": 'vo_n' is not below 'v_rest'; seed 000 §4.2 expects Vo,N < the median voltage");
    if (source_ == Source::Target) {
      ts_ = period_of(c, d);
      add_input("target", 1, "m", "reference position rho_i(t)");
    } else {
      add_input("dtarget", 1, "m", "dTarget(t) = rho(t) - rho(t - Ts), seed 000 eq (27)");
      add_input("d2target", 1, "m/s", "d2Target(t), seed 000 eq (30)");
    }
    add_output("v", 1, "V", "pre-compensation voltage V_PC(t)");
    // x = {rho(t-Ts), dTarget(t-Ts)}, w = {primed, last direction: 0 none, 1 forward, 2 backward}
    declare_state({{"rho_prev", 1}, {"dtarget_prev", 1}}, {{"primed", 1}, {"direction", 1}});
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    const Differences dd = diffs(u, x);
    int dir = dd.d1 > 0.0 ? 1 : dd.d1 < 0.0 ? 2 : 0;
    if (dir == 0 && hold_) dir = static_cast<int>(x.w[1]);
    double v = vrest_;
    if (dir == 1) v = g_.k1_f * dd.d1 + g_.k2_f * dd.d2 + g_.vo_f;
    if (dir == 2) v = g_.k1_n * dd.d1 + g_.k2_n * dd.d2 + g_.vo_n;
    y[0][0] = std::clamp(v, vmin_, vmax_);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    const Differences dd = diffs(u, ConstState{x.x, x.w});
    if (dd.d1 > 0.0) x.w[1] = 1;
    if (dd.d1 < 0.0) x.w[1] = 2;
    if (source_ == Source::Target) Differences::store(u[0][0], x, ts_);
  }

 private:
  struct Gains {
    double k1_f = 0, k2_f = 0, vo_f = 0, k1_n = 0, k2_n = 0, vo_n = 0;
  };
  bool set(const std::string& k, double v) {
    if (k == "k1_f") g_.k1_f = v;
    else if (k == "k2_f") g_.k2_f = v;
    else if (k == "vo_f") g_.vo_f = v;
    else if (k == "k1_n") g_.k1_n = v;
    else if (k == "k2_n") g_.k2_n = v;
    else if (k == "vo_n") g_.vo_n = v;
    else return false;
    return true;
  }
  Differences diffs(In u, ConstState x) const {
    if (source_ == Source::Target) return Differences::of(u[0][0], x, ts_);
    Differences r;
    r.d1 = u[0][0];
    r.d2 = u[1][0];
    return r;
  }

  Source source_;
  bool hold_;
  double vrest_, vmin_, vmax_, ts_ = 0.0;
  Gains g_;
};

// A 3-2-1 network in one line of flow syntax (layer = [activation, W, b]), so the contract test can
// build the examples without a file. Illustrative weights, not trained on the seed's data.
const char* const kExampleNet =
    "[[tansig, [[0.5, -0.3, 0.2], [0.1, 0.4, -0.6]], [0.05, -0.02]], [purelin, [[0.8, -0.5]], [0.1]]]";

std::vector<ParamSpec> source_params() {
  return {enum_param("source", {"target", "differences"},
                     "target: one input 'target' (rho_i), dTarget and d2Target formed inside by eqs (27) and (30); "
                     "differences: inputs 'dtarget' and 'd2target' given directly")
              .def("target"),
          real_param("v_min", "V", "lower clamp of the output (valve command range, seed 000: 0 V)").def("0 V"),
          real_param("v_max", "V", "upper clamp of the output (valve command range, seed 000: 10 V)").def("10 V")};
}

}  // namespace

void register_nn_blocks_impl(Registry& r) {
  r.add({.name = "nn.mlp",
         .summary = "Multilayer perceptron y = net(x) with MATLAB-style mapminmax normalization.",
         .doc = "Any number of layers; layer k computes n = W a + b (seed 000 eq 32; W has one row per neuron) and "
                "a = f(n) with f one of tansig (eq 33: 2/(1+exp(-2n))-1), logsig (1/(1+exp(-n))), purelin (n), "
                "relu (max(0,n)). Optional mapminmax settings like MATLAB's processSettings: 'input' maps x by "
                "y = (ymax-ymin)(x-xmin)/(xmax-xmin)+ymin before the first layer, 'output' reverses it after the last "
                "(rows with xmax = xmin use gain 1, as mapminmax.m). 'net' is a mapping {input, output, layers: "
                "[{activation, W, b}, ...]}, a bare list of layers, or {include: weights.yaml} as written by "
                "`plcrt nn train`; a layer may also be the list [activation, W, b]. Ports: x (inputs of layer 1), "
                "y (outputs of the last layer). A non-finite input raises NonFiniteInput. 'net' is tunable with the "
                "same layer sizes.",
         .reference = "seed 000 §4.2 eqs (32)-(33); MATLAB Deep Learning Toolbox tansig/logsig/purelin/poslin, mapminmax",
         .params = {tree_param("net", "the network: {input, output, layers: [{activation, W, b}]} or a list of layers")
                        .tune()},
         .example = {{"net", kExampleNet}},
         .factory = blk::factory<MlpBlock>()});

  auto nnpc_params = source_params();
  nnpc_params.insert(nnpc_params.begin(),
                     tree_param("net", "a 3-input, 1-output network (as for nn.mlp), inputs in the order "
                                       "temperature, dTarget, d2Target")
                         .tune());
  nnpc_params.push_back(bool_param("clamp_temperature",
                                   "hold the temperature input within the range the network was trained on (its input "
                                   "normalization's xmin .. xmax): a network extrapolates outside its data, and a "
                                   "tansig layer with large weights does so wildly")
                            .def("false"));
  r.add({.name = "nn.nnpc",
         .summary = "Neural-network pre-compensation V_NNPC = net(temperature, dTarget, d2Target) (seed 000 §4.2).",
         .doc = "Feeds [temperature, dTarget, d2Target] to a 3-input 1-output MLP (seed 000 Fig. 6: 3-10-1, tansig "
                "hidden layer) and outputs its voltage, clamped to [v_min, v_max]. With source: target the block "
                "takes rho_i(t) and forms dTarget = rho(t) - rho(t-Ts) (eq 27; a difference per scan in m, not a "
                "rate) and d2Target = (dTarget(t) - dTarget(t-Ts))/Ts (eq 30, in m/s) from its state, Ts being the "
                "block's task period; on the first scan both are 0. With source: differences they are inputs. The "
                "network must have been trained on the same units (the seed used degC for temperature). With "
                "clamp_temperature the temperature is held to the network's training range before it is fed in "
                "(the default, false, evaluates the network wherever the input is, as MATLAB's sim does). A "
                "non-finite input raises NonFiniteInput and leaves the state unchanged.",
         .reference = "seed 000 §4.2 eqs (27), (30), (32), (33) and Fig. 6",
         .params = nnpc_params,
         .example = {{"net", kExampleNet}},
         .factory = blk::factory<Nnpc>()});

  auto lp_params = source_params();
  const std::vector<ParamSpec> gains = {
      real_param("k1_f", "V/m", "K1,F: gain on dTarget when moving forward (dTarget > 0)").tune(),
      real_param("k2_f", "V*s/m", "K2,F: gain on d2Target when moving forward").tune(),
      real_param("vo_f", "V", "Vo,F: offset voltage forward (seed 000: above the median 5 V)").tune(),
      real_param("k1_n", "V/m", "K1,N: gain on dTarget when moving backward (dTarget < 0)").tune(),
      real_param("k2_n", "V*s/m", "K2,N: gain on d2Target when moving backward").tune(),
      real_param("vo_n", "V", "Vo,N: offset voltage backward (seed 000: below the median 5 V)").tune(),
      enum_param("at_rest", {"median", "hold"},
                 "output when dTarget = 0 (eq 31 leaves it open): median = v_rest, hold = the last motion's branch")
          .def("median"),
      real_param("v_rest", "V", "median voltage of the valve (no flow); output at rest").def("5 V")};
  lp_params.insert(lp_params.begin(), gains.begin(), gains.end());
  r.add({.name = "nn.linear_precomp",
         .summary = "Direction-dependent linear pre-compensation V_PC (seed 000 eq 31).",
         .doc = "V_PC = K1,F dTarget + K2,F d2Target + Vo,F if dTarget > 0; K1,N dTarget + K2,N d2Target + Vo,N if "
                "dTarget < 0; at dTarget = 0 (not defined in the paper) v_rest (at_rest: median) or the branch of the "
                "last nonzero dTarget (at_rest: hold; v_rest before any motion). dTarget and d2Target as in nn.nnpc "
                "(eqs 27 and 30, formed inside with source: target). Output clamped to [v_min, v_max]. Gains and "
                "offsets are tunable. A non-finite input raises NonFiniteInput and leaves the state unchanged.",
         .reference = "seed 000 §4.2 eqs (27), (29)-(31)",
         .params = lp_params,
         // Illustrative values (the paper gives none): 0.1 mm per 1 ms scan -> +0.5 V above Vo.
         .example = {{"k1_f", "5000 V/m"},
                     {"k2_f", "10 V*s/m"},
                     {"vo_f", "5.8 V"},
                     {"k1_n", "5000 V/m"},
                     {"k2_n", "10 V*s/m"},
                     {"vo_n", "4.2 V"}},
         .factory = blk::factory<LinearPrecomp>()});
}

}  // namespace plcrt::nnblk
