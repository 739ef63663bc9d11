#pragma once
// emulator.ph_ldr: the PH-LDR of seed 000 as an I/O module. Three Festo DGC-25-500 rod-less
// cylinders on MPYE valves drive the carriages of a linear delta robot (ldr_mechanics.hpp); the
// chamber pressures follow Richer & Hurmuzlu 2000 with ISO 6358 valve flow
// (plcrt/io/physics/pneumatics.hpp); friction is Stribeck with stick/slip. read() integrates one
// base period in fixed substeps (Heun, see PhLdrConfig::order) with the valve commands latched by
// the previous write().
// A ModuleBase: `health` (1 + N elements), `fault_policy` on valve_cmd (safe value 5 V = closed
// centre); a non-finite state marks valve_cmd's device lost (health 4), and the policy acts on it.
#include <Eigen/Dense>
#include <array>
#include <random>

#include "plcrt/io/devices/sensors.hpp"
#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/plants/ldr_mechanics.hpp"
#include "plcrt/io/plants/pneumatic_axis.hpp"
#include "plcrt/io/module_base.hpp"

namespace plcrt::plants {

// A value-initialised config is the simplest model (fixed exponents, the ideal valve, ideal
// sensors), for unit tests that isolate one effect. The module's parameters default to the
// corrected models instead (plant_util.cpp: energy chambers, the device valve at 2.75e-8,
// SDE1), and that is what every diagram runs.
struct PhLdrConfig {
  LdrGeometry geometry;
  LdrMasses masses;  // platform includes the payload
  CylinderGeometry cylinder;
  MpyeValve valve;  // the ideal valve (valve_model: ideal)
  // valve_model: mpye, the device model shared with emulator.cylinder (spool dynamics, overlap,
  // land leakage, NI 9263 command); its C_max and b are `valve`'s.
  bool device_valves = false;
  dev::MpyeParams valve_device;
  // pressure_sensors: sde1, the chamber pressures through the SDE1 model (3 ms lag, noise) and
  // the NI 9215's 16 bits, as emulator.cylinder reads them; else the true pressures.
  bool pressure_sensors = false;
  // Seal friction at the reference temperature 24 degC, forward (+q) and backward values
  // (seed 000 before eq (31): they differ; no numbers given, so equal by default).
  phys::StribeckFriction friction{50.0, 50.0, 35.0, 35.0, 11.6, 11.6, 0.01, 0.0, 297.15};
  double friction_temp_coeff = 0.01;  // relative friction change per K above 24 degC (assumed)
  phys::Polytropic poly;
  // Chambers with their gas temperature as a state (phys::chamber_energy_rates: mass- and
  // energy-conserving, heat exchanged with the wall) instead of the fixed exponents of `poly`.
  bool energy_chambers = false;
  phys::ChamberHeat heat;
  double temperature = 297.15;        // ambient = supply = wall temperature (and the gas's with `poly`) [K]
  double supply_abs = 6e5 + phys::kAtmosphere;
  double atmosphere = phys::kAtmosphere;
  double q_min = 0.065;               // [m] seed 000 §3.3: minimum q from the 130 mm chain
  Vec3 initial_p{0.0, 0.0, -0.6425};
  // Integration: `substeps` fixed steps per base period of Heun's method (order 2) or classical
  // RK4 (order 4). The error of one 1 ms period against RK4 at 10 us, from the states of the
  // star seed run (tests/plants/integration_error_test.cpp, docs/plants.md "Integration"), is
  // the stick/slip switching's, decided once per step: first order in h for the velocity, and
  // the same for both schemes at the same step (h = 0.25 ms: q 0.171 / 0.177 um, 0.68 / 0.71 Pa).
  // So the cheaper Heun, at h = 0.25 ms: q 0.17 um (a sixth of the 1 um encoder step), qdot
  // 0.18 mm/s, 0.68 Pa, for 8 evaluations per period where RK4 x 5 took 20 for q 0.15 um.
  // Stable: h lambda ~ 0.5 for the stiffest chamber (laminar flow, smallest volume, lambda ~
  // 1.9e3 1/s; Heun's bound is 2), and h w = 0.34 for the end stops (w ~ 1.35e3 rad/s, damping
  // ratio 0.67).
  int order = 2;
  int substeps = 4;
  double encoder_resolution = 1e-6;   // [m] seed 000 §2
  double temperature_noise = 0.05;    // [K] std dev of the reading (assumed, Pt100 class A band)
  unsigned long long seed = 1;
};

class PhLdrPlant final : public ModuleBase {
 public:
  // State: q(3), qdot(3), pA(3), pB(3), cumulative net mass into A(3), into B(3), gas
  // temperatures TA(3), TB(3) (constant at cfg.temperature unless energy_chambers).
  using State = Eigen::Matrix<double, 24, 1>;

