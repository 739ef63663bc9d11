// Membership functions (MATLAB definitions), rule-base validation and the compiled evaluator.
// See fis.hpp for the semantics. The evaluator is hand-written rather than delegated to fuzzylite
// because fuzzylite (a) samples the centroid (the issue asks for the exact one on piecewise-linear
// sets), (b) allocates and calls virtual functions per term and rule, and (c) departs from MATLAB
// on som/lom and the no-rule-fired value. It is tested against fuzzylite where the semantics
// agree (tests/fuzzy/oracle_test.cpp).
#include "plcrt/blocks/fuzzy/fis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <set>

namespace plcrt::fuzzy {

namespace {
struct MfInfo {
  MfType type;
  const char* name;
  int nparams;  // -1: linear (n_inputs + 1)
};
constexpr MfInfo kMfs[] = {
    {MfType::Trimf, "trimf", 3},     {MfType::Trapmf, "trapmf", 4},   {MfType::Gaussmf, "gaussmf", 2},
    {MfType::Gauss2mf, "gauss2mf", 4}, {MfType::Gbellmf, "gbellmf", 3}, {MfType::Sigmf, "sigmf", 2},
    {MfType::Dsigmf, "dsigmf", 4},   {MfType::Psigmf, "psigmf", 4},   {MfType::Smf, "smf", 2},
    {MfType::Zmf, "zmf", 2},         {MfType::Pimf, "pimf", 4},       {MfType::Constant, "constant", 1},
    {MfType::Linear, "linear", -1},
};

inline double sig(double a, double c, double x) { return 1.0 / (1.0 + std::exp(-a * (x - c))); }

// smf.m: a quadratic spline rising from 0 at a to 1 at b, joined at (a+b)/2; a >= b is a step.
inline double smf(double a, double b, double x) {
  if (a >= b) return x >= 0.5 * (a + b) ? 1.0 : 0.0;
  if (x <= a) return 0.0;
  if (x >= b) return 1.0;
  if (x <= 0.5 * (a + b)) {
    const double t = (x - a) / (b - a);
    return 2.0 * t * t;
  }
  const double t = (x - b) / (b - a);
  return 1.0 - 2.0 * t * t;
}
// zmf.m: the mirror image, falling from 1 at a to 0 at b.
inline double zmf(double a, double b, double x) {
  if (a >= b) return x <= 0.5 * (a + b) ? 1.0 : 0.0;
  if (x <= a) return 1.0;
  if (x >= b) return 0.0;
  if (x <= 0.5 * (a + b)) {
    const double t = (x - a) / (b - a);
    return 1.0 - 2.0 * t * t;
  }
  const double t = (x - b) / (b - a);
  return 2.0 * t * t;
}
}  // namespace

const char* mf_name(MfType t) {
  for (const auto& m : kMfs)
    if (m.type == t) return m.name;
  return "?";
}
bool mf_from_name(const std::string& name, MfType& out) {
  for (const auto& m : kMfs)
    if (name == m.name) {
      out = m.type;
      return true;
    }
  return false;
}
std::vector<std::string> mf_names() {
  std::vector<std::string> v;
  for (const auto& m : kMfs) v.emplace_back(m.name);
  return v;
}
int mf_param_count(MfType t, int n_inputs) {
  for (const auto& m : kMfs)
    if (m.type == t) return m.nparams < 0 ? n_inputs + 1 : m.nparams;
  return 0;
}
bool mf_piecewise_linear(MfType t) { return t == MfType::Trimf || t == MfType::Trapmf; }
bool mf_piecewise_quadratic(MfType t, const std::vector<double>& p) {
  switch (t) {
    case MfType::Trimf:
    case MfType::Trapmf:
    case MfType::Smf:
    case MfType::Zmf: return true;
    case MfType::Pimf:
      // smf(a, b) * zmf(c, d): quadratic where at most one half is in transition; where the open
      // intervals (a, b) and (c, d) overlap it is a quartic.
      return !(p[0] < p[1] && p[2] < p[3] && std::max(p[0], p[2]) < std::min(p[1], p[3]));
    default: return false;
  }
}

double mf_eval(MfType t, const double* p, double x) {
  switch (t) {
    case MfType::Trimf: {  // trimf.m: shoulders 0, slopes only where a != b / b != c, 1 at x == b
      const double a = p[0], b = p[1], c = p[2];
      if (x == b) return 1.0;
      if (x <= a || x >= c) return 0.0;
      if (x < b) return (x - a) / (b - a);
      return (c - x) / (c - b);
    }
    case MfType::Trapmf: {  // trapmf.m: min(y1, y2) of the rising and falling halves
      const double a = p[0], b = p[1], c = p[2], d = p[3];
      double y1 = 0.0, y2 = 0.0;
      if (x >= b) y1 = 1.0;
      else if (x >= a && a != b) y1 = (x - a) / (b - a);
      if (x <= c) y2 = 1.0;
      else if (x <= d && c != d) y2 = (d - x) / (d - c);
      return std::min(y1, y2);
    }
    case MfType::Gaussmf: {  // gaussmf.m [sigma c]
      const double z = (x - p[1]) / p[0];
      return std::exp(-0.5 * z * z);
    }
    case MfType::Gauss2mf: {  // gauss2mf.m [sig1 c1 sig2 c2]: left Gaussian below c1, right above c2
      double y1 = 1.0, y2 = 1.0;
      if (x <= p[1]) {
        const double z = (x - p[1]) / p[0];
        y1 = std::exp(-0.5 * z * z);
      }
      if (x >= p[3]) {
        const double z = (x - p[3]) / p[2];
        y2 = std::exp(-0.5 * z * z);
      }
      return y1 * y2;
    }
    case MfType::Gbellmf: {  // gbellmf.m [a b c]: 1 / (1 + |(x - c)/a|^(2b))
      const double z = std::abs((x - p[2]) / p[0]);
      return 1.0 / (1.0 + std::pow(z, 2.0 * p[1]));
    }
    case MfType::Sigmf: return sig(p[0], p[1], x);                                  // sigmf.m [a c]
    case MfType::Dsigmf: return std::abs(sig(p[0], p[1], x) - sig(p[2], p[3], x));  // dsigmf.m
    case MfType::Psigmf: return sig(p[0], p[1], x) * sig(p[2], p[3], x);            // psigmf.m
    case MfType::Smf: return smf(p[0], p[1], x);
    case MfType::Zmf: return zmf(p[0], p[1], x);
    case MfType::Pimf: return smf(p[0], p[1], x) * zmf(p[2], p[3], x);  // pimf.m = smf .* zmf
    case MfType::Constant:
    case MfType::Linear: return 0.0;
  }
  return 0.0;
}

double sugeno_value(MfType t, const double* p, const double* in, int n) {
  if (t == MfType::Constant) return p[0];
  double z = p[n];
  for (int i = 0; i < n; ++i) z += p[i] * in[i];
  return z;
}

const char* name_of(FisType v) { return v == FisType::Mamdani ? "mamdani" : "sugeno"; }
const char* name_of(AndMethod v) { return v == AndMethod::Min ? "min" : "prod"; }
const char* name_of(OrMethod v) { return v == OrMethod::Max ? "max" : "probor"; }
const char* name_of(ImpMethod v) { return v == ImpMethod::Min ? "min" : "prod"; }
const char* name_of(AggMethod v) {
  switch (v) {
    case AggMethod::Max: return "max";
    case AggMethod::Sum: return "sum";
    case AggMethod::Probor: return "probor";
  }
  return "?";
}
const char* name_of(Defuzz v) {
  switch (v) {
    case Defuzz::Centroid: return "centroid";
    case Defuzz::Bisector: return "bisector";
    case Defuzz::Mom: return "mom";
    case Defuzz::Som: return "som";
    case Defuzz::Lom: return "lom";
    case Defuzz::Wtaver: return "wtaver";
    case Defuzz::Wtsum: return "wtsum";
  }
  return "?";
}

int Variable::find_term(const std::string& n) const {
  for (std::size_t i = 0; i < terms.size(); ++i)
    if (terms[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void validate_variable(const Variable& v, bool is_output, const FisSpec& fis, Diagnostics& d) {
  const std::string what = std::string(is_output ? "output" : "input") + " '" + v.name + "'";
  if (v.name.empty()) d.error(v.mark, std::string(is_output ? "output" : "input") + " variable without a name");
  if (!std::isfinite(v.lo) || !std::isfinite(v.hi) || !(v.lo < v.hi))
    d.error(v.mark, what + ": range [" + num(v.lo) + " " + num(v.hi) + "]; expected finite lo < hi");
  if (v.terms.empty()) d.error(v.mark, what + " has no terms; expected at least one membership function");
  const int n_in = static_cast<int>(fis.inputs.size());
  for (const auto& t : v.terms) {
    // Term names need not be unique: MATLAB's rules refer to terms by index, and files written by
    // its tools repeat names. A readable rule naming a repeated term takes the first.
    const std::string tw = what + ", term '" + t.name + "'";
    if (t.name.empty()) d.error(t.mark, what + ": a term without a name");
    const bool sugeno_kind = t.type == MfType::Constant || t.type == MfType::Linear;
    if (!is_output && sugeno_kind)
      d.error(t.mark, tw + ": '" + mf_name(t.type) + "' is a Sugeno output kind; inputs take membership functions");
    if (is_output && fis.type == FisType::Sugeno && !sugeno_kind)
      d.error(t.mark, tw + ": '" + mf_name(t.type) + "' in a Sugeno system; expected 'constant' or 'linear'");
    if (is_output && fis.type == FisType::Mamdani && sugeno_kind)
      d.error(t.mark, tw + ": '" + mf_name(t.type) + "' in a Mamdani system; expected a membership function");
    const int want = mf_param_count(t.type, n_in);
    if (static_cast<int>(t.params.size()) != want) {
      d.error(t.mark, tw + ": " + mf_name(t.type) + " has " + std::to_string(t.params.size()) + " parameters; expected " +
                          std::to_string(want));
      continue;
    }
    bool finite = true;
    for (double p : t.params) finite = finite && std::isfinite(p);
    if (!finite) {
      d.error(t.mark, tw + ": a parameter is not a finite number");
      continue;
    }
    const auto& p = t.params;
    switch (t.type) {
      case MfType::Trimf:
        if (!(p[0] <= p[1] && p[1] <= p[2]))
          d.error(t.mark, tw + ": trimf [" + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "]; expected a <= b <= c");
        break;
      case MfType::Trapmf:
        if (!(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3]))
          d.error(t.mark, tw + ": trapmf parameters not ordered; expected a <= b <= c <= d");
        break;
      // Only sigma^2 enters gaussmf.m / gauss2mf.m, and MATLAB's clustering and ANFIS tools write
      // negative sigmas: accept any non-zero sigma.
      case MfType::Gaussmf:
        if (p[0] == 0.0) d.error(t.mark, tw + ": gaussmf sigma is 0; expected a non-zero number");
        break;
      case MfType::Gauss2mf:
        if (p[0] == 0.0 || p[2] == 0.0) d.error(t.mark, tw + ": gauss2mf sigma is 0; expected non-zero sigmas");
        break;
      case MfType::Gbellmf:
        if (p[0] == 0.0) d.error(t.mark, tw + ": gbellmf width a is 0; expected a != 0");
        break;
      default: break;
    }
  }
}
}  // namespace

bool validate(const FisSpec& fis, Diagnostics& d) {
  const std::size_t before = d.error_count();
  if (fis.inputs.empty()) d.error(fis.mark, "fuzzy system '" + fis.name + "' has no inputs");
  if (fis.outputs.empty()) d.error(fis.mark, "fuzzy system '" + fis.name + "' has no outputs");
  if (fis.outputs.size() > 32) d.error(fis.mark, "fuzzy system has " + std::to_string(fis.outputs.size()) + " outputs; at most 32 are supported");
  if (fis.rules.empty()) d.error(fis.mark, "fuzzy system '" + fis.name + "' has no rules");
  const bool sugeno = fis.type == FisType::Sugeno;
  const bool sugeno_defuzz = fis.defuzz == Defuzz::Wtaver || fis.defuzz == Defuzz::Wtsum;
  if (sugeno != sugeno_defuzz)
    d.error(fis.mark, std::string("defuzzification '") + name_of(fis.defuzz) + "' in a " + name_of(fis.type) +
                          " system; expected " +
                          (sugeno ? "'wtaver' or 'wtsum'" : "'centroid', 'bisector', 'mom', 'som' or 'lom'"));
  // Variable names are unique among the inputs and among the outputs; an input and an output may
  // share one (MATLAB allows it; ports and rule clauses keep them apart).
  std::set<std::string> in_names, out_names;
  for (const auto& v : fis.inputs) {
    validate_variable(v, false, fis, d);
    if (!in_names.insert(v.name).second) d.error(v.mark, "input '" + v.name + "' is defined twice");
  }
  for (const auto& v : fis.outputs) {
    validate_variable(v, true, fis, d);
    if (!out_names.insert(v.name).second) d.error(v.mark, "output '" + v.name + "' is defined twice");
  }
  for (std::size_t r = 0; r < fis.rules.size(); ++r) {
    const Rule& rule = fis.rules[r];
    const std::string rw = "rule " + std::to_string(r + 1);
    if (rule.ante.size() != fis.inputs.size() || rule.cons.size() != fis.outputs.size()) {
      d.error(rule.mark, rw + " has " + std::to_string(rule.ante.size()) + " antecedent and " +
                             std::to_string(rule.cons.size()) + " consequent indices; expected " +
                             std::to_string(fis.inputs.size()) + " and " + std::to_string(fis.outputs.size()));
      continue;
    }
    bool any_a = false, any_c = false;
    for (std::size_t i = 0; i < rule.ante.size(); ++i) {
      const int k = rule.ante[i], n = static_cast<int>(fis.inputs[i].terms.size());
      if (k != 0) any_a = true;
      if (std::abs(k) > n)
        d.error(rule.mark, rw + ": input " + std::to_string(i + 1) + " ('" + fis.inputs[i].name + "') term index " +
                               std::to_string(k) + "; expected 0 (don't care) or +-1.." + std::to_string(n));
    }
    for (std::size_t o = 0; o < rule.cons.size(); ++o) {
      const int k = rule.cons[o], n = static_cast<int>(fis.outputs[o].terms.size());
      if (k != 0) any_c = true;
      // A negative index is NOT (the term 1 - mu), as MATLAB; Sugeno consequents cannot be negated.
      if (k < 0 && fis.type == FisType::Sugeno)
        d.error(rule.mark, rw + ": output " + std::to_string(o + 1) + " ('" + fis.outputs[o].name +
                               "') has a NOT consequent (" + std::to_string(k) + ") in a Sugeno system; expected 0.." +
                               std::to_string(n));
      else if (std::abs(k) > n)
        d.error(rule.mark, rw + ": output " + std::to_string(o + 1) + " ('" + fis.outputs[o].name + "') term index " +
                               std::to_string(k) + "; expected 0 (none) or +-1.." + std::to_string(n));
    }
    if (!any_a) d.error(rule.mark, rw + " has no antecedent clause; expected at least one input term");
    if (!any_c) d.error(rule.mark, rw + " has no consequent; expected at least one output term");
    if (!(rule.weight >= 0.0 && rule.weight <= 1.0))
      d.error(rule.mark, rw + ": weight " + num(rule.weight) + "; expected a number in [0, 1]");
  }
  return d.error_count() == before;
}

// ---------------------------------------------------------------------------------------------
// Engine

namespace {
// The x interval outside which a membership function is exactly 0 (validated parameters): lets
// the sampled path skip samples where a term contributes an exact zero. Unbounded: +-inf.
void mf_support(MfType t, const std::vector<double>& p, double& lo, double& hi) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  lo = -inf;
  hi = inf;
  switch (t) {
    case MfType::Trimf: lo = p[0], hi = p[2]; break;
    case MfType::Trapmf: lo = p[0], hi = p[3]; break;
    case MfType::Smf: lo = std::min(p[0], 0.5 * (p[0] + p[1])); break;   // a >= b: a step at (a+b)/2
    case MfType::Zmf: hi = std::max(p[1], 0.5 * (p[0] + p[1])); break;
    case MfType::Pimf: lo = std::min(p[0], 0.5 * (p[0] + p[1])), hi = std::max(p[3], 0.5 * (p[2] + p[3])); break;
    default: break;
  }
}
}  // namespace

Engine::Engine(const FisSpec& fis, int resolution, Mode mode)
    : type_(fis.type), and_(fis.and_method), or_(fis.or_method), imp_(fis.imp_method), agg_(fis.agg_method),
      defuzz_(fis.defuzz), n_in_(static_cast<int>(fis.inputs.size())), n_out_(static_cast<int>(fis.outputs.size())),
      n_rules_(static_cast<int>(fis.rules.size())), resolution_(std::max(3, resolution)), mode_(mode) {
  for (int i = 0; i < n_in_; ++i) {
    in_term_off_.push_back(static_cast<int>(in_type_.size()));
    for (const auto& t : fis.inputs[static_cast<std::size_t>(i)].terms) {
      in_type_.push_back(t.type);
      in_par_off_.push_back(static_cast<int>(in_par_.size()));
      in_of_term_.push_back(i);
      double slo = 0.0, shi = 0.0;
      mf_support(t.type, t.params, slo, shi);
      in_sup_lo_.push_back(slo);
      in_sup_hi_.push_back(shi);
      in_par_.insert(in_par_.end(), t.params.begin(), t.params.end());
    }
  }
  in_term_off_.push_back(static_cast<int>(in_type_.size()));
  n_mu_ = in_type_.size();
  for (const auto& r : fis.rules) {
    rule_begin_.push_back(static_cast<int>(clause_term_.size()));
    for (int i = 0; i < n_in_; ++i) {
      const int k = r.ante[static_cast<std::size_t>(i)];
      if (k == 0) continue;  // don't care
      clause_term_.push_back(in_term_off_[static_cast<std::size_t>(i)] + std::abs(k) - 1);
      clause_neg_.push_back(k < 0 ? 1 : 0);
    }
    rule_or_.push_back(r.use_or ? 1 : 0);
    rule_weight_.push_back(r.weight);
  }
  rule_begin_.push_back(static_cast<int>(clause_term_.size()));
  // Pruning input: one that every rule ANDs with a positive clause. A rule's strength is then 0
  // (exactly, for min and prod) unless its term of that input has a non-zero membership.
  for (int i = 0; i < n_in_ && prune_input_ < 0; ++i) {
    bool all = n_rules_ > 0;
    for (const auto& r : fis.rules) all = all && !r.use_or && r.ante[static_cast<std::size_t>(i)] > 0;
    if (all) prune_input_ = i;
  }
  if (prune_input_ >= 0) {
    const auto ui = static_cast<std::size_t>(prune_input_);
    for (std::size_t t = 0; t < fis.inputs[ui].terms.size(); ++t) {
      term_rule_begin_.push_back(static_cast<int>(term_rules_.size()));
      for (int r = 0; r < n_rules_; ++r)
        if (fis.rules[static_cast<std::size_t>(r)].ante[ui] == static_cast<int>(t) + 1) term_rules_.push_back(r);
    }
    term_rule_begin_.push_back(static_cast<int>(term_rules_.size()));
  }
  // The rule table of two inputs (every rule an AND of a positive clause on each): the rules of
  // each pair of terms, so that only the pairs with both memberships non-zero are visited.
  bool grid = n_in_ == 2 && n_rules_ > 0;
  for (const auto& r : fis.rules) grid = grid && !r.use_or && r.ante[0] > 0 && r.ante[1] > 0;
  if (grid) {
    const auto n1 = fis.inputs[1].terms.size();
    grid_n1_ = static_cast<int>(n1);
    for (std::size_t cell = 0; cell < fis.inputs[0].terms.size() * n1; ++cell) {
      grid_begin_.push_back(static_cast<int>(grid_rules_.size()));
      for (int r = 0; r < n_rules_; ++r) {
        const auto& a = fis.rules[static_cast<std::size_t>(r)].ante;
        if (static_cast<std::size_t>(a[0] - 1) * n1 + static_cast<std::size_t>(a[1] - 1) == cell) grid_rules_.push_back(r);
      }
    }
    grid_begin_.push_back(static_cast<int>(grid_rules_.size()));
  }
  std::size_t max_terms = 0, max_cons = 0;
  cons_of_rule_.assign(static_cast<std::size_t>(n_rules_) * static_cast<std::size_t>(n_out_), -1);
  for (int o = 0; o < n_out_; ++o) {
    const auto& v = fis.outputs[static_cast<std::size_t>(o)];
    const int nt = static_cast<int>(v.terms.size());
    bool has_not = false;
    std::size_t ncons = 0;
    for (int r = 0; r < n_rules_; ++r) {
      const int k = fis.rules[static_cast<std::size_t>(r)].cons[static_cast<std::size_t>(o)];
      if (k == 0) continue;
      has_not = has_not || k < 0;
      ++ncons;
      // Local term index within the output; a NOT consequent names the negated copy.
      cons_of_rule_[static_cast<std::size_t>(r) * static_cast<std::size_t>(n_out_) + static_cast<std::size_t>(o)] =
          k > 0 ? k - 1 : nt + (-k) - 1;
    }
    max_cons = std::max(max_cons, ncons);
    out_term_off_.push_back(static_cast<int>(out_type_.size()));
    bool pwl = agg_ != AggMethod::Probor && !has_not;
    bool quad = pwl;  // every term piecewise quadratic (walk_quadratic)
    for (int copy = 0; copy < (has_not ? 2 : 1); ++copy)
      for (const auto& t : v.terms) {
        out_type_.push_back(t.type);
        out_par_off_.push_back(static_cast<int>(out_par_.size()));
        out_par_.insert(out_par_.end(), t.params.begin(), t.params.end());
        out_neg_.push_back(copy == 1 ? 1 : 0);
        double slo = 0, shi = 0;
        mf_support(t.type, t.params, slo, shi);
        if (copy == 1) slo = -std::numeric_limits<double>::infinity(), shi = std::numeric_limits<double>::infinity();
        out_sup_lo_.push_back(slo);
        out_sup_hi_.push_back(shi);
        pwl = pwl && mf_piecewise_linear(t.type);
        quad = quad && mf_piecewise_quadratic(t.type, t.params);
      }
    max_terms = std::max(max_terms, static_cast<std::size_t>(has_not ? 2 * nt : nt));
    out_lo_.push_back(v.lo);
    out_hi_.push_back(v.hi);
    const bool analytic = mode_ == Mode::Exact && type_ == FisType::Mamdani;
    exact_.push_back(analytic && pwl ? 1 : analytic && quad ? 2 : 0);
  }
  out_term_off_.push_back(static_cast<int>(out_type_.size()));
  for (std::size_t t = 0; t < out_type_.size(); ++t) {
    const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
    double i0 = 0.0, i1 = 0.0;
    switch (out_type_[t]) {
      case MfType::Trimf: i0 = 1.0 / (p[1] - p[0]), i1 = 1.0 / (p[2] - p[1]); break;
      case MfType::Trapmf:
      case MfType::Pimf: i0 = 1.0 / (p[1] - p[0]), i1 = 1.0 / (p[3] - p[2]); break;
      case MfType::Smf:
      case MfType::Zmf: i0 = 1.0 / (p[1] - p[0]); break;
      default: break;
    }
    QuadTerm q{{0.0, 0.0, 0.0, 0.0}, {i0, i1}, out_type_[t]};
    const std::size_t end = t + 1 < out_type_.size() ? static_cast<std::size_t>(out_par_off_[t + 1]) : out_par_.size();
    const std::size_t np = std::min<std::size_t>(4, end - static_cast<std::size_t>(out_par_off_[t]));
    for (std::size_t j = 0; j < np; ++j) q.p[j] = p[j];
    out_q_.push_back(q);
  }
  knot_first_.assign(out_type_.size(), 0);
  for (int o = 0; o < n_out_; ++o) {
    knot_begin_.push_back(static_cast<int>(knot_x_.size()));
    const int t0 = out_term_off_[static_cast<std::size_t>(o)], nt = out_term_off_[static_cast<std::size_t>(o) + 1] - t0;
    if (exact_[static_cast<std::size_t>(o)] == 0 || nt > 64) continue;
    // The knots the walks' breakpoints take from each term (the same expressions).
    std::vector<std::pair<double, std::uint64_t>> kn;
    for (int lt = 0; lt < nt; ++lt) {
      const auto t = static_cast<std::size_t>(t0 + lt);
      const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
      const std::uint64_t bit = std::uint64_t{1} << lt;
      auto add = [&](double x) { kn.emplace_back(x, bit); };
      switch (out_type_[t]) {
        case MfType::Trimf: add(p[0]), add(p[1]), add(p[2]); break;
        case MfType::Trapmf: add(p[0]), add(p[1]), add(p[2]), add(p[3]); break;
        case MfType::Smf:
        case MfType::Zmf: add(p[0]), add(0.5 * (p[0] + p[1])), add(p[1]); break;
        default:
          add(p[0]), add(0.5 * (p[0] + p[1])), add(p[1]);
          add(p[2]), add(0.5 * (p[2] + p[3])), add(p[3]);
          break;
      }
    }
    std::stable_sort(kn.begin(), kn.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [x, bit] : kn) {
      if (static_cast<int>(knot_x_.size()) > knot_begin_.back() && knot_x_.back() == x) knot_mask_.back() |= bit;
      else knot_x_.push_back(x), knot_mask_.push_back(bit);
    }
    for (int lt = 0; lt < nt; ++lt) {
      int i = knot_begin_.back();
      while (!(knot_mask_[static_cast<std::size_t>(i)] >> lt & 1u)) ++i;
      knot_first_[static_cast<std::size_t>(t0 + lt)] = i;
    }
  }
  knot_begin_.push_back(static_cast<int>(knot_x_.size()));
  reduce_per_term_ = agg_ == AggMethod::Max || (agg_ == AggMethod::Sum && imp_ == ImpMethod::Prod);
  max_imp_ = std::max<std::size_t>(1, reduce_per_term_ ? max_terms : max_cons);
  const std::size_t m = max_imp_;
  // Both walks (the linear one in the quadratic one's layout): breakpoints (10 per set + 2), three
  // coefficients per set, up to two crossings per pair, the sets' supports, terms and levels in
  // order, the clip points (2 per set).
  const std::size_t exact_scratch = (10 * m + 2) + 3 * m + m * (m - 1) + 2 + 4 * m + 2 * m;
  bool all_exact = true;
  for (auto e : exact_) all_exact = all_exact && e != 0;
  if (type_ == FisType::Sugeno) all_exact = true;  // no set to sample
  const std::size_t scratch = all_exact ? exact_scratch : std::max(exact_scratch, static_cast<std::size_t>(resolution_));
  // mu, fired weights, fired rule indices, lev, tid, scratch, the non-zero input terms.
  scratch_size_ = scratch;
  work_size_ = n_mu_ + 2 * static_cast<std::size_t>(n_rules_) + 2 * m + scratch + n_mu_;
}

std::vector<double> Engine::operator()(const std::vector<double>& in) const {
  std::vector<double> work(work_size_), out(static_cast<std::size_t>(n_out_));
  evaluate(in.data(), out.data(), work);
  return out;
}

double Engine::out_mf(std::size_t t, double x) const {
  const double m = mf_eval(out_type_[t], &out_par_[static_cast<std::size_t>(out_par_off_[t])], x);
  return out_neg_[t] ? 1.0 - m : m;
}

double Engine::aggregate_at(const Implied& s, double x) const {
  double acc = 0.0;
  for (int k = 0; k < s.n; ++k) {
    const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
    const double mu = out_mf(t, x);
    const double v = imp_ == ImpMethod::Min ? std::min(s.lev[k], mu) : s.lev[k] * mu;
    switch (agg_) {
      case AggMethod::Max: acc = std::max(acc, v); break;
      case AggMethod::Sum: acc += v; break;
      case AggMethod::Probor: acc = acc + v - acc * v; break;
    }
  }
  return acc;
}

// Exact mode, a zero-area set: the fired zero-width terms (trimf [c c c], trapmf [c c c c]) are
// singletons; the result is their strength-weighted mean (mom/som/lom: over those at the highest
// strength), the limit of ever narrower triangles of the same heights.
bool Engine::singletons(int o, const Implied& s, double& y) const {
  const double lo = out_lo_[static_cast<std::size_t>(o)], hi = out_hi_[static_cast<std::size_t>(o)];
  double num = 0.0, den = 0.0, top = 0.0, tsum = 0.0, som = 0.0, som_abs = std::numeric_limits<double>::infinity();
  double lom = 0.0, lom_abs = -1.0;
  int tn = 0;
  for (int k = 0; k < s.n; ++k) {
    const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
    if (!mf_piecewise_linear(out_type_[t])) continue;  // a spline has area or is a step
    const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
    const int np = out_type_[t] == MfType::Trimf ? 3 : 4;
    if (p[0] != p[np - 1] || p[0] < lo || p[0] > hi) continue;
    const double L = s.lev[k], x = p[0];
    num += L * x;
    den += L;
    if (L > top) top = L, tsum = 0.0, tn = 0, som_abs = std::numeric_limits<double>::infinity(), lom_abs = -1.0;
    if (L == top) {
      tsum += x;
      ++tn;
      if (std::abs(x) < som_abs) som_abs = std::abs(x), som = x;
      if (std::abs(x) > lom_abs) lom_abs = std::abs(x), lom = x;
    }
  }
  if (!(den > 0.0)) return false;
  switch (defuzz_) {
    case Defuzz::Mom: y = tsum / tn; break;
    case Defuzz::Som: y = som; break;
    case Defuzz::Lom: y = lom; break;
    default: y = num / den; break;
  }
  return true;
}

namespace {
// trimf / trapmf exactly as mf_eval computes them (same operations, same bits), without the
// dispatch over every kind: the inner loop of the exact path.
inline double pwl_mf(MfType t, const double* p, double x) {
  if (t == MfType::Trimf) {
    const double a = p[0], b = p[1], c = p[2];
    if (x == b) return 1.0;
    if (x <= a || x >= c) return 0.0;
    if (x < b) return (x - a) / (b - a);
    return (c - x) / (c - b);
  }
  const double a = p[0], b = p[1], c = p[2], d = p[3];
  double y1 = 0.0, y2 = 0.0;
  if (x >= b) y1 = 1.0;
  else if (x >= a && a != b) y1 = (x - a) / (b - a);
  if (x <= c) y2 = 1.0;
  else if (x <= d && c != d) y2 = (d - x) / (d - c);
  return std::min(y1, y2);
}

// MATLAB's maximisers (defuzz.m: mom, and som / lom by absolute value) of a set walked piece by
// piece from left to right: a piece at the maximum fmax (within 1e-12 of it) all along is a
// plateau; otherwise its ends, and an inner peak, count as points where they reach it. A
// maximiser at a piece's left end is counted there unless the previous piece ended at it at the
// maximum (then it was counted as that piece's right end); after a vertical edge it was not.
// mom is the middle of the plateaus when there are any, else the mean of the points.
struct Maxima {
  double fmax, tol;
  double plat_len = 0.0, plat_mom = 0.0, pt_sum = 0.0;
  int pt_n = 0;
  double som = 0.0, som_abs = std::numeric_limits<double>::infinity();
  double lom = 0.0, lom_abs = -1.0;
  bool prev_a1 = false;
  explicit Maxima(double m) : fmax(m), tol(1e-12 * m) {}
  bool at_max(double f) const { return f >= fmax - tol; }
  void point(double x) {
    if (std::abs(x) < som_abs) som_abs = std::abs(x), som = x;
    if (std::abs(x) > lom_abs) lom_abs = std::abs(x), lom = x;
  }
  void piece(double x0, double x1, bool a0, bool a1, bool plateau, bool inner, double x_inner) {
    if (plateau) {
      plat_len += x1 - x0;
      plat_mom += (x1 - x0) * 0.5 * (x0 + x1);
      point(std::clamp(0.0, x0, x1));
      point(x0);
      point(x1);
    } else {
      if (a0 && !prev_a1) pt_sum += x0, ++pt_n, point(x0);
      if (inner) pt_sum += x_inner, ++pt_n, point(x_inner);
      if (a1) pt_sum += x1, ++pt_n, point(x1);
    }
    prev_a1 = a1 && !plateau;
  }
  double result(Defuzz d) const {
    if (d == Defuzz::Som) return som;
    if (d == Defuzz::Lom) return lom;
    return plat_len > 0.0 ? plat_mom / plat_len : pt_sum / std::max(1, pt_n);
  }
};

// Sorts n values in place and drops repeats; returns the new count. Insertion sort: a few dozen
// breakpoints, mostly in order already (terms are listed by position), where std::sort's setup
// costs more than the sorting.
int sort_unique(double* v, int n) {
  for (int i = 1; i < n; ++i) {
    const double x = v[i];
    int j = i - 1;
    for (; j >= 0 && v[j] > x; --j) v[j + 1] = v[j];
    v[j + 1] = x;
  }
  return static_cast<int>(std::unique(v, v + n) - v);
}
}  // namespace

// The part of output o's range where some implied set can be non-zero: the hull of their
// supports within [lo, hi]. The walks start and end there: outside it every piece is 0 and adds
// exactly 0 to every sum. False when it is empty.
bool Engine::support_hull(int o, const Implied& s, double& lo, double& hi) const {
  double a = std::numeric_limits<double>::infinity(), b = -a;
  for (int k = 0; k < s.n; ++k) {
    const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
    a = std::min(a, out_sup_lo_[t]);
    b = std::max(b, out_sup_hi_[t]);
  }
  lo = std::max(a, out_lo_[static_cast<std::size_t>(o)]);
  hi = std::min(b, out_hi_[static_cast<std::size_t>(o)]);
  return lo < hi;
}

namespace {
// Where a spline meets a clip level 0 < L < 1, solved from its halves (smf.m: 2 t^2 below the
// joint (a+b)/2 with t = (x - a)/(b - a), 1 - 2 t^2 above it with t = (x - b)/(b - a)); a < b.
inline double smf_at(double a, double b, double L) {
  return L <= 0.5 ? a + (b - a) * std::sqrt(0.5 * L) : b - (b - a) * std::sqrt(0.5 * (1.0 - L));
}
// zmf.m, the mirror image: 1 - 2 t^2 below the joint, 2 t^2 above it.
inline double zmf_at(double a, double b, double L) {
  return L >= 0.5 ? a + (b - a) * std::sqrt(0.5 * (1.0 - L)) : b - (b - a) * std::sqrt(0.5 * L);
}
// One piece of smf(a, b) (rising = true) or zmf(a, b): the polynomial of the knot interval that
// holds xm, evaluated at x (smf.m / zmf.m: 2 t^2 and 1 - 2 t^2, t from a resp. b in units of
// b - a; a >= b is a step at the joint). The walk's breakpoints include every knot, so one piece
// covers the whole interval, and its ends take the one-sided limits from inside.
struct SplinePiece {
  int kind;  // 0: 0, 1: 1, 2: 2 ((x - a) k)^2, 3: 1 - 2 ((x - a) k)^2, 4: 2 ((x - b) k)^2, 5: 1 - 2 ((x - b) k)^2
  double a, b, k;
  // inv: 1 / (b - a), computed once (Engine::out_q_).
  SplinePiece(bool rising, double a_, double b_, double inv, double xm) : kind(0), a(a_), b(b_), k(0.0) {
    const double mid = 0.5 * (a + b);
    if (a >= b) kind = (xm >= mid) == rising ? 1 : 0;
    else if (xm <= a) kind = rising ? 0 : 1;
    else if (xm >= b) kind = rising ? 1 : 0;
    else {
      k = inv;
      kind = xm <= mid ? (rising ? 2 : 3) : (rising ? 5 : 4);
    }
  }
  [[gnu::always_inline]] double at(double x) const {
    switch (kind) {
      case 0: return 0.0;
      case 1: return 1.0;
      case 2: { const double t = (x - a) * k; return 2.0 * t * t; }
      case 3: { const double t = (x - a) * k; return 1.0 - 2.0 * t * t; }
      case 4: { const double t = (x - b) * k; return 2.0 * t * t; }
      default: { const double t = (x - b) * k; return 1.0 - 2.0 * t * t; }
    }
  }
};
// A piecewise-quadratic term on an interval inside one of its knot intervals (chosen by the
// midpoint xm): its values at the ends and the midpoint, v[0..2]. inv: the reciprocals of the
// widths (Engine::out_q_), the same divisions made once.
// Inlined into the walk's inner loop (measured with callgrind: 4417 -> 4338 instructions an
// evaluation of seed 002's base).
[[gnu::always_inline]] inline void term_piece(MfType t, const double* p, const double* inv, double xa, double xm,
                                              double xb, double* v) {
  auto lin = [&](double x0, double k, double sign) {  // sign (x - x0) k
    v[0] = sign * (xa - x0) * k, v[1] = sign * (xm - x0) * k, v[2] = sign * (xb - x0) * k;
  };
  auto konst = [&](double c) { v[0] = v[1] = v[2] = c; };
  switch (t) {
    case MfType::Trimf:  // trimf.m
      if (xm <= p[0] || xm >= p[2]) konst(0.0);
      else if (xm < p[1]) lin(p[0], inv[0], 1.0);
      else lin(p[2], inv[1], -1.0);
      return;
    case MfType::Trapmf:  // trapmf.m
      if (xm <= p[0] || xm >= p[3]) konst(0.0);
      else if (xm < p[1]) lin(p[0], inv[0], 1.0);
      else if (xm <= p[2]) konst(1.0);
      else lin(p[3], inv[1], -1.0);
      return;
    case MfType::Smf:
    case MfType::Zmf: {
      const SplinePiece sp(t == MfType::Smf, p[0], p[1], inv[0], xm);
      v[0] = sp.at(xa), v[1] = sp.at(xm), v[2] = sp.at(xb);
      return;
    }
    default: {  // Pimf = smf .* zmf (pimf.m); one factor is constant where the halves do not overlap
      const SplinePiece s(true, p[0], p[1], inv[0], xm), z(false, p[2], p[3], inv[1], xm);
      v[0] = s.at(xa) * z.at(xa), v[1] = s.at(xm) * z.at(xm), v[2] = s.at(xb) * z.at(xb);
      return;
    }
  }
}
// A trimf / trapmf term on an interval inside one of its linear pieces (chosen by the midpoint
// xm): its values at the ends, the one-sided limits from inside where the term has a vertical
// edge. inv: the reciprocals of the slopes' widths (Engine::out_q_).
[[gnu::always_inline]] inline void line_piece(MfType t, const double* p, const double* inv, double xa, double xm,
                                              double xb, double& va, double& vb) {
  switch (t) {
    case MfType::Trimf:  // trimf.m
      if (xm <= p[0] || xm >= p[2]) va = vb = 0.0;
      else if (xm < p[1]) va = (xa - p[0]) * inv[0], vb = (xb - p[0]) * inv[0];
      else va = (p[2] - xa) * inv[1], vb = (p[2] - xb) * inv[1];
      return;
    default:  // Trapmf, trapmf.m
      if (xm <= p[0] || xm >= p[3]) va = vb = 0.0;
      else if (xm < p[1]) va = (xa - p[0]) * inv[0], vb = (xb - p[0]) * inv[0];
      else if (xm <= p[2]) va = vb = 1.0;
      else va = (p[3] - xa) * inv[1], vb = (p[3] - xb) * inv[1];
      return;
  }
}
// The quadratic on u in [0, 1] through (0, f0), (1/2, fm), (1, f1), as f0 + B u + A u^2.
struct Quad {
  double a, b, c;
  Quad(double f0, double fm, double f1) : a(2.0 * (f0 + f1 - 2.0 * fm)), b(f1 - f0 - a), c(f0) {}
  double at(double u) const { return c + u * (b + u * a); }
  // integral over [0, u]
  double area(double u) const { return u * (c + u * (0.5 * b + u * a / 3.0)); }
};
// Roots in the open interval (0, 1) of c + b u + a u^2, written to r; returns their number
// (0..2). A quadratic term below 1e-12 of the others is rounding of a straight line.
inline int roots01(double a, double b, double c, double* r) {
  int n = 0;
  auto keep = [&](double u) {
    if (u > 0.0 && u < 1.0) r[n++] = u;
  };
  if (std::abs(a) <= 1e-12 * (std::abs(b) + std::abs(c))) {
    if (b != 0.0) keep(-c / b);
    return n;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  // The stable pair of roots (Numerical Recipes, 3rd ed., eq. 5.6.4-5.6.5).
  const double m = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (m == 0.0) return 0;  // b = c = 0: a double root at u = 0
  keep(m / a);
  keep(c / m);
  return n;
}
// The largest value of a piece strictly inside it (a concave piece's vertex), else 0.
inline double inner_peak(double f0, double fm, double f1, double& u) {
  const Quad q(f0, fm, f1);
  if (!(q.a < 0.0)) return 0.0;
  u = -q.b / (2.0 * q.a);
  return u > 0.0 && u < 1.0 ? q.at(u) : 0.0;
}
}  // namespace

// Walks the aggregated set of output o from lo to hi as quadratic pieces emit(x0, x1, f0, fm, f1)
// (values at the ends and the midpoint). Valid for piecewise-quadratic terms with max or sum
// aggregation (exact_[o] == 2). Between consecutive breakpoints (the terms' knots and the points
// where a clip level meets a slope) every implied set is one polynomial of degree <= 2, the
// term's piece there (term_piece).
// The breakpoints of output o's aggregated set from lo to hi (its support hull), sorted and
// unique, into bp; returns their count. They are lo, hi, the fired terms' knots and the points
// where a clip level meets a slope inside (lo, hi): between two of them every implied set is one
// piece of its term. cx: room for the clip points (2 per set). Both walks take them from here.
int Engine::breakpoints(int o, const Implied& s, double lo, double hi, double* bp, double* cx) const {
  int nb = 0;
  const bool clip = imp_ == ImpMethod::Min;
  const auto uo = static_cast<std::size_t>(o);
  if (knot_begin_[uo] < knot_begin_[uo + 1]) {
    // The breakpoints, sorted and unique, without sorting them: the fired terms' knots come in
    // order from the output's knot list, the clip points (a few) are sorted, and the two are
    // merged. The same values as the general path below.
    int nc = 0;
    auto add_clip = [&](double x) { cx[nc++] = x; };
    const int t0 = out_term_off_[uo];
    std::uint64_t fired = 0;
    int first = knot_begin_[uo + 1];
    for (int k = 0; k < s.n; ++k) {
      const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
      fired |= std::uint64_t{1} << (static_cast<int>(t) - t0);
      first = std::min(first, knot_first_[t]);
      const double L = s.lev[k];
      if (!(clip && L < 1.0)) continue;
      const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
      switch (out_type_[t]) {
        case MfType::Trimf:
          add_clip(p[0] + L * (p[1] - p[0]));
          add_clip(p[2] - L * (p[2] - p[1]));
          break;
        case MfType::Trapmf:
          add_clip(p[0] + L * (p[1] - p[0]));
          add_clip(p[3] - L * (p[3] - p[2]));
          break;
        case MfType::Smf:
          if (p[0] < p[1]) add_clip(smf_at(p[0], p[1], L));
          break;
        case MfType::Zmf:
          if (p[0] < p[1]) add_clip(zmf_at(p[0], p[1], L));
          break;
        default:  // Pimf
          if (p[0] < p[1]) add_clip(smf_at(p[0], p[1], L));
          if (p[2] < p[3]) add_clip(zmf_at(p[2], p[3], L));
          break;
      }
    }
    // Those inside (lo, hi), sorted in place (a few, mostly in order already).
    int nin = 0;
    for (int a = 0; a < nc; ++a) {
      const double x = cx[a];
      if (!(x > lo && x < hi)) continue;
      int i = nin - 1;
      for (; i >= 0 && cx[i] > x; --i) cx[i + 1] = cx[i];
      cx[i + 1] = x;
      ++nin;
    }
    nc = nin;
    bp[nb++] = lo;
    double last = lo;
    int j = 0;
    for (int i = first; i < knot_begin_[uo + 1]; ++i) {
      const double x = knot_x_[static_cast<std::size_t>(i)];
      if (!(x < hi)) break;
      if (!(x > lo) || !(knot_mask_[static_cast<std::size_t>(i)] & fired)) continue;
      for (; j < nc && cx[j] <= x; ++j)
        if (cx[j] != last) bp[nb++] = last = cx[j];
      if (x != last) bp[nb++] = last = x;
    }
    for (; j < nc; ++j)
      if (cx[j] != last) bp[nb++] = last = cx[j];
    bp[nb++] = hi;
  } else {
    bp[nb++] = lo;
    bp[nb++] = hi;
    auto add = [&](double x) {
      if (x > lo && x < hi) bp[nb++] = x;
    };
    for (int k = 0; k < s.n; ++k) {
      const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
      const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
      const double L = s.lev[k];
      const bool cl = clip && L < 1.0;
      switch (out_type_[t]) {
        // In ascending order, so that the insertion sort below has little to move.
        case MfType::Trimf:
          add(p[0]);
          if (cl) add(p[0] + L * (p[1] - p[0]));
          add(p[1]);
          if (cl) add(p[2] - L * (p[2] - p[1]));
          add(p[2]);
          break;
        case MfType::Trapmf:
          add(p[0]);
          if (cl) add(p[0] + L * (p[1] - p[0]));
          add(p[1]), add(p[2]);
          if (cl) add(p[3] - L * (p[3] - p[2]));
          add(p[3]);
          break;
        case MfType::Smf:
        case MfType::Zmf:
          add(p[0]), add(0.5 * (p[0] + p[1])), add(p[1]);
          if (cl && p[0] < p[1]) add(out_type_[t] == MfType::Smf ? smf_at(p[0], p[1], L) : zmf_at(p[0], p[1], L));
          break;
        default:  // Pimf
          add(p[0]), add(0.5 * (p[0] + p[1])), add(p[1]);
          if (cl && p[0] < p[1]) add(smf_at(p[0], p[1], L));
          add(p[2]), add(0.5 * (p[2] + p[3])), add(p[3]);
          if (cl && p[2] < p[3]) add(zmf_at(p[2], p[3], L));
          break;
      }
    }
    nb = sort_unique(bp, nb);
  }
  return nb;
}

// The implied sets in the order their supports begin (slo, shi; ord: the flat term, olev: the
// level), by insertion (a few, mostly in order already), so that an interval need only look at
// the sets up to the first that begins beyond it.
void Engine::sets_by_support(const Implied& s, double* slo, double* shi, double* ord, double* olev) const {
  for (int k = 0; k < s.n; ++k) {
    const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
    int i = k - 1;
    for (; i >= 0 && slo[i] > out_sup_lo_[t]; --i)
      slo[i + 1] = slo[i], shi[i + 1] = shi[i], ord[i + 1] = ord[i], olev[i + 1] = olev[i];
    slo[i + 1] = out_sup_lo_[t];
    shi[i + 1] = out_sup_hi_[t];
    ord[i + 1] = s.tid[k];
    olev[i + 1] = s.lev[k];
  }
}

template <class F>
void Engine::walk_quadratic(int o, const Implied& s, double* scratch, F&& emit) const {
  double lo = 0.0, hi = 0.0;
  if (!support_hull(o, s, lo, hi)) return;
  const std::size_t m = max_imp_;
  double* bp = scratch;
  const bool clip = imp_ == ImpMethod::Min;
  double* qa = bp + (10 * m + 2);  // each set on the interval as qc + qb u + qa u^2 (Quad)
  double* qb = qa + m;
  double* qc = qb + m;
  double* cr = qc + m;  // crossings of pairs of sets (fractions of the interval)
  // The sets by where their supports begin (a few, mostly in order already): an interval need
  // only look at the sets up to the first that begins beyond it.
  double* slo = cr + m * (m - 1) + 2;
  double* shi = slo + m;
  double* ord = shi + m;  // their terms
  double* olev = ord + m;  // and levels
  const int nb = breakpoints(o, s, lo, hi, bp, olev + m);
  sets_by_support(s, slo, shi, ord, olev);
  int i0 = 0;
  for (int j = 0; j + 1 < nb; ++j) {
    const double xa = bp[j], xb = bp[j + 1], h = xb - xa;
    if (!(h > 0.0)) continue;
    const double xm = xa + 0.5 * h;
    int nl = 0;
    double s0 = 0.0, sm = 0.0, s1 = 0.0;
    for (int i = i0; i < s.n && slo[i] < xb; ++i) {
      if (xa >= shi[i]) {
        i0 += i == i0;  // the sets before i0 end at or before xa, which only grows: done
        continue;
      }
      double v[3];
      const QuadTerm& qt = out_q_[static_cast<std::size_t>(static_cast<int>(ord[i]))];
      term_piece(qt.type, qt.p, qt.inv, xa, xm, xb, v);
      const double L = olev[i];
      // The clip points are breakpoints, so min(L, mu) is L or mu on the whole interval: L where
      // the middle reaches it (as in walk_pieces: an end at a clip point stays exactly L).
      if (clip) {
        if (v[1] >= L) v[0] = v[1] = v[2] = L;
        else v[0] = std::min(L, v[0]), v[1] = std::min(L, v[1]), v[2] = std::min(L, v[2]);
      } else {
        v[0] *= L, v[1] *= L, v[2] *= L;
      }
      if (v[0] <= 0.0 && v[1] <= 0.0 && v[2] <= 0.0) continue;
      s0 += v[0];
      sm += v[1];
      s1 += v[2];
      const Quad q(v[0], v[1], v[2]);
      qa[nl] = q.a;
      qb[nl] = q.b;
      qc[nl] = q.c;
      ++nl;
    }
    if (agg_ == AggMethod::Sum || nl <= 1) {
      emit(xa, xb, s0, sm, s1);
      continue;
    }
    // Max of quadratics: one of them between consecutive pairwise crossings (the order changes
    // only there), so the envelope is exact from its values at three points of each such piece.
    int nc = 0;
    for (int i = 0; i < nl; ++i)
      for (int k = i + 1; k < nl; ++k) nc += roots01(qa[i] - qa[k], qb[i] - qb[k], qc[i] - qc[k], cr + nc);
    if (nc > 1) nc = sort_unique(cr, nc);
    // Between two crossings one set is the largest all along: the one largest at the middle;
    // the piece is that set's quadratic (its values at both ends and the middle), never below 0.
    double u0 = 0.0;
    for (int c = 0; c <= nc; ++c) {
      const double u1 = c < nc ? cr[c] : 1.0;
      if (u1 <= u0) continue;
      const double um = 0.5 * (u0 + u1);
      int w = 0;
      double em = qc[0] + um * (qb[0] + um * qa[0]);
      for (int i = 1; i < nl; ++i) {
        const double e = qc[i] + um * (qb[i] + um * qa[i]);
        if (e > em) em = e, w = i;
      }
      const double e0 = std::max(0.0, qc[w] + u0 * (qb[w] + u0 * qa[w]));
      const double e1 = std::max(0.0, qc[w] + u1 * (qb[w] + u1 * qa[w]));
      emit(xa + u0 * h, c < nc ? xa + u1 * h : xb, e0, std::max(0.0, em), e1);
      u0 = u1;
    }
  }
}

// Walks the aggregated set of output o from lo to hi as linear pieces emit(x0, x1, f0, f1). Valid
// only for piecewise-linear terms with max or sum aggregation (exact_[o] == 1). The breakpoints
// and the order of the sets are walk_quadratic's; on each interval every implied set is one
// line, its term's piece there (line_piece) clipped or scaled, and the max of a few lines is
// linear between their crossings.
template <class F>
void Engine::walk_pieces(int o, const Implied& s, double* scratch, F&& emit) const {
  double lo = 0.0, hi = 0.0;
  if (!support_hull(o, s, lo, hi)) return;
  const std::size_t m = max_imp_;
  // walk_quadratic's layout (the scratch is sized for it): la / lb in its first two coefficient
  // rows, the crossings (m (m - 1) / 2 at most) in its crossings' room.
  double* bp = scratch;
  double* la = bp + (10 * m + 2);  // line values at the left end of an interval
  double* lb = la + m;             // ... and at the right end
  double* cr = lb + 2 * m;         // crossings of pairs of lines (fractions of the interval)
  double* slo = cr + m * (m - 1) + 2;
  double* shi = slo + m;
  double* ord = shi + m;
  double* olev = ord + m;
  const int nb = breakpoints(o, s, lo, hi, bp, olev + m);
  sets_by_support(s, slo, shi, ord, olev);
  const bool clip = imp_ == ImpMethod::Min;
  int i0 = 0;
  for (int j = 0; j + 1 < nb; ++j) {
    const double xa = bp[j], xb = bp[j + 1], h = xb - xa;
    if (!(h > 0.0)) continue;
    const double xm = xa + 0.5 * h;
    int nl = 0;
    double sa = 0.0, sb = 0.0;
    for (int i = i0; i < s.n && slo[i] < xb; ++i) {
      if (xa >= shi[i]) {
        i0 += i == i0;  // the sets before i0 end at or before xa, which only grows: done
        continue;
      }
      const QuadTerm& qt = out_q_[static_cast<std::size_t>(static_cast<int>(ord[i]))];
      double a = 0.0, b = 0.0;
      line_piece(qt.type, qt.p, qt.inv, xa, xm, xb, a, b);
      const double L = olev[i];
      // The clip points are breakpoints, so min(L, mu) is L or mu on the whole interval: L where
      // the piece's middle reaches it. Deciding there keeps an end at a clip point exactly L; the
      // line's own value there carries the rounding of x - x0, large relative to a small L
      // (L = 5e-5 on a width of 0.55: 4e-12), enough to lose the maximiser there (mom, som, lom).
      if (clip) {
        if (0.5 * (a + b) >= L) a = b = L;
        else a = std::min(L, a), b = std::min(L, b);
      } else {
        a *= L, b *= L;
      }
      if (a <= 0.0 && b <= 0.0) continue;
      sa += a;
      sb += b;
      la[nl] = a;
      lb[nl] = b;
      ++nl;
    }
    if (agg_ == AggMethod::Sum || nl <= 1) {
      emit(xa, xb, sa, sb);
      continue;
    }
    // Max of lines: linear between consecutive pairwise crossings (the order of the lines only
    // changes there), so the envelope is exact from its values at those points.
    int nc = 0;
    for (int i = 0; i < nl; ++i)
      for (int k = i + 1; k < nl; ++k) {
        const double d0 = la[i] - la[k], d1 = lb[i] - lb[k];
        if ((d0 > 0.0 && d1 < 0.0) || (d0 < 0.0 && d1 > 0.0)) cr[nc++] = d0 / (d0 - d1);
      }
    if (nc > 1) std::sort(cr, cr + nc);
    auto env = [&](double u) {
      double mx = 0.0;
      for (int i = 0; i < nl; ++i) mx = std::max(mx, la[i] + (lb[i] - la[i]) * u);
      return mx;
    };
    double u0 = 0.0, f0 = env(0.0);
    for (int c = 0; c <= nc; ++c) {
      const double u1 = c < nc ? cr[c] : 1.0;
      if (u1 <= u0) continue;
      const double f1 = env(u1);
      emit(xa + u0 * h, c < nc ? xa + u1 * h : xb, f0, f1);
      u0 = u1;
      f0 = f1;
    }
  }
}

bool Engine::defuzz_exact(int o, const Implied& s, double* scratch, double& y) const {
  if (defuzz_ == Defuzz::Centroid) {
    // The centroid alone (what every shipped diagram asks for): twice the area and six times the
    // moment of each linear piece, the factors cancelled once at the end instead of a division
    // per piece, and no maximum tracked (5 % of the pid_gains base's evaluation).
    double area2 = 0.0, moment6 = 0.0;
    walk_pieces(o, s, scratch, [&](double x0, double x1, double f0, double f1) {
      const double h = x1 - x0;
      area2 += h * (f0 + f1);
      moment6 += h * (x0 * (2.0 * f0 + f1) + x1 * (f0 + 2.0 * f1));  // 6 x integral of x f(x), f linear
    });
    if (!(area2 > 0.0)) return false;
    y = moment6 / (3.0 * area2);
    return true;
  }
  double area = 0.0, moment = 0.0, fmax = 0.0;
  walk_pieces(o, s, scratch, [&](double x0, double x1, double f0, double f1) {
    const double h = x1 - x0;
    area += 0.5 * h * (f0 + f1);
    moment += h * (x0 * (2.0 * f0 + f1) + x1 * (f0 + 2.0 * f1)) / 6.0;  // integral of x f(x), f linear
    fmax = std::max(fmax, std::max(f0, f1));
  });
  if (!(area > 0.0)) return false;
  switch (defuzz_) {
    case Defuzz::Bisector: {
      // The x splitting the area in halves: on the piece where the running area crosses A/2,
      // solve f0 t + (f1 - f0) t^2 / (2h) = r for t in [0, h] (stable form of the root).
      const double half = 0.5 * area;
      double run = 0.0;
      bool done = false;
      y = out_hi_[static_cast<std::size_t>(o)];
      walk_pieces(o, s, scratch, [&](double x0, double x1, double f0, double f1) {
        if (done) return;
        const double h = x1 - x0, pa = 0.5 * h * (f0 + f1);
        if (run + pa >= half && pa > 0.0) {
          const double r = half - run, c = (f1 - f0) / (2.0 * h);
          const double disc = std::max(0.0, f0 * f0 + 4.0 * c * r);
          const double t = 2.0 * r / (f0 + std::sqrt(disc));
          y = x0 + std::clamp(t, 0.0, h);
          done = true;
        }
        run += pa;
      });
      return true;
    }
    case Defuzz::Mom:
    case Defuzz::Som:
    case Defuzz::Lom: {
      Maxima mx(fmax);
      walk_pieces(o, s, scratch, [&](double x0, double x1, double f0, double f1) {
        const bool a0 = mx.at_max(f0), a1 = mx.at_max(f1);
        mx.piece(x0, x1, a0, a1, a0 && a1, false, 0.0);
      });
      y = mx.result(defuzz_);
      return true;
    }
    default: return false;
  }
}


bool Engine::defuzz_quadratic(int o, const Implied& s, double* scratch, double& y) const {
  // Simpson's rule, exact for the quadratic piece (area) and for x times it, a cubic (moment);
  // both sums are kept times 6, which cancels in the centroid. The peak is only looked for when
  // a maximum is asked for.
  const bool maxima = defuzz_ == Defuzz::Mom || defuzz_ == Defuzz::Som || defuzz_ == Defuzz::Lom;
  double area6 = 0.0, moment6 = 0.0, fmax = 0.0;
  walk_quadratic(o, s, scratch, [&](double x0, double x1, double f0, double fm, double f1) {
    const double h = x1 - x0;
    area6 += h * (f0 + 4.0 * fm + f1);
    moment6 += h * (x0 * f0 + 2.0 * (x0 + x1) * fm + x1 * f1);
    if (maxima) {
      double u = 0.0;
      fmax = std::max({fmax, f0, f1, inner_peak(f0, fm, f1, u)});
    }
  });
  if (!(area6 > 0.0)) return false;
  const double area = area6 / 6.0;
  switch (defuzz_) {
    case Defuzz::Centroid: y = moment6 / area6; return true;
    case Defuzz::Bisector: {
      // On the piece where the running area reaches A/2, solve h G(u) = r for u in [0, 1], G the
      // cubic integral of the piece, increasing (the set is >= 0): Newton's method kept inside a
      // shrinking bracket, bisecting when a step would leave it; 100 steps bound it (each
      // bisection halves the bracket, so 1e-15 of the piece is reached in about 50).
      const double half = 0.5 * area;
      double run = 0.0;
      bool done = false;
      y = out_hi_[static_cast<std::size_t>(o)];
      walk_quadratic(o, s, scratch, [&](double x0, double x1, double f0, double fm, double f1) {
        if (done) return;
        const double h = x1 - x0, pa = h * (f0 + 4.0 * fm + f1) / 6.0;
        if (run + pa >= half && pa > 0.0) {
          const Quad q(f0, fm, f1);
          const double r = (half - run) / h;
          double ulo = 0.0, uhi = 1.0, u = std::clamp(r * h / pa, 0.0, 1.0);
          for (int it = 0; it < 100 && uhi - ulo > 1e-15; ++it) {
            const double g = q.area(u) - r;
            if (g == 0.0) break;
            (g > 0.0 ? uhi : ulo) = u;
            const double d = q.at(u);
            double next = d > 0.0 ? u - g / d : 0.5 * (ulo + uhi);
            if (!(next > ulo && next < uhi)) next = 0.5 * (ulo + uhi);
            if (std::abs(next - u) <= 1e-16) {
              u = next;
              break;
            }
            u = next;
          }
          y = x0 + std::clamp(u, 0.0, 1.0) * h;
          done = true;
        }
        run += pa;
      });
      return true;
    }
    case Defuzz::Mom:
    case Defuzz::Som:
    case Defuzz::Lom: {
      // As defuzz_exact, with a concave piece's vertex as one more candidate maximiser.
      Maxima mx(fmax);
      walk_quadratic(o, s, scratch, [&](double x0, double x1, double f0, double fm, double f1) {
        const bool a0 = mx.at_max(f0), a1 = mx.at_max(f1);
        double u = 0.0;
        const bool inner = mx.at_max(inner_peak(f0, fm, f1, u));
        mx.piece(x0, x1, a0, a1, a0 && mx.at_max(fm) && a1, inner, x0 + u * (x1 - x0));
      });
      y = mx.result(defuzz_);
      return true;
    }
    default: return false;
  }
}

// MATLAB's discrete defuzzification (defuzz.m) over `resolution_` samples of [lo, hi]. Each
// implied set is accumulated only over the samples inside its support (outside it contributes an
// exact 0 to max, sum and probor), and the sums run over the union of the supports: the same bits
// as aggregating every term at every sample, at a fraction of the cost.
bool Engine::defuzz_sampled(int o, const Implied& s, double* mu, double& y) const {
  const double lo = out_lo_[static_cast<std::size_t>(o)], hi = out_hi_[static_cast<std::size_t>(o)];
  const int n = resolution_;
  const double dx = (hi - lo) / (n - 1);
  auto xs = [&](int j) { return j == n - 1 ? hi : lo + j * dx; };
  // Sample index range [j0, j1] that may lie inside term t's support (one sample of margin for
  // the rounding of lo + j dx); j0 > j1 when the support misses the range.
  auto span_of = [&](std::size_t t, int& j0, int& j1) {
    const double a = out_sup_lo_[t], b = out_sup_hi_[t];
    j0 = 0;
    j1 = n - 1;
    if (a > hi || b < lo) {
      j0 = 1, j1 = 0;
      return;
    }
    if (a > lo) j0 = std::max(0, static_cast<int>(std::floor((a - lo) / dx)) - 1);
    if (b < hi) j1 = std::min(n - 1, static_cast<int>(std::ceil((b - lo) / dx)) + 1);
  };
  int jlo = n, jhi = -1;
  for (int k = 0; k < s.n; ++k) {
    int j0 = 0, j1 = 0;
    span_of(static_cast<std::size_t>(s.tid[k]), j0, j1);
    if (j0 > j1) continue;
    jlo = std::min(jlo, j0);
    jhi = std::max(jhi, j1);
  }
  if (jlo > jhi) return false;
  for (int j = jlo; j <= jhi; ++j) mu[j] = 0.0;
  for (int k = 0; k < s.n; ++k) {
    const auto t = static_cast<std::size_t>(static_cast<int>(s.tid[k]));
    int j0 = 0, j1 = 0;
    span_of(t, j0, j1);
    const double L = s.lev[k];
    const MfType ty = out_type_[t];
    const double* p = &out_par_[static_cast<std::size_t>(out_par_off_[t])];
    const bool neg = out_neg_[t] != 0;
    // The kind is dispatched once per set, not per sample; each branch computes what mf_eval
    // computes (same operations, same bits).
    auto accumulate = [&](auto mf) {
      for (int j = j0; j <= j1; ++j) {
        double m = mf(xs(j));
        if (neg) m = 1.0 - m;
        const double v = imp_ == ImpMethod::Min ? std::min(L, m) : L * m;
        double& acc = mu[j];
        switch (agg_) {
          case AggMethod::Max: acc = std::max(acc, v); break;
          case AggMethod::Sum: acc += v; break;
          case AggMethod::Probor: acc = acc + v - acc * v; break;
        }
      }
    };
    switch (ty) {
      case MfType::Trimf:
      case MfType::Trapmf: accumulate([&](double x) { return pwl_mf(ty, p, x); }); break;
      case MfType::Smf: accumulate([&](double x) { return smf(p[0], p[1], x); }); break;
      case MfType::Zmf: accumulate([&](double x) { return zmf(p[0], p[1], x); }); break;
      case MfType::Pimf: accumulate([&](double x) { return smf(p[0], p[1], x) * zmf(p[2], p[3], x); }); break;
      default: accumulate([&](double x) { return mf_eval(ty, p, x); }); break;
    }
  }
  double total = 0.0, moment = 0.0, fmax = 0.0;
  for (int j = jlo; j <= jhi; ++j) {
    total += mu[j];
    moment += xs(j) * mu[j];
    fmax = std::max(fmax, mu[j]);
  }
  if (!(total > 0.0)) return false;
  switch (defuzz_) {
    case Defuzz::Centroid: y = moment / total; return true;
    case Defuzz::Bisector: {
      double run = 0.0;
      for (int j = jlo; j <= jhi; ++j) {
        run += mu[j];
        if (run >= 0.5 * total) {
          y = xs(j);
          return true;
        }
      }
      y = hi;
      return true;
    }
    default: {
      double sum = 0.0, som = 0.0, som_abs = std::numeric_limits<double>::infinity(), lom = 0.0, lom_abs = -1.0;
      int cnt = 0;
      for (int j = jlo; j <= jhi; ++j) {
        if (mu[j] != fmax) continue;
        const double x = xs(j);
        sum += x;
        ++cnt;
        if (std::abs(x) < som_abs) som_abs = std::abs(x), som = x;
        if (std::abs(x) > lom_abs) lom_abs = std::abs(x), lom = x;
      }
      y = defuzz_ == Defuzz::Mom ? sum / cnt : defuzz_ == Defuzz::Som ? som : lom;
      return true;
    }
  }
}

std::uint32_t Engine::evaluate(const double* in, double* out, std::span<double> work) const {
  double* mu = work.data();
  double* fw = mu + n_mu_;       // strengths of the fired rules
  double* fr = fw + n_rules_;    // their indices (ascending), stored as doubles
  double* lev = fr + n_rules_;
  double* tid = lev + max_imp_;
  double* scratch = tid + max_imp_;
  // Fuzzify: membership of every input in every one of its terms. With rule pruning only the
  // pruning input's terms are needed up front; the others are computed when a candidate rule
  // first reads them (NaN marks "not yet"; a NaN input recomputes to NaN, the same value).
  // Outside a term's support the membership is an exact 0 (mf_support), without evaluating it.
  auto fuzzify = [&](std::size_t t) {
    const double x = in[in_of_term_[t]];
    if (x < in_sup_lo_[t] || x > in_sup_hi_[t]) return mu[t] = 0.0;
    return mu[t] = mf_eval(in_type_[t], &in_par_[static_cast<std::size_t>(in_par_off_[t])], x);
  };
  if (grid_n1_ > 0) {
    // fuzzified below, with the list of the non-zero terms
  } else if (prune_input_ >= 0) {
    for (std::size_t t = 0; t < n_mu_; ++t) mu[t] = std::numeric_limits<double>::quiet_NaN();
    const auto ui = static_cast<std::size_t>(prune_input_);
    for (auto t = static_cast<std::size_t>(in_term_off_[ui]); t < static_cast<std::size_t>(in_term_off_[ui + 1]); ++t)
      fuzzify(t);
  } else {
    for (std::size_t t = 0; t < n_mu_; ++t) fuzzify(t);
  }
  // Firing strengths of the rules that can fire; rules with strength 0 contribute nothing
  // (max(l, 0) = l, l + 0 = l, and the Sugeno sums skip them), so they are left out.
  int nf = 0;
  auto fire = [&](int r) {
    const bool use_or = rule_or_[static_cast<std::size_t>(r)] != 0;
    double acc = use_or ? 0.0 : 1.0;
    for (int c = rule_begin_[static_cast<std::size_t>(r)]; c < rule_begin_[static_cast<std::size_t>(r) + 1]; ++c) {
      const auto t = static_cast<std::size_t>(clause_term_[static_cast<std::size_t>(c)]);
      double m = mu[t];
      if (std::isnan(m)) m = fuzzify(t);
      if (clause_neg_[static_cast<std::size_t>(c)]) m = 1.0 - m;
      if (use_or) acc = or_ == OrMethod::Max ? std::max(acc, m) : acc + m - acc * m;
      else {
        acc = and_ == AndMethod::Min ? std::min(acc, m) : acc * m;
        // An AND at 0 stays 0 (or becomes NaN with a NaN clause): the rule does not fire either
        // way, and the clauses after it need not be fuzzified.
        if (!(acc > 0.0)) return;
      }
    }
    const double wr = rule_weight_[static_cast<std::size_t>(r)] * acc;
    if (wr > 0.0) {
      fw[nf] = wr;
      fr[nf] = r;
      ++nf;
    }
  };
  // Ascending rule order, so sums run in the order of a full evaluation (insertion sort: a
  // handful of entries).
  auto sort_fired = [&] {
    for (int i = 1; i < nf; ++i) {
      const double r = fr[i], v = fw[i];
      int j = i - 1;
      for (; j >= 0 && fr[j] > r; --j) fr[j + 1] = fr[j], fw[j + 1] = fw[j];
      fr[j + 1] = r;
      fw[j + 1] = v;
    }
  };
  if (grid_n1_ > 0) {
    // Two inputs: strength and(mu_a, mu_b) * weight, as fire() computes it (min(1, m) = m and
    // 1 * m = m exactly), for the rules of the pairs of non-zero terms. The non-zero terms of
    // both inputs are listed in nz (flat term indices, as doubles: work is one double arena).
    double* nz = scratch + scratch_size_;
    const int na = in_term_off_[1], nb = in_term_off_[2] - na;
    int nza = 0, nzb = 0;
    // One input at a time (its value read once); a NaN membership fires nothing.
    auto fuzzify_input = [&](int t_begin, int t_end, double x, double* list, int& count) {
      const double* slo_in = in_sup_lo_.data();
      const double* shi_in = in_sup_hi_.data();
      for (int t = t_begin; t < t_end; ++t) {
        const auto ut = static_cast<std::size_t>(t);
        const double m = x < slo_in[ut] || x > shi_in[ut]
                             ? 0.0
                             : mf_eval(in_type_[ut], &in_par_[static_cast<std::size_t>(in_par_off_[ut])], x);
        mu[ut] = m;
        if (m > 0.0) list[count++] = t;
      }
    };
    fuzzify_input(0, na, in[0], nz, nza);
    fuzzify_input(na, na + nb, in[1], nz + na, nzb);
    for (int i = 0; i < nza; ++i)
      for (int j = 0; j < nzb; ++j) {
        const int ta = static_cast<int>(nz[i]), tb = static_cast<int>(nz[na + j]);
        const double ma = mu[ta], mb = mu[tb];
        const double acc = and_ == AndMethod::Min ? std::min(ma, mb) : ma * mb;
        const auto cell = static_cast<std::size_t>(ta * grid_n1_ + (tb - na));
        for (int k = grid_begin_[cell]; k < grid_begin_[cell + 1]; ++k) {
          const int r = grid_rules_[static_cast<std::size_t>(k)];
          const double wr = rule_weight_[static_cast<std::size_t>(r)] * acc;
          if (wr > 0.0) fw[nf] = wr, fr[nf] = r, ++nf;
        }
      }
    sort_fired();
  } else if (prune_input_ >= 0) {
    const int t0 = in_term_off_[static_cast<std::size_t>(prune_input_)];
    const int nt = in_term_off_[static_cast<std::size_t>(prune_input_) + 1] - t0;
    for (int t = 0; t < nt; ++t) {
      if (!(mu[t0 + t] > 0.0)) continue;
      for (int k = term_rule_begin_[static_cast<std::size_t>(t)]; k < term_rule_begin_[static_cast<std::size_t>(t) + 1]; ++k)
        fire(term_rules_[static_cast<std::size_t>(k)]);
    }
    sort_fired();
  } else {
    for (int r = 0; r < n_rules_; ++r) fire(r);
  }
  const auto uno = static_cast<std::size_t>(n_out_);
  std::uint32_t none = 0;
  for (int o = 0; o < n_out_; ++o) {
    const auto uo = static_cast<std::size_t>(o);
    const double mid = 0.5 * (out_lo_[uo] + out_hi_[uo]);
    double y = mid;
    bool fired = false;
    auto cons_of = [&](int k) { return cons_of_rule_[static_cast<std::size_t>(fr[k]) * uno + uo]; };
    if (type_ == FisType::Sugeno) {
      double num = 0.0, den = 0.0;
      for (int k = 0; k < nf; ++k) {
        const int ct = cons_of(k);
        if (ct < 0) continue;
        const double wr = fw[k];
        const auto t = static_cast<std::size_t>(out_term_off_[uo] + ct);
        num += wr * sugeno_value(out_type_[t], &out_par_[static_cast<std::size_t>(out_par_off_[t])], in, n_in_);
        den += wr;
      }
      if (den > 0.0) {
        fired = true;
        y = defuzz_ == Defuzz::Wtaver ? num / den : num;
      }
    } else {
      int n = 0;
      if (reduce_per_term_) {
        // max_r imp(w_r, mu_T) = imp(max_r w_r, mu_T) for min and prod; sum_r w_r mu_T = (sum w_r) mu_T.
        const int nt = out_term_off_[uo + 1] - out_term_off_[uo];
        for (int t = 0; t < nt; ++t) lev[t] = 0.0;
        for (int k = 0; k < nf; ++k) {
          const int ct = cons_of(k);
          if (ct < 0) continue;
          double& l = lev[ct];
          l = agg_ == AggMethod::Max ? std::max(l, fw[k]) : l + fw[k];
        }
        for (int t = 0; t < nt; ++t)
          if (lev[t] > 0.0) {
            lev[n] = lev[t];
            tid[n] = out_term_off_[uo] + t;
            ++n;
          }
      } else {
        for (int k = 0; k < nf; ++k) {
          const int ct = cons_of(k);
          if (ct < 0) continue;
          lev[n] = fw[k];
          tid[n] = out_term_off_[uo] + ct;
          ++n;
        }
      }
      if (n > 0) {
        const Implied s{lev, tid, n};
        if (exact_[uo] == 1) fired = defuzz_exact(o, s, scratch, y) || singletons(o, s, y);
        else if (exact_[uo] == 2) fired = defuzz_quadratic(o, s, scratch, y) || singletons(o, s, y);
        else fired = defuzz_sampled(o, s, scratch, y);
        if (!fired) y = mid;
      }
    }
    if (!fired) none |= (1u << o);
    out[o] = y;
  }
  return none;
}

}  // namespace plcrt::fuzzy
