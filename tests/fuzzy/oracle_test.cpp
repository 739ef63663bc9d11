// The compiled evaluator against fuzzylite 6.0 on random rule bases and random inputs, for every
// operator combination whose semantics fuzzylite shares with MATLAB.
// Tolerances: fuzzylite's Centroid and Bisector sample the set at `resolution` points (here
// 20000, h = range / 20000); its results converge to our exact ones at O(h) (measured: worst
// 2.2e-5 of a range of 5 at 20000, 3.3e-6 at 100000), so the bound is one sample width h for the
// centroid and 2 h for the bisector. Our sampled path (smooth terms, probor) runs at 200001
// points; MATLAB's discrete centroid weights the end samples fully, an O(h) effect, so there the
// tolerance is 1e-4 of the range. fuzzylite's activation threshold (machine epsilon 1e-6) is
// lowered to 1e-14 (fl_oracle.hpp) because MATLAB has none.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fl_oracle.hpp"
#include "spline_terms.hpp"

using namespace plcrt::fuzzy;

namespace {
constexpr int kFlRes = 20000;

Variable random_var(std::mt19937& rng, const std::string& name, bool pwl_only, double lo, double hi) {
  Variable v;
  v.name = name;
  v.lo = lo;
  v.hi = hi;
  std::uniform_real_distribution<double> u(lo, hi), w(0.05 * (hi - lo), 0.4 * (hi - lo));
  std::uniform_int_distribution<int> kind(0, pwl_only ? 1 : 5);
  const int n = 3 + static_cast<int>(rng() % 3);
  for (int k = 0; k < n; ++k) {
    Term t;
    t.name = "T" + std::to_string(k);
    const double c = lo + (hi - lo) * (k + 0.5) / n + 0.1 * (u(rng) - 0.5 * (lo + hi)) / n;
    switch (kind(rng)) {
      case 0: t.type = MfType::Trimf; t.params = {c - w(rng), c, c + w(rng)}; break;
      case 1: {
        t.type = MfType::Trapmf;
        const double a = w(rng) * 0.3;
        t.params = {c - a - w(rng), c - a, c + a, c + a + w(rng)};
        break;
      }
      case 2: t.type = MfType::Gaussmf; t.params = {w(rng) * 0.5, c}; break;
      case 3: t.type = MfType::Gbellmf; t.params = {w(rng) * 0.5, 2.0, c}; break;
      case 4: t.type = MfType::Gauss2mf; t.params = {w(rng) * 0.3, c - 0.05, w(rng) * 0.3, c + 0.05}; break;
      default: t.type = MfType::Psigmf; t.params = {8.0 / w(rng), c - w(rng), -8.0 / w(rng), c + w(rng)}; break;
    }
    v.terms.push_back(std::move(t));
  }
  return v;
}

FisSpec random_fis(std::mt19937& rng, bool pwl_out, FisType type = FisType::Mamdani) {
  FisSpec f;
  f.type = type;
  f.inputs = {random_var(rng, "a", false, -1, 1), random_var(rng, "b", false, 0, 10)};
  if (type == FisType::Mamdani) {
    f.outputs = {random_var(rng, "y", pwl_out, -2, 3), random_var(rng, "z", pwl_out, 0, 1)};
  } else {
    for (const char* n : {"y", "z"}) {
      Variable v;
      v.name = n;
      v.lo = -5;
      v.hi = 5;
      for (int k = 0; k < 3; ++k) {
        Term t;
        t.name = "C" + std::to_string(k);
        t.type = k == 2 ? MfType::Linear : MfType::Constant;
        t.params = k == 2 ? std::vector<double>{0.5, -0.2, 1.0} : std::vector<double>{k * 2.0 - 1.0};
        v.terms.push_back(std::move(t));
      }
      f.outputs.push_back(std::move(v));
    }
    f.defuzz = Defuzz::Wtaver;
  }
  std::uniform_real_distribution<double> unit(0, 1);
  const int nr = 6 + static_cast<int>(rng() % 10);
  for (int r = 0; r < nr; ++r) {
    Rule rule;
    for (const auto& v : f.inputs) {
      int k = 1 + static_cast<int>(rng() % v.terms.size());
      if (unit(rng) < 0.2) k = -k;          // NOT
      if (unit(rng) < 0.15) k = 0;          // don't care
      rule.ante.push_back(k);
    }
    if (rule.ante[0] == 0 && rule.ante[1] == 0) rule.ante[0] = 1;
    for (const auto& v : f.outputs) rule.cons.push_back(unit(rng) < 0.2 ? 0 : 1 + static_cast<int>(rng() % v.terms.size()));
    if (rule.cons[0] == 0 && rule.cons[1] == 0) rule.cons[1] = 1;
    rule.use_or = unit(rng) < 0.3;
    rule.weight = unit(rng) < 0.3 ? 0.2 + 0.8 * unit(rng) : 1.0;
    f.rules.push_back(std::move(rule));
  }
  return f;
}

// Runs our engine and fuzzylite on random inputs; returns the number of compared values.
int compare(const FisSpec& f, int our_res, double rel_tol, const std::string& what, std::mt19937& rng) {
  plcrt::Diagnostics d;
  EXPECT_TRUE(validate(f, d)) << d.str();
  Engine ours(f, our_res);
  auto fl = oracle::fl_engine(f, kFlRes);
  std::uniform_real_distribution<double> ua(-1.1, 1.1), ub(-0.5, 10.5);
  int compared = 0;
  for (int k = 0; k < 25; ++k) {
    const std::vector<double> in = {ua(rng), ub(rng)};
    const auto y = ours(in);
    const auto z = oracle::fl_eval(*fl, in);
    for (std::size_t o = 0; o < y.size(); ++o) {
      const double range = f.outputs[o].hi - f.outputs[o].lo;
      if (std::isnan(z[o])) {
        // fuzzylite: nothing above its activation threshold fired. We (MATLAB) either fired
        // nothing (midpoint; checked exactly in NoRuleFiresGivesMidRange) or fired rules with
        // degrees below the threshold: a finite value.
        EXPECT_TRUE(std::isfinite(y[o])) << what;
        continue;
      }
      // fuzzylite's sampled result converges to ours at O(h) (measured on these cases: worst error
      // 2.2e-5 at 20000 samples, 3.3e-6 at 100000), so one sample width h bounds it.
      double tol = std::max(rel_tol * range, range / kFlRes);
      if (f.defuzz == Defuzz::Bisector) tol = std::max(tol, 2.0 * range / kFlRes);
      EXPECT_NEAR(y[o], z[o], tol) << what << " output " << o << " at (" << in[0] << ", " << in[1] << ")\n"
                                   << write_fis(f);
      ++compared;
    }
  }
  return compared;
}
}  // namespace

