#pragma once
// Pieces of a valve-driven double-acting cylinder that the multi-body plants couple to their own
// mechanics: the MPYE 5/3 spool valve as four ISO 6358 restrictions, the two chamber volumes,
// Stribeck friction, end stops. The flow and chamber equations themselves are the I/O
// framework's (plcrt/io/physics/pneumatics.hpp: ISO 6358 [S8], Richer & Hurmuzlu 2000 [S11]);
// only what a multi-body plant needs in a different shape (forces and pressure rates returned
// separately, the slider integrated by the plant) lives here.
#include <algorithm>
#include <array>
#include <cmath>

#include "plcrt/io/devices/daq.hpp"
#include "plcrt/io/devices/mpye.hpp"
#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/physics/pneumatics.hpp"

namespace plcrt::plants {

// Festo MPYE-5-1/8-HF-010-B as a 5/3 proportional spool valve: 0..10 V setpoint, 5 V centre
// (devices-facts §2, [S4], [S6]). Spool opening x = (u - 5 V)/5 V in [-1, 1]; x > 0 connects
// supply -> A and B -> exhaust, x < 0 the reverse. Each path is an ISO 6358 restriction with
// C = C_max |x| on its open side plus a centre leakage C_leak on all four paths (the [S6] fit has
// A(5 V)/A_max ~ 0.118/3.1 mm^2 ~ 4 %, which is where the default leak fraction comes from).
struct MpyeValve {
  double C_max = 6.2e-9;       // [m^3/(s Pa)] devices-facts §2 (Δ from the [S6] area fit)
  double b = 0.3;              // critical pressure ratio (assumed; [S6] 0.52, [S7] 0.21)
  double leak_fraction = 0.04;  // C_leak / C_max, see above

  struct Paths {
    double supply_a, a_exhaust, supply_b, b_exhaust;
  };
  Paths paths(double u_volt) const {
    const double x = std::clamp((u_volt - 5.0) / 5.0, -1.0, 1.0);
    const double leak = leak_fraction * C_max;
    const double pos = C_max * std::max(x, 0.0) + leak;
    const double neg = C_max * std::max(-x, 0.0) + leak;
    return {pos, neg, neg, pos};
  }
};

// The proportional valves of a multi-axis plant, as the ISO 6358 ports of each axis:
// - Ideal: the MpyeValve above (opening linear in the command, no spool dynamics, one centre
//   leak on all four paths), the command as given;
// - Mpye: the device model every emulator shares (devices/mpye.hpp, the one emulator.cylinder
//   uses): the command through the NI 9263's 16-bit DAC, second-order spool dynamics, overlap,
//   land leakage falling with the spool travel.
template <int N>
class ValveBank {
 public:
  enum class Model { Ideal, Mpye };
  ValveBank() = default;
  // `h`: the plant's substep, at which the spools are stepped.
  void configure(Model m, const MpyeValve& ideal, const dev::MpyeParams& device, double h) {
    model_ = m;
    ideal_ = ideal;
    for (auto& v : valves_) v = dev::MpyeValve(device, h);
    dac_ = dev::ni9263_dac();
  }
  Model model() const { return model_; }
  // What reaches valve i for a command u [V] (Mpye: quantised by the DAC).
  double command(double u) const { return model_ == Model::Mpye ? dac_.quantize(u) : u; }
  // One substep: the spools move towards the commands (held over the substep).
  void step(const double* u) {
    if (model_ != Model::Mpye) return;
    for (int i = 0; i < N; ++i) valves_[static_cast<std::size_t>(i)].step(u[i]);
  }
  phys::ValvePorts ports(int i, double u) const {
    if (model_ == Model::Mpye) return valves_[static_cast<std::size_t>(i)].ports();
    const auto p = ideal_.paths(u);
    return {{p.supply_a, ideal_.b, 0.999}, {p.a_exhaust, ideal_.b, 0.999}, {p.supply_b, ideal_.b, 0.999}, {p.b_exhaust, ideal_.b, 0.999}};
  }
  double spool(int i) const { return valves_[static_cast<std::size_t>(i)].spool(); }
  void reset() {
    for (auto& v : valves_) v.reset();
  }

