// Scan cost per block for a chain of 1,000 gain blocks, and compile time of generated diagrams
// of 1k, 10k and 100k blocks (which must grow linearly). Numbers in the README.
//   ./build/bench/bench_scan --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <chrono>
#include <stdexcept>
#include <utility>
#include <vector>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"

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

// constant -> gain -> gain -> ... (n gains).
DiagramSpec chain(int n) {
  DiagramSpec s;
  s.name = "chain";
  auto file = std::make_shared<const std::string>("<bench>");
  SourceMark m{file, 1, 1};
  BlockSpec c;
  c.name = "c";
  c.type = "math.constant";
  c.mark = m;
  c.params.push_back({"value", m, Node::scalar("1", m)});
  s.blocks.push_back(c);
  std::string prev = "c";
  for (int i = 0; i < n; ++i) {
    BlockSpec g;
    g.name = "g" + std::to_string(i);
    g.type = "math.gain";
    g.mark = m;
    g.params.push_back({"k", m, Node::scalar("1.0000001", m)});
    g.inputs.push_back({"u", -1, PortRef{prev, "y", m}});
    prev = g.name;
    s.blocks.push_back(std::move(g));
  }
  return s;
}

void BM_ScanChainOfGains(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  Diagnostics diag;
  auto d = Compiler(reg()).compile(chain(n), diag);
  if (!d) {
    st.SkipWithError(diag.str().c_str());
    return;
  }
  Executor ex(*d);
  for (auto _ : st) {
    ex.scan();
    benchmark::DoNotOptimize(ex.arena().data());
  }
  st.counters["ns_per_block"] = benchmark::Counter(static_cast<double>(st.iterations()) * n,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ScanChainOfGains)->Arg(1000);

// A task of n gains between two rate.hold blocks, at the base period so that every scan releases
// and publishes it: arg 1 = 0 on the scan thread, 1 threaded inline (sim: the price of the
// transfer copies), 2 threaded on its own thread (the scan, then the wait for the job: the
// hand-over round trip).
DiagramSpec task_chain(int n, bool threaded) {
  DiagramSpec s;
  s.name = "task_chain";
  auto file = std::make_shared<const std::string>("<bench>");
  SourceMark m{file, 1, 1};
  TaskSpec t{"t", 0.001, m};
  t.thread = threaded;
  s.tasks = {t};
  auto add = [&](const std::string& name, const char* type, const char* task, const std::string& from) {
    BlockSpec b;
    b.name = name;
    b.type = type;
    b.mark = m;
    b.task = task;
    if (!from.empty()) b.inputs.push_back({"u", -1, PortRef{from, "y", m}});
    return b;
  };
  BlockSpec c = add("c", "math.constant", "", "");
  c.params.push_back({"value", m, Node::scalar("1", m)});
  s.blocks.push_back(c);
  s.blocks.push_back(add("in", "rate.hold", "t", "c"));
  std::string prev = "in";
  for (int i = 0; i < n; ++i) {
    BlockSpec g = add("g" + std::to_string(i), "math.gain", "t", prev);
    g.params.push_back({"k", m, Node::scalar("1.0000001", m)});
    prev = g.name;
    s.blocks.push_back(std::move(g));
  }
  s.blocks.push_back(add("out", "rate.hold", "", prev));
  return s;
}

void BM_ScanTaskTransfer(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int mode = static_cast<int>(st.range(1));
  Diagnostics diag;
  auto d = Compiler(reg()).compile(task_chain(n, mode > 0), diag);
  if (!d) {
    st.SkipWithError(diag.str().c_str());
    return;
  }
  Executor ex(*d);
  if (mode == 2) ex.start_task_threads(0);
  double round_trip = 0;
  for (auto _ : st) {
    // The time is the scan's alone (what the scan thread pays); with a thread, the wait for the
    // job after it is the round trip, reported apart.
    const auto t0 = std::chrono::steady_clock::now();
    ex.scan();
    const auto t1 = std::chrono::steady_clock::now();
    if (mode == 2)
      while (!ex.at_hand_over_point()) {
      }
    round_trip += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    benchmark::DoNotOptimize(ex.arena().data());
  }
  if (mode == 2) st.counters["round_trip_ns"] = round_trip * 1e9 / static_cast<double>(st.iterations());
  st.SetLabel(mode == 0 ? "scan thread" : mode == 1 ? "threaded, inline" : "threaded, own thread");
}
BENCHMARK(BM_ScanTaskTransfer)->ArgsProduct({{10, 100}, {0, 1, 2}})->UseManualTime();

long minor_page_faults() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_minflt;
}

// Two compiles before the timed ones, so that every size is timed on a heap already grown to it
// (glibc's malloc settles its mmap and trim thresholds in the first frees of large arrays).
// Without them the 100k chain, timed in one or two iterations a repetition, paid the kernel's
// first touch of its fresh heap pages in its first repetitions (30,000 page faults, 5.3 us a
// block against 1.2-1.6 in the next ones), which the 1k and 10k chains spread over hundreds of
// iterations. The counter `page_faults` (per compile) shows that none are left in the time.
void warm_up(const DiagramSpec& s) {
  for (int i = 0; i < 2; ++i) {
    Diagnostics diag;
    benchmark::DoNotOptimize(Compiler(reg()).compile(s, diag).get());
  }
}

// The chains compiled by BM_CompileChain and BM_FreeChain, built once, all three before any
// compile, as a loader builds a file's spec on a heap that no diagram has used. Built anew for
// every repetition, each spec was laid out in the holes the previous repetition's diagram had
// left, scattered as no spec read from a file is, and the 100k compile, reading it from memory,
// paid for that.
const DiagramSpec& compiled_chain(int n) {
  static const std::vector<std::pair<int, DiagramSpec>> specs = [] {
    std::vector<std::pair<int, DiagramSpec>> v;
    for (int k : {1000, 10000, 100000}) v.emplace_back(k, chain(k));
    return v;
  }();
  for (const auto& [k, s] : specs)
    if (k == n) return s;
  throw std::logic_error("no chain of " + std::to_string(n) + " blocks built");
}

// The compile alone: the previous iteration's diagram is freed outside the timed region (that
// is BM_FreeChain's time; it was in this one's).
void BM_CompileChain(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const DiagramSpec& s = compiled_chain(n);
  warm_up(s);
  long faults = 0;
  for (auto _ : st) {
    Diagnostics diag;
    const long f0 = minor_page_faults();
    auto d = Compiler(reg()).compile(s, diag);
    faults += minor_page_faults() - f0;
    benchmark::DoNotOptimize(d.get());
    st.PauseTiming();
    d.reset();
    st.ResumeTiming();
  }
  st.SetComplexityN(n);
  st.counters["page_faults"] = static_cast<double>(faults) / static_cast<double>(st.iterations());
  st.counters["us_per_block"] = benchmark::Counter(static_cast<double>(st.iterations()) * n * 1e-6,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CompileChain)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

// Freeing a compiled diagram, the part of a compile's life BM_CompileChain leaves out.
void BM_FreeChain(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const DiagramSpec& s = compiled_chain(n);
  warm_up(s);
  for (auto _ : st) {
    st.PauseTiming();
    Diagnostics diag;
    auto d = Compiler(reg()).compile(s, diag);
    st.ResumeTiming();
    d.reset();
  }
  st.counters["us_per_block"] = benchmark::Counter(static_cast<double>(st.iterations()) * n * 1e-6,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FreeChain)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