TEST(FuzzyOracle, MamdaniExactEveryOperatorCombination) {
  std::mt19937 rng(2026);
  int compared = 0;
  for (auto am : {AndMethod::Min, AndMethod::Prod})
    for (auto om : {OrMethod::Max, OrMethod::Probor})
      for (auto im : {ImpMethod::Min, ImpMethod::Prod})
        for (auto ag : {AggMethod::Max, AggMethod::Sum})
          for (auto df : {Defuzz::Centroid, Defuzz::Bisector})
            for (int rep = 0; rep < 3; ++rep) {
              FisSpec f = random_fis(rng, true);
              f.and_method = am, f.or_method = om, f.imp_method = im, f.agg_method = ag, f.defuzz = df;
              Engine e(f);
              ASSERT_TRUE(e.exact(0) && e.exact(1));
              compared += compare(f, 1001, 1e-7,
                                  std::string(name_of(am)) + "/" + name_of(om) + "/" + name_of(im) + "/" + name_of(ag) +
                                      "/" + name_of(df),
                                  rng);
            }
  EXPECT_GT(compared, 2000);  // most inputs fire some rule
}

// Outputs with smf / zmf terms take the piecewise-quadratic closed form.
TEST(FuzzyOracle, MamdaniExactSplineOutputs) {
  std::mt19937 rng(2027);
  int compared = 0;
  for (auto im : {ImpMethod::Min, ImpMethod::Prod})
    for (auto ag : {AggMethod::Max, AggMethod::Sum})
      for (auto df : {Defuzz::Centroid, Defuzz::Bisector})
        for (int rep = 0; rep < 4; ++rep) {
          FisSpec f = random_fis(rng, true);
          f.outputs = {spline_terms::spline_variable(rng, "y", -2, 3, false), spline_terms::spline_variable(rng, "z", 0, 1, false)};
          for (auto& r : f.rules)
            for (std::size_t o = 0; o < 2; ++o)
              if (r.cons[o] != 0) r.cons[o] = 1 + static_cast<int>(rng() % f.outputs[o].terms.size());
          f.imp_method = im, f.agg_method = ag, f.defuzz = df;
          ASSERT_TRUE(Engine(f).exact(0) && Engine(f).exact(1));
          compared += compare(f, 1001, 1e-7, std::string("spline ") + name_of(im) + "/" + name_of(ag) + "/" + name_of(df), rng);
        }
  EXPECT_GT(compared, 500);
}

