#pragma once
// Recursive least squares with exponential forgetting, a bound on the covariance, projection onto
// box bounds of the parameters and a limit on the adaptation rate: the estimator of seed 003 §4.2
// (eqs 28-41, most of which did not survive extraction; re-derived from the standard literature:
// Ljung & Soderstrom, "Theory and Practice of Recursive Identification", 1983, and the RLS with
// projection and rate limit of Yao's adaptive robust control, e.g. B. Yao, "Integrated direct/
// indirect adaptive robust control of SISO nonlinear systems in semi-strict feedback form", ACC
// 2003, and L. Xu, B. Yao, IEEE/ASME TMech 6(4) 2001).
//
// For y_k = phi_k^T theta + noise, one step with forgetting factor lambda (0 < lambda <= 1):
//   eps   = y - phi^T theta                      (a-priori prediction error)
//   g     = P phi / (lambda + phi^T P phi)
//   theta' = theta + g eps  ->  rate limit |theta'_i - theta_i| <= rate_max_i h (seed 003 eq 29)
//                           ->  projection onto [theta_min, theta_max] (eq 28; for box bounds the
//                               projection is the element-wise clamp)
//   P'    = (P - g phi^T P)/lambda, symmetrised; if the Gershgorin bound of P' (the largest
//           P'_ii + sum_{j != i} |P'_ij|, seed 003 eqs 39-41) exceeds rho_max, forgetting is
//           switched off for this step: P' = P - g phi^T P (covariance cannot blow up when the
//           excitation is poor; seed 003 eq 38 "spectral radius saturation").
// Without projection, rate limit and bound, theta_N equals the weighted regularised batch
// solution theta_N = (sum lambda^(N-k) phi phi^T + lambda^N P0^-1)^-1 (sum lambda^(N-k) phi y
// + lambda^N P0^-1 theta0) (tested against Eigen).
//
// Written with plain loops on caller memory instead of Eigen expressions: n is small (2..10) and
// the scan path must not allocate (a dynamic Eigen product allocates its temporary).
#include <span>

namespace plcrt::rls {

struct RlsConfig {
  int n = 1;
  double lambda = 1.0;          // forgetting factor
  double rho_max = 1e300;       // bound on the Gershgorin radius of P
  double h_s = 0.001;           // sample period, for the rate limit
  std::span<const double> theta_min, theta_max, rate_max;  // n each (rate_max [units/s]); may be empty
};

struct RlsResult {
  double eps = 0.0;          // a-priori prediction error
  bool projected = false;    // a bound was active
  bool rate_limited = false; // the rate limit was active
  bool cov_bounded = false;  // forgetting was switched off this step
};

// Gershgorin bound of the largest eigenvalue of the n x n row-major matrix.
double gershgorin_bound(std::span<const double> p, int n);

// One update of theta (n) and P (n x n, row-major) in place. `work` holds at least 2n doubles.
RlsResult rls_step(const RlsConfig& c, std::span<const double> phi, double y, std::span<double> theta,
                   std::span<double> p, std::span<double> work);

}  // namespace plcrt::rls
