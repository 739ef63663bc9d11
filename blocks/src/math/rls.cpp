#include "plcrt/blocks/math/rls.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt::rls {

double gershgorin_bound(std::span<const double> p, int n) {
  double best = 0.0;
  for (int i = 0; i < n; ++i) {
    double s = p[static_cast<std::size_t>(i * n + i)];
    for (int j = 0; j < n; ++j)
      if (j != i) s += std::abs(p[static_cast<std::size_t>(i * n + j)]);
    best = std::max(best, s);
  }
  return best;
}

RlsResult rls_step(const RlsConfig& c, std::span<const double> phi, double y, std::span<double> theta,
                   std::span<double> p, std::span<double> work) {
  const auto n = static_cast<std::size_t>(c.n);
  RlsResult r;
  double pred = 0.0;
  for (std::size_t i = 0; i < n; ++i) pred += phi[i] * theta[i];
  r.eps = y - pred;
  // pphi = P phi (P symmetric, so phi^T P = pphi^T)
  std::span<double> pphi = work.subspan(0, n);
  double den = c.lambda;
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (std::size_t j = 0; j < n; ++j) s += p[i * n + j] * phi[j];
    pphi[i] = s;
    den += phi[i] * s;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double next = theta[i] + pphi[i] / den * r.eps;
    if (!c.rate_max.empty()) {
      const double lim = c.rate_max[i] * c.h_s;
      const double d = std::clamp(next - theta[i], -lim, lim);
      if (theta[i] + d != next) r.rate_limited = true;
      next = theta[i] + d;
    }
    if (!c.theta_min.empty()) {
      const double cl = std::clamp(next, c.theta_min[i], c.theta_max[i]);
      if (cl != next) r.projected = true;
      next = cl;
    }
    theta[i] = next;
  }
  // P - pphi pphi^T / den, symmetric by construction; then forgetting unless bounded.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i; j < n; ++j) {
      const double v = p[i * n + j] - pphi[i] * pphi[j] / den;
      p[i * n + j] = v;
      p[j * n + i] = v;
    }
  if (c.lambda < 1.0) {
    // Try the forgetting; keep it only when the Gershgorin bound stays below rho_max.
    const double bound = gershgorin_bound(p, c.n) / c.lambda;
    if (bound <= c.rho_max) {
      for (std::size_t i = 0; i < n * n; ++i) p[i] /= c.lambda;
    } else {
      r.cov_bounded = true;
    }
  }
  return r;
}

}  // namespace plcrt::rls
