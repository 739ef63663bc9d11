// The scan-thread side of retain and online change, and the service-thread save:
//   capture   copying n retained integrators' state at a scan boundary (RetainCapture)
//   adopt     the swap of an online change: state, signals and forces of n carried blocks
//   encode    building the file image (service thread)
//   save      encode + write FILE.tmp + fsync + two renames + fsync of the folder
//   ./build/bench/bench_retain --benchmark_counters_tabular=true
// Numbers in docs/runtime.md ("Retained state") and the README's performance table.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <unistd.h>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/retain.hpp"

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

// n PID controllers on one constant, all retained (6 state reals each).
std::unique_ptr<Diagram> pids(int n, const char* kp = "1") {
  DiagramSpec s;
  s.name = "pids";
  auto file = std::make_shared<const std::string>("<bench>");
  SourceMark m{file, 1, 1};
  BlockSpec c;
  c.name = "c";
  c.type = "math.constant";
  c.mark = m;
  c.params.push_back({"value", m, Node::scalar("1", m)});
  s.blocks.push_back(c);
  for (int i = 0; i < n; ++i) {
    BlockSpec p;
    p.name = "p" + std::to_string(i);
    p.type = "control.pid";
    p.mark = m;
    p.params.push_back({"kp", m, Node::scalar(kp, m)});
    p.params.push_back({"ki", m, Node::scalar("1", m)});
    p.inputs.push_back({"r", -1, PortRef{"c", "y", m}});
    p.inputs.push_back({"y", -1, PortRef{"c", "y", m}});
    s.blocks.push_back(std::move(p));
  }
  s.retain.push_back({"all", m});
  Diagnostics diag;
  auto d = Compiler(reg()).compile(s, diag);
  if (!d) throw std::runtime_error(diag.str());
  return d;
}

void BM_Capture(benchmark::State& st) {
  auto d = pids(static_cast<int>(st.range(0)));
  Executor ex(*d);
  ex.scan();
  const RetainPlan plan(*d);
  RetainCapture cap(plan);
  // Manual time around the scan thread's part only (take() builds the image on the service
  // thread and makes the capture idle again for the next iteration).
  for (auto _ : st) {
    cap.request();
    const auto t0 = std::chrono::steady_clock::now();
    cap.capture(ex);
    const auto t1 = std::chrono::steady_clock::now();
    st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    (void)cap.take(1);
  }
  st.counters["blocks"] = static_cast<double>(st.range(0));
  st.counters["reals"] = static_cast<double>(plan.reals());
}
BENCHMARK(BM_Capture)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime();

void BM_Adopt(benchmark::State& st) {
  auto a = pids(static_cast<int>(st.range(0)));
  auto b = pids(static_cast<int>(st.range(0)), "2");
  Executor ea(*a), eb(*b);
  ea.scan();
  const StateDiff diff = diff_diagrams(*a, *b);
  for (auto _ : st) eb.adopt(ea, diff);
  st.counters["blocks"] = static_cast<double>(st.range(0));
}
BENCHMARK(BM_Adopt)->Arg(10)->Arg(100)->Arg(1000);

void BM_Encode(benchmark::State& st) {
  auto d = pids(static_cast<int>(st.range(0)));
  Executor ex(*d);
  ex.scan();
  const RetainPlan plan(*d);
  const RetainImage img = snapshot_retain(plan, ex, 1);
  std::size_t bytes = 0;
  for (auto _ : st) bytes = encode_retain(img).size();
  st.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Encode)->Arg(10)->Arg(100)->Arg(1000);

void BM_Save(benchmark::State& st) {
  auto d = pids(static_cast<int>(st.range(0)));
  Executor ex(*d);
  ex.scan();
  const RetainPlan plan(*d);
  const RetainImage img = snapshot_retain(plan, ex, 1);
  const std::string dir = std::filesystem::temp_directory_path() / ("plcrt_bench_retain_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string f = dir + "/b.retain";
  std::string err;
  for (auto _ : st)
    if (!save_retain(f, img, err)) st.SkipWithError(err.c_str());
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_Save)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
