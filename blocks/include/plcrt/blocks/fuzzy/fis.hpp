#pragma once
// Fuzzy inference systems with MATLAB Fuzzy Logic Toolbox semantics (evalfis): the rule-base data
// model (FisSpec), the membership functions with MATLAB's definitions, and the compiled evaluator
// (Engine) that runs in a scan: flat arrays, one switch per membership evaluation, no virtual call
// per rule, no allocation.
//
// Semantics (MATLAB evalfis; docs/fuzzy.md has the full page):
// - Firing strength of a rule: AND (min|prod) or OR (max|probor) over its clauses; a clause index
//   of 0 is "don't care" and is skipped; a negative index is NOT (1 - mu). The rule weight
//   multiplies the firing strength.
// - Mamdani: implication min (clip) or prod (scale) of the consequent term by the strength (a
//   negative consequent index is NOT: the term 1 - mu, as MATLAB); aggregation max, sum
//   (unbounded, as MATLAB's 'sum') or probor over all rules; defuzzification centroid, bisector,
//   mom, som, lom. MATLAB's som/lom pick the maximiser with the smallest / largest ABSOLUTE value
//   (defuzz.m), not the leftmost/rightmost; we follow MATLAB.
// - Two ways to defuzzify (Mode):
//   Matlab: the aggregated set is sampled at `resolution` points of the output range (101 =
//     evalfis' NumSamplePoints default) and defuzzified with defuzz.m's discrete formulas
//     (centroid = sum(x mu)/sum(mu), bisector = first sample where the running sum reaches half,
//     mom/som/lom over the samples equal to the maximum). This is MATLAB's answer, to rounding,
//     for every term kind; the default for a rule base read from a MATLAB .fis file. It is not an
//     integral: its centroid is O(h) from the continuous one (the end samples carry full weight),
//     measured up to 3.3e-4 of the range at 1001 points on real files; a zero-width term (trimf
//     [c c c]) counts where a sample hits it, and an isolated peak counts only if a sample hits it.
//   Exact: the continuous definitions (centroid = integral x mu / integral mu, ...). When every
//     term of an output is piecewise linear (trimf, trapmf), aggregation is max or sum and no
//     consequent is negated, they are computed analytically from the linear pieces of the
//     aggregated set (breakpoints: term vertices, clip points and the crossings of the clipped
//     sets). When the output also has quadratic splines (smf, zmf, and pimf whose rising and
//     falling halves do not overlap), the aggregated set is piecewise quadratic: the breakpoints
//     add the splines' knots and the points where a clip level meets them (a square root), the
//     crossings of two pieces are the roots of a quadratic, and the integrals are Simpson's rule
//     on each piece, exact for the quadratic (area) and the cubic x mu (moment); the bisector
//     solves a cubic per piece by safeguarded Newton iteration (bounded, to 1e-15 of the piece).
//     Zero-width terms are singletons: when the aggregated set has no area, the result is
//     the strength-weighted mean of the fired singletons (mom/som/lom: of those at the highest
//     strength), the limit of ever narrower triangles. Other outputs (Gaussian, bell and sigmoid
//     terms, overlapping pimf halves, probor aggregation, NOT consequents) are sampled as in
//     Matlab mode at `resolution` points (an approximation; exact(o) says which outputs are
//     analytic).
// - Sugeno: constant or linear consequents z_r; output sum(w z)/sum(w) (wtaver) or sum(w z)
//   (wtsum); the same in both modes.
// - No rule fires (all strengths 0, or a zero-area aggregated set): the output is the midpoint of
//   the output range, as MATLAB's evalfis does (it warns "No rules fired for Output k. Defuzzified
//   output value set to its mean range value."); Engine::evaluate reports it in its return value.
// - Inputs are not clamped to their ranges (MATLAB evaluates the MFs at the given value; it only
//   warns). Blocks that want saturation (fuzzy.pid_gains) clamp before.
// - Speed: only the rules that can fire are evaluated: with two inputs and every rule an AND of
//   positive clauses on both (a rule table), the rules of the pairs of terms with non-zero
//   membership (4 of 49 for a 7 x 7 table of overlapping terms); else, when every rule ANDs a
//   positive clause on one input, the rules of that input's non-zero terms. A membership outside
//   its term's support is 0 without evaluating it, an input's other terms are fuzzified when a
//   candidate rule first needs them, and an AND stops at its first zero. Sampled sets are
//   accumulated over each term's support only, and the exact walks run over the hull of the
//   fired sets' supports. All of this skips exact zeros, so results are the same bits as a full
//   evaluation (for finite inputs: the blocks refuse others before evaluating, NonFiniteInput).
//   Both exact walks take the fired terms' knots in order from a sorted list made at compile
//   time (knot_x_) instead of sorting breakpoints per evaluation, visit on each interval only the
//   sets whose supports reach it, and evaluate each set there from its piece's line (reciprocal
//   widths made once) instead of sampling the membership function.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"

