// The energy chamber model of physics/pneumatics.hpp (gas temperature as a state) against
// results derived by hand from the first law, independent of the rate equations:
// - adiabatic filling of a rigid tank: p - p0 = k R T_s (m - m0) / V (energy balance of the
//   tank: d(p V / (k - 1)) = c_p T_s dm), so m and T follow from p alone;
// - adiabatic venting: the gas left behind expands isentropically, p / p0 = (T / T0)^(k/(k-1));
// - a closed chamber compressed by the piston: p V^k and T V^(k-1) constant;
// - a closed rigid chamber exchanging heat: T - T_w decays with tau = m c_v / (h A_w);
// - and along every one of them the gas content p V / (R T) equals the initial content plus the
//   integrated flows, to 1e-9 (the mass balance the fixed-exponent form breaks by 40 %).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "plcrt/io/physics/pneumatics.hpp"

using namespace plcrt::phys;

namespace {

constexpr double k = 1.4, R = 287.0;

struct Gas {
  double p, T, m_flowed;  // m_flowed: integrated net mass flow [kg]
};

// RK4 of (p, T, integral of the net flow) for a chamber of volume V(t) (its rate dV(t)) with
// flows f(p, T).
template <class Flows, class Volume, class Rate>
Gas integrate(Gas g, double t_end, int steps, Flows flows, Volume volume, Rate rate, double h_conv, double T_wall, double bore_area) {
  const double dt = t_end / steps;
  ChamberHeat heat;
  heat.h = h_conv;
  auto rates = [&](double t, const Gas& s, double& dp, double& dT, double& dm) {
    const double V = volume(t), dV = rate(t);
    const ChamberFlows f = flows(s.p, s.T);
    const double Q = heat.h * heat.wall_area(V, bore_area) * (T_wall - s.T);
    const ChamberRates r = chamber_energy_rates(s.p, s.T, V, dV, f, Q);
    dp = r.dp;
    dT = r.dT;
    dm = f.net();
  };
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    double p1, T1, m1, p2, T2, m2, p3, T3, m3, p4, T4, m4;
    rates(t, g, p1, T1, m1);
    rates(t + dt / 2, {g.p + dt / 2 * p1, g.T + dt / 2 * T1, 0}, p2, T2, m2);
    rates(t + dt / 2, {g.p + dt / 2 * p2, g.T + dt / 2 * T2, 0}, p3, T3, m3);
    rates(t + dt, {g.p + dt * p3, g.T + dt * T3, 0}, p4, T4, m4);
    g.p += dt / 6 * (p1 + 2 * p2 + 2 * p3 + p4);
    g.T += dt / 6 * (T1 + 2 * T2 + 2 * T3 + T4);
    g.m_flowed += dt / 6 * (m1 + 2 * m2 + 2 * m3 + m4);
  }
  return g;
}

constexpr double kArea = 4.909e-4;  // DGC-25 bore [m^2]

}  // namespace

TEST(ChamberEnergy, AdiabaticFillingFollowsTheFirstLawByHand) {
  const double V = 1e-4, Ts = 293.15, ps = 7e5, p0 = 1.2e5, T0 = 293.15;
  const Iso6358 valve{2e-9, 0.3, 0.999};
  auto flows = [&](double p, double T) {
    ChamberFlows f;
    add_port_flow(f, valve, ps, Ts, p, T);
    return f;
  };
  const double m0 = p0 * V / (R * T0);
  for (double t : {0.005, 0.02, 0.05, 0.2}) {
    const Gas g = integrate({p0, T0, 0.0}, t, 4000, flows, [&](double) { return V; }, [](double) { return 0.0; }, 0.0, Ts, kArea);
    const double m_hand = m0 + (g.p - p0) * V / (k * R * Ts);
    EXPECT_NEAR(g.p * V / (R * g.T), m_hand, 1e-9 * m_hand) << t;
    EXPECT_NEAR(m0 + g.m_flowed, m_hand, 1e-9 * m_hand) << t;
    EXPECT_GT(g.T, T0 + 1.0) << t;  // filling heats the gas
  }
  // Filled to the supply, the tank holds T_f = p_s V / (R m_f): k T_s over the hand ratio.
  const Gas full = integrate({p0, T0, 0.0}, 2.0, 20000, flows, [&](double) { return V; }, [](double) { return 0.0; }, 0.0, Ts, kArea);
  EXPECT_NEAR(full.p, ps, 1.0);
  const double m_f = m0 + (ps - p0) * V / (k * R * Ts);
  EXPECT_NEAR(full.T, ps * V / (R * m_f), 1e-6 * full.T);
  EXPECT_GT(full.T, 360.0);  // about 1.3 T_s from 1.2 bar: far from the isothermal 293 K
}

