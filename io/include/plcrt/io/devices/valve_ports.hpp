#pragma once
// Maps a normalised spool position to the four ISO 6358 paths of a 5/3 closed-centre valve:
// s > 0 opens P->A and B->R (slider moves +x), s < 0 opens P->B and A->R. Within the overlap
// |s| <= overlap the lands still cover the ports (dead zone). Around the centre every path
// leaks (the MPYE fit of [S6] has a centre area of 0.118 mm^2 against 3.1 mm^2 open); the leak
// of a covered land falls linearly to zero over `leak_band` of spool travel, because the land
// covers its port the more the farther the spool moves (assumed shape; without it a fully
// open valve would keep filling the exhausting chamber through its covered supply land).
// The opening is linear in the uncovered spool travel; [S6]'s logistic area fit is steeper near
// the centre (see docs/devices.md: flow characteristic).
#include <algorithm>
#include <cmath>

#include "plcrt/io/physics/cylinder.hpp"

namespace plcrt::dev {

struct ValveFlow {
  double C_max = 6.2e-9;      // fully open path [m^3/(s Pa)]
  double b = 0.21;            // critical pressure ratio [1]
  double overlap = 0.02;      // spool overlap as a fraction of the travel [1]
  double leak_supply = 0.038; // leakage of the P->A / P->B lands, fraction of C_max [1]
  double leak_exhaust = 0.020;// leakage of the A->R / B->R lands, fraction of C_max [1]
  double leak_band = 0.1;     // spool travel over which a covered land's leak vanishes [1]
  double beta_lam = 0.999;
};

// Opening of the uncovered spool travel, in [0, 1].
inline double valve_opening(const ValveFlow& f, double s) {
  const double a = std::abs(s);
  if (a <= f.overlap) return 0.0;
  return std::min(1.0, (a - f.overlap) / (1.0 - f.overlap));
}

inline phys::ValvePorts valve_ports(const ValveFlow& f, double s) {
  const double o = valve_opening(f, s);
  const double cover = std::max(0.0, 1.0 - std::abs(s) / f.leak_band);
  const double ls = f.leak_supply * f.C_max * cover, le = f.leak_exhaust * f.C_max * cover;
  const double open_s = std::max(ls, o * f.C_max), open_e = std::max(le, o * f.C_max);
  phys::ValvePorts p;
  p.pa = {s > 0.0 ? open_s : ls, f.b, f.beta_lam};
  p.br = {s > 0.0 ? open_e : le, f.b, f.beta_lam};
  p.pb = {s < 0.0 ? open_s : ls, f.b, f.beta_lam};
  p.ar = {s < 0.0 ? open_e : le, f.b, f.beta_lam};
  return p;
}

// Pressure [Pa] at which a closed, centred valve's supply-land leakage balances its exhaust-land
// leakage in a rigid chamber (where the chambers of the rig sit at rest): dp/dt = 0 of the
// fixed-exponent chamber equation, alpha_in mdot_in = alpha_out mdot_out (alpha 1: the mass
// balance, which is where the energy model rests too, the gas at the wall's temperature), by
// bisection. Start-up only.
inline double centre_equilibrium_pressure(const ValveFlow& f, const phys::Polytropic& n, double p_supply, double p_exhaust, double T) {
  const phys::ValvePorts ports = valve_ports(f, 0.0);
  double lo = p_exhaust, hi = p_supply;
  for (int i = 0; i < 200; ++i) {
    const double p = 0.5 * (lo + hi);
    const double net = n.alpha_in * phys::iso6358_mass_flow(ports.pa, p_supply, p, T) -
                       n.alpha_out * phys::iso6358_mass_flow(ports.ar, p, p_exhaust, T);
    (net > 0.0 ? lo : hi) = p;
  }
  return 0.5 * (lo + hi);
}

}  // namespace plcrt::dev
