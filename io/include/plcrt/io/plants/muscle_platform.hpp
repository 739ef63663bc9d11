#pragma once
// emulator.muscle_platform: the parallel platform of seed 003 (Zuo & Tao 2016): a moving plate on
// a central cylinder (rod hinged at the plate centre, yaw held by an auxiliary fixation) and three
// Festo DMSP-40 muscles at 120 degrees between the plates. Generalized coordinates
// X = [roll theta_x, pitch theta_y, height z], plate rotation R = Rx(theta_x) Ry(theta_y).
// Muscle static force: Tondu & Lopez 2000 (devices-facts §7a),
//   F = pi r0^2 p [a (1 - k eps)^2 - b], a = 3/tan^2 alpha0, b = 1/sin^2 alpha0, eps = (L0 - L)/L0,
// tension only (F >= 0), with alpha0 and k fitted here to the DMSP-40 data: F(6 bar, eps = 0) =
// 6000 N [S31] gives alpha0 = 25.3 deg, zero force at 25 % contraction [S30] gives k = 1.446 (Δ).
// Pressures: proportional pressure valves as first-order lags p' = (p_cmd - p)/tau (time
// constants assumed; seed 003 only says the cylinder's MPPES has a tank and eq (9) is linear).
// Dynamics (Lagrange; T = 1/2 (I c^2 + Iz s^2) thx'^2 + 1/2 I thy'^2 + 1/2 m z'^2, c, s of thy):
//   (I c^2 + Iz s^2) thx'' + 2 (Iz - I) s c thx' thy' = Q_x
//   I thy'' - (Iz - I) s c thx'^2                     = Q_y
//   m z''                                           = Q_z
// with Q = -sum_i F_i dL_i/dX + (F_N - f_N - m g) e_z (virtual work).
// A ModuleBase: `health` (1 + N elements), `fault_policy` on pressure_cmd (safe 0 = vented); a
// non-finite state restarts from the initial state and marks pressure_cmd's device lost (health 4).
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "plcrt/io/plants/pneumatic_axis.hpp"
#include "plcrt/io/module_base.hpp"

