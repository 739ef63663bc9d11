// ISO 6358 flow, chamber energy equation: against closed forms re-derived here, the de Saint-
// Venant nozzle formula of Richer & Hurmuzlu (an independent published flow model) and the
// isothermal mass balance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/physics/pneumatics.hpp"

using namespace plcrt::phys;

TEST(Iso6358, ChokedFlowIsTheClosedForm) {
  // C = 1e-8 m^3/(s Pa) (1 dm^3/(s bar)), p1 = 6 bar abs, T = T0: mdot = C p1 rho0.
  EXPECT_DOUBLE_EQ(iso6358_mass_flow(1e-8, 0.3, 0.999, 6e5, 1e5, 293.15), 1e-8 * 6e5 * 1.185);
  // Temperature: sqrt(T0/T1).
  EXPECT_NEAR(iso6358_mass_flow(1e-8, 0.3, 0.999, 6e5, 1e5, 353.15), 1e-8 * 6e5 * 1.185 * std::sqrt(293.15 / 353.15), 1e-15);
}

TEST(Iso6358, SubsonicIsTheEllipse) {
  // r = 0.6, b = 0.3: ((0.6-0.3)/0.7)^2 = 0.18367..., sqrt(1 - that) = 0.903508...
  const double m = iso6358_mass_flow(1e-8, 0.3, 0.999, 5e5, 3e5, 293.15);
  EXPECT_NEAR(m, 1e-8 * 5e5 * 1.185 * 0.9035079029052513, 1e-14);
}

TEST(Iso6358, ContinuousAtBothBoundariesAndZeroAtEqualPressure) {
  const double C = 5e-9, b = 0.21, bl = 0.999, p1 = 7e5, T = 293.15;
  auto f = [&](double r) { return iso6358_mass_flow(C, b, bl, p1, r * p1, T); };
  EXPECT_NEAR(f(b - 1e-12), f(b + 1e-12), 1e-12);
  EXPECT_NEAR(f(bl - 1e-12), f(bl + 1e-12), 1e-12);
  EXPECT_EQ(f(1.0), 0.0);
  // Monotone non-increasing in the downstream pressure.
  double prev = f(0.0);
  for (int i = 1; i <= 2000; ++i) {
    const double cur = f(i / 2000.0);
    EXPECT_LE(cur, prev + 1e-18);
    prev = cur;
  }
  // Laminar region is linear in (1 - r): half way between beta_lam and 1 gives half the flow.
  EXPECT_NEAR(f(0.5 * (bl + 1.0)), 0.5 * f(bl), 1e-15);
}

TEST(Iso6358, SignedOrificeIsAntisymmetric) {
  Iso6358 o{4e-9, 0.25, 0.999};
  EXPECT_DOUBLE_EQ(orifice_flow(o, 6e5, 2e5, 300.0), -orifice_flow(o, 2e5, 6e5, 300.0));
}

TEST(Iso6358, ChokedMatchesTheNozzleFormulaOfRicherHurmuzlu) {
  // de Saint-Venant choked flow: mdot = A C1 p / sqrt(T), C1 = sqrt(k/R (2/(k+1))^((k+1)/(k-1)))
  // (Richer & Hurmuzlu 2000 via [S5]). The ISO conductance of an ideal orifice of area A is
  // C = A C1 / (rho0 sqrt(T0)); both must give the same choked flow.
  const double k = 1.4, R = 287.0;
  const double C1 = std::sqrt(k / R * std::pow(2.0 / (k + 1.0), (k + 1.0) / (k - 1.0)));
  EXPECT_NEAR(C1, 0.0404, 5e-5);  // the constant quoted in [S5]
  const double A = 3.1e-6, p = 7e5, T = 300.0;
  const double C = A * C1 / (1.185 * std::sqrt(293.15));
  EXPECT_NEAR(iso6358_mass_flow(C, 0.528, 0.999, p, 1e5, T), A * C1 * p / std::sqrt(T), 1e-12);
  // The C of devices-facts §2 (Δ 6.2e-9 for 3.1 mm^2).
  EXPECT_NEAR(C, 6.2e-9, 0.1e-9);
  // Subsonic, b = P_cr: ISO's ellipse approximates the nozzle function within a few percent.
  const double C2 = std::sqrt(2.0 * k / (R * (k - 1.0)));
  for (double r : {0.6, 0.7, 0.8, 0.9}) {
    const double nozzle = A * C2 * p / std::sqrt(T) * std::pow(r, 1.0 / k) * std::sqrt(1.0 - std::pow(r, (k - 1.0) / k));
    const double iso = iso6358_mass_flow(C, 0.528, 0.999, p, r * p, T);
    EXPECT_NEAR(iso / nozzle, 1.0, 0.05) << "r = " << r;
  }
}

TEST(Iso6358, SeriesConductance) {
  EXPECT_NEAR(series_conductance(2e-9, 2e-9), 2e-9 / std::sqrt(2.0), 1e-24);
  EXPECT_EQ(series_conductance(0.0, 2e-9), 0.0);
}

TEST(Iso6358, TheMpyeNominalFlowsAreTheirConductances) {
  // Festo's standard nominal flow: p1 = 6 bar gauge, p2 = p1 - 1 bar, at 20 degC, in l/min ANR
  // (the volume of the mass flow at rho0). MPYE-5-1/8-HF 700 l/min, -LF 350 l/min (catalogue),
  // and what the emulators' default 6.2e-9 (the [S6] area fit) passes.
  const double p1 = 6e5 + kAtmosphere, p2 = p1 - 1e5, T = kRefTemperature;
  auto lpm = [&](double C) { return iso6358_mass_flow(C, 0.3, 0.999, p1, p2, T) / kRefDensity * 60000.0; };
  EXPECT_NEAR(lpm(2.75e-8), 700.0, 1.0);
  EXPECT_NEAR(lpm(1.375e-8), 350.0, 0.5);
  EXPECT_NEAR(lpm(6.2e-9), 158.0, 0.5);
}

