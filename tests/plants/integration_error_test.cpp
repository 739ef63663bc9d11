// The fixed-step integration of the plant emulators against a reference integration of the same
// model, along their seed runs (docs/plants.md "Integration"); the measured errors are written
// down there and next to each plant's default step.
// emulator.ph_ldr: the seed's closed loop (ph_ldr_star.yaml, 13 s) is simulated once and traced;
// from the state of every 4th scan and the valve commands of that scan, one base period is
// integrated with the default scheme and with RK4 at 100 substeps (10 us, the reference), and the
// largest difference over the run is the error of one period. Over a whole run the closed loop
// does not add these errors up: the encoder feedback pulls the state back every scan; what it
// does instead is diverge from any other run by the sensitivity of stick-slip to the 1 um
// quantization (docs/plants.md).
// emulator.angle_manipulator: as the PH-LDR, one period from the states of its seed run.
// emulator.muscle_platform: see replay_error() and valve_replay_errors().
// emulator.cylinder: see cylinder_period_error().
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "harness.hpp"
#include "plcrt/io/devices/valve_ports.hpp"
#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/io/physics/cylinder_presets.hpp"
#include "plcrt/io/plants/angle_manipulator.hpp"
#include "plcrt/io/plants/muscle_platform.hpp"
#include "plcrt/io/plants/ph_ldr.hpp"

using namespace plcrt;
using namespace plcrt::plants;

namespace {

struct Errors {
  double q = 0, qdot = 0, pressure = 0;
};

// One period from each traced state with `substeps` against the reference; rows: t, cmd.y (3),
// robot.true_q (3), robot.true_qdot (3), robot.pressure (6, gauge).
Errors one_period_errors(const std::vector<std::vector<double>>& rows, int substeps, int order = 4) {
  // The module's friction and 24 degC, as ph_ldr_star.yaml runs. The chambers and the valve are
  // the config's fixed-exponent, ideal ones: the states replayed here are (q, qdot, p) of the
  // trace, and the energy model's temperatures and the device valve's spool are not traced. The
  // energy chambers are held to the first law by the mass- and energy-balance tests instead.
  PhLdrConfig cfg;
  PhLdrConfig ref_cfg = cfg;
  cfg.substeps = substeps;
  cfg.order = order;
  ref_cfg.substeps = 100;
  PhLdrPlant plant("p", cfg, 1e-3), ref("r", ref_cfg, 1e-3);
  Errors e;
  for (std::size_t k = 0; k < rows.size(); k += 4) {
    const auto& r = rows[k];
    PhLdrPlant::State x = PhLdrPlant::State::Zero();
    for (int i = 0; i < 3; ++i) {
      x[i] = r[4 + static_cast<std::size_t>(i)];
      x[3 + i] = r[7 + static_cast<std::size_t>(i)];
      x[6 + i] = r[10 + 2 * static_cast<std::size_t>(i)] + cfg.atmosphere;
      x[9 + i] = r[11 + 2 * static_cast<std::size_t>(i)] + cfg.atmosphere;
    }
    const Vec3 u(std::clamp(r[1], 0.0, 10.0), std::clamp(r[2], 0.0, 10.0), std::clamp(r[3], 0.0, 10.0));
    plant.set_state(x);
    ref.set_state(x);
    plant.set_commands(u);
    ref.set_commands(u);
    EXPECT_TRUE(plant.advance(1e-3));
    EXPECT_TRUE(ref.advance(1e-3));
    const PhLdrPlant::State d = plant.state() - ref.state();
    e.q = std::max(e.q, d.segment<3>(0).cwiseAbs().maxCoeff());
    e.qdot = std::max(e.qdot, d.segment<3>(3).cwiseAbs().maxCoeff());
    e.pressure = std::max(e.pressure, d.segment<6>(6).cwiseAbs().maxCoeff());
  }
  return e;
}

// The trace of a seed diagram's closed-loop run, rows of numbers (t first), header dropped.
std::vector<std::vector<double>> seed_trace(const std::string& seed, const std::string& signals) {
  const std::string src = std::string(PLCRT_SOURCE_DIR) + "/diagrams/seeds/" + seed + ".yaml";
  const auto out = std::filesystem::temp_directory_path() / ("plcrt_int_err_" + std::to_string(::getpid()) + ".csv");
  const auto r = plcrt::testing::cli({"sim", src, "-q", "--trace", out.string(), "--signals", signals});
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<std::vector<double>> rows;
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) row.push_back(std::stod(c));
    rows.push_back(std::move(row));
  }
  std::filesystem::remove(out);
  std::filesystem::remove(out.string() + ".meta.json");
  return rows;
}

