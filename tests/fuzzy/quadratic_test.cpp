// The closed form for outputs with quadratic spline terms (smf, zmf, pimf): hand-computed
// integrals of single clipped and scaled splines, and random rule bases against a brute-force
// integration written here (its own aggregation of the terms, the midpoint rule at 200,000
// points), for every implication, aggregation and defuzzification the closed form covers. The
// comparison with fuzzylite (SShape / ZShape, its twins of smf / zmf) is in oracle_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "spline_terms.hpp"

using namespace plcrt::fuzzy;

namespace {
// One input (a shoulder that is 1 everywhere on [0, 1], so the rule's strength is the weight w)
// and one output term.
FisSpec one_term(MfType t, std::vector<double> p, double w, ImpMethod im, Defuzz df) {
  FisSpec f;
  f.inputs = {Variable{"x", 0, 1, {{"A", MfType::Trapmf, {-1, -1, 2, 2}, {}}}, {}}};
  f.outputs = {Variable{"y", 0, 1, {{"T", t, std::move(p), {}}}, {}}};
  f.rules = {Rule{{1}, {1}, w, false, {}}};
  f.imp_method = im;
  f.defuzz = df;
  return f;
}
double run(const FisSpec& f) { return Engine(f)({0.5})[0]; }
}  // namespace

// smf(0, 1) clipped at 1/2 (the clip meets the spline at its joint x = 1/2):
//   area = int_0^1/2 2x^2 dx + 1/2 * 1/2 = 1/12 + 1/4 = 1/3,
//   moment = int_0^1/2 2x^3 dx + 1/2 int_1/2^1 x dx = 1/32 + 3/16 = 7/32, centroid 21/32;
// the maximum is the plateau [1/2, 1]: mom 3/4, som 1/2, lom 1.
TEST(FuzzyQuadratic, ClippedSmfByHand) {
  auto f = one_term(MfType::Smf, {0, 1}, 0.5, ImpMethod::Min, Defuzz::Centroid);
  ASSERT_EQ(Engine(f).exact(0), true);
  EXPECT_NEAR(run(f), 21.0 / 32.0, 1e-15);
  f.defuzz = Defuzz::Mom;
  EXPECT_NEAR(run(f), 0.75, 1e-15);
  f.defuzz = Defuzz::Som;
  EXPECT_NEAR(run(f), 0.5, 1e-12);
  f.defuzz = Defuzz::Lom;
  EXPECT_NEAR(run(f), 1.0, 1e-15);
  // Bisector: the running area reaches 1/6 on the plateau, at 1/12 + (y - 1/2) / 2 = 1/6.
  f.defuzz = Defuzz::Bisector;
  EXPECT_NEAR(run(f), 2.0 / 3.0, 1e-14);
}

// smf(0, 1) scaled by 1/2 (prod): the centroid does not depend on the level:
//   area = 1/2, moment = int_0^1/2 2x^3 + int_1/2^1 x (1 - 2 (x - 1)^2) dx = 1/32 + 31/96 = 17/48,
//   centroid 17/24. The bisector y solves int_0^y smf = 1/4, i.e. with w = 1 - y:
//   2/3 w^3 - w + 1/4 = 0 (the integral is y - 1/2 + 2/3 (1 - y)^3 for y >= 1/2).
TEST(FuzzyQuadratic, ScaledSmfByHand) {
  auto f = one_term(MfType::Smf, {0, 1}, 0.5, ImpMethod::Prod, Defuzz::Centroid);
  EXPECT_NEAR(run(f), 17.0 / 24.0, 1e-15);
  f.defuzz = Defuzz::Bisector;
  const double w = 1.0 - run(f);
  EXPECT_NEAR(2.0 / 3.0 * w * w * w - w + 0.25, 0.0, 1e-15);
  EXPECT_GT(w, 0.0);
  EXPECT_LT(w, 0.5);
  f.defuzz = Defuzz::Lom;  // the single maximiser x = 1 (the spline reaches 1 there)
  EXPECT_NEAR(run(f), 1.0, 1e-15);
}