namespace plcrt::plants {

struct MuscleModel {
  double r0 = 0.020;          // [m] DMSP-40 inner radius (devices-facts §7b)
  double alpha0 = 0.4416;     // [rad] 25.3 deg, fitted (see above)
  double k = 1.446;           // end-effect factor, fitted (see above)
  double length0 = 0.6;       // [m] seed 003 §5
  // The parts of the force and volume laws that depend on the parameters alone: a = 3/tan^2
  // alpha0 and b = 1/sin^2 alpha0, pi r0^2, the volume's factors and cos alpha0. For a caller that
  // evaluates them many times with the same parameters (the plant: three muscles in every RK
  // stage), so that the trigonometry is not redone; the overloads without them compute them.
  struct Coefficients {
    double a, b;
    double area;          // pi r0^2
    double volume_scale;  // pi D0^2 L0 / (4 sin^2 alpha0) (D0 = 2 r0)
    double rate_scale;    // pi D0^2 / (4 sin^2 alpha0)
    double cos_alpha0;
  };
  Coefficients coefficients() const;
  double force(double p_gauge, double length) const { return force(p_gauge, length, coefficients()); }
  double force(double p_gauge, double length, const Coefficients& c) const;
  // Gas volume of the braided muscle at a length (McKibben geometry: thread length and turns
  // constant, D0 = 2 r0 at L0): V = pi D0^2 L0 / (4 sin^2 alpha0) lambda (1 - lambda^2 cos^2
  // alpha0), lambda = L / L0; and dV/dL.
  double volume(double length) const { return volume(length, coefficients()); }
  double volume(double length, const Coefficients& c) const;
  double volume_rate(double length) const { return volume_rate(length, coefficients()); }
  double volume_rate(double length, const Coefficients& c) const;
  // Potential of the force at constant pressure, U(L) = integral of F dL (taut region only).
  double potential(double p_gauge, double length) const;
};

// Inline: the plant evaluates them three times per RK stage (and volume() and volume_rate()
// share their L / L0).
inline double MuscleModel::force(double p, double L, const Coefficients& c) const {
  const double eps = (length0 - L) / length0;
  const double s = 1.0 - k * eps;
  return std::max(0.0, c.area * std::max(p, 0.0) * (c.a * s * s - c.b));
}

inline double MuscleModel::volume(double L, const Coefficients& c) const {
  const double ca = c.cos_alpha0, lam = L / length0;
  return c.volume_scale * lam * (1.0 - lam * lam * ca * ca);
}

inline double MuscleModel::volume_rate(double L, const Coefficients& c) const {
  const double ca = c.cos_alpha0, lam = L / length0;
  return c.rate_scale * (1.0 - 3.0 * lam * lam * ca * ca);
}

struct MusclePlatformConfig {
  MuscleModel muscle;
  double base_radius = 0.2;    // [m] attachment radius on the fixed plate (assumed)
  double plate_radius = 0.2;   // [m] attachment radius on the moving plate (assumed)
  double plate_mass = 10.0;    // [kg] moving plate + connector (assumed)
  double piston_mass = 1.0;    // [kg] m_N, piston + rod (assumed)
  double plate_inertia = 0.16; // I = I_xx = I_yy [kg m^2] (assumed: disc 0.25 m, m R^2/4 ... rounded)
  double plate_inertia_z = 0.32;
  double cylinder_area = 5.027e-3;  // 80 mm bore, seed 003 §5
  double z_min = 0.40, z_max = 0.65; // [m] stroke 0.25 m, seed 003 §5 (mounting assumed)
  double tau_muscle = 0.05, tau_cylinder = 0.2;  // [s] (assumed)
  double muscle_damping = 200.0;     // [N s/m] along each muscle (assumed)
  double cylinder_friction = 20.0;   // [N] Coulomb, regularized over 1 mm/s (assumed)
  double cylinder_viscous = 50.0;    // [N s/m] (assumed)
  double rotational_damping = 2.0;   // [N m s] joint (assumed)
  double supply_gauge = 6e5;
  // drive: valves. The muscles on MPYE proportional directional valves (seed 003 §2: "three MPYE
  // proportional directional overlapped valves", eq (8); port A to the muscle, the device model
  // of devices/mpye.hpp), their gas by the energy chamber model (pneumatics.hpp; seed 003 eq (6)
  // is its polytropic form) in the muscle's own volume V(L); the cylinder stays on its pressure
  // valve (eq (9)). Else (drive: pressure) every pressure follows its command as a lag.
  bool valve_drive = false;
  dev::MpyeParams muscle_valve;
  phys::ChamberHeat heat;
  double temperature = 293.15;       // supply, ambient and wall [K]
  double muscle_dead_volume = 2e-5;  // [m^3] fitting and tube per muscle (assumed)
  // Braid friction (the muscle's hysteresis, described by the surveys [S38]): a force
  // h pi r0^2 p (a - b) opposing the length change, smoothed over 1 mm/s; h assumed.
  double hysteresis = 0.0;  // (the surveys [S38] report it for braided muscles; no DMSP-40 number found)
  double gravity = 9.80665;
  Eigen::Vector3d initial_pose{0.0, 0.0, 0.40};
  // Integration steps per base period. Without braid friction the model is smooth, and RK4's
  // order pays (its error falls as h^4): replaying the parallel platform seed's pressure
  // commands, the largest pose error against RK4 at 50 us
  // is 3e-3 / 0.027 urad (roll / pitch) and 0.019 um (height) at 5 substeps (0.2 ms), below a
  // thousandth of the quantization (tests/plants/integration_error_test.cpp, docs/plants.md).
  // 2 substeps would still be 0.9 urad and 0.57 um, but that is enough to flip a quantized pose
  // reading somewhere in the 50 s and move the seed's metrics by 2 urad; at 5 they move by 1e-14.
  // With braid friction, ROS2 (below) at 3 substeps (0.33 ms): on the valve-driven seed's commands
  // it is more accurate than RK4 at 5 on every pose coordinate, at a third of RK4's derivative
  // evaluations (docs/plants.md). The module's `substeps: 0` takes the scheme's default.
  static constexpr int kRk4Substeps = 5, kRos2Substeps = 3;
  int substeps = kRk4Substeps;
  // The scheme of those substeps. Rk4: classical RK4. Ros2: the two-stage linearly implicit
  // Rosenbrock-W method ROS2 (Verwer, Spee, Blom, Hundsdorfer, SIAM J. Sci. Comput. 20(4), 1999,
  // eq. 2.2), whose matrix W = I - gamma h J takes only the stiff part J of the Jacobian: the
  // velocities' damping by the braid friction, the muscles' and cylinder's viscous and Coulomb
  // friction and the joints (Damping below). ROS2 is second order for any W (a W-method) and
  // L-stable with the exact J; the braid friction's tanh over 1 mm/s is a damper of ~1.5e5 N s/m
  // per muscle, which puts RK4 at 0.2 ms on its stability bound (docs/plants.md: the study).
  enum class Integrator { Rk4, Ros2 };
  Integrator integrator = Integrator::Rk4;
  double angle_resolution = 1e-4, height_resolution = 1e-5;  // sensor quantization (assumed)
};

class MusclePlatformPlant final : public ModuleBase {
 public:
  // thx, thy, z, rates (3), p1 p2 p3 pN (gauge), muscle gas temperatures T1 T2 T3 (constant at
  // cfg.temperature unless valve_drive)
  using State = Eigen::Matrix<double, 13, 1>;
  // The module (base period from ctx, fault_policy from p).
  MusclePlatformPlant(std::string name, const MusclePlatformConfig& cfg, const ParamSet& p, const IoContext& ctx,
                      Diagnostics& d);
  // For tests and benchmarks: no parameters (fault_policy safe).
  MusclePlatformPlant(std::string name, const MusclePlatformConfig& cfg, double base_period);