 private:
  Model model_ = Model::Ideal;
  MpyeValve ideal_;
  std::array<dev::MpyeValve, static_cast<std::size_t>(N)> valves_{};
  dev::Converter dac_;
};

// The flows through one chamber's two ports (from the supply at ps, to the exhaust at pa) with
// each flow at its upstream temperature, for the energy chamber model.
inline phys::ChamberFlows chamber_port_flows(const phys::Iso6358& from_supply, const phys::Iso6358& to_exhaust, double ps, double pa,
                                             double T_ambient, double p, double T) {
  phys::ChamberFlows f;
  phys::add_port_flow(f, from_supply, ps, T_ambient, p, T);
  phys::add_port_flow(f, to_exhaust, pa, T_ambient, p, T);
  return f;
}
// Same, with sqrt(T0 / T_ambient) and sqrt(T0 / T) given: the same flows.
inline phys::ChamberFlows chamber_port_flows_at(const phys::Iso6358& from_supply, const phys::Iso6358& to_exhaust, double ps,
                                                double pa, double T_ambient, double sqrt_t0_ambient, double p, double sqrt_t0_t) {
  phys::ChamberFlows f;
  phys::add_port_flow_at(f, from_supply, ps, T_ambient, sqrt_t0_ambient, p, sqrt_t0_t);
  phys::add_port_flow_at(f, to_exhaust, pa, T_ambient, sqrt_t0_ambient, p, sqrt_t0_t);
  return f;
}

// Net mass flow [kg/s] into a chamber at p fed from supply ps through C_in and vented to pa
// through C_out (signed ISO 6358 flows, so backflow into the supply is possible).
// chamber_net_flow_at takes sqrt(T0/T) precomputed (phys::iso6358_mass_flow_at), the same value.
inline double chamber_net_flow_at(double C_in, double C_out, double b, double ps, double pa, double p, double sqrt_t0_t) {
  const phys::Iso6358 in{C_in, b, 0.999}, out{C_out, b, 0.999};
  return phys::orifice_flow_at(in, ps, p, sqrt_t0_t) - phys::orifice_flow_at(out, p, pa, sqrt_t0_t);
}
inline double chamber_net_flow(double C_in, double C_out, double b, double ps, double pa, double p, double T) {
  return chamber_net_flow_at(C_in, C_out, b, ps, pa, p, std::sqrt(phys::kRefTemperature / T));
}

// Rod-less double-acting cylinder geometry: chamber A grows with the slider position s.
struct CylinderGeometry {
  double area = 4.909e-4;      // [m^2] 25 mm bore (devices-facts §1, Δ)
  double stroke = 0.5;         // [m] DGC-25-500 (type code)
  double dead_volume = 2.5e-5;  // [m^3] per side incl. port and tubing (assumed; [S7] range)
  double volume_a(double s) const { return dead_volume + area * s; }
  double volume_b(double s) const { return dead_volume + area * (stroke - s); }
};

// Static Stribeck friction (the form of seed 003 eq (5) / [S5]): magnitude of the sliding
// friction at speed v, F_C + (F_S - F_C) exp(-(v/v_s)^2) + b_v |v|. Sticking is handled by the
// plant (a Karnopp-style stick/slip switch), not by smoothing the sign function.
struct Stribeck {
  double static_force = 50.0;    // F_S [N] (assumed; OSP-P25 theoretical - effective ~ 45 N [S1])
  double coulomb_force = 35.0;   // F_C [N] (assumed)
  double stribeck_speed = 0.01;  // v_s [m/s] (assumed)
  double viscous = 11.6;         // b_v [N s/m] ([S7] example rig)
  double sliding(double v) const {
    const double av = std::abs(v);
    const double e = av / stribeck_speed;
    return coulomb_force + (static_force - coulomb_force) * phys::stribeck_decay(e * e) + viscous * av;
  }
};

// End stop as a stiff spring-damper acting only in contact (penalty method).
struct EndStops {
  double lo = 0.0, hi = 0.5;   // [m]
  double stiffness = 2e6;      // [N/m] (assumed)
  double damping = 2e3;        // [N s/m] (assumed)
  double force(double s, double v) const {
    if (s < lo) return stiffness * (lo - s) - std::min(damping * v, 0.0);
    if (s > hi) return -stiffness * (s - hi) - std::max(damping * v, 0.0);
    return 0.0;
  }
};

}  // namespace plcrt::plants