// zmf(0.2, 0.6) clipped at 0.9: the mirror image of a clipped smf; the clip meets the upper half
// at x = 0.2 + 0.4 sqrt(0.05). The centroid by hand, with s = sqrt(0.05), x_c = 0.2 + 0.4 s:
//   area = 0.9 x_c + int_xc^0.4 (1 - 2 t^2) + int_0.4^0.6 2 t'^2, t = (x - 0.2)/0.4, t' = (x - 0.6)/0.4.
TEST(FuzzyQuadratic, ClippedZmfByHand) {
  auto f = one_term(MfType::Zmf, {0.2, 0.6}, 0.9, ImpMethod::Min, Defuzz::Centroid);
  const double s = std::sqrt(0.05), xc = 0.2 + 0.4 * s;
  // Antiderivatives in x of the two halves and of x times them.
  auto F1 = [](double x) { const double t = (x - 0.2) / 0.4; return x - 2.0 * 0.4 * t * t * t / 3.0; };
  auto M1 = [](double x) {  // int x (1 - 2 ((x - 0.2)/0.4)^2) dx = x^2/2 - 2/0.16 (x^4/4 - 0.4 x^3/3 + 0.04 x^2/2)
    return x * x / 2.0 - 2.0 / 0.16 * (x * x * x * x / 4.0 - 0.4 * x * x * x / 3.0 + 0.04 * x * x / 2.0);
  };
  auto F2 = [](double x) { const double t = (x - 0.6) / 0.4; return 2.0 * 0.4 * t * t * t / 3.0; };
  auto M2 = [](double x) {  // int x 2 ((x - 0.6)/0.4)^2 dx = 2/0.16 (x^4/4 - 1.2 x^3/3 + 0.36 x^2/2)
    return 2.0 / 0.16 * (x * x * x * x / 4.0 - 1.2 * x * x * x / 3.0 + 0.36 * x * x / 2.0);
  };
  const double area = 0.9 * xc + (F1(0.4) - F1(xc)) + (F2(0.6) - F2(0.4));
  const double moment = 0.9 * xc * xc / 2.0 + (M1(0.4) - M1(xc)) + (M2(0.6) - M2(0.4));
  EXPECT_NEAR(run(f), moment / area, 1e-14);
  f.defuzz = Defuzz::Mom;
  EXPECT_NEAR(run(f), xc / 2.0, 1e-12);
}

namespace {
// The brute force: the aggregated set written out here (the MATLAB definitions of smf, zmf,
// pimf, trimf and trapmf; min or prod implication; max or sum aggregation), sampled at the
// midpoints of N cells.
struct Brute {
  const FisSpec& f;
  static double smf(double a, double b, double x) {
    if (x <= a) return 0.0;
    if (x >= b) return 1.0;
    const double m = 0.5 * (a + b);
    return x <= m ? 2.0 * std::pow((x - a) / (b - a), 2) : 1.0 - 2.0 * std::pow((x - b) / (b - a), 2);
  }
  static double mu(const Term& t, double x) {
    const auto& p = t.params;
    switch (t.type) {
      case MfType::Trimf: return std::max(0.0, std::min((x - p[0]) / (p[1] - p[0]), (p[2] - x) / (p[2] - p[1])));
      case MfType::Trapmf:
        return std::max(0.0, std::min({(x - p[0]) / (p[1] - p[0]), 1.0, (p[3] - x) / (p[3] - p[2])}));
      case MfType::Smf: return smf(p[0], p[1], x);
      case MfType::Zmf: return 1.0 - smf(p[0], p[1], x);
      case MfType::Pimf: return smf(p[0], p[1], x) * (1.0 - smf(p[2], p[3], x));
      default: return std::numeric_limits<double>::quiet_NaN();
    }
  }
  // Firing strengths: AND over the clauses (min or prod), times the weight; no NOT, no OR here.
  std::vector<double> strengths(const std::vector<double>& in) const {
    std::vector<double> w;
    for (const auto& r : f.rules) {
      double a = 1.0;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (r.ante[i] == 0) continue;
        const double m = mu(f.inputs[i].terms[static_cast<std::size_t>(r.ante[i] - 1)], in[i]);
        a = f.and_method == AndMethod::Min ? std::min(a, m) : a * m;
      }
      w.push_back(r.weight * a);
    }
    return w;
  }
  double set_at(std::size_t o, const std::vector<double>& w, double x) const {
    double acc = 0.0;
    for (std::size_t r = 0; r < f.rules.size(); ++r) {
      const int c = f.rules[r].cons[o];
      if (c == 0 || w[r] <= 0.0) continue;
      const double m = mu(f.outputs[o].terms[static_cast<std::size_t>(c - 1)], x);
      const double v = f.imp_method == ImpMethod::Min ? std::min(w[r], m) : w[r] * m;
      acc = f.agg_method == AggMethod::Max ? std::max(acc, v) : acc + v;
    }
    return acc;
  }
  // Centroid, bisector and the maxima of output o; NaN when nothing fired.
  double defuzz(std::size_t o, const std::vector<double>& in, int n) const {
    const auto w = strengths(in);
    const auto& v = f.outputs[o];
    const double h = (v.hi - v.lo) / n;
    std::vector<double> ys(static_cast<std::size_t>(n));
    double area = 0.0, moment = 0.0, top = 0.0;
    for (int j = 0; j < n; ++j) {
      const double x = v.lo + (j + 0.5) * h, y = set_at(o, w, x);
      ys[static_cast<std::size_t>(j)] = y;
      area += y * h;
      moment += x * y * h;
      top = std::max(top, y);
    }
    if (!(area > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    switch (f.defuzz) {
      case Defuzz::Centroid: return moment / area;
      case Defuzz::Bisector: {
        double run = 0.0;
        for (int j = 0; j < n; ++j) {
          const double a = ys[static_cast<std::size_t>(j)] * h;
          if (run + a >= 0.5 * area) return v.lo + j * h + h * (0.5 * area - run) / a;
          run += a;
        }
        return v.hi;
      }
      default: {
        // The cells within 1e-12 of the top: a plateau's cells, or the cell nearest a point
        // maximum.
        double sum = 0.0, som = 0.0, lom = 0.0;
        int cnt = 0;
        for (int j = 0; j < n; ++j) {
          if (ys[static_cast<std::size_t>(j)] < top - 1e-12 * top) continue;
          const double x = v.lo + (j + 0.5) * h;
          sum += x;
          ++cnt;
          if (cnt == 1 || std::abs(x) < std::abs(som)) som = x;
          if (cnt == 1 || std::abs(x) > std::abs(lom)) lom = x;
        }
        return f.defuzz == Defuzz::Mom ? sum / cnt : f.defuzz == Defuzz::Som ? som : lom;
      }
    }
  }
};

FisSpec spline_fis(std::mt19937& rng) {
  FisSpec f;
  f.inputs = {spline_terms::spline_variable(rng, "a", -1, 1, true), spline_terms::spline_variable(rng, "b", 0, 10, true)};
  f.outputs = {spline_terms::spline_variable(rng, "y", -2, 3, true)};
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < f.inputs[0].terms.size(); ++i)
    for (std::size_t j = 0; j < f.inputs[1].terms.size(); ++j)
      if (u(rng) < 0.7)
        f.rules.push_back(Rule{{static_cast<int>(i) + 1, static_cast<int>(j) + 1},
                               {1 + static_cast<int>(rng() % f.outputs[0].terms.size())},
                               u(rng) < 0.3 ? 0.3 + 0.7 * u(rng) : 1.0, false, {}});
  if (f.rules.empty()) f.rules.push_back(Rule{{1, 1}, {1}, 1.0, false, {}});
  return f;
}
}  // namespace

