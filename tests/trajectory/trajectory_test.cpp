// Trajectories (seed 000 §5, seed 003 §5): exact boundary conditions, velocity and acceleration
// against central differences of position, star vertices and edges against eq (35) and the
// paper's printed vertices, helix radius and pitch, multi-sine seeding; the traj.* blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "harness.hpp"
#include "plcrt/blocks/math/trajectory.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
namespace math = plcrt::math;
constexpr double kPi = std::numbers::pi;

namespace {

// p, v, a of a trajectory at t.
using Eval = std::function<void(double, math::Pva3&)>;

// v = dp/dt and a = dv/dt by central differences at points away from the segment joints.
void check_derivatives(const Eval& f, const std::vector<double>& times, double tol_v, double tol_a) {
  const double h = 1e-5;
  for (double t : times) {
    math::Pva3 c, lo, hi;
    f(t, c);
    f(t - h, lo);
    f(t + h, hi);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(c.v[i], (hi.p[i] - lo.p[i]) / (2 * h), tol_v) << "t=" << t << " axis " << i;
      EXPECT_NEAR(c.a[i], (hi.v[i] - lo.v[i]) / (2 * h), tol_a) << "t=" << t << " axis " << i;
    }
  }
}

}  // namespace

TEST(Quintic, BoundaryConditionsAreExact) {
  double s, ds, dds;
  math::quintic_profile(0.0, 2.0, s, ds, dds);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(ds, 0.0);
  EXPECT_EQ(dds, 0.0);
  math::quintic_profile(2.0, 2.0, s, ds, dds);
  EXPECT_EQ(s, 1.0);
  EXPECT_EQ(ds, 0.0);
  EXPECT_EQ(dds, 0.0);
  // Just inside both ends: velocity O(tau^2), acceleration O(tau) (continuous at the joints).
  math::quintic_profile(1e-6, 2.0, s, ds, dds);
  EXPECT_LT(std::abs(ds), 1e-10);
  EXPECT_LT(std::abs(dds), 1e-4);
  math::quintic_profile(2.0 - 1e-6, 2.0, s, ds, dds);
  EXPECT_LT(std::abs(ds), 1e-10);
  EXPECT_LT(std::abs(dds), 1e-4);
  // Midpoint: s = 1/2, peak velocity 15/8 per T, zero acceleration (symmetry of the quintic).
  math::quintic_profile(1.0, 2.0, s, ds, dds);
  EXPECT_NEAR(s, 0.5, 1e-15);
  EXPECT_NEAR(ds, 15.0 / 8.0 / 2.0, 1e-15);
  EXPECT_NEAR(dds, 0.0, 1e-15);
}

TEST(Quintic, DerivativesMatchFiniteDifferences) {
  const std::array<double, 3> a{0, 0, -0.55}, b{0.1, -0.05, -0.6};
  check_derivatives([&](double t, math::Pva3& o) { math::quintic_segment(a, b, 0.5, 3.0, t, o); },
                    {0.2, 0.6, 1.0, 1.7, 2.5, 3.4, 4.0}, 1e-9, 1e-8);
}

TEST(Quintic, BlockHitsStartAndEndExactly) {
  BlockHarness q("traj.quintic", {{"start", "[0, 0, -0.55]"}, {"end", "[0.1, 0, -0.6]"}, {"duration", "3 s"},
                                  {"start_time", "1 s"}},
                 0.001);
  ASSERT_TRUE(q.ok()) << q.errors();
  std::vector<std::vector<double>> p;
  for (int k = 0; k <= 5000; ++k) {
    ASSERT_EQ(q.step(), BlockStatus::Ok);
    if (k == 1000) {
      EXPECT_EQ(q.out(0), (std::vector<double>{0, 0, -0.55}));
      EXPECT_EQ(q.out(1), (std::vector<double>{0, 0, 0}));
      EXPECT_EQ(q.out(2), (std::vector<double>{0, 0, 0}));
    }
    if (k == 4000 || k == 5000) {
      EXPECT_EQ(q.out(0), (std::vector<double>{0.1, 0, -0.6}));
      EXPECT_EQ(q.out(1), (std::vector<double>{0, 0, 0}));
      EXPECT_EQ(q.out(2), (std::vector<double>{0, 0, 0}));
    }
  }
  EXPECT_EQ(plcrt::testing::build_errors("traj.quintic", {{"start", "[0, 0]"}, {"end", "[1, 2, 3]"}, {"duration", "1"}}),
            "<test>:1:1: error: block 'b': 'start' has 2 elements; expected 3 like 'end' (or 1)\n");
}

