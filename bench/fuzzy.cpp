// One evaluation of a 49-rule Mamdani base with triangular terms (the seed 000 dKp table on
// 7 + 7 triangles, one output): plcrt's compiled evaluator with the exact centroid against
// fuzzylite 6.0 with Centroid at resolution 1000 (its default is 100). Issue target: >= 20x.
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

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

std::vector<double> inputs() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<double> v(2048);
  for (auto& x : v) x = u(rng);
  return v;
}

void BM_Plcrt49RuleExactCentroid(benchmark::State& st) {
  const FisSpec f = base49();
  const Engine e(f);
  std::vector<double> work(e.work_size());
  const auto xs = inputs();
  double y = 0;
  std::size_t k = 0;
  for (auto _ : st) {
    e.evaluate(&xs[k], &y, work);
    benchmark::DoNotOptimize(y);
    k = (k + 2) & 2047;
  }
}
BENCHMARK(BM_Plcrt49RuleExactCentroid);

void BM_Fuzzylite49RuleCentroid1000(benchmark::State& st) {
  const FisSpec f = base49();
  std::unique_ptr<fl::Engine> e(fl::FisImporter().fromString(write_fis(f)));
  e->getOutputVariable(0)->setDefuzzifier(new fl::Centroid(1000));
  const auto xs = inputs();
  std::size_t k = 0;
  for (auto _ : st) {
    e->getInputVariable(0)->setValue(xs[k]);
    e->getInputVariable(1)->setValue(xs[k + 1]);
    e->process();
    benchmark::DoNotOptimize(e->getOutputVariable(0)->getValue());
    k = (k + 2) & 2047;
  }
}
BENCHMARK(BM_Fuzzylite49RuleCentroid1000);

// The seed 002 controller (spline terms, sampled centroid at 1001 points).
void BM_PlcrtSeed002Sampled(benchmark::State& st) {
  FisSpec f;
  plcrt::Diagnostics d;
  read_rule_base_file((std::filesystem::path(__FILE__).parent_path().parent_path() / "diagrams/examples/fuzzy/seed002_position.fis").string(), f, d);
  const Engine e(f);
  std::vector<double> work(e.work_size());
  const auto xs = inputs();
  double y = 0;
  std::size_t k = 0;
  for (auto _ : st) {
    const double in[2] = {xs[k] / 3, xs[k + 1] / 3};
    e.evaluate(in, &y, work);
    benchmark::DoNotOptimize(y);
    k = (k + 2) & 2047;
  }
}
BENCHMARK(BM_PlcrtSeed002Sampled);
}  // namespace

BENCHMARK_MAIN();