TEST(FuzzyQuadratic, RandomSplineBasesAgainstBruteForce) {
  std::mt19937 rng(404);
  constexpr int kN = 200000;
  int compared = 0;
  for (auto am : {AndMethod::Min, AndMethod::Prod})
    for (auto im : {ImpMethod::Min, ImpMethod::Prod})
      for (auto ag : {AggMethod::Max, AggMethod::Sum})
        for (auto df : {Defuzz::Centroid, Defuzz::Bisector, Defuzz::Mom, Defuzz::Som, Defuzz::Lom})
          for (int rep = 0; rep < 2; ++rep) {
            FisSpec f = spline_fis(rng);
            f.and_method = am, f.imp_method = im, f.agg_method = ag, f.defuzz = df;
            plcrt::Diagnostics d;
            ASSERT_TRUE(validate(f, d)) << d.str();
            Engine e(f);
            ASSERT_TRUE(e.exact(0)) << write_fis(f);
            const Brute b{f};
            std::uniform_real_distribution<double> ua(-1.05, 1.05), ub(-0.2, 10.2);
            for (int k = 0; k < 6; ++k) {
              const std::vector<double> in = {ua(rng), ub(rng)};
              const double want = b.defuzz(0, in, kN);
              if (std::isnan(want)) continue;
              const double got = e(in)[0];
              // Midpoint rule: O(h^2) for the integrals; a cell (h = 5 / 400000) for the bisector
              // and a point maximum; the maxima of a clip plateau or of prod-scaled peaks are
              // exact up to the cell at the plateau's ends.
              const double h = 5.0 / kN;
              const double tol = df == Defuzz::Centroid ? 2e-8 : 2.0 * h;
              EXPECT_NEAR(got, want, tol) << name_of(am) << "/" << name_of(im) << "/" << name_of(ag) << "/"
                                          << name_of(df) << " at (" << in[0] << ", " << in[1] << ")";
              ++compared;
            }
          }
  EXPECT_GT(compared, 300);
}

// Overlapping pimf halves make a quartic: that output is sampled, and says so.
TEST(FuzzyQuadratic, OverlappingPimfHalvesFallBackToSampling) {
  EXPECT_TRUE(mf_piecewise_quadratic(MfType::Pimf, {0, 1, 1, 2}));
  EXPECT_TRUE(mf_piecewise_quadratic(MfType::Pimf, {0, 1, 2, 3}));
  EXPECT_FALSE(mf_piecewise_quadratic(MfType::Pimf, {0, 2, 1, 3}));
  EXPECT_FALSE(mf_piecewise_quadratic(MfType::Gaussmf, {1, 0}));
  auto f = one_term(MfType::Pimf, {0, 0.6, 0.4, 1}, 0.5, ImpMethod::Min, Defuzz::Centroid);
  EXPECT_FALSE(Engine(f).exact(0));
  f.outputs[0].terms[0].params = {0, 0.4, 0.6, 1};
  EXPECT_TRUE(Engine(f).exact(0));
  EXPECT_NEAR(run(f), 0.5, 1e-15);  // symmetric
}
