// discrete.integrator, discrete.filter1, discrete.filter2 against closed-form discrete and
// continuous solutions, and filter2's coefficients against scipy (gen_reference.py).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../../blocks/src/basic/basic_math.hpp"
#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST(DiscreteIntegrator, ConstantGivesRampForEveryMethod) {
  // u = 2, K = 1.5: y_k = initial + K * 2 * t_k exactly for all three rules (a constant is
  // integrated exactly by rectangles too, given y_0 = initial).
  for (const char* m : {"forward_euler", "backward_euler", "trapezoidal"}) {
    BlockHarness b("discrete.integrator", {{"method", m}, {"gain", "1.5"}, {"initial", "0.5"}}, 0.01);
    ASSERT_TRUE(b.ok()) << b.errors();
    b.set_input(0, 2.0);
    for (int k = 0; k < 200; ++k) {
      b.step();
      ASSERT_NEAR(b.y(), 0.5 + 3.0 * k * 0.01, 1e-12) << m << " k=" << k;
    }
  }
}

TEST(DiscreteIntegrator, RampInputRules) {
  // u = t. Exact integral t^2/2. Trapezoid: exact. Forward Euler: dt^2 k(k-1)/2. Backward Euler:
  // dt^2 k(k+1)/2 (sums of the left / right samples).
  const double dt = 0.01;
  BlockHarness tr("discrete.integrator", {{"method", "trapezoidal"}}, dt);
  BlockHarness fe("discrete.integrator", {{"method", "forward_euler"}}, dt);
  BlockHarness be("discrete.integrator", {{"method", "backward_euler"}}, dt);
  for (int k = 0; k < 300; ++k) {
    const double t = k * dt;
    for (auto* b : {&tr, &fe, &be}) b->set_input(0, t);
    tr.step();
    fe.step();
    be.step();
    ASSERT_NEAR(tr.y(), t * t / 2, 1e-12) << k;
    ASSERT_NEAR(fe.y(), dt * dt * k * (k - 1) / 2.0, 1e-12) << k;
    ASSERT_NEAR(be.y(), dt * dt * k * (k + 1) / 2.0, 1e-12) << k;
  }
}

TEST(DiscreteIntegrator, ForwardEulerHasNoFeedthroughFromU) {
  BlockHarness fe("discrete.integrator", {{"method", "forward_euler"}, {"reset_port", "true"}});
  ASSERT_TRUE(fe.ok());
  EXPECT_FALSE(fe.block().feedthrough(0, 0));
  EXPECT_TRUE(fe.block().feedthrough(0, 1));  // reset acts in the same scan
  BlockHarness tr("discrete.integrator", {});
  EXPECT_TRUE(tr.block().feedthrough(0, 0));
}

TEST(DiscreteIntegrator, LimitsClampStateAntiWindup) {
  // dt 0.1, u = +1 for 30 scans (would reach 3) with upper 1: y stops at 1; then u = -1: it
  // leaves the limit on the very next increment (no wound-up excess to unwind).
  BlockHarness b("discrete.integrator",
                 {{"method", "forward_euler"}, {"limited", "true"}, {"lower", "-1"}, {"upper", "1"}}, 0.1);
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, 1.0);
  for (int k = 0; k < 30; ++k) b.step();
  b.output_only();
  EXPECT_DOUBLE_EQ(b.y(), 1.0);
  b.set_input(0, -1.0);
  b.step();  // outputs 1 (forward Euler), state -> 0.9
  b.output_only();
  EXPECT_NEAR(b.y(), 0.9, 1e-12);
  for (int k = 0; k < 40; ++k) b.step();
  b.output_only();
  EXPECT_DOUBLE_EQ(b.y(), -1.0);
}

