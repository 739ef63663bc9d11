// The cost of the CANopen path per scan, on the in-memory bus (no system calls: what the
// master and the emulated devices cost in CPU): a seed diagram in process against the same
// diagram through its `*_mem` station (master read + write: dispatch, PDO packing, SYNC,
// heartbeats; plus the emulated machine's node side), one executor scan per iteration. The
// difference is the CAN path's cost; SocketCAN's own system calls come on top (docs/canopen.md).
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"

using namespace plcrt;

namespace {

const Registry& reg() {
  static const Registry r = [] {
    Registry x;
    register_standard_blocks(x);
    return x;
  }();
  return r;
}
const IoRegistry& io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    register_standard_io(x);
    return x;
  }();
  return r;
}

struct Loaded {
  std::unique_ptr<Diagram> d;
  IoHost host;
  std::unique_ptr<Executor> ex;
};

std::unique_ptr<Loaded> load(const std::string& file) {
  Diagnostics diag;
  DiagramDoc doc;
  bool ok = false;
  if (is_station_file(file)) {
    StationSpec st;
    ok = load_station(file, st, diag) && load_diagram(st.diagram, reg(), doc, diag) && apply_station_io(st, doc.spec, diag) &&
         apply_overrides(doc.spec, st.sets, diag);
  } else {
    ok = load_diagram(file, reg(), doc, diag);
  }
  auto l = std::make_unique<Loaded>();
  if (ok) l->d = build_diagram(doc, reg(), &io(), diag);
  if (!l->d || !l->host.bring_up(*l->d, diag)) throw std::runtime_error(file + ": " + diag.str());
  l->ex = std::make_unique<Executor>(*l->d, l->host);
  return l;
}

void scan(benchmark::State& state, const char* file) {
  auto l = load(std::string(PLCRT_BENCH_SOURCE_DIR) + "/" + file);
  for (auto _ : state) {
    l->ex->scan();
    if (l->ex->fault().active) l->ex->clear_fault();
  }
  state.counters["rt_factor"] = benchmark::Counter(1e-3, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK_CAPTURE(scan, ph_ldr_star_in_process, "diagrams/seeds/ph_ldr_star.yaml");
BENCHMARK_CAPTURE(scan, ph_ldr_star_over_can_mem, "diagrams/can/ph_ldr_star_mem.station.yaml");
BENCHMARK_CAPTURE(scan, angle_manipulator_in_process, "diagrams/seeds/angle_manipulator_lqr.yaml");
BENCHMARK_CAPTURE(scan, angle_manipulator_over_can_mem, "diagrams/can/angle_manipulator_lqr_mem.station.yaml");

BENCHMARK_MAIN();
