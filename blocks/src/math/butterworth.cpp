#include "plcrt/blocks/math/butterworth.hpp"

#include <cmath>
#include <numbers>

namespace plcrt::butter {

std::vector<Biquad> design_lowpass(int order, double fc_hz, double h_s) {
  std::vector<Biquad> sos;
  const double k = std::tan(std::numbers::pi * fc_hz * h_s);  // tan(omega_c h / 2), prewarped
  const double k2 = k * k;
  for (int i = 0; i < order / 2; ++i) {
    const double theta = (2.0 * i + 1.0) * std::numbers::pi / (2.0 * order);
    const double q = 2.0 * std::sin(theta);
    const double den = 1.0 + q * k + k2;
    Biquad s;
    s.b0 = k2 / den;
    s.b1 = 2.0 * s.b0;
    s.b2 = s.b0;
    s.a1 = 2.0 * (k2 - 1.0) / den;
    s.a2 = (1.0 - q * k + k2) / den;
    sos.push_back(s);
  }
  if (order % 2 == 1) {
    Biquad s;
    s.b0 = k / (1.0 + k);
    s.b1 = s.b0;
    s.b2 = 0.0;
    s.a1 = (k - 1.0) / (1.0 + k);
    s.a2 = 0.0;
    sos.push_back(s);
  }
  return sos;
}

static std::vector<double> conv(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> r(x.size() + y.size() - 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < y.size(); ++j) r[i + j] += x[i] * y[j];
  return r;
}

void to_transfer_function(const std::vector<Biquad>& sos, std::vector<double>& b, std::vector<double>& a) {
  b = {1.0};
  a = {1.0};
  for (const auto& s : sos) {
    const bool first_order = s.b2 == 0.0 && s.a2 == 0.0;
    b = conv(b, first_order ? std::vector<double>{s.b0, s.b1} : std::vector<double>{s.b0, s.b1, s.b2});
    a = conv(a, first_order ? std::vector<double>{1.0, s.a1} : std::vector<double>{1.0, s.a1, s.a2});
  }
}

double filter_step(std::span<const Biquad> sos, std::span<double> state, double u) {
  double x = u;
  for (std::size_t i = 0; i < sos.size(); ++i) {
    const Biquad& s = sos[i];
    double& z1 = state[2 * i];
    double& z2 = state[2 * i + 1];
    const double y = s.b0 * x + z1;
    z1 = s.b1 * x - s.a1 * y + z2;
    z2 = s.b2 * x - s.a2 * y;
    x = y;
  }
  return x;
}

void set_steady_state(std::span<const Biquad> sos, std::span<double> state, double u) {
  // Each section has DC gain 1, so input = output = u everywhere: z2 = (b2 - a2) u,
  // z1 = (b1 - a1) u + z2 (from the DF2T recursions with x = y = u).
  for (std::size_t i = 0; i < sos.size(); ++i) {
    const Biquad& s = sos[i];
    state[2 * i + 1] = (s.b2 - s.a2) * u;
    state[2 * i] = (s.b1 - s.a1) * u + state[2 * i + 1];
  }
}

}  // namespace plcrt::butter