TEST(DiscreteIntegrator, RisingEdgeReset) {
  BlockHarness b("discrete.integrator", {{"method", "backward_euler"}, {"initial", "2"}, {"reset_port", "true"}}, 0.5);
  ASSERT_TRUE(b.ok()) << b.errors();
  ASSERT_EQ(b.block().inputs()[1].name, "reset");
  b.set_input(0, 1.0);
  b.set_input(1, 0.0);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 2.0);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 2.5);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 3.0);
  b.set_input(1, 1.0);  // rising edge: back to initial in this scan
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 2.0);
  b.step();  // reset held high: no new edge, integration continues
  EXPECT_DOUBLE_EQ(b.y(), 2.5);
  b.set_input(1, 0.0);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 3.0);
  b.set_input(1, 0.7);  // another edge
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 2.0);
}

TEST(DiscreteIntegrator, ParamErrorsAndNaN) {
  EXPECT_EQ(build_errors("discrete.integrator", {{"limited", "true"}, {"lower", "1"}, {"upper", "0"}}),
            "<test>:2:1: error: block 'b': 'lower' (1.000000) must be below 'upper' (0.000000)\n");
  EXPECT_EQ(build_errors("discrete.integrator", {{"limited", "true"}, {"initial", "3"}}),
            "<test>:2:1: error: block 'b': 'initial' (3.000000) lies outside the limits [-1.000000, 1.000000]\n");
  BlockHarness b("discrete.integrator", {{"initial", "1"}});
  b.set_input(0, kNaN);
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
  EXPECT_DOUBLE_EQ(b.state()[0], 1.0);
}

TEST(DiscreteFilter1, StepMatchesExactZohSolution) {
  // y_k = K (1 - exp(-k dt / tau)) for a unit step from 0 (exact for ZOH at the samples).
  const double dt = 0.002, tau = 0.05, K = 3;
  BlockHarness b("discrete.filter1", {{"tau", "50 ms"}, {"gain", "3"}}, dt);
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_FALSE(b.block().feedthrough(0, 0));
  b.set_input(0, 1.0);
  for (int k = 0; k < 500; ++k) {
    b.step();
    ASSERT_NEAR(b.y(), K * (1 - std::exp(-k * dt / tau)), 1e-12) << k;
  }
  EXPECT_EQ(build_errors("discrete.filter1", {{"tau", "0"}}),
            "<test>:1:1: error: parameter 'tau': 0 is out of range; expected > 0 s\n");
  b.set_input(0, kNaN);
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
}

