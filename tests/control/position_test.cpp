// control.three_phase and control.two_phase against the laws of seed 002 §3.2 written out here.
#include <gtest/gtest.h>

#include <cmath>

#include "harness.hpp"

using plcrt::testing::BlockHarness;

namespace {

constexpr double kH = 0.001;

TEST(ThreePhase, GainPerBandBrakingAndDeadZone) {
  // K1 2000/m, K2 1000/m, K3 500/m, K_br 100 s/m, DZl -150, DZr 120, v_th 0.02 m/s.
  BlockHarness b("control.three_phase", {{"K1", "2000"}, {"K2", "1000"}, {"K3", "500"}, {"K_br", "100"},
                                         {"DZl", "-150"}, {"DZr", "120"}, {"v_th", "0.02"}},
                 kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  struct Case { double e_prev, v, u, phase; };
  const Case cases[] = {
      {0.200, 0.0, 2000 * 0.2 + 120, 1},            // far, at rest, wants right: DZr
      {-0.200, 0.0, 2000 * -0.2 - 150, 1},          // far, wants left: DZl
      {0.200, 0.5, 2000 * 0.2 - 150, 1},            // moving right fast: swapped to DZl
      {0.030, 0.1, 1000 * 0.03 - 100 * 0.1 - 150, 2},  // braking band, moving right
      {-0.030, -0.1, 1000 * -0.03 + 100 * 0.1 + 120, 2},
      {0.050, 0.0, 1000 * 0.05 + 120, 2},           // 50 mm belongs to the braking band
      {0.010, 0.0, 1000 * 0.01 + 120, 2},           // so does 10 mm
      {0.005, 0.01, 500 * 0.005 + 120, 3},          // approach band, slow: by error sign
  };
  for (const auto& c : cases) {
    // Scan 1 stores e(k-1) = r - x; scan 2 outputs the law with it.
    b.reset();
    b.set_input(0, c.e_prev);
    b.set_input(1, 0.0);
    b.set_input(2, 0.0);
    b.step();
    b.set_input(0, 9.0);  // changing r now must not matter: the law uses e(k-1)
    b.set_input(2, c.v);
    b.step();
    EXPECT_NEAR(b.y(0), c.u, 1e-9) << "e=" << c.e_prev << " v=" << c.v;
    EXPECT_EQ(b.y(1), c.phase);
  }
}

TEST(ThreePhase, InsideETolDzIsZeroAtRestButSwappedWhileMoving) {
  // Help text: DZ = 0 when |e(k-1)| <= e_tol and |v| <= v_th; above v_th the swapped DZ applies even
  // inside e_tol (valve_signal.cpp deadzone_signal checks the velocity first).
  BlockHarness b("control.three_phase", {{"K1", "2000"}, {"K2", "1000"}, {"K3", "500"}, {"K_br", "100"},
                                         {"DZl", "-150"}, {"DZr", "120"}, {"v_th", "0.02"}, {"e_tol", "1 mm"}},
                 kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  struct Case { double e_prev, v, u; };
  const Case cases[] = {
      {0.0005, 0.0, 500 * 0.0005},           // inside e_tol, at rest: no DZ
      {-0.0005, 0.01, 500 * -0.0005},        // inside e_tol, slow: no DZ
      {0.0005, 0.03, 500 * 0.0005 - 150},    // inside e_tol, moving right above v_th: DZl (brakes)
      {-0.0005, -0.03, 500 * -0.0005 + 120}, // moving left above v_th: DZr
      {0.002, 0.0, 500 * 0.002 + 120},       // outside e_tol at rest: by error sign
  };
  for (const auto& c : cases) {
    b.reset();
    b.set_input(0, c.e_prev);
    b.set_input(1, 0.0);
    b.set_input(2, 0.0);
    b.step();
    b.set_input(2, c.v);
    b.step();
    EXPECT_NEAR(b.y(0), c.u, 1e-9) << "e=" << c.e_prev << " v=" << c.v;
  }
}

TEST(ThreePhase, NoDirectFeedthroughFromPosition) {
  BlockHarness b("control.three_phase", {}, kH);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b.block().feedthrough(0, 0));
  EXPECT_FALSE(b.block().feedthrough(0, 1));
  EXPECT_TRUE(b.block().feedthrough(0, 2));
}

TEST(ThreePhase, BandOrderIsValidated) {
  const std::string e = plcrt::testing::build_errors("control.three_phase", {{"e1", "5 mm"}, {"e2", "10 mm"}});
  EXPECT_NE(e.find("'e2' (0.01) must be below 'e1' (0.005)"), std::string::npos) << e;
}

TEST(ThreePhase, PositionsALongStageWithoutOvershootBeyondOneMillimetre) {
  // Valve + cylinder as velocity source with lag: v' = (g (u - dz(u)) - v)/tau; stage dead zone +-100.
  BlockHarness b("control.three_phase", {{"K1", "20000"}, {"K2", "10000"}, {"K3", "8000"}, {"K_br", "2000"},
                                         {"DZl", "-100"}, {"DZr", "100"}, {"v_th", "0.05"}, {"e_tol", "0.5 mm"},
                                         {"u_min", "-2048"}, {"u_max", "2047"}},
                 kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  double x = 0.0, v = 0.0;
  const double r = 0.8, g = 0.00025, tau = 0.05;  // ~0.5 m/s at full command
  double xmax = 0.0;
  for (int k = 0; k < 8000; ++k) {
    b.set_input(0, r);
    b.set_input(1, x);
    b.set_input(2, v);
    b.step();
    const double u = b.y();
    const double eff = std::abs(u) <= 100 ? 0.0 : u - std::copysign(100.0, u);
    v += kH / tau * (g * eff - v);
    x += kH * v;
    xmax = std::max(xmax, x);
    if (k == 3999) { EXPECT_LT(std::abs(x - r), 1e-3); }  // seed 002 Fig. 7: within 1 mm in 4 s
  }
  EXPECT_LT(std::abs(x - r), 1e-3);
  EXPECT_LT(xmax - r, 1e-3);
}

TEST(TwoPhase, SwitchesToPiAtEightyPercentAndSettles) {
  BlockHarness b("control.two_phase", {{"K1", "2000"}, {"Kp2", "1500"}, {"Ki2", "500"}, {"u_min", "-2048"},
                                       {"u_max", "2047"}},
                 kH);
  ASSERT_TRUE(b.ok()) << b.errors();
  double x = 0.1;
  const double r = 0.225, g = 0.002;  // 125 mm move, as in seed 002 Fig. 6; integrating plant
  int switch_k = -1;
  double x_at_switch = 0.0, x_before = 0.0;
  for (int k = 0; k < 10000; ++k) {
    b.set_input(0, r);
    b.set_input(1, x);
    const double x_in = x;
    b.step();
    if (switch_k < 0 && b.y(1) == 2.0) {
      switch_k = k;
      x_at_switch = x_in;
    }
    if (switch_k < 0) x_before = x_in;
    x += kH * g * b.y();
  }
  ASSERT_GT(switch_k, 0);
  // The phase seen at scan k was decided by the update of scan k-1 on x of scan k-1.
  EXPECT_GE(x_before - 0.1, 0.8 * 0.125 - 1e-12);
  EXPECT_LT(x_at_switch - 0.1, 0.8 * 0.125 + 0.125 * 0.1);
  EXPECT_LT(std::abs(x - r), 0.3e-3);  // seed 002: steady-state error 0.3 mm
}

TEST(TwoPhase, NewSetpointRestartsPhaseOne) {
  BlockHarness b("control.two_phase", {}, kH);
  ASSERT_TRUE(b.ok());
  b.set_input(0, 0.1);
  b.set_input(1, 0.0);
  b.step();               // the move starts at x = 0
  b.set_input(1, 0.095);  // 95 % covered: phase 2 from the next scan
  b.step();
  b.step();
  EXPECT_EQ(b.y(1), 2.0);
  b.set_input(0, 0.5);
  b.step();
  b.step();
  EXPECT_EQ(b.y(1), 1.0);
  EXPECT_NEAR(b.y(0), 2000 * (0.5 - 0.095), 1e-9);
}

}  // namespace
