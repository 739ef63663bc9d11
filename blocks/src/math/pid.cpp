#include "plcrt/blocks/math/pid.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt::pidm {

double filter_tf(const PidConfig& c, const PidGains& g) {
  if (c.n > 0.0) {
    // Td/N with Td = Kd/Kp (parallel form -> ideal form); without a P part there is no Td.
    if (g.kp != 0.0) return std::abs(g.kd / g.kp) / c.n;
    return c.tf_s;
  }
  return c.tf_s;
}

PidTerms pid_output(const PidConfig& c, const PidGains& g, const PidState& s, const PidInput& in) {
  PidTerms t;
  const double h = c.dt_s;
  const bool first = s.started == 0.0;
  const double y_prev = first ? in.y : s.y_prev;
  const double z_prev = first ? 0.0 : s.z;
  const double tf = filter_tf(c, g);
  // Backward difference of the filter -kd s/(1 + s Tf) applied to y (Astrom & Hagglund §13.3).
  t.z = (tf / (tf + h)) * z_prev - (in.y - y_prev) / (tf + h);
  t.e = in.r - in.y;
  t.p = g.kp * t.e;
  t.d = g.kd * t.z;
  const double kp_prev = first ? g.kp : s.kp_prev;
  const double kd_prev = first ? g.kd : s.kd_prev;
  // Bumpless gain change: the integrator absorbs what the new Kp, Kd would add to v.
  t.i = s.integ + (kp_prev - g.kp) * t.e + (kd_prev - g.kd) * t.z;
  t.v = t.p + t.i + t.d;
  const double target = in.manual ? in.u_manual : t.v;
  t.u = std::clamp(target, c.u_min, c.u_max);
  t.saturated = t.u != target;
  return t;
}

PidState pid_update(const PidConfig& c, const PidGains& g, const PidState& s, const PidInput& in) {
  const PidTerms t = pid_output(c, g, s, in);
  PidState n = s;
  const double h = c.dt_s;
  if (in.manual) {
    // Tracking: with this integrator, v equals the applied manual output (bumpless return).
    n.integ = t.u - t.p - t.d;
  } else {
    double di = g.ki * h * t.e;
    switch (c.anti_windup) {
      case AntiWindup::None:
        break;
      case AntiWindup::Clamping:
        // Conditional integration: freeze while the output is limited and the integration would
        // drive v further past the limit it sits at.
        if ((t.v > c.u_max && di > 0.0) || (t.v < c.u_min && di < 0.0)) di = 0.0;
        break;
      case AntiWindup::BackCalculation:
        // Astrom & Hagglund §3.5: dI/dt = Ki e + (u - v)/Tt.
        di += (h / c.tt_s) * (t.u - t.v);
        break;
    }
    n.integ = t.i + di;
  }
  n.z = t.z;
  n.y_prev = in.y;
  n.kp_prev = g.kp;
  n.kd_prev = g.kd;
  n.started = 1.0;
  return n;
}

}  // namespace plcrt::pidm