TEST(FuzzyOracle, MamdaniSampledSmoothTermsAndProbor) {
  std::mt19937 rng(99);
  int compared = 0;
  for (auto im : {ImpMethod::Min, ImpMethod::Prod})
    for (auto ag : {AggMethod::Max, AggMethod::Sum, AggMethod::Probor})
      for (int rep = 0; rep < 3; ++rep) {
        FisSpec f = random_fis(rng, ag == AggMethod::Probor && rep == 0);
        f.imp_method = im, f.agg_method = ag;
        compared += compare(f, 200001, 1e-4, std::string("sampled ") + name_of(im) + "/" + name_of(ag), rng);
      }
  EXPECT_GT(compared, 300);
}

TEST(FuzzyOracle, SugenoWeightedAverageAndSum) {
  std::mt19937 rng(5);
  int compared = 0;
  for (auto df : {Defuzz::Wtaver, Defuzz::Wtsum})
    for (auto am : {AndMethod::Min, AndMethod::Prod})
      for (int rep = 0; rep < 4; ++rep) {
        FisSpec f = random_fis(rng, true, FisType::Sugeno);
        f.defuzz = df;
        f.and_method = am;
        compared += compare(f, 1001, 1e-12, std::string("sugeno ") + name_of(df), rng);
      }
  EXPECT_GT(compared, 300);
}

