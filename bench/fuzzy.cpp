// One evaluation of the two reference rule bases, plcrt against fuzzylite 6.0 (Debian
// libfuzzylite-dev) in the same run, on the same 1024 seeded random inputs:
// - seed 000's dKp table (49 rules, 7 + 7 triangles, one output; the fuzzy.pid_gains block and
//   the PH-LDR diagrams): plcrt's exact centroid (analytic) against fuzzylite's Centroid at
//   resolution 1000;
// - seed 002's position controller (diagrams/examples/fuzzy/seed002_position.fis: 49 rules, zmf /
//   pimf / smf inputs, zmf / trimf / smf outputs): plcrt in MATLAB mode (evalfis' 101 samples,
//   what `auto` gives a .fis file) and in exact mode (the closed form for piecewise-quadratic
//   outputs; the rod-less stage diagram runs this) against fuzzylite's Centroid at 1000. fuzzylite has
//   no pimf; its PiShape is a different spline, so its numbers here are a cost, not an oracle.
// Goals: <= 250 ns and <= 300 ns, >= 100x fuzzylite.
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>

#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/blocks/fuzzy/pid_gains.hpp"

using namespace plcrt::fuzzy;

namespace {
FisSpec base49() {
  FisSpec f = pid_gain_fis();
  f.outputs.resize(1);  // dkp only
  for (auto& r : f.rules) r.cons.resize(1);
  return f;
}

// The file beside this source (__FILE__ may be relative to the build directory), else from the
// current directory (run from the source tree).
FisSpec seed002() {
  const std::string rel = "diagrams/examples/fuzzy/seed002_position.fis";
  std::string path = (std::filesystem::path(__FILE__).parent_path().parent_path() / rel).string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) path = rel;
  FisSpec f;
  plcrt::Diagnostics d;
  if (!read_rule_base_file(path, f, d)) {
    std::fprintf(stderr, "%s", d.str().c_str());
    std::exit(2);
  }
  return f;
}

// 1024 input pairs uniform over [lo, hi]^2.
std::vector<double> inputs(double lo, double hi) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(2048);
  for (auto& x : v) x = u(rng);
  return v;
}

void run_plcrt(benchmark::State& st, const FisSpec& f, const Engine& e, const std::vector<double>& xs) {
  std::vector<double> work(e.work_size());
  double y = 0;
  std::size_t k = 0;
  for (auto _ : st) {
    e.evaluate(&xs[k], &y, work);
    benchmark::DoNotOptimize(y);
    k = (k + 2) & 2047;
  }
  (void)f;
}

void run_fuzzylite(benchmark::State& st, const FisSpec& f, const std::vector<double>& xs) {
  std::unique_ptr<fl::Engine> e(fl::FisImporter().fromString(write_fis(f)));
  e->getOutputVariable(0)->setDefuzzifier(new fl::Centroid(1000));
  std::size_t k = 0;
  for (auto _ : st) {
    e->getInputVariable(0)->setValue(xs[k]);
    e->getInputVariable(1)->setValue(xs[k + 1]);
    e->process();
    benchmark::DoNotOptimize(e->getOutputVariable(0)->getValue());
    k = (k + 2) & 2047;
  }
}

void BM_Plcrt49RuleExactCentroid(benchmark::State& st) {
  const FisSpec f = base49();
  run_plcrt(st, f, Engine(f), inputs(-3, 3));
}
BENCHMARK(BM_Plcrt49RuleExactCentroid);

void BM_Fuzzylite49RuleCentroid1000(benchmark::State& st) { run_fuzzylite(st, base49(), inputs(-3, 3)); }
BENCHMARK(BM_Fuzzylite49RuleCentroid1000);

// The whole fuzzy.pid_gains rule base (dKp, dKi, dKd: three outputs of the same 49 rules), as
// each PH-LDR axis evaluates it every scan.
void BM_PlcrtPidGains3Outputs(benchmark::State& st) {
  const FisSpec f = pid_gain_fis();
  const Engine e(f);
  const std::vector<double> xs = inputs(-3, 3);
  std::vector<double> work(e.work_size());
  double y[3] = {0, 0, 0};
  std::size_t k = 0;
  for (auto _ : st) {
    e.evaluate(&xs[k], y, work);
    benchmark::DoNotOptimize(y);
    k = (k + 2) & 2047;
  }
}
BENCHMARK(BM_PlcrtPidGains3Outputs);

void BM_PlcrtSeed002Matlab101(benchmark::State& st) {
  const FisSpec f = seed002();
  run_plcrt(st, f, Engine(f, Engine::kMatlabSamples, Engine::Mode::Matlab), inputs(-1, 1));
}
BENCHMARK(BM_PlcrtSeed002Matlab101);

void BM_PlcrtSeed002ExactModeSampled1001(benchmark::State& st) {
  const FisSpec f = seed002();
  run_plcrt(st, f, Engine(f, 1001, Engine::Mode::Exact), inputs(-1, 1));
}
BENCHMARK(BM_PlcrtSeed002ExactModeSampled1001);

void BM_FuzzyliteSeed002Centroid1000(benchmark::State& st) { run_fuzzylite(st, seed002(), inputs(-1, 1)); }
BENCHMARK(BM_FuzzyliteSeed002Centroid1000);
}  // namespace

BENCHMARK_MAIN();