namespace plcrt::fuzzy {

enum class MfType : std::uint8_t {
  Trimf, Trapmf, Gaussmf, Gauss2mf, Gbellmf, Sigmf, Dsigmf, Psigmf, Smf, Zmf, Pimf,
  Constant, Linear,  // Sugeno consequents
};
const char* mf_name(MfType t);
bool mf_from_name(const std::string& name, MfType& out);
std::vector<std::string> mf_names();
// Number of parameters; Linear: n_inputs + 1 (coefficients then constant, MATLAB order).
int mf_param_count(MfType t, int n_inputs);
bool mf_piecewise_linear(MfType t);  // trimf, trapmf
// trimf, trapmf, smf, zmf, and pimf whose rising and falling halves do not overlap (validated
// parameters).
bool mf_piecewise_quadratic(MfType t, const std::vector<double>& params);

// Membership of x in a term with MATLAB's definition (trimf.m, trapmf.m, ... of the Fuzzy Logic
// Toolbox). Constant/Linear are not memberships: use sugeno_value.
double mf_eval(MfType t, const double* p, double x);
// z of a Sugeno consequent at inputs `in` (n values).
double sugeno_value(MfType t, const double* p, const double* in, int n);

enum class FisType : std::uint8_t { Mamdani, Sugeno };
enum class AndMethod : std::uint8_t { Min, Prod };
enum class OrMethod : std::uint8_t { Max, Probor };
enum class ImpMethod : std::uint8_t { Min, Prod };
enum class AggMethod : std::uint8_t { Max, Sum, Probor };
enum class Defuzz : std::uint8_t { Centroid, Bisector, Mom, Som, Lom, Wtaver, Wtsum };
const char* name_of(FisType v);
const char* name_of(AndMethod v);
const char* name_of(OrMethod v);
const char* name_of(ImpMethod v);
const char* name_of(AggMethod v);
const char* name_of(Defuzz v);

struct Term {
  std::string name;
  MfType type = MfType::Trimf;
  std::vector<double> params;
  SourceMark mark;
  bool operator==(const Term& o) const { return name == o.name && type == o.type && params == o.params; }
};

struct Variable {
  std::string name;
  double lo = 0.0, hi = 1.0;
  std::vector<Term> terms;
  SourceMark mark;
  int find_term(const std::string& n) const;  // -1 when absent
  bool operator==(const Variable& o) const {
    return name == o.name && lo == o.lo && hi == o.hi && terms == o.terms;
  }
};

// One rule in MATLAB's numeric form: ante[i] / cons[o] are 1-based term indices, 0 = absent,
// negative = NOT.
struct Rule {
  std::vector<int> ante, cons;
  double weight = 1.0;
  bool use_or = false;  // connective: false = AND (MATLAB 1), true = OR (MATLAB 2)
  SourceMark mark;
  bool operator==(const Rule& o) const {
    return ante == o.ante && cons == o.cons && weight == o.weight && use_or == o.use_or;
  }
};

struct FisSpec {
  std::string name = "fis";
  FisType type = FisType::Mamdani;
  AndMethod and_method = AndMethod::Min;
  OrMethod or_method = OrMethod::Max;
  ImpMethod imp_method = ImpMethod::Min;
  AggMethod agg_method = AggMethod::Max;
  Defuzz defuzz = Defuzz::Centroid;
  std::vector<Variable> inputs, outputs;
  std::vector<Rule> rules;
  SourceMark mark;
  bool operator==(const FisSpec& o) const {
    return name == o.name && type == o.type && and_method == o.and_method && or_method == o.or_method &&
           imp_method == o.imp_method && agg_method == o.agg_method && defuzz == o.defuzz &&
           inputs == o.inputs && outputs == o.outputs && rules == o.rules;
  }
};

// Checks a rule base completely (every problem reported, at the marks of the offending items):
// ranges, term parameter counts and orderings, term kinds per system type, rule sizes and
// indices, weights in [0, 1], defuzzification method per type. Returns true when usable.
bool validate(const FisSpec& fis, Diagnostics& diag);

// The compiled evaluator. Build from a validated spec (compile time); evaluate in the scan.
class Engine {
 public:
  enum class Mode : std::uint8_t { Exact, Matlab };
  static constexpr int kMatlabSamples = 101;  // evalfis' NumSamplePoints default
  Engine() = default;
  // `resolution`: sample count of the sampled path (>= 3): every output in Matlab mode, the
  // outputs without a closed form in Exact mode.
  explicit Engine(const FisSpec& fis, int resolution = 1001, Mode mode = Mode::Exact);