TEST(Star, VerticesAndEdgesFollowEquation35) {
  math::StarLoop s;  // S = 19 cm, P1 = (10, 0, -60) cm
  const auto v = s.vertices();
  // The vertices printed in seed 000 §5.1, rounded there to 1 mm.
  const double paper[5][2] = {{10, 0}, {-8.1, 5.9}, {3.1, -9.5}, {3.1, 9.5}, {-8.1, -5.9}};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(v[i][0], paper[i][0] / 100, 0.0011) << i;
    EXPECT_NEAR(v[i][1], paper[i][1] / 100, 0.0011) << i;
    EXPECT_EQ(v[i][2], -0.60);
  }
  // Every edge, including the closing one P5 -> P1, has length S; the loop closes.
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % 5];
    EXPECT_NEAR(std::hypot(b[0] - a[0], b[1] - a[1]), 0.19, 1e-15) << i;
  }
  // A regular pentagram: every vertex at S / (2 sin 72deg) from the centre of the vertices.
  double cx = 0, cy = 0;
  for (const auto& p : v) cx += p[0] / 5, cy += p[1] / 5;
  for (const auto& p : v) EXPECT_NEAR(std::hypot(p[0] - cx, p[1] - cy), 0.19 / (2 * std::sin(72 * kPi / 180)), 1e-15);
}

TEST(Star, TimingDerivativesAndProfiles) {
  math::StarLoop s;
  s.approach = true;
  s.home = {0, 0, -0.55};
  EXPECT_DOUBLE_EQ(s.duration(), 3.0 + 10.0);
  const auto v = s.vertices();
  math::Pva3 o;
  s.eval(0.0, o);
  EXPECT_EQ(o.p, s.home);
  for (int k = 0; k <= 5; ++k) {  // at the vertex times, exactly on the vertex, at rest
    s.eval(3.0 + 2.0 * k, o);
    EXPECT_EQ(o.p, v[static_cast<std::size_t>(k % 5)]) << k;
    EXPECT_EQ(o.v, (std::array<double, 3>{0, 0, 0}));
  }
  check_derivatives([&](double t, math::Pva3& r) { s.eval(t, r); }, {0.7, 2.2, 3.5, 4.9, 6.3, 8.8, 10.1, 12.6}, 1e-8,
                    1e-7);
  // Linear profile: constant speed S / edge_time along each edge, in the edge's direction.
  s.profile = math::EdgeProfile::Linear;
  s.eval(3.0 + 2.0 * 2 + 0.7, o);  // edge 3: +y
  EXPECT_NEAR(o.v[0], 0.0, 1e-15);
  EXPECT_NEAR(o.v[1], 0.19 / 2.0, 1e-15);
  for (double t : {3.3, 5.5, 7.9, 9.2, 12.4}) {
    s.eval(t, o);
    EXPECT_NEAR(std::hypot(o.v[0], o.v[1]), 0.095, 1e-15);
  }
}

TEST(Star, BlockThroughTheHarness) {
  BlockHarness b("traj.star", {{"edge_time", "1 s"}, {"loops", "2"}}, 0.01);
  ASSERT_TRUE(b.ok()) << b.errors();
  math::StarLoop s;
  s.edge_time = 1.0;
  s.loops = 2;
  const auto v = s.vertices();
  for (int k = 0; k <= 1100; ++k) {
    b.step();
    if (k == 1100) {  // after the two loops: holding at P1
      EXPECT_NEAR(b.y(0, 0), v[0][0], 1e-15);
      EXPECT_NEAR(b.y(0, 1), v[0][1], 1e-15);
      EXPECT_EQ(b.y(1, 0), 0.0);
    } else if (k % 100 == 0) {
      const auto& w = v[static_cast<std::size_t>((k / 100) % 5)];
      EXPECT_NEAR(b.y(0, 0), w[0], 1e-15) << k;
      EXPECT_NEAR(b.y(0, 1), w[1], 1e-15) << k;
    }
  }
  auto d = b.block().derived();
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[1].second, "10 s");
}

