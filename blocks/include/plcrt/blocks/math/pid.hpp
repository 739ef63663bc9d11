#pragma once
// Discrete PID in parallel form, kept apart from its block adapter (as control_toolbox keeps
// its Pid class apart from the ros2_control wrapper) so that it can be tested and reused alone.
//
//   u = sat( Kp e + I + Kd z ),   e = r - y,   z ~ d/dt(-y) filtered
//
// Derivative on the measurement (no derivative kick on a setpoint step), first-order filter
// with time constant Tf, discretised by the backward difference (Astrom & Hagglund, "Advanced
// PID Control", 2006, §13.3):
//   z_k = Tf/(Tf+h) z_{k-1} - (y_k - y_{k-1})/(Tf+h)
// Integrator state I is kept in output units (it holds Ki*∫e, not ∫e), forward Euler:
//   I_{k+1} = I_k + Ki h e_k [+ (h/Tt)(u_k - v_k) with back-calculation]
// so a change of Ki alone never moves u. A change of Kp or Kd moves the integrator by
// (Kp_old - Kp) e_k + (Kd_old - Kd) z_k before the output is formed, so v is continuous at the
// change (bumpless parameter change, Astrom & Hagglund §13.5). In manual the integrator tracks
// I = u_manual - Kp e - Kd z, so the switch back to automatic does not move u.
// Everything here is allocation-free and exception-free (it runs on the scan path).
#include <cstdint>

namespace plcrt::pidm {

enum class AntiWindup : std::uint8_t {
  None,              // integrate always (shows windup; for comparison)
  Clamping,          // conditional integration: stop when saturated and e pushes further out
  BackCalculation,   // I += (h/Tt)(u - v): the integrator is pulled back by the saturation excess
};

struct PidGains {
  double kp = 0.0;  // [u/e]
  double ki = 0.0;  // [u/(e s)]
  double kd = 0.0;  // [u s/e]
};

struct PidConfig {
  double dt_s = 0.001;      // sample period h [s]
  double tf_s = 0.0;        // derivative filter time constant [s]; 0 = no filter
  double n = 0.0;           // when > 0: Tf = (Kd/Kp)/N per scan (Td/N); overrides tf_s
  double u_min = -1e300;    // output limits
  double u_max = 1e300;
  AntiWindup anti_windup = AntiWindup::Clamping;
  double tt_s = 1.0;        // tracking time constant of back-calculation [s]
};

// The state, in this order in the block's state vector (PidState::kSize reals).
struct PidState {
  double integ = 0.0;    // I_k [output units]
  double z = 0.0;        // z_{k-1}: filtered derivative of -y
  double y_prev = 0.0;   // y_{k-1}
  double kp_prev = 0.0;  // gains used at k-1 (bumpless change)
  double kd_prev = 0.0;
  double started = 0.0;  // 0 before the first scan: y_prev, gains and z are taken from scan 0
  static constexpr int kSize = 6;
  void load(const double* x) { integ = x[0]; z = x[1]; y_prev = x[2]; kp_prev = x[3]; kd_prev = x[4]; started = x[5]; }
  void store(double* x) const { x[0] = integ; x[1] = z; x[2] = y_prev; x[3] = kp_prev; x[4] = kd_prev; x[5] = started; }
};

struct PidInput {
  double r = 0.0;          // setpoint
  double y = 0.0;          // measurement
  bool manual = false;
  double u_manual = 0.0;
};

// Everything one scan computes; `u` is the output, the rest explains it (and is tested).
struct PidTerms {
  double e = 0.0;       // r - y
  double p = 0.0;       // Kp e
  double i = 0.0;       // integrator after the bumpless gain adjustment
  double d = 0.0;       // Kd z_k
  double z = 0.0;       // z_k
  double v = 0.0;       // p + i + d (before limits)
  double u = 0.0;       // applied output
  bool saturated = false;
};

// Effective derivative filter time constant for these gains.
double filter_tf(const PidConfig& c, const PidGains& g);

// y_k = g(x_k, u_k): the output of scan k.
PidTerms pid_output(const PidConfig& c, const PidGains& g, const PidState& s, const PidInput& in);

// x_{k+1} = f(x_k, u_k): the state after scan k (recomputes pid_output; deterministic).
PidState pid_update(const PidConfig& c, const PidGains& g, const PidState& s, const PidInput& in);

}  // namespace plcrt::pidm
