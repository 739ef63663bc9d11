#pragma once
// Rod-less double-acting pneumatic cylinder, pure math, SI units:
// position x [m] in [0, stroke] measured from the chamber-A end cap, velocity v [m/s],
// chamber pressures p_a, p_b [Pa] absolute. Chamber A drives +x, chamber B drives -x.
//
// Model (Richer & Hurmuzlu 2000, ASME JDSMC 122(3):416 [S11], rod-less form of [S5] §6a):
//   V_a = V0_a + A x,   V_b = V0_b + A (L - x)                              (chamber volumes)
//   dp_i/dt: Richer & Hurmuzlu energy equation, see pneumatics.hpp          (polytropic)
//   m dv/dt = A (p_a - p_b) - F_f(v, F_app) + F_stop + F_ext                (rod-less: A_r = 0)
// mass flows through the valve's four ISO 6358 paths P->A, A->R, P->B, B->R (supply p_s,
// exhaust p_e) plus an optional piston-seal leak A<->B.
// Friction: Stribeck curve with static, Coulomb and viscous parts, each with its own forward
// (v > 0) and backward (v < 0) value because seed 000 (text before eq (31)) reports that "the
// degree of frictional resistance to forward and backward motion is different":
//   F_f(v) = sgn(v) (F_c + (F_s - F_c) exp(-(v/v_s)^2)) + b v,   v != 0
//   F_f(0) = clamp(F_app, -F_s-, F_s+)                               (stiction, Karnopp form)
// and every force scales by (1 + c_T (T - T_ref)) (seed 000: friction varies with the operating
// temperature; c_T is an assumption, see docs/devices.md).
// Cushioned end stops (Festo "PPV"): inside the cushion length the air leaving the chamber at
// that end also passes a cushion throttle of conductance C_cush in series; beyond the stroke a
// stiff spring-damper stands for the end cap.
#include <algorithm>
#include <cmath>

#include "plcrt/io/physics/pneumatics.hpp"

