#pragma once
// Pneumatic building blocks, pure math (no runtime types), SI units throughout:
// pressures [Pa] absolute, temperatures [K], volumes [m^3], mass flows [kg/s],
// sonic conductance C [m^3/(s*Pa)] (ISO 6358; 1 dm^3/(s*bar) = 1e-8 m^3/(s*Pa)).
//
// Sources (keys of /work/shared/reference/devices-facts.md, copied into docs/devices.md):
// - ISO 6358 flow characteristic (C, b) with choked and subsonic regions [S8], [S9] (§6b).
// - Laminar regularisation for p2/p1 -> 1, linear in (1 - p2/p1) above beta_lam [S8] (§6b):
//   without it d(mdot)/d(p2) is unbounded at p2 = p1 and any explicit integrator rings.
// - Chamber energy equation of E. Richer, Y. Hurmuzlu, "A High Performance Pneumatic Force
//   Actuator System: Part I - Nonlinear Mathematical Model", ASME J. Dyn. Sys. Meas. Control
//   122(3):416-425, 2000 [S11], in the form of [S5] (§6a):
//     dp/dt = (R T / V) (alpha_in mdot_in - alpha_out mdot_out) - alpha (p / V) dV/dt
//   with alpha_in = 1.4 (charging), alpha_out = 1.0 (discharging), alpha = 1.2 (piston motion).
//   Like Richer & Hurmuzlu we take the chamber temperature equal to the supply temperature T.
#include <algorithm>
#include <cmath>

