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

void BM_PhLdrWithPController(benchmark::State& state) {
  PhLdrConfig cfg;
  cfg.substeps = static_cast<int>(state.range(0));
  cfg.order = static_cast<int>(state.range(1));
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
BENCHMARK(BM_PhLdrWithPController)->Args({4, 2})->Args({5, 4})->ArgNames({"substeps", "order"});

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

void BM_MusclePlatform(benchmark::State& state) {
  MusclePlatformConfig cfg;
  cfg.substeps = static_cast<int>(state.range(0));
  MusclePlatformPlant plant("mp", cfg, 1e-3);
  auto buf = bind_all(plant);
  const auto cmd = static_cast<std::size_t>(plant.channel_index("pressure_cmd"));
  buf[cmd] = {1e5, 1e5, 1e5, 3.5e5};
  for (auto _ : state) {
    io_read(plant, {}, buf);
    io_write(plant, {}, buf);
  }
  state.counters["rt_factor"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MusclePlatform)->Arg(5)->Arg(10)->ArgName("substeps");

}  // namespace

BENCHMARK_MAIN();