TEST(Helix, RadiusPitchAndEnds) {
  math::Helix h;  // gamma = 10 cm, theta 0..10 pi, pi/300 per 10 ms step, z -65 -> -60 cm
  EXPECT_NEAR(h.duration(), 30.0, 1e-12);
  math::Pva3 o;
  h.eval(0.0, o);
  EXPECT_NEAR(o.p[0], 0.0, 1e-15);
  EXPECT_NEAR(o.p[1], 0.10, 1e-15);
  EXPECT_NEAR(o.p[2], -0.65, 1e-15);
  for (double t = 0.0; t <= 30.0; t += 0.37) {
    h.eval(t, o);
    EXPECT_NEAR(std::hypot(o.p[0], o.p[1]), 0.10, 1e-15) << t;
  }
  // Pitch: one turn (2 pi / (pi/300) = 600 steps = 6 s) raises z by 1 cm.
  math::Pva3 a, b;
  for (double t0 : {0.5, 7.0, 20.0}) {
    h.eval(t0, a);
    h.eval(t0 + 6.0, b);
    EXPECT_NEAR(b.p[2] - a.p[2], 0.01, 1e-15);
    EXPECT_NEAR(b.p[0], a.p[0], 1e-14);
    EXPECT_NEAR(b.p[1], a.p[1], 1e-14);
  }
  // Eq (36) step by step: theta_k = k pi/300, z_k = z_0 + k dz with dz = 5 cm / 3000.
  for (int k : {1, 300, 1777, 3000}) {
    h.eval(k * 0.01, o);
    const double th = k * kPi / 300;
    EXPECT_NEAR(o.p[0], 0.1 * std::sin(th), 1e-14);
    EXPECT_NEAR(o.p[1], 0.1 * std::cos(th), 1e-14);
    EXPECT_NEAR(o.p[2], -0.65 + k * (0.05 / 3000), 1e-14);
  }
  h.eval(40.0, o);
  EXPECT_NEAR(o.p[2], -0.60, 1e-15);
  EXPECT_EQ(o.v, (std::array<double, 3>{0, 0, 0}));
  // Speed along the helix: gamma omega in the plane.
  h.eval(12.3, o);
  EXPECT_NEAR(std::hypot(o.v[0], o.v[1]), 0.1 * kPi / 3, 1e-14);
  check_derivatives([&](double t, math::Pva3& r) { h.eval(t, r); }, {0.3, 5.0, 12.345, 29.9}, 1e-9, 1e-8);
  h.approach = true;
  h.home = {0, 0, -0.55};
  h.eval(3.0, o);
  EXPECT_NEAR(o.p[1], 0.10, 1e-15);
  check_derivatives([&](double t, math::Pva3& r) { h.eval(t, r); }, {0.3, 1.5, 2.9, 4.0}, 1e-9, 1e-8);
}

