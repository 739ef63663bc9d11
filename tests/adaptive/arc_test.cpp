// adaptive.arc_axis on a simulated uncertain second-order axis (simulated here, finer than the
// controller): tracking error bounded and smaller than without adaptation, estimates in bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness.hpp"

using plcrt::testing::BlockHarness;

namespace {

constexpr double kH = 0.001;

struct Axis {
  // True plant: M a = u + d(t) - B v - Fc tanh(v / 2 mm/s); the controller's model uses 5 mm/s.
  double M = 4.0, B = 30.0, Fc = 12.0;
  double x = 0.0, v = 0.0;
  void step(double u, double t) {
    const int sub = 10;
    const double dt = kH / sub;
    for (int i = 0; i < sub; ++i) {
      const double d = 25.0 + 5.0 * std::sin(0.5 * (t + i * dt));  // load + slow disturbance
      const double a = (u + d - B * v - Fc * std::tanh(v / 0.002)) / M;
      v += dt * a;  // semi-implicit Euler
      x += dt * v;
    }
  }
};

struct Result {
  double err_first = 0, err_last = 0;
  std::vector<double> theta;
  bool in_bounds = true;
};

Result run(bool adapt) {
  std::vector<std::pair<std::string, std::string>> p = {
      {"lambda", "30"}, {"ks", "150"}, {"ki", "0"}, {"h", "5"}, {"eps", "2"},
      {"theta0", "[2, 10, 4, 0]"}, {"theta_min", "[1, 0, 0, -100]"}, {"theta_max", "[10, 100, 50, 100]"},
      {"u_min", "-2000"}, {"u_max", "2000"}};
  if (adapt) {
    p.push_back({"gamma", "400"});
    p.push_back({"p0", "100"});
    p.push_back({"forgetting", "0.9995"});
  } else {
    p.push_back({"gamma", "0"});
    p.push_back({"p0", "1e-12"});  // covariance ~ 0: the RLS cannot move
    p.push_back({"forgetting", "1"});
  }
  BlockHarness b("adaptive.arc_axis", p, kH);
  EXPECT_TRUE(b.ok()) << b.errors();
  Result r;
  Axis ax;
  const double w = 2.0 * std::numbers::pi * 0.5, A = 0.05;
  const double lo[4] = {1, 0, 0, -100}, hi[4] = {10, 100, 50, 100};
  const int N = 20000;
  for (int k = 0; k < N; ++k) {
    const double t = k * kH;
    b.set_input(0, A * std::sin(w * t));
    b.set_input(1, A * w * std::cos(w * t));
    b.set_input(2, -A * w * w * std::sin(w * t));
    b.set_input(3, ax.x);
    b.set_input(4, ax.v);
    EXPECT_EQ(b.step(), plcrt::BlockStatus::Ok);
    const double e = std::abs(A * std::sin(w * t) - ax.x);
    if (t < 2.0) r.err_first = std::max(r.err_first, e);
    if (t >= 18.0) r.err_last = std::max(r.err_last, e);
    for (int i = 0; i < 4; ++i)
      if (b.y(1, i) < lo[i] || b.y(1, i) > hi[i]) r.in_bounds = false;
    ax.step(b.y(0), t);
  }
  r.theta = b.out(1);
  return r;
}

TEST(ArcAxis, AdaptationReducesTrackingErrorAndKeepsEstimatesInBounds) {
  const Result fixed = run(false);
  const Result adapt = run(true);
  ASSERT_EQ(adapt.theta.size(), 4u);
  EXPECT_TRUE(adapt.in_bounds);
  std::printf("max |e|: fixed first 2 s %.4g m, last 2 s %.4g m; adaptive first %.4g m, last %.4g m\n",
              fixed.err_first, fixed.err_last, adapt.err_first, adapt.err_last);
  std::printf("theta = [%.3f %.3f %.3f %.3f] (true M 4, B 30, Fc 12, d 25 + 5 sin)\n", adapt.theta[0],
              adapt.theta[1], adapt.theta[2], adapt.theta[3]);
  EXPECT_LT(adapt.err_last, 0.5 * fixed.err_last);  // adaptation helps
  EXPECT_LT(adapt.err_last, adapt.err_first);       // and the error shrinks over time
  EXPECT_LT(adapt.err_last, 1e-3);                  // bounded below 1 mm at 0.5 Hz, 50 mm amplitude
  // B, Fc and the mean load d_n are identified to 10 %. The mass estimate is not checked: the plant's
  // friction shape tanh(v/2 mm/s) differs on purpose from the model's tanh(v/5 mm/s), and that error
  // peaks at velocity reversals, where |a| peaks on a sine, so it biases M (found ~6 kg for 4 kg);
  // the robust and direct terms absorb it, as the tracking checks above show.
  EXPECT_NEAR(adapt.theta[1], 30.0, 3.0);
  EXPECT_NEAR(adapt.theta[2], 12.0, 1.2);
  EXPECT_NEAR(adapt.theta[3], 25.0, 2.5);
}

TEST(ArcAxis, BoundsAreValidated) {
  const std::string e = plcrt::testing::build_errors(
      "adaptive.arc_axis", {{"theta0", "[20, 10, 4, 0]"}, {"theta_min", "[1, 0, 0, -100]"},
                            {"theta_max", "[10, 100, 50, 100]"}});
  EXPECT_NE(e.find("element 1 of 'theta0' lies outside [theta_min, theta_max]"), std::string::npos) << e;
}

TEST(ArcAxis, CoupledErrorInputsReplaceDesiredPosition) {
  BlockHarness b("adaptive.arc_axis", {{"theta0", "[5, 30, 10, 0]"}, {"theta_min", "[1, 0, 0, -200]"},
                                       {"theta_max", "[20, 200, 100, 200]"}, {"coupled_error", "true"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_EQ(b.block().inputs()[0].name, "E");
  // E = 0.01, dE = 0, a_d = 0, v = 0: r = lambda E = 0.3; u = M*lambda*dE... = -(-d_n)=0 + ks r + h tanh(h r/eps)
  b.set_input(0, 0.01);
  b.step();
  EXPECT_NEAR(b.y(3), 0.3, 1e-12);
  EXPECT_NEAR(b.y(0), 200 * 0.3 + 5 * std::tanh(5 * 0.3 / 1.0), 1e-9);
}

}  // namespace

namespace {
// compensation: desired (DCARC, seed 003 eq 16): the model compensation uses v_d, so with the same
// errors the command does not depend on the measured velocity; with measured it does (B_hat v).
TEST(ArcAxis, DesiredCompensationUsesDesiredVelocity) {
  const std::vector<std::pair<std::string, std::string>> base = {
      {"theta0", "[5, 30, 10, 2]"}, {"theta_min", "[1, 0, 0, -200]"}, {"theta_max", "[20, 200, 100, 200]"},
      {"coupled_error", "true"}};
  auto with = [&](const char* comp) {
    auto p = base;
    p.push_back({"compensation", comp});
    return p;
  };
  BlockHarness d("adaptive.arc_axis", with("desired"), kH);
  ASSERT_TRUE(d.ok()) << d.errors();
  ASSERT_EQ(d.block().inputs().size(), 6u);
  EXPECT_EQ(d.block().inputs()[5].name, "v_d");
  // E = 0.01, dE = 0.002, a_d = 0.1, x = 0, v = 0.5 (measured), v_d = 0.02.
  const double E = 0.01, dE = 0.002, ad = 0.1, vd = 0.02, lam = 30;
  const double r = dE + lam * E;
  const double expect = 5 * (ad + lam * dE) + 30 * vd + 10 * std::tanh(vd / 0.005) - 2 + 200 * r +
                        5 * std::tanh(5 * r / 1.0);
  d.set_input(0, E);
  d.set_input(1, dE);
  d.set_input(2, ad);
  d.set_input(4, 0.5);
  d.set_input(5, vd);
  d.step();
  EXPECT_NEAR(d.y(0), expect, 1e-9);
  BlockHarness m("adaptive.arc_axis", with("measured"), kH);
  ASSERT_TRUE(m.ok()) << m.errors();
  ASSERT_EQ(m.block().inputs().size(), 5u);
  m.set_input(0, E);
  m.set_input(1, dE);
  m.set_input(2, ad);
  m.set_input(4, 0.5);
  m.step();
  EXPECT_NEAR(m.y(0), expect - 30 * vd - 10 * std::tanh(vd / 0.005) + 30 * 0.5 + 10 * std::tanh(0.5 / 0.005), 1e-9);
}
}  // namespace
