// Simulated seconds per wall second of one emulated cylinder (emulator.cylinder, DGC-25-500 +
// MPYE, 10 substeps) at a 1 kHz scan, through the compiler and the executor, with a sine
// command so the valve and the slider keep moving. Reported as the counter `sim_s_per_wall_s`.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/registry.hpp"
#include "plcrt/runtime/spec.hpp"

namespace {

plcrt::BlockSpec spec(const std::string& name, const std::string& type, std::vector<std::pair<std::string, std::string>> params) {
  plcrt::BlockSpec b;
  b.name = name;
  b.type = type;
  for (auto& [k, v] : params) {
    plcrt::Node n;
    plcrt::parse_flow(v, {}, n);
    b.params.push_back({k, {}, std::move(n)});
  }
  return b;
}

void BM_EmulatorCylinder1kHz(benchmark::State& state) {
  plcrt::Registry reg;
  plcrt::register_standard_blocks(reg);
  plcrt::IoRegistry io;
  plcrt::register_standard_io(io);
  plcrt::DiagramSpec s;
  s.base_period = 0.001;
  s.blocks.push_back(spec("cmd", "signal.sine", {{"amplitude", "2.5"}, {"frequency", "0.5"}, {"bias", "5"}}));
  plcrt::ModuleSpec m = spec("cyl", "emulator.cylinder", {{"substeps", std::to_string(state.range(0))}});
  plcrt::InputSpec in;
  in.port = "valve_cmd";
  in.source.block = "cmd";
  m.inputs.push_back(in);
  s.modules.push_back(std::move(m));
  plcrt::Diagnostics d;
  auto dia = plcrt::Compiler(reg, &io).compile(s, d);
  if (!dia) {
    state.SkipWithError(d.str().c_str());
    return;
  }
  plcrt::IoHost host;
  if (!host.bring_up(*dia, d)) {
    state.SkipWithError(d.str().c_str());
    return;
  }
  plcrt::Executor ex(*dia, host);
  std::int64_t scans = 0;
  for (auto _ : state) {
    ex.scan();
    ++scans;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(static_cast<double>(scans) * 0.001, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EmulatorCylinder1kHz)->Arg(10)->Arg(4)->Arg(40);

}  // namespace

BENCHMARK_MAIN();