// Closed forms on one clipped right triangle (trimf [0 0 1] on [0, 1], clipped at 0.5):
// area 3/8, moment 7/48 -> centroid 7/18; bisector 0.375; maxima = the plateau [0, 0.5].
TEST(FuzzyExact, ClosedFormDefuzzification) {
  FisSpec f;
  Variable in{"x", 0, 1, {{"A", MfType::Trimf, {-1, 0, 1}, {}}}, {}};
  Variable out{"y", 0, 1, {{"R", MfType::Trimf, {0, 0, 1}, {}}}, {}};
  f.inputs = {in};
  f.outputs = {out};
  f.rules = {Rule{{1}, {1}, 1.0, false, {}}};
  const double x = 0.5;  // mu_A(0.5) = 0.5
  auto run = [&](Defuzz df) {
    f.defuzz = df;
    return Engine(f)({x})[0];
  };
  EXPECT_NEAR(run(Defuzz::Centroid), 7.0 / 18.0, 1e-15);
  EXPECT_NEAR(run(Defuzz::Bisector), 0.375, 1e-15);
  EXPECT_NEAR(run(Defuzz::Mom), 0.25, 1e-15);
  EXPECT_NEAR(run(Defuzz::Som), 0.0, 1e-15);
  EXPECT_NEAR(run(Defuzz::Lom), 0.5, 1e-15);
  // prod implication scales instead: 0.5 * triangle, centroid 1/3 regardless of the level.
  f.imp_method = ImpMethod::Prod;
  EXPECT_NEAR(run(Defuzz::Centroid), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(run(Defuzz::Bisector), 1.0 - std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(run(Defuzz::Lom), 0.0, 1e-15);  // a single maximiser at the vertical edge x = 0
}

// MATLAB som/lom are by absolute value; two equal peaks at -0.5 and 0.8: som -0.5, lom 0.8,
// mom their mean (no plateau).
TEST(FuzzyExact, MaximaFollowMatlabAbsoluteValueRule) {
  FisSpec f;
  f.inputs = {Variable{"x", 0, 1, {{"A", MfType::Trapmf, {-1, -1, 2, 2}, {}}}, {}}};
  f.outputs = {Variable{"y", -1, 1, {{"L", MfType::Trimf, {-0.7, -0.5, -0.3}, {}}, {"R", MfType::Trimf, {0.6, 0.8, 1.0}, {}}}, {}}};
  f.rules = {Rule{{1}, {1}, 1.0, false, {}}, Rule{{1}, {2}, 1.0, false, {}}};
  auto run = [&](Defuzz df) {
    f.defuzz = df;
    return Engine(f)({0.5})[0];
  };
  EXPECT_NEAR(run(Defuzz::Som), -0.5, 1e-12);
  EXPECT_NEAR(run(Defuzz::Lom), 0.8, 1e-12);
  EXPECT_NEAR(run(Defuzz::Mom), 0.15, 1e-12);
  EXPECT_NEAR(run(Defuzz::Centroid), 0.15, 1e-12);  // equal triangles: midpoint of the centres
}

// A tiny clip level L = 5e-5 on one trimf [a, b, c]: the implied set is a plateau between the
// clip points a + L (b - a) and c - L (c - b), cut by the output range. At a clip point the
// term's own value carries the rounding of x - a or c - x (4e-12 of L), more than the 1e-12 the
// maxima allow, which once lost the maximiser there (som of [0.17, 2.71, 2.93] came out 2.93, the
// far end). The plateau's ends by hand: som, lom and mom from them; on the term's mirror image
// too, and with both walks (an unfired spline term makes the output piecewise quadratic).
TEST(FuzzyExact, MaximaOfATinyClipLevelAreThePlateausEnds) {
  const double L = 5e-5;
  const std::vector<std::vector<double>> shapes = {
      {0.17048431288498112, 2.7111794477631417, 2.9344840396169545},  // inside the range [-2, 3]
      {-2.315073397465475, 2.276575470496226, 2.8308141007309686},   // cut by it on the left
  };
  for (const auto& p : shapes)
    for (int mirror = 0; mirror < 2; ++mirror)
      for (int quadratic = 0; quadratic < 2; ++quadratic) {
        const double s = mirror ? -1.0 : 1.0;
        const double r_lo = mirror ? -3.0 : -2.0, r_hi = mirror ? 2.0 : 3.0;
        const std::vector<double> q = mirror ? std::vector<double>{-p[2], -p[1], -p[0]} : p;
        FisSpec f;
        // mu_A(x) = x on [0, 1]: the rule fires at L.
        f.inputs = {Variable{"x", 0, 1, {{"A", MfType::Trimf, {0, 1, 2}, {}}}, {}}};
        Variable out{"y", r_lo, r_hi, {Term{"R", MfType::Trimf, q, {}}}, {}};
        if (quadratic) out.terms.push_back(Term{"S", MfType::Smf, {s * 2.95, s * 3.0}, {}});
        f.outputs = {out};
        f.rules = {Rule{{1}, {1}, 1.0, false, {}}};
        auto run = [&](Defuzz df) {
          f.defuzz = df;
          return Engine(f)({L})[0];
        };
        const double lo = std::max(r_lo, q[0] + L * (q[1] - q[0])), hi = std::min(r_hi, q[2] - L * (q[2] - q[1]));
        const double som = lo <= 0.0 && hi >= 0.0 ? 0.0 : std::abs(lo) < std::abs(hi) ? lo : hi;
        const double lom = std::abs(lo) > std::abs(hi) ? lo : hi;
        const std::string what = "shape a = " + std::to_string(p[0]) + (mirror ? ", mirrored" : "") + (quadratic ? ", quadratic walk" : "");
        EXPECT_NEAR(run(Defuzz::Som), som, 1e-12) << what;
        EXPECT_NEAR(run(Defuzz::Lom), lom, 1e-12) << what;
        EXPECT_NEAR(run(Defuzz::Mom), 0.5 * (lo + hi), 1e-12) << what;
      }
}

// No rule fires: MATLAB returns the midpoint of the output range (and warns); so do we, and the
// evaluator reports it in its return mask.
TEST(FuzzyExact, NoRuleFiresGivesMidRange) {
  FisSpec f;
  f.inputs = {Variable{"x", 0, 10, {{"A", MfType::Trimf, {0, 1, 2}, {}}}, {}}};
  f.outputs = {Variable{"y", 2, 6, {{"R", MfType::Trimf, {2, 3, 4}, {}}}, {}},
               Variable{"s", -1, 3, {{"C", MfType::Trimf, {0, 1, 2}, {}}}, {}}};
  f.rules = {Rule{{1}, {1, 1}, 1.0, false, {}}};
  Engine e(f);
  std::vector<double> work(e.work_size()), out(2);
  const double in = 5.0;
  EXPECT_EQ(e.evaluate(&in, out.data(), work), 0b11u);
  EXPECT_DOUBLE_EQ(out[0], 4.0);
  EXPECT_DOUBLE_EQ(out[1], 1.0);
  const double in2 = 1.0;
  EXPECT_EQ(e.evaluate(&in2, out.data(), work), 0u);
  EXPECT_NEAR(out[0], 3.0, 1e-15);
  // Sugeno: same rule (MATLAB's evalfis also uses the mid-range value when no rule fires).
  f.type = FisType::Sugeno;
  f.defuzz = Defuzz::Wtaver;
  f.outputs[0].terms = {{"K", MfType::Constant, {5.0}, {}}};
  f.outputs[1].terms = {{"K", MfType::Constant, {2.0}, {}}};
  Engine s(f);
  std::vector<double> w2(s.work_size());
  EXPECT_EQ(s.evaluate(&in, out.data(), w2), 0b11u);
  EXPECT_DOUBLE_EQ(out[0], 4.0);
  EXPECT_EQ(s.evaluate(&in2, out.data(), w2), 0u);
  EXPECT_DOUBLE_EQ(out[0], 5.0);
}

namespace {
// Two inputs, 7 x 7 AND table on overlapping triangles (the shape rule pruning is for).
FisSpec table7(AggMethod ag, ImpMethod im, Defuzz df, bool smooth_out) {
  FisSpec f;
  auto seven = [](const std::string& n, bool smooth) {
    Variable v{n, -3, 3, {}, {}};
    for (int k = 0; k < 7; ++k) {
      const double c = k - 3.0;
      if (smooth && (k == 0 || k == 6)) v.terms.push_back({"T" + std::to_string(k), k == 0 ? MfType::Zmf : MfType::Smf,
                                                           k == 0 ? std::vector<double>{c, c + 1} : std::vector<double>{c - 1, c}, {}});
      else if (smooth) v.terms.push_back({"T" + std::to_string(k), MfType::Pimf, {c - 1, c, c, c + 1}, {}});
      else v.terms.push_back({"T" + std::to_string(k), MfType::Trimf, {c - 1, c, c + 1}, {}});
    }
    return v;
  };
  f.inputs = {seven("a", false), seven("b", true)};
  f.outputs = {seven("y", smooth_out), seven("z", false)};
  f.agg_method = ag;
  f.imp_method = im;
  f.defuzz = df;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) f.rules.push_back(Rule{{i + 1, j + 1}, {1 + (i + j) % 7, 1 + (i * j) % 7}, 0.5 + 0.07 * j, false, {}});
  return f;
}
}  // namespace

// Rule pruning (only the rules of the pruning input's non-zero terms) skips exact zeros, so the
// results are the same bits as evaluating all rules: a zero-weight OR rule disables pruning (it
// never fires, so it changes nothing else).
TEST(FuzzyEngine, PrunedRulesGiveTheSameBitsAsAllRules) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.3, 3.3);
  int checked = 0;
  for (auto ag : {AggMethod::Max, AggMethod::Sum, AggMethod::Probor})
    for (auto im : {ImpMethod::Min, ImpMethod::Prod})
      for (auto mode : {Engine::Mode::Exact, Engine::Mode::Matlab}) {
        const FisSpec f = table7(ag, im, Defuzz::Centroid, ag == AggMethod::Probor);
        FisSpec g = f;
        g.rules.push_back(Rule{{1, 0}, {1, 1}, 0.0, true, {}});
        const Engine pruned(f, 101, mode), full(g, 101, mode);
        for (int k = 0; k < 200; ++k) {
          const std::vector<double> in = {u(rng), u(rng)};
          const auto a = pruned(in), b = full(in);
          ASSERT_EQ(a[0], b[0]) << in[0] << "," << in[1];
          ASSERT_EQ(a[1], b[1]) << in[0] << "," << in[1];
          ++checked;
        }
      }
  EXPECT_EQ(checked, 2400);
}

