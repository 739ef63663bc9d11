#pragma once
// The current-commanded proportional valve of seed 002 (section 3, text after Fig. 4): "from 0 to
// 300 mA the valve is completely open in one direction (say A); from 300 to 500 mA the flow in
// direction A changes linearly; from 500 to 600 mA the valve is closed; from 600 to 800 mA the
// flow changes linearly in the other direction (say B); above 800 mA the valve is completely open
// in direction B". Direction A is our +x (P->A, B->R).
//
// Solenoid hysteresis: a play (backlash) operator of total width `hysteresis` [A] between the
// coil current and the armature force (assumed value, seed 002 gives none). The seed adds a 50 Hz
// sinusoidal current to the command "to deal with the solenoid hysteresis": with a dither
// amplitude >= half the play width the play is swept every dither period, so the armature
// follows the mean current; the 50 Hz ripple itself is filtered by the spool dynamics
// (|H(j 2 pi 50)| ~ 0.1 with omega = 100 rad/s, zeta = 0.7). This emerges from the model, it is
// not a switch: tests/physics measure the loop width with and without dither.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "plcrt/io/devices/spool.hpp"
#include "plcrt/io/devices/valve_ports.hpp"

namespace plcrt::dev {

struct CurrentValveParams {
  ValveFlow flow;
  SpoolDynamics spool;
  double zones[4] = {0.300, 0.500, 0.600, 0.800};  // [A], seed 002
  double hysteresis = 0.040;        // total play width [A] (assumed)
  double dither_amplitude = 0.030;  // [A] (assumed; seed 002 gives only the frequency)
  double dither_frequency = 50.0;   // [Hz], seed 002
};

// The five-zone static characteristic: current [A] -> normalised target spool position.
inline double current_zone_target(const CurrentValveParams& p, double i) {
  const double* z = p.zones;
  if (i <= z[0]) return 1.0;
  if (i < z[1]) return (z[1] - i) / (z[1] - z[0]);
  if (i <= z[2]) return 0.0;
  if (i < z[3]) return -(i - z[2]) / (z[3] - z[2]);
  return -1.0;
}

// Play operator: the output moves only when the input pushes it beyond half the width.
inline double play(double y_prev, double u, double width) {
  const double h = 0.5 * width;
  return std::clamp(y_prev, u - h, u + h);
}

class CurrentValve {
 public:
  CurrentValve() = default;
  CurrentValve(const CurrentValveParams& p, double h) : p_(p), spool_(p.spool, h) {}
  // The closed centre, the middle of the 500-600 mA zone.
  static double centre(const CurrentValveParams& p) { return 0.5 * (p.zones[1] + p.zones[2]); }
  void reset() {
    spool_.reset(0.0);
    armature_ = centre(p_);
  }
  // One substep at virtual time t [s] with command current i [A] (the dither is added here,
  // by the valve's driver, phase-locked to the virtual clock).
  void step(double i_cmd, double t) {
    const double i = i_cmd + p_.dither_amplitude * std::sin(2.0 * std::numbers::pi * p_.dither_frequency * t);
    armature_ = play(armature_, i, p_.hysteresis);
    spool_.step(current_zone_target(p_, armature_));
  }
  double spool() const { return spool_.position(); }
  double armature_current() const { return armature_; }
  phys::ValvePorts ports() const { return valve_ports(p_.flow, spool_.position()); }
  const CurrentValveParams& params() const { return p_; }

 private:
  CurrentValveParams p_;
  Spool spool_;
  double armature_ = 0.55;
};

}  // namespace plcrt::dev
