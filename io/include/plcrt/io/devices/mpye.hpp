#pragma once
// Festo MPYE-5-1/8-HF-010-B proportional directional valve, voltage commanded.
// 0-10 V setpoint, 5 V = closed centre [S4], [S6]; u > 5 V opens P->A / B->R here (+x), the
// mirror of [S6]'s convention only by the naming of the ports. The normalised target spool
// position is (u - 5 V) / 5 V, clamped to [-1, 1] (the command input saturates at 0 and 10 V),
// then second-order spool dynamics (spool.hpp) and the port map (valve_ports.hpp).
#include <algorithm>

#include "plcrt/io/devices/spool.hpp"
#include "plcrt/io/devices/valve_ports.hpp"

namespace plcrt::dev {

struct MpyeParams {
  ValveFlow flow;
  SpoolDynamics spool;
  double u_centre = 5.0;  // [V]
  double u_span = 5.0;    // [V] from centre to fully open
};

class MpyeValve {
 public:
  MpyeValve() = default;
  MpyeValve(const MpyeParams& p, double h) : p_(p), spool_(p.spool, h) {}
  void reset() { spool_.reset(0.0); }
  static double target(const MpyeParams& p, double u_volts) {
    return std::clamp((u_volts - p.u_centre) / p.u_span, -1.0, 1.0);
  }
  // One substep of length h (the one given at construction) with command u [V].
  void step(double u_volts) { spool_.step(target(p_, u_volts)); }
  double spool() const { return spool_.position(); }
  phys::ValvePorts ports() const { return valve_ports(p_.flow, spool_.position()); }
  const MpyeParams& params() const { return p_; }

 private:
  MpyeParams p_;
  Spool spool_;
};

}  // namespace plcrt::dev