// The muscle platform is smooth (no stick/slip; its Coulomb friction is a tanh) and publishes no
// velocities, so its error is that of the whole run: the seed's pressure commands replayed open
// loop from its initial pose, `substeps` RK4 steps per period against 20 (50 us; RK4's error
// falls as h^4 here: 5 -> 10 substeps divided it by 13..16, so 20 is ~1e-10 off). Largest
// deviation of roll, pitch [rad] and height [m] over the 50 s.
Eigen::Vector3d replay_error(const std::vector<std::vector<double>>& rows, int substeps) {
  MusclePlatformConfig cfg;
  cfg.initial_pose = {0.0, 0.13962634, 0.55};  // parallel_platform_cciarc.yaml
  MusclePlatformConfig ref_cfg = cfg;
  cfg.substeps = substeps;
  ref_cfg.substeps = 20;
  MusclePlatformPlant plant("p", cfg, 1e-3), ref("r", ref_cfg, 1e-3);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (const auto& r : rows) {
    Eigen::Vector4d u;
    for (int i = 0; i < 4; ++i) u[i] = std::clamp(r[1 + static_cast<std::size_t>(i)], 0.0, cfg.supply_gauge);
    plant.set_commands(u);
    ref.set_commands(u);
    EXPECT_TRUE(plant.advance(1e-3));
    EXPECT_TRUE(ref.advance(1e-3));
    e = e.cwiseMax((plant.state().head<3>() - ref.state().head<3>()).cwiseAbs());
  }
  return e;
}

// One period of the angle manipulator from each traced state with `substeps` RK4 steps against
// RK4 at 100 (10 us); rows: t, cmd.y (2), true_angle, true_rate, pressure (4, gauge). Largest
// error of angle [rad], rate [rad/s], pressure [Pa].
Eigen::Vector3d angle_period_error(const std::vector<std::vector<double>>& rows, int substeps) {
  AngleManipulatorConfig cfg;
  cfg.cylinder.area = std::numbers::pi * 0.032 * 0.032 / 4.0;  // the module's, from its 32 mm bore
  AngleManipulatorConfig ref_cfg = cfg;
  cfg.substeps = substeps;
  ref_cfg.substeps = 100;
  AngleManipulatorPlant plant("p", cfg, 1e-3), ref("r", ref_cfg, 1e-3);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    AngleManipulatorPlant::State x;
    const double T = cfg.temperature;  // the gas temperatures (constant: fixed-exponent chambers)
    x << r[3], r[4], r[5] + cfg.atmosphere, r[6] + cfg.atmosphere, r[7] + cfg.atmosphere, r[8] + cfg.atmosphere, T, T, T, T;
    for (AngleManipulatorPlant* m : {&plant, &ref}) {
      m->mutable_state() = x;
      m->set_commands(std::clamp(r[1], 0.0, 10.0), std::clamp(r[2], 0.0, 10.0));
      EXPECT_TRUE(m->advance(1e-3));
    }
    const AngleManipulatorPlant::State d = (plant.state() - ref.state()).cwiseAbs();
    e = e.cwiseMax(Eigen::Vector3d(d[0], d[1], d.segment<4>(2).maxCoeff()));
  }
  return e;
}

// The valve-driven platform with braid friction (the module's defaults), where the braid's tanh
// over 1 mm/s is a stiff damper: the flow-inverting seed's valve commands (its first 10 s)
// replayed open loop on a reference, RK4 at 100 substeps (10 us; its own one-period errors
// against RK4 at 400 are under a three-hundredth of the default's). From every period's reference state, one
// period with the candidate (its own spools, stepped per substep as it runs them): the largest
// pose [rad, rad, m] and rate [rad/s, rad/s, m/s] errors. And the replay run by the candidate on
// its own: the global pose error (stick/slip turns local errors into drift; first order in the
// step, as the ports are held over a substep).
struct PlatformErrors {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero(), rate = Eigen::Vector3d::Zero(), global = Eigen::Vector3d::Zero();
};

