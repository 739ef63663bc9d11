// Slider mechanics of physics/cylinder.hpp: stiction below breakaway (forward and backward
// values differ, seed 000), energy only dissipated, end stops, determinism, and the steady
// velocity of a fully open valve against an independent steady-state solution of the same
// equations (flow = volume rate, force balance), solved here by bisection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "plcrt/io/devices/mpye.hpp"
#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/physics/cylinder_presets.hpp"

using namespace plcrt;
using namespace plcrt::phys;

namespace {
CylinderInputs closed_valve() {
  CylinderInputs in;
  in.ports = ValvePorts{};
  return in;
}
// Chamber pressures whose force A (pa - pb) is f.
CylinderState pushed(const CylinderParams& c, double f) { return {0.25, 0.0, 4e5 + f / c.area, 4e5}; }
}  // namespace

TEST(Friction, HoldsBelowBreakawayInBothDirections) {
  const CylinderParams c = dgc25_500();  // F_s = 45 N forward, 54 N backward at 20 degC
  const CylinderInputs in = closed_valve();
  for (double f : {44.0, -53.0, 0.0, 20.0, -50.0}) {
    CylinderState s = pushed(c, f);
    const CylinderState s0 = s;
    for (int i = 0; i < 10000; ++i) s = cylinder_step(c, in, s, 1e-4);
    EXPECT_EQ(s.x, s0.x) << "f = " << f;  // exactly: stuck
    EXPECT_EQ(s.v, 0.0) << "f = " << f;
  }
}

TEST(Friction, BreaksAwayAboveTheDirectionsStaticForce) {
  const CylinderParams c = dgc25_500();
  const CylinderInputs in = closed_valve();
  // 50 N: above forward breakaway (45 N) but below backward (54 N): moves only forward.
  CylinderState f = pushed(c, 50.0), b = pushed(c, -50.0);
  for (int i = 0; i < 1000; ++i) {
    f = cylinder_step(c, in, f, 1e-4);
    b = cylinder_step(c, in, b, 1e-4);
  }
  EXPECT_GT(f.x, 0.25 + 1e-4);
  EXPECT_EQ(b.x, 0.25);
  CylinderState b2 = pushed(c, -56.0);
  for (int i = 0; i < 1000; ++i) b2 = cylinder_step(c, in, b2, 1e-4);
  EXPECT_LT(b2.x, 0.25 - 1e-4);
}

TEST(Friction, StribeckCurveValues) {
  const CylinderParams c = dgc25_500();
  const auto& f = c.friction;
  // Far above v_s: Coulomb + viscous; at v -> 0+: the static force.
  EXPECT_NEAR(friction_force(f, 0.5, 0.0, 293.15), -(f.coulomb_fwd + f.viscous_fwd * 0.5), 1e-9);
  EXPECT_NEAR(friction_force(f, -0.5, 0.0, 293.15), f.coulomb_bwd + f.viscous_bwd * 0.5, 1e-9);
  EXPECT_NEAR(friction_force(f, 1e-9, 0.0, 293.15), -f.static_fwd, 1e-6);
  // Temperature: -0.5 %/K (assumed coefficient): 10 K warmer = 5 % less.
  EXPECT_NEAR(friction_force(f, 0.5, 0.0, 303.15), 0.95 * friction_force(f, 0.5, 0.0, 293.15), 1e-9);
}

TEST(Energy, ConservedWithoutFrictionDissipatedWithIt) {
  CylinderParams c = dgc25_500();
  CylinderInputs in = closed_valve();
  CylinderParams frictionless = c;
  frictionless.friction = StribeckFriction{};
  CylinderState s{0.25, 0.6, 4e5, 4e5};
  const double e0 = cylinder_energy(frictionless, s);
  for (int i = 0; i < 5000; ++i) s = cylinder_step(frictionless, in, s, 1e-4);
  EXPECT_NEAR(cylinder_energy(frictionless, s) / e0, 1.0, 1e-7);

  s = {0.25, 0.6, 4e5, 4e5};
  double prev = cylinder_energy(c, s);
  const double start = prev;
  for (int i = 0; i < 5000; ++i) {
    s = cylinder_step(c, in, s, 1e-4);
    const double e = cylinder_energy(c, s);
    ASSERT_LE(e, prev + 1e-9 * start) << "energy created at step " << i;
    prev = e;
  }
  EXPECT_LT(prev, start - 0.5 * 0.5 * c.mass * 0.6 * 0.6);  // lost (at least) the kinetic energy
  EXPECT_EQ(s.v, 0.0);                                     // and came to rest by stiction
}