namespace plcrt::phys {

// Air as an ideal gas [S5]: R = 287 J/(kg K), k = cp/cv = 1.4.
inline constexpr double kGasConstantAir = 287.0;
inline constexpr double kHeatRatioAir = 1.4;
// ISO 8778 standard reference atmosphere (ANR) used by ISO 6358: T0 = 293.15 K, p0 = 100 kPa,
// rho0 = 1.185 kg/m^3 (devices-facts §2, C conversion row).
inline constexpr double kRefTemperature = 293.15;
inline constexpr double kRefDensity = 1.185;
// Standard atmosphere, the exhaust pressure [Pa].
inline constexpr double kAtmosphere = 101325.0;

// One ISO 6358 restriction: sonic conductance C [m^3/(s Pa)], critical pressure ratio b [1],
// and the pressure ratio above which the laminar (linear) regularisation takes over.
struct Iso6358 {
  double C = 0.0;
  double b = 0.3;
  double beta_lam = 0.999;  // [S8]: 0.995 ... 0.999
};

// Mass flow [kg/s] from the upstream pressure p_up to p_down through (C, b) at upstream
// temperature T_up; zero when p_down >= p_up (use orifice_flow() for the signed form).
//   choked   (p_down/p_up <= b):  mdot = C p_up rho0 sqrt(T0/T_up)                 [S8], [S9]
//   subsonic (b < r <= beta_lam): mdot = C p_up rho0 sqrt(T0/T_up) sqrt(1 - ((r-b)/(1-b))^2)
//   laminar  (beta_lam < r <= 1): the subsonic value at beta_lam, scaled by (1-r)/(1-beta_lam) [S8]
// The temperature enters only through sqrt(T0/T_up): iso6358_mass_flow_at() takes that factor
// precomputed (a plant at one fixed gas temperature evaluates a dozen flows per RK stage), with
// the same result bit for bit.
inline double iso6358_mass_flow_at(double C, double b, double beta_lam, double p_up, double p_down, double sqrt_t0_t) {
  if (!(C > 0.0) || !(p_up > p_down) || !(p_up > 0.0)) return 0.0;
  const double choked = C * p_up * kRefDensity * sqrt_t0_t;
  const double r = std::max(p_down, 0.0) / p_up;
  if (r <= b) return choked;
  const auto subsonic = [&](double ratio) {
    const double s = (ratio - b) / (1.0 - b);
    return std::sqrt(std::max(0.0, 1.0 - s * s));
  };
  if (r <= beta_lam) return choked * subsonic(r);
  return choked * subsonic(beta_lam) * (1.0 - r) / (1.0 - beta_lam);
}

inline double iso6358_mass_flow(double C, double b, double beta_lam, double p_up, double p_down, double T_up) {
  return iso6358_mass_flow_at(C, b, beta_lam, p_up, p_down, std::sqrt(kRefTemperature / T_up));
}

inline double iso6358_mass_flow(const Iso6358& o, double p_up, double p_down, double T_up) {
  return iso6358_mass_flow(o.C, o.b, o.beta_lam, p_up, p_down, T_up);
}

// Signed mass flow [kg/s] from side 1 to side 2 (negative: from 2 to 1). Both sides are at the
// same temperature T here (see the note on Richer & Hurmuzlu above).
inline double orifice_flow(const Iso6358& o, double p1, double p2, double T) {
  return p1 >= p2 ? iso6358_mass_flow(o, p1, p2, T) : -iso6358_mass_flow(o, p2, p1, T);
}
// Same, with sqrt(T0/T) given (see iso6358_mass_flow_at).
inline double orifice_flow_at(const Iso6358& o, double p1, double p2, double sqrt_t0_t) {
  return p1 >= p2 ? iso6358_mass_flow_at(o.C, o.b, o.beta_lam, p1, p2, sqrt_t0_t)
                  : -iso6358_mass_flow_at(o.C, o.b, o.beta_lam, p2, p1, sqrt_t0_t);
}

// Two restrictions in series (a cushion throttle behind a valve port): the ISO 6358 series rule
// for conductances, C = (C1^-2 + C2^-2)^-1/2 (exact for b = 0; the usual approximation otherwise).
inline double series_conductance(double C1, double C2) {
  if (!(C1 > 0.0) || !(C2 > 0.0)) return 0.0;
  return 1.0 / std::sqrt(1.0 / (C1 * C1) + 1.0 / (C2 * C2));
}

// Polytropic exponents of the chamber energy equation (Richer & Hurmuzlu 2000 via [S5]).
// alpha_in = alpha_out = alpha = 1 is the isothermal chamber (exact mass balance in p V / (R T)),
// all = 1.4 the adiabatic one.
struct Polytropic {
  double alpha_in = 1.4;   // charging
  double alpha_out = 1.0;  // discharging
  double alpha = 1.2;      // compression / expansion by the piston
};

// dp/dt [Pa/s] of one chamber of volume V [m^3] changing at dVdt [m^3/s], with mass flows in and
// out [kg/s] (both >= 0), at gas temperature T [K]. Richer & Hurmuzlu 2000, energy equation [S5].
inline double chamber_pressure_rate(double p, double V, double dVdt, double mdot_in, double mdot_out, double T,
                                    const Polytropic& n) {
  return kGasConstantAir * T / V * (n.alpha_in * mdot_in - n.alpha_out * mdot_out) - n.alpha * p / V * dVdt;
}

// Same, with the net signed flow into the chamber (positive = charging).
inline double chamber_pressure_rate(double p, double V, double dVdt, double mdot_net, double T, const Polytropic& n) {
  return mdot_net >= 0.0 ? chamber_pressure_rate(p, V, dVdt, mdot_net, 0.0, T, n)
                         : chamber_pressure_rate(p, V, dVdt, 0.0, -mdot_net, T, n);
}

// ---------------------------------------------------------------------------------------------
// The chamber as an open thermodynamic system with its gas temperature as a state: mass- and
// energy-conserving, unlike the fixed-exponent form above (whose alpha_in = 1.4, alpha_out = 1.0
// with T held at the supply temperature make the gas content p V / (R T) grow 1.4 times the
// inflow). Ideal gas with constant c_v, inflow at its upstream temperature, outflow at the
// chamber's, heat exchanged with the wall. The energy balance
//   d(m c_v T)/dt = c_p sum(mdot_in,i T_in,i) - c_p mdot_out T - p dV/dt + Qdot
// with m = p V / (R T) and c_p - c_v = R, c_p / c_v = k, gives (Richer & Hurmuzlu 2000, the
// energy equation before their polytropic simplification; derived again here):
//   dp/dt = (k R / V) (sum mdot_in,i T_in,i - mdot_out T) - k p dV/dt / V + (k - 1) Qdot / V
//   dT/dt = (R T / (p V)) (k sum mdot_in,i T_in,i - T mdot_in - (k - 1) T mdot_out)
//           - (k - 1) T dV/dt / V + (k - 1) T Qdot / (p V)
// so that d/dt (p V / (R T)) = mdot_in - mdot_out exactly. Qdot = h A_w (T_wall - T).
// The flows use ISO 6358 at their upstream temperature (sqrt(T0 / T_up)).

// What flows through a chamber's ports at one instant.
struct ChamberFlows {
  double in = 0.0;     // mass flow entering [kg/s]
  double in_T = 0.0;   // sum of mdot_in,i T_in,i [kg K/s] (the enthalpy inflow / c_p)
  double out = 0.0;    // mass flow leaving [kg/s], at the chamber's temperature
  double net() const { return in - out; }
};

// One port of the chamber at (p, T) to a reservoir at (p_far, T_far) through restriction o.
inline void add_port_flow(ChamberFlows& f, const Iso6358& o, double p_far, double T_far, double p, double T) {
  if (p_far > p) {
    const double m = iso6358_mass_flow(o, p_far, p, T_far);
    f.in += m;
    f.in_T += m * T_far;
  } else {
    f.out += iso6358_mass_flow(o, p, p_far, T);
  }
}
// Same, with sqrt(T0 / T_far) and sqrt(T0 / T) given (see iso6358_mass_flow_at), the same flows.
inline void add_port_flow_at(ChamberFlows& f, const Iso6358& o, double p_far, double T_far, double sqrt_t0_far, double p,
                             double sqrt_t0_t) {
  if (p_far > p) {
    const double m = iso6358_mass_flow_at(o.C, o.b, o.beta_lam, p_far, p, sqrt_t0_far);
    f.in += m;
    f.in_T += m * T_far;
  } else {
    f.out += iso6358_mass_flow_at(o.C, o.b, o.beta_lam, p, p_far, sqrt_t0_t);
  }
}

// Heat exchange of the chamber gas with its wall: a convection coefficient h over the wall area
// of a cylinder chamber of bore area A holding volume V (two end faces and the barrel of length
// V / A; the dead volume is counted as barrel). ChamberWall holds that area's constant parts for
// one bore, for a plant that evaluates it in every derivative (its square root depends on the
// bore alone); ChamberHeat::wall_area() is the same computation.
struct ChamberWall {
  double two_area = 0.0, pi_d = 0.0, area = 1.0;
  explicit ChamberWall(double bore_area)
      : two_area(2.0 * bore_area), pi_d(3.141592653589793 * std::sqrt(4.0 * bore_area / 3.141592653589793)), area(bore_area) {}
  ChamberWall() = default;
  double at(double V) const { return two_area + pi_d * V / area; }
};

struct ChamberHeat {
  double h = 30.0;  // [W/(m^2 K)] assumed, see docs/plants.md ("Chambers")
  double wall_area(double V, double bore_area) const { return ChamberWall(bore_area).at(V); }
};

struct ChamberRates {
  double dp = 0.0, dT = 0.0;
};

// The two rates above for a chamber at (p, T) of volume V changing at dVdt, with heat Qdot [W]
// flowing into the gas.
inline ChamberRates chamber_energy_rates(double p, double T, double V, double dVdt, const ChamberFlows& f, double Qdot) {
  constexpr double k = kHeatRatioAir, R = kGasConstantAir;
  ChamberRates r;
  r.dp = k * R / V * (f.in_T - f.out * T) - k * p * dVdt / V + (k - 1.0) * Qdot / V;
  r.dT = R * T / (p * V) * (k * f.in_T - T * f.in - (k - 1.0) * T * f.out) - (k - 1.0) * T * dVdt / V +
         (k - 1.0) * T * Qdot / (p * V);
  return r;
}

// exp(-x2) for x2 >= 0, the Stribeck curve's decay exp(-(v/v_s)^2): the same value as std::exp,
// but without entering libm's underflow path where the result is exactly 0 (x2 > 745.14, i.e.
// beyond ~27 Stribeck speeds, where every moving slider is). That path was 5 % of the PH-LDR
// plant's time.
inline double stribeck_decay(double x2) { return x2 > 745.2 ? 0.0 : std::exp(-x2); }

// tanh(x), the regularised sign of a friction law (tanh(v / 1 mm/s)): the same value as
// std::tanh, returning its exact +-1 for |x| >= 22 without calling libm. There 1 - tanh(x) <
// 2 e^-44 = 1.6e-19 is far below half an ulp of 1 (5.6e-17), so the double nearest tanh(x) is
// +-1 (glibc branches at the same 22 and returns +-1 too). Half of the muscle platform's tanh
// calls along its valve-driven seeds are beyond it (muscles moving faster than 22 mm/s).
inline double tanh_saturating(double x) { return std::abs(x) >= 22.0 ? std::copysign(1.0, x) : std::tanh(x); }

// Ideal-gas mass [kg] in a chamber (for mass-balance checks).
inline double chamber_mass(double p, double V, double T) { return p * V / (kGasConstantAir * T); }

}  // namespace plcrt::phys