MusclePlatformConfig valve_platform(MusclePlatformConfig::Integrator scheme, int substeps) {
  MusclePlatformConfig cfg;  // the module's valve drive with its default parameters
  cfg.initial_pose = {0.0, 0.13962634, 0.55};
  cfg.valve_drive = true;
  cfg.hysteresis = 0.05;
  cfg.heat.h = 30;
  cfg.muscle_valve.flow.C_max = 2.75e-8;
  cfg.integrator = scheme;
  cfg.substeps = substeps;
  return cfg;
}

std::vector<PlatformErrors> valve_replay_errors(const std::vector<std::vector<double>>& rows,
                                                const std::vector<std::pair<MusclePlatformConfig::Integrator, int>>& cands) {
  using I = MusclePlatformConfig::Integrator;
  MusclePlatformPlant ref("r", valve_platform(I::Rk4, 100), 1e-3);
  std::vector<std::unique_ptr<MusclePlatformPlant>> run, step;
  for (const auto& [scheme, n] : cands) {
    run.push_back(std::make_unique<MusclePlatformPlant>("g", valve_platform(scheme, n), 1e-3));
    step.push_back(std::make_unique<MusclePlatformPlant>("l", valve_platform(scheme, n), 1e-3));
  }
  std::vector<PlatformErrors> e(cands.size());
  for (const auto& r : rows) {
    const Eigen::Vector4d u(r[1], r[2], r[3], r[4]);
    const MusclePlatformPlant::State x0 = ref.state();
    ref.set_commands(u);
    EXPECT_TRUE(ref.advance(1e-3));
    for (std::size_t c = 0; c < cands.size(); ++c) {
      run[c]->set_commands(u);
      EXPECT_TRUE(run[c]->advance(1e-3));
      e[c].global = e[c].global.cwiseMax((run[c]->state().head<3>() - ref.state().head<3>()).cwiseAbs());
      step[c]->mutable_state() = x0;
      step[c]->set_commands(u);
      EXPECT_TRUE(step[c]->advance(1e-3));
      const MusclePlatformPlant::State d = step[c]->state() - ref.state();
      e[c].pose = e[c].pose.cwiseMax(d.head<3>().cwiseAbs());
      e[c].rate = e[c].rate.cwiseMax(d.segment<3>(3).cwiseAbs());
    }
  }
  return e;
}

// emulator.cylinder (the rod-less stage): one base period from every `every`-th traced state of
// a seed run, `substeps` RK4 steps (with the stiction projection after each, physics/cylinder.hpp)
// against `ref_substeps`, the valve's ports held at the traced spool position over the period (the
// module moves its spool once per substep; held here, the comparison is the integrator's alone).
// The module's defaults as the rod-less seeds run them: the Origa P210 preset, seed 002's
// current valve at the module's conductance 6.2e-9, 6 bar, 20 degC, energy chambers at h = 30
// (their gas temperatures are not traced: taken at the wall's 20 degC). Rows: t, true_position,
// true_velocity, true_p_a, true_p_b (absolute), true_spool. Largest error of position [m],
// velocity [m/s], pressure [Pa].
Eigen::Vector3d cylinder_period_error(const std::vector<std::vector<double>>& rows, int substeps, int ref_substeps, std::size_t every) {
  phys::CylinderParams c = phys::origa_p210_1200();
  c.energy = true;
  c.heat.h = 30.0;
  dev::CurrentValveParams valve = phys::current5_valve();
  valve.flow.C_max = 6.2e-9;
  phys::CylinderInputs in;
  in.p_supply = 6e5 + phys::kAtmosphere;
  in.p_exhaust = phys::kAtmosphere;
  in.temperature = 293.15;
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < rows.size(); k += every) {
    const auto& r = rows[k];
    phys::CylinderState x;
    x.x = r[1];
    x.v = r[2];
    x.pa = r[3];
    x.pb = r[4];
    x.ta = x.tb = in.temperature;
    in.ports = dev::valve_ports(valve.flow, r[5]);
    const phys::CylinderState a = phys::cylinder_advance(c, in, x, 1e-3, substeps);
    const phys::CylinderState b = phys::cylinder_advance(c, in, x, 1e-3, ref_substeps);
    e = e.cwiseMax(Eigen::Vector3d(std::abs(a.x - b.x), std::abs(a.v - b.v), std::max(std::abs(a.pa - b.pa), std::abs(a.pb - b.pb))));
  }
  return e;
}

}  // namespace

