// control.pid against closed forms (P, I ramp, filtered D of a ramp), anti-windup on a saturated
// loop with a first-order plant simulated here, bumpless gain change and manual->auto switch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "harness.hpp"
#include "plcrt/blocks/math/pid.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;

namespace {

constexpr double kH = 0.001;

TEST(Pid, ProportionalOnlyIsKpTimesError) {
  BlockHarness b("control.pid", {{"kp", "2.5"}}, kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 10; ++k) {
    b.set_input(0, 1.0);
    b.set_input(1, 0.25 + 0.01 * k);
    ASSERT_EQ(b.step(), BlockStatus::Ok);
    EXPECT_DOUBLE_EQ(b.y(), 2.5 * (1.0 - 0.25 - 0.01 * k));
  }
}

TEST(Pid, IntegralOfConstantErrorIsRamp) {
  // u_k = Ki h e k (forward Euler; the output of scan k uses I_k).
  BlockHarness b("control.pid", {{"kp", "0"}, {"ki", "3"}}, kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, 0.5);
  b.set_input(1, 0.0);
  for (int k = 0; k < 2000; ++k) {
    b.step();
    EXPECT_NEAR(b.y(), 3.0 * kH * 0.5 * k, 1e-12) << "k=" << k;
  }
}

TEST(Pid, FilteredDerivativeOfRampMatchesClosedForm) {
  // y_k = a k h, z_k = alpha z_{k-1} - a h/(Tf+h), z_0 = 0 (y_{-1} = y_0):
  // D_k = -Kd a (1 - alpha^k), alpha = Tf/(Tf+h).
  const double a = 0.3, kd = 0.2, tf = 0.01;
  BlockHarness b("control.pid", {{"kp", "0"}, {"kd", "0.2"}, {"tf", "10 ms"}}, kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  const double alpha = tf / (tf + kH);
  for (int k = 0; k < 200; ++k) {
    b.set_input(0, 0.0);
    b.set_input(1, a * k * kH);
    b.step();
    EXPECT_NEAR(b.y(), -kd * a * (1.0 - std::pow(alpha, k)), 1e-12) << "k=" << k;
  }
}

TEST(Pid, FilterFromNEqualsTimeConstant) {
  // Tf = (Kd/Kp)/N: kp 2, kd 0.1, N 5 -> Tf = 10 ms.
  BlockHarness a("control.pid", {{"kp", "2"}, {"kd", "0.1"}, {"tf", "10 ms"}}, kH);
  BlockHarness b("control.pid", {{"kp", "2"}, {"kd", "0.1"}, {"n", "5"}}, kH);
  ASSERT_TRUE(a.ok() && b.ok()) << a.errors() << b.errors();
  for (int k = 0; k < 100; ++k) {
    const double y = std::sin(0.05 * k);
    a.set_input(1, y);
    b.set_input(1, y);
    a.step();
    b.step();
    EXPECT_NEAR(a.y(), b.y(), 1e-12);
  }
}

TEST(Pid, NoDerivativeKickOnSetpointStep) {
  BlockHarness b("control.pid", {{"kp", "0"}, {"kd", "1"}}, kH);
  ASSERT_TRUE(b.ok());
  b.set_input(1, 0.2);
  b.step();
  b.set_input(0, 5.0);  // setpoint step
  b.step();
  EXPECT_EQ(b.y(), 0.0);
}

// First-order plant y' = (u - y)/tau, exact ZOH discretisation.
struct Plant {
  double y = 0.0, tau = 0.5;
  void step(double u) {
    const double a = std::exp(-kH / tau);
    y = a * y + (1.0 - a) * u;
  }
};

// PI on the plant with output limits +-1 and setpoint 0.9 (reachable only at u = 0.9 with
// saturation during the rise): returns the overshoot max(y) - r.
double overshoot(const char* mode) {
  BlockHarness b("control.pid",
                 {{"kp", "1"}, {"ki", "20"}, {"u_min", "-1"}, {"u_max", "1"}, {"anti_windup", mode}, {"tt", "0.05"}},
                 kH);
  EXPECT_TRUE(b.ok()) << b.errors();
  Plant p;
  double ymax = 0.0;
  for (int k = 0; k < 8000; ++k) {
    b.set_input(0, 0.9);
    b.set_input(1, p.y);
    b.step();
    EXPECT_LE(std::abs(b.y()), 1.0);
    p.step(b.y());
    ymax = std::max(ymax, p.y);
  }
  EXPECT_NEAR(p.y, 0.9, 2e-3) << mode;  // all three settle eventually
  return ymax - 0.9;
}

TEST(Pid, AntiWindupReducesOvershootOnSaturatedLoop) {
  const double none = overshoot("none");
  const double clamp = overshoot("clamping");
  const double back = overshoot("back_calculation");
  // Without anti-windup the integrator winds up during the ~1.1 s of saturation.
  EXPECT_GT(none, 0.05);
  EXPECT_LT(clamp, 0.5 * none);
  EXPECT_LT(back, 0.5 * none);
}

TEST(Pid, ClampingFreezesIntegratorWhileSaturated) {
  BlockHarness b("control.pid", {{"kp", "1"}, {"ki", "10"}, {"u_min", "-1"}, {"u_max", "1"}}, kH);
  ASSERT_TRUE(b.ok());
  b.set_input(0, 5.0);  // e = 5 -> v = 5 > 1: saturated from the first scan
  for (int k = 0; k < 100; ++k) b.step();
  EXPECT_EQ(b.state()[0], 0.0);  // integrator state (pid.hpp PidState layout: integ first)
  EXPECT_EQ(b.y(1), 1.0);        // saturated flag
}

TEST(Pid, BumplessGainChangeThroughTune) {
  BlockHarness b("control.pid", {{"kp", "2"}, {"ki", "5"}, {"kd", "0.02"}, {"tf", "5 ms"}}, kH);
  ASSERT_TRUE(b.ok());
  Plant p;
  double prev = 0.0, max_normal = 0.0, at_change = 0.0, e_at_change = 0.0;
  for (int k = 0; k < 3000; ++k) {
    if (k == 2000) {
      ASSERT_TRUE(b.tune("kp", "6"));
      ASSERT_TRUE(b.tune("kd", "0.05"));
    }
    const double r = 0.5 * k * kH;  // a ramp keeps e away from 0
    b.set_input(0, r);
    b.set_input(1, p.y);
    b.step();
    const double du = std::abs(b.y() - prev);
    if (k == 2000) { at_change = du; e_at_change = r - p.y; }
    else if (k > 100 && k < 2000) max_normal = std::max(max_normal, du);
    prev = b.y();
    p.step(b.y());
  }
  ASSERT_GT(std::abs(e_at_change), 0.01);  // a non-bumpless change would jump by 4 e
  EXPECT_LT(at_change, 2.0 * max_normal + 1e-9);
  EXPECT_LT(at_change, 0.01 * 4.0 * std::abs(e_at_change));
}

TEST(Pid, BumplessGainChangeThroughGainInputs) {
  BlockHarness b("control.pid", {{"gain_inputs", "true"}}, kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  ASSERT_EQ(b.block().inputs().size(), 5u);
  Plant p;
  double prev = 0.0, at_change = 0.0;
  for (int k = 0; k < 1500; ++k) {
    b.set_input(0, 1.0);
    b.set_input(1, p.y);
    b.set_input(2, k < 1000 ? 1.0 : 3.0);  // kp
    b.set_input(3, 2.0);                   // ki
    b.set_input(4, k < 1000 ? 0.0 : 0.1);  // kd
    b.step();
    if (k == 1000) at_change = std::abs(b.y() - prev);
    prev = b.y();
    p.step(b.y());
  }
  EXPECT_LT(at_change, 1e-2);
}

TEST(Pid, ManualTracksAndSwitchesBackBumplessly) {
  BlockHarness b("control.pid", {{"kp", "2"}, {"ki", "4"}, {"kd", "0.01"}, {"manual_inputs", "true"},
                                 {"u_min", "-1"}, {"u_max", "1"}},
                 kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  Plant p;
  double prev = 0.0, at_switch = 0.0;
  for (int k = 0; k < 6000; ++k) {
    const bool manual = k < 2000;
    b.set_input(0, 0.6);
    b.set_input(1, p.y);
    b.set_input(2, manual ? 1.0 : 0.0);
    b.set_input(3, 0.3);
    b.step();
    if (manual) { EXPECT_DOUBLE_EQ(b.y(), 0.3); }
    if (k == 2000) at_switch = std::abs(b.y() - prev);
    prev = b.y();
    p.step(b.y());
  }
  // Without tracking the integrator would hold 0 and u would jump from 0.3 to 2 e = 0.6.
  EXPECT_LT(at_switch, 1e-2);
  EXPECT_NEAR(p.y, 0.6, 1e-2);
}

TEST(Pid, NonFiniteInputFaults) {
  BlockHarness b("control.pid", {{"kp", "1"}}, kH);
  b.set_input(1, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
  EXPECT_TRUE(std::isfinite(b.y()));
}

TEST(Pid, BadParametersAreReported) {
  const std::string e1 = plcrt::testing::build_errors("control.pid", {{"u_min", "1"}, {"u_max", "-1"}});
  EXPECT_NE(e1.find("'u_max' (-1) must be above 'u_min' (1)"), std::string::npos) << e1;
  const std::string e2 = plcrt::testing::build_errors("control.pid", {{"tf", "1 ms"}, {"n", "10"}});
  EXPECT_NE(e2.find("both 'tf' and 'n'"), std::string::npos) << e2;
  EXPECT_NE(e2.find("<test>:2:1"), std::string::npos) << e2;
}

TEST(PidMath, UpdateMatchesOutputPlusIntegration) {
  // Pure-math check independent of the block: after one scan with e, I grows by Ki h e.
  plcrt::pidm::PidConfig c;
  c.dt_s = 0.01;
  plcrt::pidm::PidGains g{1.0, 2.0, 0.0};
  plcrt::pidm::PidState s;
  auto s1 = plcrt::pidm::pid_update(c, g, s, {1.0, 0.0, false, 0.0});
  EXPECT_DOUBLE_EQ(s1.integ, 2.0 * 0.01 * 1.0);
  EXPECT_DOUBLE_EQ(plcrt::pidm::pid_output(c, g, s1, {1.0, 0.0, false, 0.0}).u, 1.0 + 0.02);
}

}  // namespace
