// The cost of the CANopen path per scan, on the in-memory bus (no system calls: what the
// master and the emulated devices cost in CPU): a seed diagram in process against the same
// diagram through its `*_mem` station (master read + write: dispatch, PDO packing, SYNC,
// heartbeats; plus the emulated machine's node side), one executor scan per iteration. The
// difference is the CAN path's cost; SocketCAN's own system calls come on top (docs/canopen.md).
//
// `flood/N`: the angle manipulator over a shared in-memory bus while a flooder puts N frames a
// scan on it (unknown COB-IDs, TPDOs of the wrong length, remote and extended frames, short
// heartbeats): 10 a 1 ms scan is the storm of 10,000 frames/s, about what a 1 Mbit/s bus can
// carry at all (Davis et al.: 55 + 10 n bits a frame); 512 is the master's default rx_budget,
// beyond any real bus, the most a scan ever reads. Only the executor's scan is timed (the
// emulated machine's handling of the same frames is not).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/io/can/canopen_io.hpp"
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

void flood(benchmark::State& state) {
  const std::string src = PLCRT_BENCH_SOURCE_DIR;
  auto hub = can::mem_hub("bench-flood");
  Diagnostics d;
  Node root;
  can::NodeFile nf;
  const std::string node_file = src + "/diagrams/can/machines/angle_manipulator.node.yaml";
  if (!read_yaml_file(node_file, root, d) || !can::parse_node_file(root, src + "/diagrams/can/machines", nf, d) ||
      !nf.plant->configure(d) || !nf.plant->activate(d))
    throw std::runtime_error(node_file + ": " + d.str());
  can::EmulatedMachine m(std::move(nf.plant), nf.map, can::MachineOptions{});
  std::string err;
  if (!m.attach({{nf.map.buses[0], &hub->endpoint(4096)}}, 0, err)) throw std::runtime_error(err);
  const int responder = hub->add_responder([&] { m.poll(hub->time()); });
  const auto station = std::filesystem::temp_directory_path() / "plcrt_bench_flood.station.yaml";
  std::ofstream(station) << "station: bench_flood\ndiagram: " << src << "/diagrams/seeds/angle_manipulator_lqr.yaml\n"
                         << "io:\n  plant:\n    type: canopen.master\n    bus: mem:bench-flood\n    map: {include: " << src
                         << "/diagrams/can/machines/angle_manipulator.canmap.yaml}\n";
  ::setenv("PLCRT_INCLUDE_PATH", (src + "/diagrams").c_str(), 1);  // the station lives in the temp folder
  auto l = load(station.string());
  can::MemBus& evil = hub->endpoint(16);
  const auto n = static_cast<int>(state.range(0));
  std::int64_t k = 0;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      can::Frame f;
      f.id = static_cast<std::uint32_t>((k * n + i) * 7919 % 0x800);
      f.len = static_cast<std::uint8_t>(i % 9);
      f.ext = i % 10 == 3;
      f.rtr = i % 10 == 4;
      if (f.id >= 0x700 || (f.id & 0x7F) == 0) f.id = 0x7FF;  // never a real heartbeat or NMT
      (void)evil.send(f);
    }
    const auto t0 = std::chrono::steady_clock::now();
    l->ex->scan();
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (l->ex->fault().active) throw std::runtime_error("the flood faulted the diagram: " + l->ex->fault_message());
    m.poll(k * 1000000);
    ++k;
  }
  hub->remove_responder(responder);
}

}  // namespace

BENCHMARK(flood)->Arg(0)->Arg(10)->Arg(512)->UseManualTime();
BENCHMARK_CAPTURE(scan, ph_ldr_star_in_process, "diagrams/seeds/ph_ldr_star.yaml");
BENCHMARK_CAPTURE(scan, ph_ldr_star_over_can_mem, "diagrams/can/ph_ldr_star_mem.station.yaml");
BENCHMARK_CAPTURE(scan, angle_manipulator_in_process, "diagrams/seeds/angle_manipulator_lqr.yaml");
BENCHMARK_CAPTURE(scan, angle_manipulator_over_can_mem, "diagrams/can/angle_manipulator_lqr_mem.station.yaml");

BENCHMARK_MAIN();
