#pragma once
// Second-order spool dynamics shared by the valve models, normalised spool position s in [-1, 1]:
//   s'' + 2 zeta omega s' + omega^2 s = omega^2 u
// omega = 100 rad/s, zeta = 0.7 are the "typical for pneumatic proportional valves" placeholder
// of [S7] (devices-facts §2, §6e): no MPYE-specific bandwidth was found (docs/devices.md).
// Discretised once per substep length h as the exact 4th-order Taylor map of the linear system
// (what RK4 computes for it), with the input held over the step, so a step costs 6 multiplies.
#include <algorithm>

namespace plcrt::dev {

struct SpoolDynamics {
  double omega = 100.0;  // [rad/s]
  double zeta = 0.7;     // [1]
};

class Spool {
 public:
  Spool() = default;
  Spool(const SpoolDynamics& d, double h) { configure(d, h); }
  void configure(const SpoolDynamics& d, double h) {
    // A = [[0, 1], [-w^2, -2 z w]], B = [0, w^2]; Phi = sum_{k<=4} (hA)^k / k!, Gam = sum (h^k A^(k-1) / k!) B.
    const double w2 = d.omega * d.omega, c = 2.0 * d.zeta * d.omega;
    double A[2][2] = {{0.0, 1.0}, {-w2, -c}};
    double P[2][2] = {{1.0, 0.0}, {0.0, 1.0}};  // running (hA)^k / k!
    double Phi[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
    double G[2][2] = {{h, 0.0}, {0.0, h}};      // running h^k A^(k-1) / k! (k = 1 term: h I)
    double Gs[2][2] = {{h, 0.0}, {0.0, h}};
    for (int k = 1; k <= 4; ++k) {
      double N[2][2];
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) N[i][j] = (P[i][0] * A[0][j] + P[i][1] * A[1][j]) * h / k;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) { P[i][j] = N[i][j]; Phi[i][j] += N[i][j]; }
      if (k < 4) {
        double M[2][2];
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) M[i][j] = (G[i][0] * A[0][j] + G[i][1] * A[1][j]) * h / (k + 1);
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) { G[i][j] = M[i][j]; Gs[i][j] += M[i][j]; }
      }
    }
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) phi_[i][j] = Phi[i][j];
    gam_[0] = Gs[0][1] * w2;
    gam_[1] = Gs[1][1] * w2;
  }
  void reset(double s0 = 0.0) { s_ = s0; ds_ = 0.0; }
  // One substep with the target u held; the spool stops at its end positions.
  void step(double u) {
    const double s = phi_[0][0] * s_ + phi_[0][1] * ds_ + gam_[0] * u;
    const double ds = phi_[1][0] * s_ + phi_[1][1] * ds_ + gam_[1] * u;
    s_ = s;
    ds_ = ds;
    if (s_ > 1.0) { s_ = 1.0; ds_ = std::min(ds_, 0.0); }
    if (s_ < -1.0) { s_ = -1.0; ds_ = std::max(ds_, 0.0); }
  }
  double position() const { return s_; }
  double velocity() const { return ds_; }

 private:
  double phi_[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
  double gam_[2] = {0.0, 0.0};
  double s_ = 0.0, ds_ = 0.0;
};

}  // namespace plcrt::dev