TEST(Sine, DerivativesAndBlockWidth) {
  double p, v, a;
  math::sine_eval(0.05, 0.1, 0.3, 0.2, 2.5, p, v, a);
  EXPECT_NEAR(p, 0.2 + 0.05 * std::sin(2 * kPi * 0.1 * 2.5 + 0.3), 1e-15);
  const double h = 1e-5;
  double pl, ph, vl, vh, dummy;
  math::sine_eval(0.05, 0.1, 0.3, 0.2, 2.5 - h, pl, vl, dummy);
  math::sine_eval(0.05, 0.1, 0.3, 0.2, 2.5 + h, ph, vh, dummy);
  EXPECT_NEAR(v, (ph - pl) / (2 * h), 1e-10);
  EXPECT_NEAR(a, (vh - vl) / (2 * h), 1e-10);
  BlockHarness b("traj.sine", {{"amplitude", "[0.1396, 0.1396, 0.05]"}, {"frequency", "0.1 Hz"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_EQ(b.block().outputs()[0].size, 3);
  EXPECT_EQ(plcrt::testing::build_errors("traj.sine", {{"amplitude", "[1, 2, 3]"}, {"phase", "[0, 1]"}}),
            "<test>:2:1: error: block 'b': 'phase' has 2 elements; expected 1 or 3 (the longest of amplitude, "
            "frequency, phase, offset)\n");
}

TEST(MultiSine, SeededPhasesAndDerivatives) {
  math::MultiSine m({0.25, 0.25, 0.25, 0.25}, {0.1, 0.2, 0.5, 1.0}, {0.0}, 3, 42);
  math::MultiSine same({0.25, 0.25, 0.25, 0.25}, {0.1, 0.2, 0.5, 1.0}, {0.0}, 3, 42);
  math::MultiSine other({0.25, 0.25, 0.25, 0.25}, {0.1, 0.2, 0.5, 1.0}, {0.0}, 3, 43);
  int differ = 0;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(m.phase(c, i), same.phase(c, i));
      EXPECT_GE(m.phase(c, i), 0.0);
      EXPECT_LT(m.phase(c, i), 2 * kPi);
      differ += m.phase(c, i) != other.phase(c, i);
    }
  EXPECT_EQ(differ, 12);
  // SplitMix64 reference values (Vigna's splitmix64.c, seed 0): first outputs.
  std::uint64_t st = 0;
  EXPECT_EQ(math::splitmix64(st), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(math::splitmix64(st), 0x6E789E6AA1B965F4ULL);
  // Sum of the components written out here, and its derivatives.
  const double t = 3.7;
  double p, v, a;
  m.eval(1, t, p, v, a);
  double ps = 0;
  const double f[4] = {0.1, 0.2, 0.5, 1.0};
  for (int i = 0; i < 4; ++i) ps += 0.25 * std::sin(2 * kPi * f[i] * t + m.phase(1, i));
  EXPECT_NEAR(p, ps, 1e-15);
  const double h = 1e-5;
  double pl, ph, vl, vh, dd;
  m.eval(1, t - h, pl, vl, dd);
  m.eval(1, t + h, ph, vh, dd);
  EXPECT_NEAR(v, (ph - pl) / (2 * h), 1e-9);
  EXPECT_NEAR(a, (vh - vl) / (2 * h), 1e-8);
  BlockHarness b("traj.multisine", {{"width", "3"}, {"seed", "42"}}, 0.1);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 37; ++k) b.step();
  b.output_only();
  m.eval(2, 3.7, p, v, a);
  EXPECT_NEAR(b.y(0, 2), p, 1e-12);
}

TEST(Helix, RampTimeGivesContinuousVelocityAndMatchesFiniteDifferences) {
  math::Helix h;
  h.ramp_time = 0.5;
  EXPECT_NEAR(h.duration(), 30.5, 1e-12);
  math::Pva3 o, lo, hi;
  h.eval(0.0, o);
  EXPECT_EQ(o.v, (std::array<double, 3>{0, 0, 0}));  // starts at rest: no velocity step
  // v and a against central differences of p (and of v), across both ramps and the middle.
  const double dt = 1e-5;
  for (double t : {0.01, 0.2, 0.49, 0.51, 3.3, 17.0, 30.05, 30.3, 30.49}) {
    h.eval(t, o);
    h.eval(t - dt, lo);
    h.eval(t + dt, hi);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(o.v[i], (hi.p[i] - lo.p[i]) / (2 * dt), 1e-7) << t << " " << i;
      EXPECT_NEAR(o.a[i], (hi.v[i] - lo.v[i]) / (2 * dt), 1e-5) << t << " " << i;
    }
  }
  // Between the ramps it is the plain helix delayed by ramp_time / 2.
  math::Helix plain;
  plain.eval(12.3 - 0.25, lo);
  h.eval(12.3, o);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(o.p[i], lo.p[i], 1e-13);
  // It ends at theta_end at rest, on the plain helix's end point.
  h.eval(30.5, o);
  plain.eval(30.0, lo);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(o.p[i], lo.p[i], 1e-13);
  EXPECT_NEAR(std::hypot(o.v[0], o.v[1]), 0.0, 1e-13);
}
