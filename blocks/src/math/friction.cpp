#include "plcrt/blocks/math/friction.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt::friction {

double smooth_sign(double v, double v_eps, Smoothing s) {
  if (v_eps <= 0.0) return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0;
  if (s == Smoothing::Tanh) return std::tanh(v / v_eps);
  return std::clamp(v / v_eps, -1.0, 1.0);
}

double stribeck_force(const Stribeck& m, double v) {
  const double mag = m.fc + (m.fs - m.fc) * std::exp(-std::pow(std::abs(v / m.vs), m.delta));
  return mag * smooth_sign(v, m.v_eps, m.smoothing) + m.b * v;
}

}  // namespace plcrt::friction