  Mode mode() const { return mode_; }
  int resolution() const { return resolution_; }
  int inputs() const { return n_in_; }
  int outputs() const { return n_out_; }
  int rules() const { return n_rules_; }
  bool exact(int output) const { return exact_[static_cast<std::size_t>(output)] != 0; }
  // Doubles of scratch memory evaluate() needs.
  std::size_t work_size() const { return work_size_; }

  // in: inputs() values; out: outputs() values; work: at least work_size() doubles. Returns a
  // bit mask of the outputs for which no rule fired (bit o set: out[o] = midpoint of its range).
  // No allocation, no exception.
  std::uint32_t evaluate(const double* in, double* out, std::span<double> work) const;
  // Convenience for tools and tests (allocates).
  std::vector<double> operator()(const std::vector<double>& in) const;

 private:
  // Implied sets of one output: n_imp pairs (level lev[k], flat output term tid[k]).
  struct Implied {
    const double* lev;
    const double* tid;  // flat output-term index stored as a double (work is one double arena)
    int n;
  };
  bool defuzz_exact(int o, const Implied& s, double* scratch, double& y) const;
  bool defuzz_sampled(int o, const Implied& s, double* scratch, double& y) const;
  double aggregate_at(const Implied& s, double x) const;
  bool singletons(int o, const Implied& s, double& y) const;
  double out_mf(std::size_t t, double x) const;
  bool support_hull(int o, const Implied& s, double& lo, double& hi) const;
  int breakpoints(int o, const Implied& s, double lo, double hi, double* bp, double* cx) const;
  void sets_by_support(const Implied& s, double* slo, double* shi, double* ord, double* olev) const;
  template <class F>
  void walk_pieces(int o, const Implied& s, double* scratch, F&& emit) const;
  // The piecewise-quadratic path (outputs with smf / zmf / pimf terms): pieces emit(x0, x1, f0,
  // fm, f1) with the values at both ends and the midpoint.
  template <class F>
  void walk_quadratic(int o, const Implied& s, double* scratch, F&& emit) const;
  bool defuzz_quadratic(int o, const Implied& s, double* scratch, double& y) const;

