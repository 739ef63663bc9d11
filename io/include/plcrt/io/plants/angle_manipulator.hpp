#pragma once
// emulator.angle_manipulator: the angle manipulator drive of seed 002 §2 (Fig. 1, eq 2.1.1).
// An arm of length L carrying a gripper with an object of mass m turns in the horizontal plane,
// driven through a gear of lever l (pinion radius) by two double-acting cylinders, each on its
// own MPYE valve. The extraction of eq (2.1.1) is ambiguous about V; derived here from the
// mechanism: piston displacement x = x_mid + l phi for both cylinders (racks on opposite sides
// of the pinion, chambers connected so that both push the same way), torque
// l A (pA1 - pB1 + pA2 - pB2), inertia J = m L^2 + J_arm, chambers by Richer & Hurmuzlu 2000.
// Linearized at mid-stroke with every chamber at P and an isothermal exponent this is exactly
// eq (2.1.1)/(2.1.2): phi'' = p 2 A l/(m L^2), p' = -2 P A l phi'/V + ..., with p the pressure
// difference of one cylinder and V the volume of ONE chamber at mid-stroke (not the full
// cylinder volume as the extracted text says; the factor is checked by a test).
// A ModuleBase: `health` (1 + N elements), `fault_policy` on valve_cmd (safe 5 V); a non-finite
// state restarts from the initial state and marks valve_cmd's device lost (health 4).
#include <Eigen/Dense>
#include <array>
#include <random>

#include "plcrt/io/devices/sensors.hpp"
#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/plants/pneumatic_axis.hpp"
#include "plcrt/io/module_base.hpp"

namespace plcrt::plants {

struct AngleManipulatorConfig {
  double mass = 5.0;           // m [kg] gripper + object (assumed)
  double arm_length = 0.5;     // L [m] (assumed)
  double arm_inertia = 0.0;    // J_arm [kg m^2] beyond m L^2 (assumed 0: point mass)
  double lever = 0.03;         // l [m] pinion radius (assumed)
  CylinderGeometry cylinder{8.042e-4, 0.1, 1e-5};  // 32 mm bore, 100 mm stroke (assumed)
  double viscous = 0.5;        // f(phi') = c phi' / J, c [N m s] (assumed)
  // Seal friction of each cylinder (Stribeck with stiction, forward = +phi), on top of `viscous`.
  phys::StribeckFriction friction;  // zero by default, see docs/plants.md
  MpyeValve valve;
  phys::Polytropic poly;
  bool energy_chambers = false;  // gas temperatures as states (see PhLdrConfig)
  phys::ChamberHeat heat;
  bool device_valves = false;    // valve_model: mpye (see PhLdrConfig)
  dev::MpyeParams valve_device;
  bool pressure_sensors = false;  // pressure_sensors: sde1 (see PhLdrConfig)
  double temperature = 293.15;
  double supply_abs = 6e5 + phys::kAtmosphere;
  double atmosphere = phys::kAtmosphere;
  double initial_angle = 0.0;
  int substeps = 10;
  double encoder_counts = 40000;  // counts per revolution (assumed, 10000 lines x4)
  unsigned long long seed = 1;
  double inertia() const { return mass * arm_length * arm_length + arm_inertia; }
  double angle_limit() const { return 0.5 * cylinder.stroke / lever; }
};

class AngleManipulatorPlant final : public ModuleBase {
 public:
  // phi, phi', pA1, pB1, pA2, pB2, TA1, TB1, TA2, TB2 (the temperatures constant at
  // cfg.temperature unless energy_chambers)
  using State = Eigen::Matrix<double, 10, 1>;
  // The module (base period from ctx, fault_policy from p).
  AngleManipulatorPlant(std::string name, const AngleManipulatorConfig& cfg, const ParamSet& p, const IoContext& ctx,
                        Diagnostics& d);
  // For tests and benchmarks: no parameters (fault_policy safe).
  AngleManipulatorPlant(std::string name, const AngleManipulatorConfig& cfg, double base_period);

  void set_commands(double u1, double u2) { u_ = {u1, u2}; }
  bool advance(double dt);
  const State& state() const { return x_; }
  State& mutable_state() { return x_; }
  const AngleManipulatorConfig& config() const { return cfg_; }
  // The state became non-finite (latched until reset()).
  bool state_lost() const { return lost_; }

 protected:
  void sample(const ScanInfo& si) override;
  void apply(const ScanInfo& si) override;
  void on_reset() override;

 private:
  // dx, and the torque of every force but friction (for the stiction decision).
  void derivative(const State& x, State& dx, double* applied = nullptr) const;
  AngleManipulatorConfig cfg_;
  double base_period_;
  phys::ChamberWall wall_;  // the cylinders' wall area for the heat exchange (energy chambers)
  State x_, x0_;
  Eigen::Vector2d u_{5.0, 5.0};
  ValveBank<2> valves_;
  std::array<dev::PressureSensor, 4> sensors_{};  // A1 B1 A2 B2
  dev::Noise sensor_noise_;
  dev::Converter adc_ = dev::ni9215_adc();
  bool lost_ = false;
  int ch_cmd_, ch_angle_, ch_pressure_, ch_true_angle_, ch_true_rate_;
};

IoModuleType angle_manipulator_type();

}  // namespace plcrt::plants
