// adaptive.cross_coupling (closed form for constant errors, zero-row-sum check) and
// adaptive.stribeck_comp (the Stribeck formula written out here, symmetry, smoothing).
#include <gtest/gtest.h>

#include <cmath>

#include "harness.hpp"

using plcrt::testing::BlockHarness;

namespace {

TEST(CrossCoupling, IntegralFormClosedFormForConstantErrors) {
  const double h = 0.001, eta = 5.0;
  BlockHarness b("adaptive.cross_coupling", {{"T", "[[1, -1, 0], [0, 1, -1], [-1, 0, 1]]"}, {"eta", "5"}}, h);
  ASSERT_TRUE(b.ok()) << b.errors();
  const std::vector<double> e = {0.01, 0.004, -0.002};
  const std::vector<double> eps = {0.006, 0.006, -0.012};  // T e by hand
  for (int k = 0; k < 100; ++k) {
    b.set_input(0, e);
    b.set_input(1, std::vector<double>{0.1, 0.2, 0.3});
    b.step();
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(b.y(2, static_cast<int>(i)), eps[i], 1e-15);
      EXPECT_NEAR(b.y(0, static_cast<int>(i)), e[i] + eta * k * h * eps[i], 1e-12);  // E_k = e + eta k h T e
      EXPECT_NEAR(b.y(1, static_cast<int>(i)), 0.1 * static_cast<double>(i + 1) + eta * eps[i], 1e-12);
    }
  }
}

TEST(CrossCoupling, EqualErrorsGiveNoSynchronisationError) {
  BlockHarness b("adaptive.cross_coupling", {{"T", "[[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]"}, {"form", "proportional"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, std::vector<double>{0.3, 0.3, 0.3});
  b.step();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.y(2, i), 0.0);
    EXPECT_EQ(b.y(0, i), 0.3);
  }
}

TEST(CrossCoupling, RowsMustSumToZero) {
  const std::string e =
      plcrt::testing::build_errors("adaptive.cross_coupling", {{"T", "[[1, -1, 0], [0, 1, -0.5], [-1, 0, 1]]"}});
  EXPECT_NE(e.find("<test>:1:1"), std::string::npos) << e;
  EXPECT_NE(e.find("row 2 of coupling matrix 'T' sums to 0.5; expected every row to sum to 0"), std::string::npos) << e;
  const std::string e2 = plcrt::testing::build_errors("adaptive.cross_coupling", {{"T", "[[1, -1, 0], [0, 1, -1]]"}});
  EXPECT_NE(e2.find("is 2x3; expected a square matrix"), std::string::npos) << e2;
}

double stribeck(double v, double fs, double fc, double vs, double b) {
  const double s = v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0;
  return (fc + (fs - fc) * std::exp(-(v / vs) * (v / vs))) * s + b * v;
}

TEST(StribeckComp, MatchesFormulaAwayFromZeroAndIsOdd) {
  BlockHarness exact("adaptive.stribeck_comp", {{"Fs", "60 N"}, {"Fc", "45 N"}, {"vs", "15 mm/s"}, {"b", "80"},
                                                {"v_eps", "0"}});
  BlockHarness smooth("adaptive.stribeck_comp", {{"Fs", "60 N"}, {"Fc", "45 N"}, {"vs", "15 mm/s"}, {"b", "80"},
                                                 {"v_eps", "0.1 mm/s"}});
  ASSERT_TRUE(exact.ok() && smooth.ok()) << exact.errors() << smooth.errors();
  for (double v : {1e-3, 0.005, 0.015, 0.03, 0.1, 0.5}) {
    for (double sv : {v, -v}) {
      exact.set_input(0, sv);
      exact.step();
      EXPECT_NEAR(exact.y(), stribeck(sv, 60, 45, 0.015, 80), 1e-12) << sv;
      smooth.set_input(0, sv);
      smooth.step();
      // tanh(v/0.1mm/s) = 1 within 1e-8 for |v| >= 1 mm/s
      EXPECT_NEAR(smooth.y(), stribeck(sv, 60, 45, 0.015, 80), 1e-6) << sv;
    }
  }
  exact.set_input(0, 0.0);
  exact.step();
  EXPECT_EQ(exact.y(), 0.0);
  // Breakaway: just above 0 the force is Fs; far above it tends to Fc + b v.
  exact.set_input(0, 1e-9);
  exact.step();
  EXPECT_NEAR(exact.y(), 60.0, 1e-6);
}

TEST(StribeckComp, SmoothingIsContinuousThroughZero) {
  BlockHarness b("adaptive.stribeck_comp", {{"Fs", "60"}, {"Fc", "45"}, {"v_eps", "1 mm/s"}, {"smoothing", "linear"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  double prev = 0;
  for (int i = -100; i <= 100; ++i) {
    b.set_input(0, i * 2e-5);
    b.step();
    if (i > -100) { EXPECT_LT(std::abs(b.y() - prev), 60.0 * 2e-5 / 1e-3 + 1e-9); }  // slope <= Fs/v_eps
    prev = b.y();
  }
  b.set_input(0, 0.5e-3);  // half the width: half the breakaway force (exp(-(0.5/10)^2) ~ 1)
  b.step();
  EXPECT_NEAR(b.y(), 0.5 * (45 + 15 * std::exp(-std::pow(0.5e-3 / 0.01, 2))), 1e-12);
}

TEST(StribeckComp, StaticBelowCoulombIsAnError) {
  const std::string e = plcrt::testing::build_errors("adaptive.stribeck_comp", {{"Fs", "10 N"}, {"Fc", "20 N"}});
  EXPECT_NE(e.find("'Fs' (10 N) is below the Coulomb friction 'Fc' (20 N)"), std::string::npos) << e;
}

}  // namespace