  void set_commands(const Eigen::Vector4d& p) { cmd_ = p; }
  bool advance(double dt);
  const State& state() const { return x_; }
  State& mutable_state() { return x_; }
  // Read only: the constants of the derivative are computed from it once, at construction.
  const MusclePlatformConfig& config() const { return cfg_; }
  // Muscle lengths and dL/dX (rows) at a pose.
  void muscle_geometry(const Eigen::Vector3d& X, Eigen::Vector3d& L, Eigen::Matrix3d& dLdX) const;
  // Kinetic + gravity + muscle (at current pressures) + cylinder potential: conserved with all
  // damping off and pressures constant.
  double total_energy() const;
  // The state became non-finite (latched until reset()).
  bool state_lost() const { return lost_; }
  // The generalized mass (diagonal: the dynamics' inertia terms without their Coriolis parts)
  // and the damping D = -dQ/dV of the velocities at a state: what ROS2's W is made of.
  struct Damping {
    Eigen::Vector3d mass;
    Eigen::Matrix3d D;
  };
  // For tests: the state's derivative, and its Damping, at x under the current commands (drive:
  // valves: the valves' ports of the last substep).
  State rate_at(const State& x, Damping* damping = nullptr) const {
    State dx;
    derivative(x, dx, damping);
    return dx;
  }

 protected:
  void sample(const ScanInfo& si) override;
  void apply(const ScanInfo& si) override;
  void on_reset() override;

 private:
  // With `damping`, also D and the mass at x (the RK4 path passes none and keeps its bits).
  void derivative(const State& x, State& dx, Damping* damping = nullptr) const;
  void rk4_substep(double h);
  void ros2_substep(double h);
  // muscle_geometry(), also returning cos and sin of the pitch (the dynamics need them too).
  void geometry(const Eigen::Vector3d& X, Eigen::Vector3d& L, Eigen::Matrix3d& dLdX, double& cy, double& sy) const;
  MusclePlatformConfig cfg_;
  // What the derivative needs of cfg_ that depends on cfg_ alone, computed once by the same
  // expressions as before (so the results are the same bit for bit): the derivative runs 20 times
  // a scan (RK4 x 5), and these took trigonometry and square roots each time.
  struct Constants {
    MuscleModel::Coefficients muscle;
    double hysteresis_scale = 0.0;  // hysteresis pi r0^2, multiplied in the force law's order
    double a_minus_b = 0.0;
    std::array<Eigen::Vector3d, 3> plate_attach, base_attach;  // attachment points, plate and base frame
    phys::ChamberWall wall;         // the muscle as a chamber of bore pi r0^2
    double sqrt_t0_ambient = 1.0;   // sqrt(T0 / temperature), the inflows' ISO 6358 factor
  };
  Constants k_;
  // The valves' ports over the current substep: the spools move once per substep, so every RK
  // stage of it sees the same ports.
  std::array<phys::ValvePorts, 3> ports_{};
  double base_period_;
  State x_, x0_;
  Eigen::Vector4d cmd_ = Eigen::Vector4d::Zero();  // pressures, or valve volts 1..3 + cylinder pressure
  ValveBank<3> valves_;
  bool lost_ = false;
  int ch_cmd_, ch_cyl_cmd_ = -1, ch_pose_, ch_len_, ch_pressure_, ch_true_pose_;
};

IoModuleType muscle_platform_type();

}  // namespace plcrt::plants