namespace {
// Continuous unit-step response of wn^2/(s^2 + 2 zeta wn s + wn^2) from rest (Ogata, Modern
// Control Engineering, sec. 5-3): under-, critically and over-damped closed forms.
double step2(double wn, double z, double t) {
  if (z < 1) {
    const double wd = wn * std::sqrt(1 - z * z);
    return 1 - std::exp(-z * wn * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
  }
  if (z == 1) return 1 - std::exp(-wn * t) * (1 + wn * t);
  const double r = std::sqrt(z * z - 1), s1 = wn * (z - r), s2 = wn * (z + r);
  return 1 + (s1 * std::exp(-s2 * t) - s2 * std::exp(-s1 * t)) / (s2 - s1);
}
}  // namespace

TEST(DiscreteFilter2, StepMatchesContinuousAtSamples) {
  // For a step input the ZOH equivalent is exact at the samples, so the discrete response must
  // equal the continuous closed form to rounding.
  struct C {
    double wn, zeta, dt;
  };
  for (C c : {C{50, 0.3, 1e-3}, C{20, 1.0, 2e-3}, C{10, 2.5, 1e-3}, C{30, 0.0, 1e-3}}) {
    BlockHarness b("discrete.filter2", {{"wn", std::to_string(c.wn)}, {"zeta", std::to_string(c.zeta)}}, c.dt);
    ASSERT_TRUE(b.ok()) << b.errors();
    b.set_input(0, 1.0);
    double worst = 0;
    for (int k = 0; k < 2000; ++k) {
      b.step();
      worst = std::max(worst, std::abs(b.y() - step2(c.wn, c.zeta, k * c.dt)));
    }
    EXPECT_LT(worst, 1e-11) << "wn=" << c.wn << " zeta=" << c.zeta;
  }
}

TEST(DiscreteFilter2, CoefficientsMatchScipyZoh) {
  // scipy.signal.cont2discrete(method='zoh'), printed by gen_reference.py.
  struct R {
    double wn, zeta, dt;
    double phi[4], gamma[2];
  };
  const R refs[] = {
      {50, 0.3, 1e-3, {0.9987626641032469, 0.0009847384604784117, -2.4618461511960295, 0.9692205102888946},
       {0.0012373358967531242, 2.461846151196029}},
      {20, 1.0, 2e-3, {0.9992210167184161, 0.0019215788783046466, -0.7686315513218587, 0.9223578615862302},
       {0.0007789832815838623, 0.7686315513218586}},
      {10, 2.5, 1e-3, {0.9999508234284066, 0.0009753952538858282, -0.09753952538858282, 0.9511810607341152},
       {4.9176571593404246e-05, 0.09753952538858282}},
  };
  for (const auto& r : refs) {
    const auto z = plcrt::basic::math::zoh_second_order(r.wn, r.zeta, r.dt);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(z.phi[static_cast<std::size_t>(i)], r.phi[i], 1e-14 * (1 + std::abs(r.phi[i])));
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(z.gamma[static_cast<std::size_t>(i)], r.gamma[i], 1e-14 * (1 + std::abs(r.gamma[i])));
  }
}

TEST(DiscreteFilter2, InitialAtRestAndErrors) {
  BlockHarness b("discrete.filter2", {{"wn", "40"}, {"zeta", "0.5"}, {"initial", "2"}});
  ASSERT_TRUE(b.ok());
  b.set_input(0, 2.0);
  for (int k = 0; k < 100; ++k) {
    b.step();
    ASSERT_NEAR(b.y(), 2.0, 1e-12);
  }
  EXPECT_EQ(build_errors("discrete.filter2", {{"wn", "10"}, {"zeta", "-0.1"}}),
            "<test>:2:1: error: parameter 'zeta': -0.1 is out of range; expected >= 0\n");
  // Above Nyquist (pi/dt = 3141.6 rad/s at 1 ms): builds, with a warning.
  const std::string w = build_errors("discrete.filter2", {{"wn", "5000"}, {"zeta", "0.7"}});
  EXPECT_NE(w.find("warning: block 'b': wn = 5000.000000 rad/s is above the Nyquist frequency"), std::string::npos) << w;
}

TEST(DiscreteDerivative, PlainDifferenceIsExactOnARamp) {
  // u = 3 t: the backward difference is 3 from the second scan on; the first scan has no
  // previous sample and gives 0 (no kick).
  const double dt = 0.002;
  BlockHarness b("discrete.derivative", {}, dt);
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_TRUE(b.block().feedthrough(0, 0));
  for (int k = 0; k < 50; ++k) {
    b.set_input(0, 1.0 + 3.0 * k * dt);
    b.step();
    ASSERT_NEAR(b.y(), k == 0 ? 0.0 : 3.0, 1e-9) << k;
  }
}

TEST(DiscreteDerivative, FilteredRateFollowsTheFirstOrderLag) {
  // u = 2 t from k = 0: the rate seen from k = 1 on is a step of 2 into the ZOH low-pass
  // a = exp(-dt/tau), so y_k = 2 (1 - a^k) for k >= 1 (closed form of the recursion).
  const double dt = 0.001, tau = 0.01, a = std::exp(-dt / tau);
  BlockHarness b("discrete.derivative", {{"tau", "10 ms"}, {"width", "2"}}, dt);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 100; ++k) {
    b.set_input(0, {2.0 * k * dt, -1.0 * k * dt});
    b.step();
    const double expect = k == 0 ? 0.0 : 2.0 * (1.0 - std::pow(a, k));
    ASSERT_NEAR(b.y(0, 0), expect, 1e-9) << k;
    ASSERT_NEAR(b.y(0, 1), -expect / 2.0, 1e-9) << k;
  }
  b.set_input(0, {kNaN, 0.0});
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
}