  FisType type_ = FisType::Mamdani;
  AndMethod and_ = AndMethod::Min;
  OrMethod or_ = OrMethod::Max;
  ImpMethod imp_ = ImpMethod::Min;
  AggMethod agg_ = AggMethod::Max;
  Defuzz defuzz_ = Defuzz::Centroid;
  int n_in_ = 0, n_out_ = 0, n_rules_ = 0, resolution_ = 1001;
  // Input terms, flattened: term t of input i is in_term_off_[i] + t.
  std::vector<int> in_term_off_;
  std::vector<MfType> in_type_;
  std::vector<int> in_par_off_;
  std::vector<int> in_of_term_;  // input index of each flat term
  std::vector<double> in_sup_lo_, in_sup_hi_;  // where each input term can be non-zero (mf_support)
  std::vector<double> in_par_;
  // Rule clauses: rule r has clauses [rule_begin_[r], rule_begin_[r+1]).
  std::vector<int> rule_begin_, clause_term_;
  std::vector<std::uint8_t> clause_neg_, rule_or_;
  std::vector<double> rule_weight_;
  // Output terms: term t of output o is out_term_off_[o] + t.
  std::vector<int> out_term_off_;
  std::vector<MfType> out_type_;
  std::vector<int> out_par_off_;
  std::vector<double> out_par_, out_lo_, out_hi_;
  // Per flat output term: negated (a NOT consequent; output terms of an output with NOT
  // consequents are doubled, the second half negated), and the x interval outside which the
  // (non-negated) membership is exactly 0 (+-inf for unbounded support).
  std::vector<std::uint8_t> out_neg_;
  std::vector<double> out_sup_lo_, out_sup_hi_;
  // Per output: 0 sampled, 1 piecewise linear (walk_pieces), 2 piecewise quadratic (walk_quadratic).
  std::vector<std::uint8_t> exact_;
  // Exact outputs with at most 64 terms (knot_begin_[o] < knot_begin_[o + 1]): the knots of all
  // their terms (the breakpoints that do not depend on the clip level), sorted and unique, each
  // with the mask of the terms (local index) it belongs to, so that the walks select the fired
  // terms' knots in order instead of sorting them per evaluation.
  std::vector<int> knot_begin_;
  std::vector<double> knot_x_;
  std::vector<std::uint64_t> knot_mask_;
  std::vector<int> knot_first_;  // per flat output term: the index of its first knot in knot_x_
  // Per flat output term, what the walks' inner loops read, in one place: the parameters
  // (up to 4), two reciprocals of the widths its pieces divide by (trimf / trapmf: rising and
  // falling slope; smf / zmf: 1 / (b - a); pimf: both halves: the same divisions term_piece
  // made per interval, made once) and the kind.
  struct QuadTerm {
    double p[4];
    double inv[2];
    MfType type;
  };
  std::vector<QuadTerm> out_q_;
  // Rule pruning: when prune_input_ >= 0, every rule is an AND with a positive clause on that
  // input; the rules of flat input term t are term_rules_[term_rule_begin_[t] .. [t+1]).
  int prune_input_ = -1;
  std::vector<int> term_rule_begin_, term_rules_;
  // Two-input rule table (grid_n1_ > 0: every rule an AND of positive clauses on both inputs):
  // the rules of term pair (a, b) are grid_rules_[grid_begin_[a * grid_n1_ + b] .. [+1]).
  int grid_n1_ = 0;
  std::vector<int> grid_begin_, grid_rules_;
  // Consequents by rule: cons_of_rule_[r * n_out + o] = flat output term (of output o) or -1.
  std::vector<int> cons_of_rule_;
  Mode mode_ = Mode::Exact;
  bool reduce_per_term_ = true;  // implied sets collapse to one per term (max agg, or sum+prod)
  std::size_t work_size_ = 0, max_imp_ = 0, n_mu_ = 0, scratch_size_ = 0;
  std::size_t max_fired_ = 0;
};

}  // namespace plcrt::fuzzy
