// Linear delta robot kinematics (seed 000 §3); see delta_kinematics.hpp for the derivation notes.
#include "plcrt/blocks/math/delta_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt::math {
namespace {

constexpr double kSqrt3 = 1.7320508075688772935;
// Unit vectors u_i of eq (1): 0, 120 and 240 degrees.
constexpr double kUx[3] = {1.0, -0.5, -0.5};
constexpr double kUy[3] = {0.0, 0.5 * kSqrt3, -0.5 * kSqrt3};

KinResult check_stroke(const DeltaGeometry& g, const Vec3& q) {
  for (double qi : q) {
    if (qi < g.q_min) return KinResult::BelowStroke;
    if (qi > g.q_max) return KinResult::BeyondStroke;
  }
  return KinResult::Ok;
}

}  // namespace

const char* kin_result_text(KinResult r) {
  switch (r) {
    case KinResult::Ok: return "ok";
    case KinResult::OutOfReach: return "out of reach of the arms";
    case KinResult::BelowStroke: return "below the stroke (q < q_min)";
    case KinResult::BeyondStroke: return "beyond the stroke (q > q_max)";
    case KinResult::AboveBase: return "not below the base (z >= 0)";
    case KinResult::Singular: return "singular configuration";
  }
  return "?";
}

KinResult delta_ik_unlimited(const DeltaGeometry& g, const Vec3& p, Vec3& q) {
  // Eq (9) in the form q_i = r + s_i + sqrt(l^2 - |p|^2 + s_i^2) (identical to the three printed
  // rows: for i = 2, s_2 = (-x + sqrt3 y)/2 and 4(l^2 - |p|^2 + s_2^2) = 4l^2 - 3x^2 - 2sqrt3 xy - y^2 - 4z^2).
  const double pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
  KinResult res = KinResult::Ok;
  for (int i = 0; i < 3; ++i) {
    const double s = kUx[i] * p[0] + kUy[i] * p[1];
    double rad = g.l * g.l - pp + s * s;
    if (rad < 0) {
      res = KinResult::OutOfReach;
      rad = 0;
    }
    q[static_cast<std::size_t>(i)] = g.r + s + std::sqrt(rad);
  }
  return res;
}

KinResult delta_ik(const DeltaGeometry& g, const Vec3& p, Vec3& q) {
  const KinResult r = delta_ik_unlimited(g, p, q);
  if (r != KinResult::Ok) return r;
  return check_stroke(g, q);
}

KinResult delta_fk_unlimited(const DeltaGeometry& g, const Vec3& q, Vec3& p) {
  const double q1 = q[0], q2 = q[1], q3 = q[2], r = g.r;
  // Common denominator of eqs (12) and (13): (q1-r)(q2-r) + (q1-r)(q3-r) + (q2-r)(q3-r).
  const double den = q1 * q2 + q1 * q3 + q2 * q3 - 2 * r * q1 - 2 * r * q2 - 2 * r * q3 + 3 * r * r;
  if (std::abs(den) <= 1e-12 * g.l * g.l) {
    p = {0, 0, 0};
    return KinResult::Singular;
  }
  const double x = (q2 + q3 - 2 * r) * (q1 * q1 - 2 * r * q1 - q2 * q3 + r * q2 + r * q3) / (2 * den);  // eq (12)
  const double y = (q2 - q3) * (2 * q1 * q2 + 2 * q1 * q3 + q2 * q3 - 6 * r * q1 - 3 * r * q2 - 3 * r * q3 +
                                q1 * q1 + 6 * r * r) /
                   (2 * kSqrt3 * den);  // eq (13)
  const double w = q1 - r - x;
  const double rad = g.l * g.l - y * y - w * w;  // eq (14)
  p = {x, y, -std::sqrt(std::max(rad, 0.0))};    // eq (15): the root below the base
  if (rad < 0) return KinResult::OutOfReach;
  if (!(p[2] < 0)) return KinResult::AboveBase;
  // The assembly branch (see the header): every slider radially beyond its platform joint. A pose
  // with q_i - r - s_i < 0 solves eq (8) but bends an arm outward, which the mechanism cannot do.
  for (int i = 0; i < 3; ++i) {
    const double s = kUx[i] * x + kUy[i] * y;
    if (q[static_cast<std::size_t>(i)] - r - s < 0) return KinResult::OutOfReach;
  }
  return KinResult::Ok;
}

KinResult delta_fk(const DeltaGeometry& g, const Vec3& q, Vec3& p) {
  const KinResult s = check_stroke(g, q);
  const KinResult r = delta_fk_unlimited(g, q, p);
  return s != KinResult::Ok ? s : r;
}

KinResult delta_jacobian(const DeltaGeometry& g, const Vec3& p, const Vec3& q, Mat3& J) {
  const double x = p[0], y = p[1], z = p[2], r = g.r;
  const double q1 = q[0], q2 = q[1], q3 = q[2];
  // Eq (19).
  const double d[3] = {-2 * q1 + 2 * r + 2 * x, -2 * q2 + 2 * r - x + kSqrt3 * y, -2 * q3 + 2 * r - x - kSqrt3 * y};
  // Eq (20) with h32 = sqrt3 q3 - sqrt3 r + 2y (the printed q2 is the extraction defect).
  const double h[9] = {-2 * q1 + 2 * r + 2 * x, 2 * y, 2 * z,
                       q2 - r + 2 * x, -kSqrt3 * q2 + kSqrt3 * r + 2 * y, 2 * z,
                       q3 - r + 2 * x, kSqrt3 * q3 - kSqrt3 * r + 2 * y, 2 * z};
  KinResult res = KinResult::Ok;
  for (int i = 0; i < 3; ++i) {
    const bool sing = std::abs(d[i]) <= 1e-12 * g.l;
    if (sing) res = KinResult::Singular;
    for (int c = 0; c < 3; ++c)
      J[static_cast<std::size_t>(3 * i + c)] = sing ? 0.0 : h[3 * i + c] / d[i];  // eq (21), (22)
  }
  return res;
}

DeltaMargins delta_margins(const DeltaGeometry& g, const Vec3& p, const Vec3& q) {
  const double x = p[0], y = p[1], z = p[2], r = g.r;
  const double q1 = q[0], q2 = q[1], q3 = q[2];
  const double d[3] = {-2 * q1 + 2 * r + 2 * x, -2 * q2 + 2 * r - x + kSqrt3 * y, -2 * q3 + 2 * r - x - kSqrt3 * y};
  const double h[9] = {-2 * q1 + 2 * r + 2 * x, 2 * y, 2 * z,
                       q2 - r + 2 * x, -kSqrt3 * q2 + kSqrt3 * r + 2 * y, 2 * z,
                       q3 - r + 2 * x, kSqrt3 * q3 - kSqrt3 * r + 2 * y, 2 * z};
  const double det = h[0] * (h[4] * h[8] - h[5] * h[7]) - h[1] * (h[3] * h[8] - h[5] * h[6]) +
                     h[2] * (h[3] * h[7] - h[4] * h[6]);
  DeltaMargins m;
  m.ik = std::min({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) / (2 * g.l);
  m.fk = std::abs(det) / (8 * g.l * g.l * g.l);
  return m;
}

Vec3 delta_arm(const DeltaGeometry& g, const Vec3& p, const Vec3& q, int i) {
  const auto k = static_cast<std::size_t>(i);
  return {p[0] + (g.r - q[k]) * kUx[i], p[1] + (g.r - q[k]) * kUy[i], p[2]};
}

}  // namespace plcrt::math