// Matlab mode against a direct transcription of evalfis' sampling written here (every term at
// every one of the 101 samples, then defuzz.m's centroid): the support-restricted accumulation
// gives the same bits.
TEST(FuzzyEngine, MatlabModeEqualsSamplingEveryTermEverywhere) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-3.3, 3.3);
  for (auto ag : {AggMethod::Max, AggMethod::Sum, AggMethod::Probor})
    for (auto im : {ImpMethod::Min, ImpMethod::Prod}) {
      const FisSpec f = table7(ag, im, Defuzz::Centroid, true);
      const Engine e(f, 101, Engine::Mode::Matlab);
      for (int k = 0; k < 100; ++k) {
        const double in[2] = {u(rng), u(rng)};
        std::vector<double> w;
        for (const auto& r : f.rules) {
          const double ma = mf_eval(f.inputs[0].terms[static_cast<std::size_t>(r.ante[0] - 1)].type,
                                    f.inputs[0].terms[static_cast<std::size_t>(r.ante[0] - 1)].params.data(), in[0]);
          const double mb = mf_eval(f.inputs[1].terms[static_cast<std::size_t>(r.ante[1] - 1)].type,
                                    f.inputs[1].terms[static_cast<std::size_t>(r.ante[1] - 1)].params.data(), in[1]);
          w.push_back(r.weight * std::min(ma, mb));
        }
        const auto& v = f.outputs[0];
        const double dx = (v.hi - v.lo) / 100;
        double total = 0, moment = 0;
        for (int j = 0; j <= 100; ++j) {
          const double x = j == 100 ? v.hi : v.lo + j * dx;
          // Per sample, rules in file order, the reduction to one level per term first, as the
          // evaluator's (exact) max/sum identities do.
          std::vector<double> lev(v.terms.size(), 0.0);
          double acc = 0.0;
          if (ag == AggMethod::Probor) {
            for (std::size_t r = 0; r < f.rules.size(); ++r) {
              if (!(w[r] > 0)) continue;
              const auto& t = v.terms[static_cast<std::size_t>(f.rules[r].cons[0] - 1)];
              const double m = mf_eval(t.type, t.params.data(), x);
              const double val = im == ImpMethod::Min ? std::min(w[r], m) : w[r] * m;
              acc = acc + val - acc * val;
            }
          } else {
            for (std::size_t r = 0; r < f.rules.size(); ++r) {
              if (!(w[r] > 0)) continue;
              double& l = lev[static_cast<std::size_t>(f.rules[r].cons[0] - 1)];
              l = ag == AggMethod::Max ? std::max(l, w[r]) : l + w[r];
            }
            if (ag == AggMethod::Sum && im == ImpMethod::Min) {
              for (std::size_t r = 0; r < f.rules.size(); ++r) {
                if (!(w[r] > 0)) continue;
                const auto& t = v.terms[static_cast<std::size_t>(f.rules[r].cons[0] - 1)];
                acc += std::min(w[r], mf_eval(t.type, t.params.data(), x));
              }
            } else {
              for (std::size_t t = 0; t < lev.size(); ++t) {
                if (!(lev[t] > 0)) continue;
                const double m = mf_eval(v.terms[t].type, v.terms[t].params.data(), x);
                const double val = im == ImpMethod::Min ? std::min(lev[t], m) : lev[t] * m;
                acc = ag == AggMethod::Max ? std::max(acc, val) : acc + val;
              }
            }
          }
          total += acc;
          moment += x * acc;
        }
        const double want = total > 0 ? moment / total : 0.5 * (v.lo + v.hi);
        ASSERT_EQ(e(std::vector<double>{in[0], in[1]})[0], want) << name_of(ag) << "/" << name_of(im) << " at " << in[0]
                                                                 << "," << in[1];
      }
    }
}