TEST(PhLdrIntegration, DefaultStepIsWithinTheEncoderResolutionOfTheReference) {
  const auto rows = seed_trace("ph_ldr_star", "cmd.y,robot.true_q,robot.true_qdot,robot.pressure");
  ASSERT_EQ(rows.size(), 13000u);
  ASSERT_EQ(rows[0].size(), 16u);
  const PhLdrConfig def;
  Errors heun, rk4;
  for (int o : {2, 4}) {
    const Errors e = one_period_errors(rows, def.substeps, o);
    std::cout << "order " << o << ", " << def.substeps << " substeps: one-period error q " << e.q << " m, qdot " << e.qdot
              << " m/s, pressure " << e.pressure << " Pa\n";
    (o == 2 ? heun : rk4) = e;
  }
  // Measured: q 1.01 um, qdot 0.65 mm/s, 4.4 Pa (docs/plants.md): about the 1 um encoder step;
  // 4.4 Pa is 1e-5 of the chamber pressure and under the SDE1's 10 mbar noise. (0.17 um with
  // the softer friction the star was first tuned on: the stick-slip of the module's 50 N / 35 N
  // is what the error is made of, and its maximum moves with the run's trajectory.)
  ASSERT_EQ(def.order, 2);
  EXPECT_LT(heun.q, 1.5e-6);
  EXPECT_LT(heun.pressure, 6.0);
  // Why not RK4: at the same step its error is the same (the stick/slip switching, once per
  // step, dominates both), at twice the evaluations.
  EXPECT_NEAR(rk4.q, heun.q, 0.1 * heun.q);
  EXPECT_NEAR(rk4.pressure, heun.pressure, 0.1 * heun.pressure);
  // And the step matters: half of it halves the position error at least (first order or better).
  const Errors half = one_period_errors(rows, 2 * def.substeps, 2);
  std::cout << "order 2, " << 2 * def.substeps << " substeps: one-period error q " << half.q << " m, qdot " << half.qdot
            << " m/s, pressure " << half.pressure << " Pa\n";
  EXPECT_LT(half.q, 0.5 * heun.q);
}

TEST(MusclePlatformIntegration, DefaultStepIsWellWithinTheSensorResolutionOfTheReference) {
  const auto rows = seed_trace("parallel_platform_cciarc", "p_cmd.y");
  ASSERT_EQ(rows.size(), 50000u);
  ASSERT_EQ(rows[0].size(), 5u);
  const MusclePlatformConfig def;
  // Measured (docs/plants.md): 2 substeps 0.11 / 0.90 urad, 0.57 um; 5 substeps (the default)
  // 3e-3 / 0.027 urad, 0.019 um, below a thousandth of the angle and height quantization.
  for (int n : {2, def.substeps}) {
    const Eigen::Vector3d e = replay_error(rows, n);
    std::cout << "RK4, " << n << " substeps: largest error roll " << e[0] << " rad, pitch " << e[1] << " rad, height " << e[2]
              << " m\n";
    if (n == def.substeps) {
      EXPECT_LT(e[0], 1e-3 * def.angle_resolution);
      EXPECT_LT(e[1], 1e-3 * def.angle_resolution);
      EXPECT_LT(e[2], 1e-2 * def.height_resolution);
    }
  }
}

TEST(AngleManipulatorIntegration, DefaultStepIsWellWithinTheEncoderResolutionOfTheReference) {
  const auto rows = seed_trace("angle_manipulator_lqr", "cmd.y,plant.true_angle,plant.true_rate,plant.pressure");
  ASSERT_EQ(rows.size(), 4000u);
  ASSERT_EQ(rows[0].size(), 9u);
  const AngleManipulatorConfig def;
  const double encoder_step = 2.0 * std::numbers::pi / def.encoder_counts;
  // Measured (docs/plants.md): 2 substeps 1.5e-10 rad, 13.5 Pa (h lambda near RK4's bound in the
  // laminar region of the smallest chamber); 5 substeps 4.9e-12 rad, 0.19 Pa; 10 (the default)
  // 5.6e-13 rad, 7.6e-10 rad/s, 0.010 Pa: the encoder step is 1.6e-4 rad.
  for (int n : {2, 5, def.substeps}) {
    const Eigen::Vector3d e = angle_period_error(rows, n);
    std::cout << "RK4, " << n << " substeps: one-period error angle " << e[0] << " rad, rate " << e[1] << " rad/s, pressure "
              << e[2] << " Pa\n";
    if (n == def.substeps) {
      EXPECT_LT(e[0], 1e-3 * encoder_step);
    }
  }
}