TEST(ChamberEnergy, AdiabaticVentingIsIsentropicForTheGasLeft) {
  const double V = 1e-4, Ta = 293.15, pa = 1.01325e5, p0 = 7e5, T0 = 293.15;
  const Iso6358 valve{2e-9, 0.3, 0.999};
  auto flows = [&](double p, double T) {
    ChamberFlows f;
    add_port_flow(f, valve, pa, Ta, p, T);
    return f;
  };
  for (double t : {0.01, 0.05, 0.1}) {
    const Gas g = integrate({p0, T0, 0.0}, t, 4000, flows, [&](double) { return V; }, [](double) { return 0.0; }, 0.0, Ta, kArea);
    ASSERT_GT(g.p, 1.5e5) << t;  // still venting (no inflow yet)
    EXPECT_NEAR(g.p / p0, std::pow(g.T / T0, k / (k - 1.0)), 1e-9) << t;
    EXPECT_NEAR(g.p * V / (R * g.T), p0 * V / (R * T0) + g.m_flowed, 1e-9 * p0 * V / (R * T0)) << t;
  }
}

TEST(ChamberEnergy, ClosedChamberCompressionIsIsentropic) {
  const double V0 = 2e-4, p0 = 3e5, T0 = 300.0;
  auto volume = [&](double t) { return V0 * (1.0 - 0.6 * t); };
  auto none = [](double, double) { return ChamberFlows{}; };
  const Gas g = integrate({p0, T0, 0.0}, 1.0, 20000, none, volume, [&](double) { return -0.6 * V0; }, 0.0, T0, kArea);
  const double V1 = volume(1.0);
  EXPECT_NEAR(g.p * std::pow(V1, k), p0 * std::pow(V0, k), 1e-8 * p0 * std::pow(V0, k));
  EXPECT_NEAR(g.T * std::pow(V1, k - 1.0), T0 * std::pow(V0, k - 1.0), 1e-8 * T0);
  EXPECT_NEAR(g.p * V1 / (R * g.T), p0 * V0 / (R * T0), 1e-9 * p0 * V0 / (R * T0));  // no mass appears
}

TEST(ChamberEnergy, HeatTransferRelaxesTheGasToTheWallWithItsTimeConstant) {
  const double V = 1.2e-4, p0 = 6e5, T0 = 340.0, Tw = 297.15, h = 30.0;
  auto none = [](double, double) { return ChamberFlows{}; };
  // Closed and rigid: m c_v dT/dt = h A_w (T_w - T), with m = p0 V / (R T0) and c_v = R / (k - 1).
  ChamberHeat heat;
  heat.h = h;
  const double m = p0 * V / (R * T0), cv = R / (k - 1.0);
  const double tau = m * cv / (h * heat.wall_area(V, kArea));
  EXPECT_GT(tau, 0.3);  // seconds, as chambers of this size are reported to have
  EXPECT_LT(tau, 5.0);
  for (double t : {0.5 * tau, tau, 3.0 * tau}) {
    const Gas g = integrate({p0, T0, 0.0}, t, 20000, none, [&](double) { return V; }, [](double) { return 0.0; }, h, Tw, kArea);
    EXPECT_NEAR(g.T, Tw + (T0 - Tw) * std::exp(-t / tau), 1e-6 * Tw) << t;
    EXPECT_NEAR(g.p / g.T, p0 / T0, 1e-9 * p0 / T0) << t;  // rigid and closed: p / T constant
  }
  // The wall area: two end faces and the barrel of length V / A.
  const double d = std::sqrt(4.0 * kArea / 3.141592653589793);
  EXPECT_NEAR(heat.wall_area(V, kArea), 2.0 * kArea + 3.141592653589793 * d * V / kArea, 1e-15);
}

TEST(ChamberEnergy, MassBalanceWithEverythingAtOnce) {
  // Moving piston, supply and exhaust ports both open, heat transfer: the content p V / (R T)
  // is the initial content plus the integrated flows.
  const double ps = 7e5, pa = 1.01325e5, T = 297.15;
  const Iso6358 in{1.5e-9, 0.3, 0.999}, out{1.0e-9, 0.3, 0.999};
  auto flows = [&](double p, double Tc) {
    ChamberFlows f;
    add_port_flow(f, in, ps, T, p, Tc);
    add_port_flow(f, out, pa, T, p, Tc);
    return f;
  };
  auto volume = [](double t) { return 6e-5 + 4e-5 * std::sin(8.0 * t); };
  auto rate = [](double t) { return 3.2e-4 * std::cos(8.0 * t); };
  const double p0 = 2e5, T0 = 297.15;
  const Gas g = integrate({p0, T0, 0.0}, 1.5, 30000, flows, volume, rate, 30.0, T, kArea);
  const double m0 = p0 * volume(0.0) / (R * T0);
  const double m = g.p * volume(1.5) / (R * g.T);
  EXPECT_GT(std::abs(g.m_flowed), 0.1 * m0);
  EXPECT_NEAR(m, m0 + g.m_flowed, 1e-9 * m);
}
