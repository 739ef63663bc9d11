// Real-time factor of the plant emulators: the PH-LDR module stepped at 1 kHz (Heun x 4 by
// default, RK4 x 5 as before, for comparison; args: substeps, order)
// through its I/O interface (read -> P controller per axis -> write), the way the executor runs
// it. Real-time factor = simulated time / wall time = 1 ms / (time per iteration); reported as
// the counter "rt_factor". The issue asks for >= 100 on one core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "plcrt/io/plants/angle_manipulator.hpp"
#include "plcrt/io/plants/muscle_platform.hpp"
#include "plcrt/io/plants/ph_ldr.hpp"

using namespace plcrt;
using namespace plcrt::plants;

namespace {

// The executor's boundary copies, done by hand: input images out after read(), output images
// in before write().
void io_read(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf) {
  m.read(si);
  for (std::size_t c = 0; c < m.channels().size(); ++c)
    if (m.channels()[c].dir == Direction::Input) {
      const auto img = m.image(static_cast<int>(c));
      std::copy(img.begin(), img.end(), buf[c].begin());
    }
}
void io_write(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf) {
  for (std::size_t c = 0; c < m.channels().size(); ++c)
    if (m.channels()[c].dir == Direction::Output) std::copy(buf[c].begin(), buf[c].end(), m.image(static_cast<int>(c)).begin());
  m.write(si);
}

template <class M>
std::vector<std::vector<double>> bind_all(M& m) {
  std::vector<std::vector<double>> buf;
  for (const auto& ch : m.channels()) buf.emplace_back(static_cast<std::size_t>(ch.size), ch.safe_value);
  return buf;
}

// corrected = 1: the models emulator.ph_ldr's parameters default to (energy chambers, the device
// valve at the MPYE-5-1/8-HF's 2.75e-8, SDE1 sensors), which the seed diagrams run; 0: the
// config's plain defaults (fixed exponents, the ideal valve).
void BM_PhLdrWithPController(benchmark::State& state) {
  PhLdrConfig cfg;
  cfg.substeps = static_cast<int>(state.range(0));
  cfg.order = static_cast<int>(state.range(1));
  if (state.range(2) != 0) {
    cfg.energy_chambers = true;
    cfg.device_valves = true;
    cfg.pressure_sensors = true;
    cfg.valve.C_max = 2.75e-8;
  }
  PhLdrPlant plant("ldr", cfg, 1e-3);
  auto buf = bind_all(plant);
  const auto cmd = static_cast<std::size_t>(plant.channel_index("valve_cmd"));
  const auto q = static_cast<std::size_t>(plant.channel_index("q"));
  std::int64_t k = 0;
  for (auto _ : state) {
    const ScanInfo si{k, static_cast<double>(k) * 1e-3, 1e-3};
    io_read(plant, si, buf);
    for (std::size_t i = 0; i < 3; ++i) {
      // P controller on each axis towards a slow circle of the carriages
      const double ref = 0.25 + 0.03 * std::sin(1e-3 * static_cast<double>(k) + 2.0 * static_cast<double>(i));
      buf[cmd][i] = std::clamp(5.0 + 150.0 * (ref - buf[q][i]), 0.0, 10.0);
    }
    io_write(plant, si, buf);
    ++k;
    if (plant.fault_requested()) {
      plant.reset();
      k = 0;
    }
  }
  state.counters["rt_factor"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhLdrWithPController)
    ->Args({4, 2, 0})
    ->Args({5, 4, 0})
    ->Args({4, 2, 1})
    ->ArgNames({"substeps", "order", "corrected"});

void BM_AngleManipulator(benchmark::State& state) {
  AngleManipulatorPlant plant("am", AngleManipulatorConfig{}, 1e-3);
  auto buf = bind_all(plant);
  for (auto _ : state) {
    io_read(plant, {}, buf);
    io_write(plant, {}, buf);
  }
  state.counters["rt_factor"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AngleManipulator);

// valves = 1: the muscles on their MPYE valves with 5 % braid friction (emulator.muscle_platform's
// parameter defaults); 0: pressure-lag muscles (drive: pressure). ros2 = 1: the ROS2 scheme
// (the module's default with braid friction: 3 substeps), 0: RK4.
void BM_MusclePlatform(benchmark::State& state) {
  MusclePlatformConfig cfg;
  cfg.substeps = static_cast<int>(state.range(0));
  cfg.valve_drive = state.range(1) != 0;
  cfg.integrator = state.range(2) != 0 ? MusclePlatformConfig::Integrator::Ros2 : MusclePlatformConfig::Integrator::Rk4;
  if (cfg.valve_drive) cfg.hysteresis = 0.05;
  MusclePlatformPlant plant("mp", cfg, 1e-3);
  auto buf = bind_all(plant);
  if (cfg.valve_drive) {
    buf[static_cast<std::size_t>(plant.channel_index("valve_cmd"))] = {6.0, 6.0, 6.0};
    buf[static_cast<std::size_t>(plant.channel_index("cylinder_pressure_cmd"))] = {3.5e5};
  } else {
    buf[static_cast<std::size_t>(plant.channel_index("pressure_cmd"))] = {1e5, 1e5, 1e5, 3.5e5};
  }
  for (auto _ : state) {
    io_read(plant, {}, buf);
    io_write(plant, {}, buf);
  }
  state.counters["rt_factor"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MusclePlatform)
    ->Args({5, 0, 0})
    ->Args({10, 0, 0})
    ->Args({5, 1, 0})
    ->Args({3, 1, 1})
    ->ArgNames({"substeps", "valves", "ros2"});

}  // namespace

BENCHMARK_MAIN();
