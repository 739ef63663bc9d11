// Scan cost per block for a chain of 1,000 gain blocks, and compile time of generated diagrams
// of 1k, 10k and 100k blocks (which must grow linearly). Numbers in the README.
//   ./build/bench/bench_scan --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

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

void BM_CompileChain(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const DiagramSpec s = chain(n);
  for (auto _ : st) {
    Diagnostics diag;
    auto d = Compiler(reg()).compile(s, diag);
    benchmark::DoNotOptimize(d.get());
  }
  st.SetComplexityN(n);
  st.counters["us_per_block"] = benchmark::Counter(static_cast<double>(st.iterations()) * n * 1e-6,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CompileChain)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