TEST(EndStop, SliderStopsAtTheCapAndStaysInside) {
  const CylinderParams c = dgc25_500();
  const dev::MpyeParams mp = mpye_5_18_hf();
  CylinderInputs in;
  in.ports = dev::valve_ports(mp.flow, 1.0);  // fully open towards +x
  CylinderState s{0.25, 0.0, 5e5, 5e5};
  double xmax = 0;
  for (int i = 0; i < 20000; ++i) {  // 2 s
    s = cylinder_step(c, in, s, 1e-4);
    xmax = std::max(xmax, s.x);
  }
  // Final force A (ps - patm) ~ 295 N on k = 1e7 N/m: ~30 um into the cap.
  EXPECT_NEAR(s.x, c.stroke, 1e-4);
  EXPECT_LT(xmax, c.stroke + 5e-4);
  EXPECT_NEAR(s.pa, in.p_supply, 0.01 * in.p_supply);
  EXPECT_NEAR(s.pb, in.p_exhaust, 0.02 * in.p_exhaust);
}

TEST(Determinism, BitwiseIdenticalReruns) {
  const CylinderParams c = origa_p210_1200();
  const dev::MpyeParams mp = mpye_5_18_hf();
  auto run = [&] {
    dev::MpyeValve v(mp, 1e-4);
    v.reset();
    CylinderInputs in;
    CylinderState s{0.6, 0.0, 4e5, 4e5};
    for (int i = 0; i < 30000; ++i) {
      v.step(5.0 + 3.0 * std::sin(i * 1e-3));
      in.ports = v.ports();
      s = cylinder_step(c, in, s, 1e-4);
    }
    return s;
  };
  const CylinderState a = run(), b = run();
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
}

TEST(ScipyReference, OpenValveTrajectoryMatchesAnIndependentIntegration) {
  // Reference: tests/physics/gen_reference.py, an independent Python transcription of the same
  // published equations integrated by scipy's implicit Radau at rtol 1e-11.
  const double ref[][5] = {
      // t, x, v, pa, pb
      {0.010, 5.115204803944e-02, 3.278235153135e-01, 4.501038105150e+05, 2.930416889853e+05},
      {0.020, 5.771175800709e-02, 1.001801673299e+00, 5.266949998418e+05, 2.902178744147e+05},
      {0.050, 1.093730490393e-01, 2.092444529625e+00, 4.880360756684e+05, 3.073156606365e+05},
      {0.100, 2.048732390370e-01, 1.634904342939e+00, 4.656024415261e+05, 3.546391190349e+05},
      {0.150, 2.781666626333e-01, 1.361068845221e+00, 4.935018912440e+05, 3.880213537086e+05},
  };
  CylinderParams c = dgc25_500();
  c.friction = StribeckFriction{};
  c.friction.viscous_fwd = c.friction.viscous_bwd = 40.0;
  c.cushion_C = 0.0;
  CylinderInputs in;
  in.ports.pa = {6.2e-9, 0.21, 0.999};
  in.ports.br = {6.2e-9, 0.21, 0.999};
  CylinderState s{0.05, 0.0, 3e5, 3e5};
  int k = 0;
  for (const auto& r : ref) {
    const int until = static_cast<int>(std::lround(r[0] / 1e-4));
    for (; k < until; ++k) s = cylinder_step(c, in, s, 1e-4);
    EXPECT_NEAR(s.x, r[1], 1e-6) << "t = " << r[0];
    EXPECT_NEAR(s.v, r[2], 1e-4) << "t = " << r[0];
    EXPECT_NEAR(s.pa, r[3], 20.0) << "t = " << r[0];
    EXPECT_NEAR(s.pb, r[4], 20.0) << "t = " << r[0];
  }
}