TEST(MusclePlatformIntegration, ValveDefaultBeatsRk4AtFiveSubstepsAtAThirdOfTheEvaluations) {
  auto rows = seed_trace("parallel_platform_cciarc_flowinv", "v_cmd.y,p_cyl.y");
  ASSERT_EQ(rows.size(), 50000u);
  ASSERT_EQ(rows[0].size(), 5u);
  rows.resize(10000);
  using I = MusclePlatformConfig::Integrator;
  const int n = MusclePlatformConfig::kRos2Substeps;
  const auto e = valve_replay_errors(rows, {{I::Ros2, n}, {I::Rk4, 5}, {I::Ros2, 2 * n}});
  for (std::size_t c = 0; c < e.size(); ++c)
    std::cout << (c == 1 ? "RK4, 5" : "ROS2, " + std::to_string(c == 0 ? n : 2 * n)) << " substeps: one period pose "
              << e[c].pose.transpose() << ", rate " << e[c].rate.transpose() << "; replay pose " << e[c].global.transpose() << "\n";
  const PlatformErrors &ros2 = e[0], &rk4 = e[1], &half = e[2];
  const MusclePlatformConfig def;
  // Measured (docs/plants.md), ROS2 at 3: one period 0.35 / 0.88 urad, 0.56 um (the sensors
  // quantize to 100 urad and 10 um); rates 0.31 / 0.96 mrad/s, 0.50 mm/s, where RK4 at 5, on
  // its stability bound in the stick band, is off by 12.4 / 7.1 mrad/s, 1.1 mm/s.
  EXPECT_LT(ros2.pose[0], 0.02 * def.angle_resolution);
  EXPECT_LT(ros2.pose[1], 0.02 * def.angle_resolution);
  EXPECT_LT(ros2.pose[2], 0.1 * def.height_resolution);
  for (int i = 0; i < 3; ++i) EXPECT_LT(ros2.rate[i], (i < 2 ? 0.2 : 1.0) * rk4.rate[i]) << i;
  // Over the replay, every pose coordinate drifts less than RK4's at 5 substeps.
  for (int i = 0; i < 3; ++i) EXPECT_LT(ros2.global[i], rk4.global[i]) << i;
  // And the step matters: half of it lowers every one-period error.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(half.pose[i], ros2.pose[i]) << i;
    EXPECT_LT(half.rate[i], ros2.rate[i]) << i;
  }
}

TEST(CylinderIntegration, DefaultStepIsWellWithinTheEncoderResolutionOfTheReference) {
  std::vector<std::vector<double>> rows;
  for (const char* seed : {"rodless_stage_three_phase", "rodless_stage_fuzzy"}) {
    const auto r = seed_trace(seed, "stage.true_position,stage.true_velocity,stage.true_p_a,stage.true_p_b,stage.true_spool");
    ASSERT_FALSE(r.empty());
    ASSERT_EQ(r[0].size(), 6u);
    rows.insert(rows.end(), r.begin(), r.end());
  }
  const double encoder = 20e-6;  // the seeds' encoder_resolution
  // Measured (docs/plants.md), every 4th state against 1,000 substeps: 10 substeps (the
  // module's default) 0.023 um, 0.039 mm/s, 0.31 Pa; 20 substeps 0.015 um, 0.029 mm/s, 0.11 Pa
  // (first order: the stiction projection after each step). The reference here is 250 substeps,
  // which differs from 2,000 by 1 nm, 2 um/s, 0.007 Pa: a twentieth of the default's error.
  const Eigen::Vector3d def = cylinder_period_error(rows, 10, 250, 8), half = cylinder_period_error(rows, 20, 250, 8);
  for (const auto& [n, e] : {std::pair{10, def}, std::pair{20, half}})
    std::cout << "RK4, " << n << " substeps: one-period error position " << e[0] << " m, velocity " << e[1] << " m/s, pressure "
              << e[2] << " Pa\n";
  EXPECT_LT(def[0], 5e-3 * encoder);
  EXPECT_LT(def[2], 1.0);  // Pa, of chamber pressures around 1-7 bar
  EXPECT_LT(half[0], def[0]);
  EXPECT_LT(half[1], def[1]);
}
