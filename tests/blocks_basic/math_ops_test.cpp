// math.product, saturation, dead_band, rate_limiter, abs/sqrt/exp/sin/cos, atan2, min, max:
// against hand-computed values and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(MathProduct, ProductsAndQuotientsElementwise) {
  BlockHarness b("math.product", {{"ops", "**/"}, {"width", "2"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  ASSERT_EQ(b.block().inputs().size(), 3u);
  b.set_input(0, {2, -3});
  b.set_input(1, {5, 4});
  b.set_input(2, {4, -8});
  EXPECT_EQ(b.step(), BlockStatus::Ok);
  EXPECT_DOUBLE_EQ(b.y(0, 0), 2.5);  // 2*5/4
  EXPECT_DOUBLE_EQ(b.y(0, 1), 1.5);  // -3*4/-8
  BlockHarness inv("math.product", {{"ops", "/"}});
  ASSERT_TRUE(inv.ok()) << inv.errors();
  inv.set_input(0, 4.0);
  inv.step();
  EXPECT_DOUBLE_EQ(inv.y(), 0.25);
}

TEST(MathProduct, DivisionByZeroIsDomainError) {
  BlockHarness b("math.product", {{"ops", "*/"}});
  ASSERT_TRUE(b.ok());
  b.set_input(0, 1.0);
  b.set_input(1, 0.0);
  EXPECT_EQ(b.step(), BlockStatus::DomainError);
  b.set_input(1, -0.0);
  EXPECT_EQ(b.step(), BlockStatus::DomainError);
  b.set_input(1, kNaN);
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
}

TEST(MathProduct, BadOpsPinned) {
  EXPECT_EQ(build_errors("math.product", {{"ops", "*+"}}),
            "<test>:1:1: error: block 'b': 'ops' may hold only '*' and '/', found '+' at position 1\n");
  EXPECT_EQ(build_errors("math.product", {{"ops", "''"}}),
            "<test>:1:1: error: block 'b': 'ops' is empty; expected one '*' or '/' per input, like \"**/\"\n");
}

TEST(MathSaturation, ClampsAndTunes) {
  BlockHarness b("math.saturation", {{"lower", "-2"}, {"upper", "3"}, {"width", "3"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, {-5, 1.5, 7});
  b.step();
  EXPECT_EQ(b.out(), (std::vector<double>{-2, 1.5, 3}));
  EXPECT_TRUE(b.tune("upper", "1"));
  b.step();
  EXPECT_EQ(b.out(), (std::vector<double>{-2, 1, 1}));
  std::string why;
  EXPECT_FALSE(b.tune("lower", "4", &why));  // lower above upper: rejected, block unchanged
  EXPECT_NE(why.find("must be at most 'upper'"), std::string::npos) << why;
  b.step();
  EXPECT_EQ(b.out(), (std::vector<double>{-2, 1, 1}));
  b.set_input(0, {0, kInf, 0});
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
}

TEST(MathSaturation, OrderPinned) {
  EXPECT_EQ(build_errors("math.saturation", {{"lower", "2"}, {"upper", "1"}}),
            "<test>:1:1: error: block 'b': 'lower' (2.000000) must be at most 'upper' (1.000000)\n");
}

TEST(MathDeadBand, SimulinkDeadZone) {
  BlockHarness b("math.dead_band", {{"start", "-1"}, {"end", "0.5"}, {"width", "6"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, {-3, -1, -0.2, 0.5, 0.75, 2});
  b.step();
  EXPECT_EQ(b.out(), (std::vector<double>{-2, 0, 0, 0, 0.25, 1.5}));
  EXPECT_EQ(build_errors("math.dead_band", {{"start", "1"}, {"end", "0"}}),
            "<test>:1:1: error: block 'b': 'start' (1.000000) must be at most 'end' (0.000000)\n");
}

TEST(MathRateLimiter, SlopeLimitedBothWays) {
  // dt = 10 ms, rising 5 /s -> at most +0.05 per scan, falling 2 /s -> at most -0.02 per scan.
  BlockHarness b("math.rate_limiter", {{"rising", "5"}, {"falling", "2"}}, 0.01);
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, 1.0);
  for (int k = 0; k < 20; ++k) {
    b.step();
    EXPECT_NEAR(b.y(), 0.05 * (k + 1), 1e-12) << k;
  }
  b.step();  // the 21st scan reaches the input and stays there
  EXPECT_DOUBLE_EQ(b.y(), 1.0);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 1.0);
  b.set_input(0, 0.0);
  for (int k = 0; k < 10; ++k) {
    b.step();
    EXPECT_NEAR(b.y(), 1.0 - 0.02 * (k + 1), 1e-12) << k;
  }
  // A small step inside the limits passes unchanged.
  b.set_input(0, 0.79);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 0.79);
  b.set_input(0, kNaN);
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
  EXPECT_DOUBLE_EQ(b.state()[0], 0.79);  // the state is not poisoned by the NaN
}

TEST(MathRateLimiter, InitialAndNegativeRatePinned) {
  BlockHarness b("math.rate_limiter", {{"rising", "1"}, {"falling", "1"}, {"initial", "3"}}, 0.1);
  ASSERT_TRUE(b.ok());
  b.set_input(0, 3.0);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 3.0);
  EXPECT_EQ(build_errors("math.rate_limiter", {{"rising", "1"}, {"falling", "-1"}}),
            "<test>:2:1: error: parameter 'falling': -1 is out of range; expected >= 0 s^-1\n");
}

TEST(MathUnary, Functions) {
  struct C {
    const char* type;
    double in, out;
  };
  const C cases[] = {{"math.abs", -2.5, 2.5},        {"math.sqrt", 6.25, 2.5},
                     {"math.exp", 1.0, 2.718281828459045}, {"math.sin", 3.14159265358979323846 / 6, 0.5},
                     {"math.cos", 3.14159265358979323846 / 3, 0.5}};
  for (const auto& c : cases) {
    BlockHarness b(c.type, {{"width", "2"}});
    ASSERT_TRUE(b.ok()) << c.type << b.errors();
    b.set_input(0, {c.in, 0.0});
    EXPECT_EQ(b.step(), BlockStatus::Ok) << c.type;
    EXPECT_NEAR(b.y(0, 0), c.out, 1e-15) << c.type;
    b.set_input(0, {kNaN, 0.0});
    EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput) << c.type;
  }
  BlockHarness s("math.sqrt", {});
  s.set_input(0, -1e-300);
  EXPECT_EQ(s.step(), BlockStatus::DomainError);
}

TEST(MathAtan2, FourQuadrants) {
  BlockHarness b("math.atan2", {{"width", "4"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_EQ(b.block().inputs()[0].name, "y");
  b.set_input(0, {1, 1, -1, 0});
  b.set_input(1, {1, -1, -1, 0});
  b.step();
  const double pi = 3.14159265358979323846;
  EXPECT_DOUBLE_EQ(b.y(0, 0), pi / 4);
  EXPECT_DOUBLE_EQ(b.y(0, 1), 3 * pi / 4);
  EXPECT_DOUBLE_EQ(b.y(0, 2), -3 * pi / 4);
  EXPECT_DOUBLE_EQ(b.y(0, 3), 0.0);
}

TEST(MathMinMax, AcrossInputsAndOverElements) {
  BlockHarness mn("math.min", {{"inputs", "3"}, {"width", "2"}});
  BlockHarness mx("math.max", {{"inputs", "3"}, {"width", "2"}});
  ASSERT_TRUE(mn.ok() && mx.ok());
  for (auto* b : {&mn, &mx}) {
    b->set_input(0, {1, -4});
    b->set_input(1, {3, 2});
    b->set_input(2, {-2, 0});
    b->step();
  }
  EXPECT_EQ(mn.out(), (std::vector<double>{-2, -4}));
  EXPECT_EQ(mx.out(), (std::vector<double>{3, 2}));
  BlockHarness one("math.max", {{"inputs", "1"}, {"width", "4"}});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.block().outputs()[0].size, 1);
  one.set_input(0, {1, 9, -3, 4});
  one.step();
  EXPECT_DOUBLE_EQ(one.y(), 9);
  one.set_input(0, {1, kNaN, -3, 4});
  EXPECT_EQ(one.step(), BlockStatus::NonFiniteInput);
}

TEST(MathNorm, EuclideanNormOfAVector) {
  // 3-4-12 gives 13 exactly (a Pythagorean quadruple); the default width is 3 (seed 000 eq 34).
  BlockHarness b("math.norm", {});
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, {3, -4, 12});
  EXPECT_EQ(b.step(), BlockStatus::Ok);
  EXPECT_DOUBLE_EQ(b.y(), 13.0);
  BlockHarness one("math.norm", {{"width", "1"}});
  one.set_input(0, {-2.5});
  one.step();
  EXPECT_DOUBLE_EQ(one.y(), 2.5);
  b.set_input(0, {1, kNaN, 0});
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
}