// The open-loop steady speed at several spool openings, against a hand solution of the
// orifice equations. At a steady speed v with constant pressures, the energy chamber model
// gives (derived from its rate equations with dp/dt = 0): the filling chamber holds the supply
// temperature, the emptying one the wall's (here both T_s), and the mass flows are the volume
// rates, mdot = p A v / (R T_s). With ISO 6358 written out here from the standard,
//   C o p_s rho0 sqrt(T0/T_s) phi(p_A / p_s) = p_A A v / (R T_s)     (supply -> A)
//   C o p_B rho0 sqrt(T0/T_s) phi(p_e / p_B) = p_B A v / (R T_s)     (B -> exhaust)
//   (p_A - p_B) A = F_C + b v                                        (force balance)
// is solved by bisection (on p_B, the exhaust giving v). The emulator must hold it within 2 %.
TEST(SteadySpeed, EnergyChambersReachTheOrificeEquationsSolvedByHand) {
  const double Ts = 293.15, ps = 7.01325e5, pe = 101325.0, b = 0.3, C = 6.2e-9, R = 287.0;
  const double rho0 = 1.185, T0 = 293.15, Fc = 20.0, visc = 15.0;
  CylinderParams c = dgc25_500();
  c.energy = true;
  c.stroke = 6.0;  // a long rail, so that the slider runs at its steady speed for seconds
  c.mass = 2.0;
  c.cushion_C = 0.0;
  c.friction = StribeckFriction{};
  c.friction.static_fwd = c.friction.static_bwd = Fc;
  c.friction.coulomb_fwd = c.friction.coulomb_bwd = Fc;
  c.friction.viscous_fwd = c.friction.viscous_bwd = visc;
  const double A = c.area;
  auto phi = [&](double r) {  // ISO 6358 flow function, subsonic ellipse above b
    if (r <= b) return 1.0;
    const double s = (r - b) / (1.0 - b);
    return std::sqrt(std::max(0.0, 1.0 - s * s));
  };
  for (double spool : {0.3, 0.5, 0.8}) {
    dev::ValveFlow vf;
    vf.C_max = C;
    vf.b = b;
    // The opening of the uncovered travel beyond the 2 % overlap (the valve model's stated
    // shape, written out here); beyond 10 % travel the covered lands no longer leak.
    ASSERT_EQ(vf.overlap, 0.02);
    ASSERT_EQ(vf.leak_band, 0.1);
    const double o = (spool - 0.02) / (1.0 - 0.02);
    auto solve_p = [&](double lo, double hi, auto residual) {  // residual increasing in p
      for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (lo + hi);
        (residual(m) > 0.0 ? hi : lo) = m;
      }
      return 0.5 * (lo + hi);
    };
    // For a trial p_B: the exhaust gives v (its mass flow is the volume rate), the supply
    // equation p_A at that v; the force balance's residual falls as p_B rises.
    auto speed_at = [&](double pb) { return C * o * rho0 * std::sqrt(T0 / Ts) * phi(pe / pb) * R * Ts / A; };
    auto pa_at = [&](double v) {
      return solve_p(pe, ps, [&](double p) { return p * A * v / (R * Ts) - C * o * ps * rho0 * std::sqrt(T0 / Ts) * phi(p / ps); });
    };
    double lo = pe * 1.0001, hi = ps;
    for (int i = 0; i < 200; ++i) {
      const double pb = 0.5 * (lo + hi), v = speed_at(pb);
      ((pa_at(v) - pb) * A - (Fc + visc * v) > 0.0 ? lo : hi) = pb;
    }
    const double pb_hand = 0.5 * (lo + hi);
    const double v_hand = speed_at(pb_hand), pa_hand = pa_at(v_hand);
    // The emulator, started 10 % slow with the hand's pressures, the valve held at `spool`: it
    // settles at the hand's speed and stays there. (From rest it approaches that speed only
    // algebraically: the filling chamber's pressure moves at a rate proportional to 1 / V_A, so
    // on a real rail the steady state is reached late or never; the physics, not the model.)
    CylinderInputs in;
    in.p_supply = ps;
    in.p_exhaust = pe;
    in.temperature = Ts;
    in.ports = dev::valve_ports(vf, spool);
    CylinderState s{0.5, 0.9 * v_hand, pa_hand, pb_hand, Ts, Ts};
    double worst = 0.0;
    for (int k = 0; k < 200000 && s.x < 5.0; ++k) {
      s = cylinder_step(c, in, s, 1e-4);
      if (k * 1e-4 > 0.5) worst = std::max(worst, std::abs(s.v - v_hand));
    }
    EXPECT_GT(s.x, 3.0) << spool;
    EXPECT_LT(worst, 0.02 * v_hand) << "spool " << spool << ": hand " << v_hand << " m/s, final " << s.v;
    EXPECT_NEAR(s.pa, pa_hand, 0.02 * pa_hand) << spool;
    EXPECT_NEAR(s.pb, pb_hand, 0.02 * pb_hand) << spool;
    EXPECT_NEAR(s.ta, Ts, 1.0) << spool;  // the filling chamber at the supply's temperature
    EXPECT_NEAR(s.tb, Ts, 1.0) << spool;  // the emptying one at the wall's
 // the filling chamber at the supply's temperature
  }
}
