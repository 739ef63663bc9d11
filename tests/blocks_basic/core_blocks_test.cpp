#include <gtest/gtest.h>

#include <cmath>

#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;

TEST(MathGain, ScalarVectorMatrix) {
  BlockHarness s("math.gain", {{"k", "2.5"}, {"width", "3"}});
  ASSERT_TRUE(s.ok()) << s.errors();
  s.set_input(0, {1, -2, 4});
  EXPECT_EQ(s.step(), BlockStatus::Ok);
  EXPECT_EQ(s.out(), (std::vector<double>{2.5, -5, 10}));

  BlockHarness m("math.gain", {{"k", "[[1, 2], [3, 4], [5, 6]]"}});
  ASSERT_TRUE(m.ok()) << m.errors();
  EXPECT_EQ(m.block().inputs()[0].size, 2);
  EXPECT_EQ(m.block().outputs()[0].size, 3);
  m.set_input(0, {1, -1});
  m.step();
  EXPECT_EQ(m.out(), (std::vector<double>{-1, -1, -1}));

  BlockHarness e("math.gain", {{"k", "[2, 3]"}, {"mode", "elementwise"}});
  ASSERT_TRUE(e.ok()) << e.errors();
  e.set_input(0, {1, 1});
  e.step();
  EXPECT_EQ(e.out(), (std::vector<double>{2, 3}));
}

TEST(MathSum, Signs) {
  BlockHarness s("math.sum", {{"signs", "+-+"}});
  ASSERT_TRUE(s.ok()) << s.errors();
  s.set_input(0, 1.0);
  s.set_input(1, 5.0);
  s.set_input(2, 0.25);
  s.step();
  EXPECT_DOUBLE_EQ(s.y(), -3.75);
  EXPECT_EQ(build_errors("math.sum", {{"signs", "+*"}}),
            "<test>:1:1: error: block 'b': 'signs' may hold only '+' and '-', found '*'\n");
}

TEST(PlantFopdt, MatchesClosedFormStepResponse) {
  // Unit step through K e^{-Ls}/(tau s+1): y(t) = K (1 - exp(-(t-L)/tau)) for t >= L, sampled
  // at the scans (exact for a zero-order-held input).
  const double dt = 0.001, K = 2.0, tau = 0.5, L = 0.02;
  BlockHarness p("plant.fopdt", {{"gain", "2"}, {"tau", "0.5 s"}, {"delay", "20 ms"}}, dt);
  ASSERT_TRUE(p.ok()) << p.errors();
  p.set_input(0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    p.step();
    // After step k the state holds y at t = (k+1) dt; the input applied from t = 0 reaches the
    // lag after L (20 scans).
    const double t = (k + 1) * dt;
    const double expect = t < L + dt / 2 ? 0.0 : K * (1 - std::exp(-(t - L) / tau));
    p.output_only();
    ASSERT_NEAR(p.y(), expect, 1e-12) << "at t=" << t;
  }
}
