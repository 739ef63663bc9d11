#pragma once
// Ground-truth mechanics of the PH-LDR of seed 000 (pneumatic-driven, horizontal-structure linear
// delta robot): kinematics (seed 000 eqs 1-23) and the coupled rigid-body dynamics of three
// carriages and a translating platform. Pure math, no runtime types, no allocation (Eigen fixed
// size). This is the plant's own copy, deliberately independent of the controller-side kinematics
// blocks, so that a kinematics bug on one side is not hidden by the same bug on the other.
//
// Geometry (seed 000 eqs 1-2, Table 1): u_i = [cos((i-1)120 deg), sin((i-1)120 deg), 0],
// carriage joint A_i = q_i u_i, platform joint B_i = p + r u_i, arm |B_i - A_i| = l.
// With w_i = B_i - A_i = p + (r - q_i) u_i the closure (eq 3) is phi_i = w_i.w_i - l^2 = 0.
//
// Inverse kinematics (eq 7/9; eq 7 takes the positive root although the text before it says
// "negative" — the positive root is the assembled one, q_i > x + r for arm 1):
//   q_i = r + u_i.p + sqrt(l^2 - |p|^2 + (u_i.p)^2)
// Forward kinematics: eqs (12), (13), (15) (z < 0, the platform hangs below the base).
// Jacobian (eqs 16-21): J = dq/dp = D^-1 H with D = diag(w_i.u_i), H rows w_i^T (the paper's
// D and H carry a common factor 2 that cancels; its h32 entry reads q2 where q3 is right,
// which follows from differentiating the third line of eq 8).
#include <Eigen/Dense>

namespace plcrt::plants {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct LdrGeometry {
  double r = 0.060;  // platform joint radius [m], seed 000 Table 1
  double l = 0.670;  // arm length [m], seed 000 Table 1
};

// Unit vector of rail i (0-based), seed 000 eq (1). cos/sin of 0, 120, 240 degrees as constants,
// inline: it is called several times in every RK stage.
inline Vec3 ldr_rail(int i) {
  constexpr double h = 0.86602540378443864676;  // sqrt(3)/2
  switch (i) {
    case 0: return Vec3(1.0, 0.0, 0.0);
    case 1: return Vec3(-0.5, h, 0.0);
    default: return Vec3(-0.5, -h, 0.0);
  }
}

// Inverse kinematics; false when p is out of reach (negative root argument).
bool ldr_ik(const LdrGeometry& g, const Vec3& p, Vec3& q);
// Forward kinematics, seed 000 eqs (12), (13), (15); false at the singularity of eq (25)
// (denominator zero) or when no real z exists.
bool ldr_fk(const LdrGeometry& g, const Vec3& q, Vec3& p);
// J = dq/dp at (q, p) (a consistent pair), seed 000 eq (21) with h32 corrected.
Mat3 ldr_jacobian(const LdrGeometry& g, const Vec3& q, const Vec3& p);

// Lumped masses (the standard approximation for a rod with spherical ends: half of each arm's
// mass moves with its carriage, half with the platform).
struct LdrMasses {
  double carriage = 1.0;  // slider + carriage per axis [kg]
  double arm = 0.2;       // one arm [kg]
  double platform = 0.5;  // platform incl. payload [kg]
  double gravity = 9.80665;
  double carriage_eff() const { return carriage + 0.5 * arm; }
  double platform_eff() const { return platform + 1.5 * arm; }
};

// Coupled dynamics. Generalized coordinates q (carriages on horizontal rails; gravity does no
// work on them). With K = J^-1 = dp/dq, pdot = K qdot, pddot = K qddot + Kdot qdot, the kinetic
// energy T = 1/2 m_c qdot^T qdot + 1/2 m_P |pdot|^2 and potential V = m_P g z give by Lagrange
// (equivalently by virtual work, F . dq = generalized force):
//   (m_c I + m_P K^T K) qddot = F - m_P K^T (Kdot qdot + g e_z)                       (D1)
// Kdot qdot comes from differentiating the closure twice instead of differentiating K:
//   w_i.(pddot - qddot_i u_i) + |pdot - qdot_i u_i|^2 = 0
// so W pddot = Dw qddot - c with W rows w_i^T, Dw = diag(w_i.u_i), c_i = |pdot - qdot_i u_i|^2,
// i.e. K = W^-1 Dw and Kdot qdot = -W^-1 c.                                             (D2)
struct LdrDynamics {
  Mat3 M;     // m_c I + m_P K^T K (symmetric positive definite away from singularities)
  Vec3 bias;  // m_P K^T (Kdot qdot + g e_z): velocity and gravity terms on the left of (D1)
  Mat3 K;     // dp/dq
  Vec3 pdot;  // platform velocity
};
// Evaluates (D1)/(D2) at a consistent (q, p) and qdot; false near a singularity.
bool ldr_dynamics(const LdrGeometry& g, const LdrMasses& m, const Vec3& q, const Vec3& p, const Vec3& qdot,
                  LdrDynamics& out);

// Mechanical energy T + V (platform height measured from z = 0, the base plane).
double ldr_mechanical_energy(const LdrMasses& m, const Vec3& qdot, const Vec3& pdot, const Vec3& p);

}  // namespace plcrt::plants