  // The module (base period from ctx, fault_policy from p).
  PhLdrPlant(std::string name, const PhLdrConfig& cfg, const ParamSet& p, const IoContext& ctx, Diagnostics& d);
  // For tests and benchmarks: no parameters (fault_policy safe).
  PhLdrPlant(std::string name, const PhLdrConfig& cfg, double base_period);

  std::vector<std::pair<std::string, std::string>> derived() const override;

  // For tests and benchmarks (not the scan path of a diagram): set commands directly, step the
  // physics, inspect the truth.
  void set_commands(const Vec3& u) { u_ = u; }
  const Vec3& commands() const { return u_; }  // what the valve models get (after policy, clamp)
  bool advance(double dt);  // integrates dt in cfg.substeps steps; false on a numerical fault
  const State& state() const { return x_; }
  State& mutable_state() { return x_; }
  // Puts the plant in state x as advance() would have left it: an axis at exactly zero speed
  // sticks (when it can), a moving one slides in its direction of motion. Platform from the FK.
  // For measuring the integration against a reference from the states of a recorded run.
  void set_state(const State& x);
  Vec3 q() const { return x_.segment<3>(0); }
  Vec3 qdot() const { return x_.segment<3>(3); }
  Vec3 platform() const { return p_; }
  Vec3 platform_velocity() const;
  // Sum over chambers of p V / (alpha - 1): the polytropic potential, or with energy_chambers
  // the internal energy m c_v T = p V / (k - 1).
  double gas_energy() const;
  double mechanical_energy() const;  // kinetic + gravity potential
  double chamber_mass(int axis, int side) const;  // side 0 = A, 1 = B
  const PhLdrConfig& config() const { return cfg_; }
  std::array<bool, 3> stuck() const { return stuck_; }
  // The integration left the workspace or became non-finite (latched until reset()).
  bool state_lost() const { return lost_; }

 protected:
  void sample(const ScanInfo& si) override;
  void apply(const ScanInfo& si) override;
  void on_reset() override;

 private:
  struct AxisRates {
    Vec3 F, dpA, dpB, mA, mB, dTA, dTB;
  };
  // Everything the rates at one state need but the stick/slip switch: the platform (FK), the
  // mechanics, the cylinder forces and chamber rates.
  struct Forces {
    Vec3 p;
    LdrDynamics dyn;
    AxisRates ar;
  };
  bool forces(const State& x, Forces& f) const;
  // The state's derivative from its Forces under the current stick/slip switch (stuck_).
  bool rates(const State& x, const Forces& f, State& dx) const;
  Vec3 accelerations(const Vec3& qd, const Forces& f) const;
  bool derivative(const State& x, State& dx) const;
  bool all_stuck() const { return stuck_[0] && stuck_[1] && stuck_[2]; }
  bool generalized_force(const State& x, AxisRates& r) const;
  // The stick/slip decisions at the start of a substep, from the Forces at that state (nullptr:
  // they could not be evaluated; then only the moving axes are updated).
  void update_stick(const State& x, const Forces* f);
  void publish();

  PhLdrConfig cfg_;
  double base_period_;
  phys::ChamberWall wall_;  // the chambers' wall area for the heat exchange (energy chambers)
  double friction_scale_;
  State x_, x0_;
  Vec3 p_ = Vec3::Zero();  // platform position consistent with x_ (FK)
  Vec3 u_ = Vec3::Constant(5.0);
  std::array<bool, 3> stuck_{};
  std::array<double, 3> slide_dir_{};  // sign of the sliding friction during a substep
  bool lost_ = false;
  ValveBank<3> valves_;
  // The valves' ports over the current substep (the spools move once per substep), for every
  // stage's generalized_force().
  std::array<phys::ValvePorts, 3> ports_{};
  std::array<dev::PressureSensor, 6> sensors_{};  // A1 B1 A2 B2 A3 B3
  dev::Noise sensor_noise_;
  dev::Converter adc_ = dev::ni9215_adc();
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  int ch_cmd_, ch_q_, ch_temp_, ch_pressure_, ch_true_q_, ch_true_p_, ch_true_qdot_;
};

}  // namespace plcrt::plants