namespace plcrt::phys {

struct StribeckFriction {
  double static_fwd = 0, static_bwd = 0;    // breakaway force F_s [N], v > 0 / v < 0
  double coulomb_fwd = 0, coulomb_bwd = 0;  // F_c [N]
  double viscous_fwd = 0, viscous_bwd = 0;  // b [N s/m]
  double stribeck_velocity = 0.01;          // v_s [m/s]
  double temp_coeff = 0.0;                  // c_T [1/K]
  double temp_ref = 293.15;                 // T_ref [K]
};

struct CylinderParams {
  double area = 4.909e-4;        // piston area A [m^2] (both chambers, rod-less)
  double stroke = 0.5;           // L [m]
  double dead_volume_a = 1e-5;   // V0_a [m^3]
  double dead_volume_b = 1e-5;   // V0_b [m^3]
  double mass = 1.0;             // slider + payload [kg]
  StribeckFriction friction;
  double cushion_length = 0.017;  // [m]
  double cushion_C = 0.0;         // cushion throttle [m^3/(s Pa)]; 0 = no cushioning
  double stop_stiffness = 1e7;    // end-cap contact [N/m]
  double stop_damping = 2e3;      // [N s/m]
  Iso6358 leak_ab{0.0, 0.3, 0.999};  // piston seal leak A<->B
  Polytropic poly;
  // Chambers with the gas temperature as a state (chamber_energy_rates, pneumatics.hpp) instead
  // of the fixed exponents of `poly`: mass- and energy-conserving, heat exchanged with the wall
  // at the supply temperature.
  bool energy = false;
  ChamberHeat heat;
  double stick_velocity = 1e-5;   // |v| below which a slider under breakaway sticks [m/s]
};

// The four valve paths at one instant (set by a valve model, held over one substep).
struct ValvePorts {
  Iso6358 pa, ar, pb, br;  // P->A, A->R, P->B, B->R
};

struct CylinderInputs {
  double p_supply = 701325.0;   // [Pa] absolute (6 bar gauge)
  double p_exhaust = kAtmosphere;
  double temperature = 293.15;  // supply and chamber gas [K]
  double force_ext = 0.0;       // external force along +x [N]
  ValvePorts ports;
};

struct CylinderState {
  double x = 0.25, v = 0.0, pa = kAtmosphere, pb = kAtmosphere;
  double ta = 293.15, tb = 293.15;  // gas temperatures [K] (states only with CylinderParams::energy)
};

struct CylinderRates {
  double dx = 0, dv = 0, dpa = 0, dpb = 0, dta = 0, dtb = 0;
  double mdot_a = 0, mdot_b = 0;  // net mass flow into A and into B [kg/s]
  double f_applied = 0;           // every force but friction [N]
  double f_friction = 0;          // friction acting on the slider, opposing motion [N]
};

inline double chamber_volume_a(const CylinderParams& c, double x) {
  return std::max(c.dead_volume_a + c.area * x, 0.1 * c.dead_volume_a);
}
inline double chamber_volume_b(const CylinderParams& c, double x) {
  return std::max(c.dead_volume_b + c.area * (c.stroke - x), 0.1 * c.dead_volume_b);
}

// The sliding friction's magnitude at speed v in direction dir (> 0 forward, else backward),
// F_C + (F_S - F_C) exp(-(v/v_s)^2) + b |v|, before the temperature scaling: the form a plant
// with its own stick/slip switch (Karnopp) subtracts along the direction of motion.
inline double sliding_friction(const StribeckFriction& f, double v, double dir) {
  const bool fwd = dir > 0.0;
  const double fs = fwd ? f.static_fwd : f.static_bwd, fc = fwd ? f.coulomb_fwd : f.coulomb_bwd;
  const double b = fwd ? f.viscous_fwd : f.viscous_bwd;
  const double av = std::abs(v);
  const double e = av / f.stribeck_velocity;
  return fc + (fs - fc) * stribeck_decay(e * e) + b * av;
}

inline double friction_scale(const StribeckFriction& f, double T) {
  return std::max(0.0, 1.0 + f.temp_coeff * (T - f.temp_ref));
}

// Friction force [N] (sign: acting along +x is positive; it opposes motion). At v == 0 it holds
// the slider against every applied force up to the breakaway force of the direction pushed.
inline double friction_force(const StribeckFriction& f, double v, double f_applied, double T) {
  const double s = friction_scale(f, T);
  if (v == 0.0) {
    return -std::clamp(f_applied, -s * f.static_bwd, s * f.static_fwd);
  }
  const bool fwd = v > 0.0;
  const double fs = s * (fwd ? f.static_fwd : f.static_bwd);
  const double fc = s * (fwd ? f.coulomb_fwd : f.coulomb_bwd);
  const double b = s * (fwd ? f.viscous_fwd : f.viscous_bwd);
  const double r = v / f.stribeck_velocity;
  const double mag = fc + (fs - fc) * stribeck_decay(r * r);
  return -(fwd ? mag : -mag) - b * v;
}

// End-cap contact force [N]: a one-sided spring-damper that only pushes.
inline double stop_force(const CylinderParams& c, double x, double v) {
  if (x < 0.0) return std::max(0.0, -c.stop_stiffness * x - c.stop_damping * v);
  if (x > c.stroke) return std::min(0.0, -c.stop_stiffness * (x - c.stroke) - c.stop_damping * v);
  return 0.0;
}

// Signed flow [kg/s] out of a chamber at pressure p through path o to the far side at p_far;
// while in the cushion zone, air *leaving* the chamber also passes the cushion throttle.
inline double chamber_port_flow_in(const Iso6358& o, double p_far, double p, double T, bool cushioned, double C_cush) {
  if (p_far >= p) return iso6358_mass_flow(o, p_far, p, T);  // filling: the cushion's check valve bypasses
  Iso6358 eff = o;
  if (cushioned) eff.C = series_conductance(o.C, C_cush);
  return -iso6358_mass_flow(eff, p, p_far, T);
}

// Like chamber_port_flow_in, into the energy model's flows: filling at the far side's
// temperature, leaving (through the cushion throttle in the cushion zone) at the chamber's.
inline void add_chamber_port(ChamberFlows& f, const Iso6358& o, double p_far, double T_far, double p, double T, bool cushioned,
                             double C_cush) {
  if (p_far >= p) {
    add_port_flow(f, o, p_far, T_far, p, T);
    return;
  }
  Iso6358 eff = o;
  if (cushioned) eff.C = series_conductance(o.C, C_cush);
  add_port_flow(f, eff, p_far, T_far, p, T);
}

// The state derivative (continuous model).
inline CylinderRates cylinder_rates(const CylinderParams& c, const CylinderInputs& in, const CylinderState& s) {
  CylinderRates r;
  const double T = in.temperature;
  const double Va = chamber_volume_a(c, s.x), Vb = chamber_volume_b(c, s.x);
  const bool cush = c.cushion_C > 0.0;
  const bool cush_a = cush && s.x < c.cushion_length;
  const bool cush_b = cush && s.x > c.stroke - c.cushion_length;
  const double dVa = c.area * s.v, dVb = -c.area * s.v;
  if (c.energy) {
    // Supply, exhaust and the wall at the supply temperature; the seal leak A <-> B carries
    // the gas of the chamber it leaves.
    ChamberFlows fa, fb;
    add_chamber_port(fa, in.ports.pa, in.p_supply, T, s.pa, s.ta, cush_a, c.cushion_C);
    add_chamber_port(fa, in.ports.ar, in.p_exhaust, T, s.pa, s.ta, cush_a, c.cushion_C);
    add_chamber_port(fb, in.ports.pb, in.p_supply, T, s.pb, s.tb, cush_b, c.cushion_C);
    add_chamber_port(fb, in.ports.br, in.p_exhaust, T, s.pb, s.tb, cush_b, c.cushion_C);
    add_port_flow(fa, c.leak_ab, s.pb, s.tb, s.pa, s.ta);
    add_port_flow(fb, c.leak_ab, s.pa, s.ta, s.pb, s.tb);
    const ChamberRates ra = chamber_energy_rates(s.pa, s.ta, Va, dVa, fa, c.heat.h * c.heat.wall_area(Va, c.area) * (T - s.ta));
    const ChamberRates rb = chamber_energy_rates(s.pb, s.tb, Vb, dVb, fb, c.heat.h * c.heat.wall_area(Vb, c.area) * (T - s.tb));
    r.mdot_a = fa.net();
    r.mdot_b = fb.net();
    r.dpa = ra.dp;
    r.dpb = rb.dp;
    r.dta = ra.dT;
    r.dtb = rb.dT;
  } else {
    // Inflows and outflows stay apart: the energy equation weighs them with different exponents.
    double in_a = 0, out_a = 0, in_b = 0, out_b = 0;
    const auto acc = [](double f, double& in_, double& out_) { (f >= 0.0 ? in_ : out_) += std::abs(f); };
    acc(chamber_port_flow_in(in.ports.pa, in.p_supply, s.pa, T, cush_a, c.cushion_C), in_a, out_a);
    acc(chamber_port_flow_in(in.ports.ar, in.p_exhaust, s.pa, T, cush_a, c.cushion_C), in_a, out_a);
    acc(chamber_port_flow_in(in.ports.pb, in.p_supply, s.pb, T, cush_b, c.cushion_C), in_b, out_b);
    acc(chamber_port_flow_in(in.ports.br, in.p_exhaust, s.pb, T, cush_b, c.cushion_C), in_b, out_b);
    const double leak = orifice_flow(c.leak_ab, s.pa, s.pb, T);  // A -> B
    acc(-leak, in_a, out_a);
    acc(leak, in_b, out_b);
    r.mdot_a = in_a - out_a;
    r.mdot_b = in_b - out_b;
    r.dpa = chamber_pressure_rate(s.pa, Va, dVa, in_a, out_a, T, c.poly);
    r.dpb = chamber_pressure_rate(s.pb, Vb, dVb, in_b, out_b, T, c.poly);
  }
  r.f_applied = c.area * (s.pa - s.pb) + in.force_ext + stop_force(c, s.x, s.v);
  r.f_friction = friction_force(c.friction, s.v, r.f_applied, T);
  r.dx = s.v;
  r.dv = (r.f_applied + r.f_friction) / c.mass;
  return r;
}

// Stored energy [J]: kinetic + the polytropic potential p V / (alpha - 1) of each chamber (for
// a closed chamber d(pV)/dt = -(alpha-1) p dV/dt, so this sum changes only by friction, flow
// and the end-cap damper) + end-cap springs. Valid for alpha > 1.
inline double cylinder_energy(const CylinderParams& c, const CylinderState& s) {
  const double a = c.energy ? kHeatRatioAir : c.poly.alpha;  // energy model: internal energy p V / (k - 1)
  double e = 0.5 * c.mass * s.v * s.v + (s.pa * chamber_volume_a(c, s.x) + s.pb * chamber_volume_b(c, s.x)) / (a - 1.0);
  if (s.x < 0.0) e += 0.5 * c.stop_stiffness * s.x * s.x;
  if (s.x > c.stroke) e += 0.5 * c.stop_stiffness * (s.x - c.stroke) * (s.x - c.stroke);
  return e;
}

// One classical RK4 step of length h, then the stiction projection: a slider whose velocity
// crossed zero (or fell below stick_velocity) while the applied force is under the breakaway
// force of that direction sticks (v = 0 exactly), so friction holds it without creeping.
// Deterministic: no adaptivity, no branching on anything but the state.
inline CylinderState cylinder_step(const CylinderParams& c, const CylinderInputs& in, const CylinderState& s, double h) {
  auto add = [](const CylinderState& b, const CylinderRates& k, double w) {
    return CylinderState{b.x + w * k.dx, b.v + w * k.dv, b.pa + w * k.dpa, b.pb + w * k.dpb, b.ta + w * k.dta, b.tb + w * k.dtb};
  };
  const CylinderRates k1 = cylinder_rates(c, in, s);
  const CylinderRates k2 = cylinder_rates(c, in, add(s, k1, 0.5 * h));
  const CylinderRates k3 = cylinder_rates(c, in, add(s, k2, 0.5 * h));
  const CylinderRates k4 = cylinder_rates(c, in, add(s, k3, h));
  CylinderState n;
  n.x = s.x + h / 6.0 * (k1.dx + 2.0 * k2.dx + 2.0 * k3.dx + k4.dx);
  n.v = s.v + h / 6.0 * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
  n.pa = s.pa + h / 6.0 * (k1.dpa + 2.0 * k2.dpa + 2.0 * k3.dpa + k4.dpa);
  n.pb = s.pb + h / 6.0 * (k1.dpb + 2.0 * k2.dpb + 2.0 * k3.dpb + k4.dpb);
  n.ta = s.ta + h / 6.0 * (k1.dta + 2.0 * k2.dta + 2.0 * k3.dta + k4.dta);
  n.tb = s.tb + h / 6.0 * (k1.dtb + 2.0 * k2.dtb + 2.0 * k3.dtb + k4.dtb);
  // Pressures are absolute; a numerical undershoot below a tiny floor would make V/p meaningless.
  n.pa = std::max(n.pa, 1.0);
  n.pb = std::max(n.pb, 1.0);
  const bool crossed = (s.v > 0.0 && n.v <= 0.0) || (s.v < 0.0 && n.v >= 0.0);
  const bool slow = s.v != 0.0 && std::abs(n.v) < c.stick_velocity;
  if (crossed || slow) {
    CylinderState probe = n;
    probe.v = 0.0;
    const CylinderRates r = cylinder_rates(c, in, probe);
    const double sc = friction_scale(c.friction, in.temperature);
    if (r.f_applied <= sc * c.friction.static_fwd && r.f_applied >= -sc * c.friction.static_bwd) n.v = 0.0;
  }
  return n;
}

// `substeps` fixed RK4 steps covering `duration` seconds with inputs held.
inline CylinderState cylinder_advance(const CylinderParams& c, const CylinderInputs& in, CylinderState s,
                                      double duration, int substeps) {
  const double h = duration / substeps;
  for (int i = 0; i < substeps; ++i) s = cylinder_step(c, in, s, h);
  return s;
}

}  // namespace plcrt::phys