TEST(Chamber, EnergyEquationTerms) {
  const Polytropic n;  // 1.4 / 1.0 / 1.2
  // Filling a rigid chamber: dp/dt = k R T mdot / V.
  EXPECT_DOUBLE_EQ(chamber_pressure_rate(3e5, 1e-4, 0.0, 1e-3, 0.0, 293.15, n), 1.4 * 287.0 * 293.15 * 1e-3 / 1e-4);
  // Emptying: alpha_out = 1.
  EXPECT_DOUBLE_EQ(chamber_pressure_rate(3e5, 1e-4, 0.0, -1e-3, 293.15, n), -287.0 * 293.15 * 1e-3 / 1e-4);
  // Closed, compressed: -alpha p dV / V.
  EXPECT_DOUBLE_EQ(chamber_pressure_rate(3e5, 1e-4, -1e-5, 0.0, 293.15, n), 1.2 * 3e5 * 1e-5 / 1e-4);
}

namespace {
CylinderParams bare() {
  CylinderParams c;
  c.friction = StribeckFriction{};
  c.cushion_C = 0.0;
  return c;
}
}  // namespace

TEST(Chamber, ClosedChambersArePolytropic) {
  // Valve closed, no friction: p V^alpha stays constant in each chamber (integrated exactly?
  // no: to RK4 accuracy), while the slider oscillates on the two air springs.
  CylinderParams c = bare();
  CylinderInputs in;
  in.ports = ValvePorts{};  // all C = 0
  CylinderState s{0.25, 0.8, 4e5, 4e5};
  const double ka = s.pa * std::pow(chamber_volume_a(c, s.x), 1.2), kb = s.pb * std::pow(chamber_volume_b(c, s.x), 1.2);
  double xmin = s.x, xmax = s.x;
  for (int i = 0; i < 20000; ++i) {
    s = cylinder_step(c, in, s, 1e-5);
    xmin = std::min(xmin, s.x);
    xmax = std::max(xmax, s.x);
    ASSERT_NEAR(s.pa * std::pow(chamber_volume_a(c, s.x), 1.2) / ka, 1.0, 1e-8);
    ASSERT_NEAR(s.pb * std::pow(chamber_volume_b(c, s.x), 1.2) / kb, 1.0, 1e-8);
  }
  EXPECT_GT(xmax - xmin, 0.01);  // it did move
}

TEST(Chamber, IsothermalMassBalance) {
  // alpha = 1 everywhere: the gas mass p V / (R T) of each chamber changes exactly by the
  // integral of its net flow (trapezoidal quadrature of the flows at the step ends).
  CylinderParams c = bare();
  c.poly = Polytropic{1.0, 1.0, 1.0};
  c.friction.viscous_fwd = c.friction.viscous_bwd = 50.0;
  CylinderInputs in;
  in.ports.pa = {6e-9, 0.21, 0.999};
  in.ports.br = {6e-9, 0.21, 0.999};
  in.ports.pb = {2e-10, 0.21, 0.999};
  in.ports.ar = {1e-10, 0.21, 0.999};
  const double T = in.temperature;
  CylinderState s{0.1, 0.0, 3e5, 3e5};
  const double ma0 = chamber_mass(s.pa, chamber_volume_a(c, s.x), T), mb0 = chamber_mass(s.pb, chamber_volume_b(c, s.x), T);
  double ia = 0, ib = 0;
  const double h = 2e-6;
  CylinderRates r0 = cylinder_rates(c, in, s);
  for (int i = 0; i < 50000; ++i) {  // 0.1 s
    s = cylinder_step(c, in, s, h);
    const CylinderRates r1 = cylinder_rates(c, in, s);
    ia += 0.5 * h * (r0.mdot_a + r1.mdot_a);
    ib += 0.5 * h * (r0.mdot_b + r1.mdot_b);
    r0 = r1;
  }
  const double ma1 = chamber_mass(s.pa, chamber_volume_a(c, s.x), T), mb1 = chamber_mass(s.pb, chamber_volume_b(c, s.x), T);
  EXPECT_GT(std::abs(ma1 - ma0), 1e-5);  // flow did happen
  EXPECT_NEAR((ma1 - ma0) / ia, 1.0, 1e-4);
  EXPECT_NEAR((mb1 - mb0) / ib, 1.0, 1e-4);
}

// tanh_saturating is std::tanh bit for bit: +-1 from |x| = 22 on, libm's value below.
TEST(TanhSaturating, IsStdTanhBitForBit) {
  const auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (double x = -40.0; x <= 40.0; x += 1.0 / 1024.0) {
    ASSERT_TRUE(same_bits(tanh_saturating(x), std::tanh(x))) << x;
    const double y = std::nextafter(x, 0.0);
    ASSERT_TRUE(same_bits(tanh_saturating(y), std::tanh(y))) << y;
  }
  for (double x : {0.0, -0.0, 1e-300, -1e-300, 19.0, 21.999999999999996, 22.0, -22.0, 1e300, -1e300,
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()})
    EXPECT_TRUE(same_bits(tanh_saturating(x), std::tanh(x))) << x;
  EXPECT_TRUE(std::isnan(tanh_saturating(std::numeric_limits<double>::quiet_NaN())));
}
