#include "plcrt/io/plants/ldr_mechanics.hpp"

#include <cmath>
#include <numbers>

namespace plcrt::plants {

bool ldr_ik(const LdrGeometry& g, const Vec3& p, Vec3& q) {
  for (int i = 0; i < 3; ++i) {
    const double up = ldr_rail(i).dot(p);
    const double disc = g.l * g.l - p.squaredNorm() + up * up;
    if (!(disc >= 0.0)) return false;
    q[i] = g.r + up + std::sqrt(disc);
  }
  return true;
}

bool ldr_fk(const LdrGeometry& g, const Vec3& q, Vec3& p) {
  // Differences of the closures (seed 000 eqs 10, 11) are linear in (x, y): with a_i = q_i - r,
  //   (a_i u_i - a_1 u_1) . p = (a_i^2 - a_1^2) / 2,  i = 2, 3
  // (the rails are horizontal, so z drops out); eqs (12), (13) are this 2x2 system solved by
  // hand. z then follows from the first closure, negative root (eq 15).
  const Vec3 a = q - Vec3::Constant(g.r);
  const Vec3 u0 = ldr_rail(0), u1 = ldr_rail(1), u2 = ldr_rail(2);
  const Eigen::Vector2d r1 = (a[1] * u1 - a[0] * u0).head<2>();
  const Eigen::Vector2d r2 = (a[2] * u2 - a[0] * u0).head<2>();
  const double det = r1[0] * r2[1] - r1[1] * r2[0];
  if (!(std::abs(det) > 1e-12)) return false;  // eq (25): q1 = q2 = q3 = r
  const double b1 = 0.5 * (a[1] * a[1] - a[0] * a[0]);
  const double b2 = 0.5 * (a[2] * a[2] - a[0] * a[0]);
  const double x = (b1 * r2[1] - b2 * r1[1]) / det;
  const double y = (r1[0] * b2 - r2[0] * b1) / det;
  const double dx = x - a[0];  // (p - a_1 u_1).e_x, u_1 = e_x
  const double rad = g.l * g.l - y * y - dx * dx;
  if (!(rad >= 0.0)) return false;
  p = Vec3(x, y, -std::sqrt(rad));
  return true;
}

Mat3 ldr_jacobian(const LdrGeometry& g, const Vec3& q, const Vec3& p) {
  Mat3 J;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = ldr_rail(i);
    const Vec3 w = p + (g.r - q[i]) * u;
    J.row(i) = w.transpose() / w.dot(u);
  }
  return J;
}

bool ldr_dynamics(const LdrGeometry& g, const LdrMasses& m, const Vec3& q, const Vec3& p, const Vec3& qdot,
                  LdrDynamics& out) {
  Mat3 W;
  Vec3 dw;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = ldr_rail(i);
    const Vec3 w = p + (g.r - q[i]) * u;
    W.row(i) = w.transpose();
    dw[i] = w.dot(u);
  }
  // W is singular when the platform is in the base plane (eq 24) — never inside the stroke.
  const double detW = W.determinant();
  if (!(std::abs(detW) > 1e-9 * g.l * g.l * g.l)) return false;
  const Mat3 Winv = W.inverse();  // closed-form 3x3 inverse in Eigen, no allocation
  out.K = Winv * dw.asDiagonal();
  out.pdot = out.K * qdot;
  Vec3 c;
  for (int i = 0; i < 3; ++i) c[i] = (out.pdot - qdot[i] * ldr_rail(i)).squaredNorm();
  const Vec3 kdot_qdot = -(Winv * c);
  const double mP = m.platform_eff();
  out.M = m.carriage_eff() * Mat3::Identity() + mP * out.K.transpose() * out.K;
  out.bias = mP * out.K.transpose() * (kdot_qdot + Vec3(0.0, 0.0, m.gravity));
  return true;
}

double ldr_mechanical_energy(const LdrMasses& m, const Vec3& qdot, const Vec3& pdot, const Vec3& p) {
  return 0.5 * m.carriage_eff() * qdot.squaredNorm() + 0.5 * m.platform_eff() * pdot.squaredNorm() +
         m.platform_eff() * m.gravity * p[2];
}

}  // namespace plcrt::plants
