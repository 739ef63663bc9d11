#pragma once
// Kinematics of the linear delta robot with three horizontal rod-less cylinders at 120 degrees
// (seed 000 §3, the PH-LDR). Pure functions: no allocation, no exceptions, usable in a scan.
//
// Geometry (seed 000 eqs (1)-(3)): rail i points along u_i = [cos((i-1)120deg), sin((i-1)120deg), 0];
// slider joint A_i = q_i u_i; platform joint B_i = p + r u_i; every arm has length l:
//   |p + r u_i - q_i u_i| = l.
// Writing s_i = u_i'p, this is (q_i - r - s_i)^2 = l^2 - |p|^2 + s_i^2, so
//   q_i = r + s_i +- sqrt(l^2 - |p|^2 + s_i^2).
// Root choice: the text before seed 000 eq (7) says "negative square root", but eqs (7) and (9)
// take the positive one, and the geometry decides for the positive one: the sliders run on the
// frame above and outside the platform, and the arms lean inward from the slider (top) down to the
// platform (bottom), so A_i lies radially beyond B_i: q_i - r - s_i = +sqrt(...) > 0. The negative
// root puts the slider inside the platform joint (the arm leaning outward), which the assembly
// cannot reach. Hence eq (9) as printed; the word "negative" is an error in the text.
// Forward kinematics: eqs (12), (13) for x, y and eq (15) for z (z < 0: below the base).
// Jacobian (eqs (16)-(22)): D dq = H dp, J = D^-1 H = dq/dp, with h32 = sqrt(3) q3 - sqrt(3) r + 2y
// (the extracted eq (20) reads q2; differentiating the third row of eq (8), eq (17), gives q3).
#include <array>
#include <string>

namespace plcrt::math {

// Table 1 of seed 000 (r, l, q_max). q_min: the text after eq (25) gives 65 mm (a 130 mm parallel
// chain with the joint A_i at its centre).
struct DeltaGeometry {
  double r = 0.060;      // platform joint radius |PB_i| [m]
  double l = 0.670;      // arm length [m]
  double q_min = 0.065;  // smallest slider position q_i [m]
  double q_max = 0.500;  // largest slider position q_i (the stroke end) [m]
};

enum class KinResult {
  Ok,
  OutOfReach,    // no real solution: a negative radicand (IK) or |arm| > l (FK)
  BelowStroke,   // some q_i < q_min
  BeyondStroke,  // some q_i > q_max
  AboveBase,     // FK: the solution has z >= 0 (the platform must hang below the base)
  Singular,      // FK denominator of eqs (12)-(13) ~ 0, or an arm perpendicular to its rail
};
const char* kin_result_text(KinResult r);

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  // row-major

// Inverse kinematics, seed 000 eq (9). q is written even on a failure (radicand clamped at 0) so
// callers have a finite value; the result tells whether it is valid. Stroke limits are checked.
KinResult delta_ik(const DeltaGeometry& g, const Vec3& p, Vec3& q);
// The same without the stroke check (for the geometry only).
KinResult delta_ik_unlimited(const DeltaGeometry& g, const Vec3& p, Vec3& q);
// Forward kinematics, seed 000 eqs (12), (13), (15). Checks the stroke of q first.
KinResult delta_fk(const DeltaGeometry& g, const Vec3& q, Vec3& p);
KinResult delta_fk_unlimited(const DeltaGeometry& g, const Vec3& q, Vec3& p);

// J = dq/dp at the pose (p, q) (q = IK of p), seed 000 eqs (19)-(22) with h32 fixed. Returns
// Singular when some d_ii is ~ 0 (the arm is perpendicular to its rail: IK singularity).
KinResult delta_jacobian(const DeltaGeometry& g, const Vec3& p, const Vec3& q, Mat3& J);

// Distance from the singularities, both dimensionless in [0, 1]:
//  ik = min_i |d_ii| / (2 l): 0 when an arm is perpendicular to its rail (eq (19), d_ii = 0);
//  fk = |det H| / (8 l^3): 0 on the direct-kinematics singularities of eqs (24), (25).
struct DeltaMargins {
  double ik = 0, fk = 0;
};
DeltaMargins delta_margins(const DeltaGeometry& g, const Vec3& p, const Vec3& q);

// The arm vector B_i - A_i, for the closed-form geometry check |arm| = l.
Vec3 delta_arm(const DeltaGeometry& g, const Vec3& p, const Vec3& q, int i);

}  // namespace plcrt::math