// Zero-width output terms (trimf [c c c]: singletons written as Mamdani terms). evalfis samples
// them where a sample hits them: on [0, 100] with 101 samples, 20 and 80 are samples, so the
// centroid is the strength-weighted mean (0.25 * 20 + 0.75 * 80) / 1 = 65. Exact mode takes them
// as singletons: the same 65; mom/som/lom: the strongest one, 80.
TEST(FuzzyEngine, ZeroWidthTermsAreSingletons) {
  FisSpec f;
  f.inputs = {Variable{"x", 0, 1, {{"A", MfType::Trimf, {-1, 0, 1}, {}}, {"B", MfType::Trimf, {0, 1, 2}, {}}}, {}}};
  f.outputs = {Variable{"y", 0, 100, {{"L", MfType::Trimf, {20, 20, 20}, {}}, {"H", MfType::Trapmf, {80, 80, 80, 80}, {}}}, {}}};
  f.rules = {Rule{{1}, {1}, 1.0, false, {}}, Rule{{2}, {2}, 1.0, false, {}}};
  for (auto mode : {Engine::Mode::Exact, Engine::Mode::Matlab}) {
    f.defuzz = Defuzz::Centroid;
    EXPECT_NEAR(Engine(f, 101, mode)({0.75})[0], 65.0, 1e-12);
    f.defuzz = Defuzz::Mom;
    EXPECT_NEAR(Engine(f, 101, mode)({0.75})[0], 80.0, 1e-12);
    f.defuzz = Defuzz::Som;
    EXPECT_NEAR(Engine(f, 101, mode)({0.1})[0], 20.0, 1e-12);
  }
}

// NOT consequents (MATLAB: the term 1 - mu): on [0, 1] with the one rule 'x is A then y is not R',
// R = trimf [0 0 1] and strength 1, the set is 1 - (1 - y) = y: sampled centroid
// sum(y^2) / sum(y) over y = j/100 = (2 * 100 + 1) / (3 * 100) = 0.67.
TEST(FuzzyEngine, NotConsequentIsTheComplement) {
  FisSpec f;
  f.inputs = {Variable{"x", 0, 1, {{"A", MfType::Trapmf, {-1, -1, 2, 2}, {}}}, {}}};
  f.outputs = {Variable{"y", 0, 1, {{"R", MfType::Trimf, {0, 0, 1}, {}}}, {}}};
  f.rules = {Rule{{1}, {-1}, 1.0, false, {}}};
  plcrt::Diagnostics d;
  ASSERT_TRUE(validate(f, d)) << d.str();
  const Engine e(f, 101, Engine::Mode::Matlab);
  EXPECT_NEAR(e({0.5})[0], 201.0 / 300.0, 1e-12);
  EXPECT_FALSE(Engine(f, 101, Engine::Mode::Exact).exact(0));  // sampled in exact mode too
}
