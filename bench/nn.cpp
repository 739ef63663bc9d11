// Neural-network costs: one MLP forward pass per scan (the seed's 3-10-1 NNPC and a larger net),
// the nn.nnpc block's scan, and Levenberg-Marquardt training epochs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "plcrt/blocks/math/lm_train.hpp"
#include "plcrt/blocks/math/mlp.hpp"

namespace {

using namespace plcrt::nn;

Mlp random_net(const std::vector<int>& sizes, std::uint64_t seed) {
  Mlp m;
  for (std::size_t l = 1; l < sizes.size(); ++l) {
    Layer L;
    L.W.resize(sizes[l], sizes[l - 1]);
    L.b.resize(sizes[l]);
    L.f = l + 1 == sizes.size() ? Activation::Purelin : Activation::Tansig;
    m.layers.push_back(L);
  }
  SplitMix64 rng(seed);
  init_nguyen_widrow(m, rng);
  MapMinMax in;
  in.xmin = Eigen::VectorXd::Constant(sizes.front(), -1.0);
  in.xmax = Eigen::VectorXd::Constant(sizes.front(), 1.0);
  m.input_map = in;
  return m;
}

void BM_MlpForward(benchmark::State& st) {
  const int hidden = static_cast<int>(st.range(0));
  const Mlp net = random_net({3, hidden, 1}, 1);
  std::vector<double> work(static_cast<std::size_t>(net.work_size()));
  double x[3] = {0.1, -0.2, 0.3}, y = 0.0;
  for (auto _ : st) {
    net.forward(x, std::span<double>(&y, 1), work);
    benchmark::DoNotOptimize(y);
    x[0] += 1e-9;
  }
}
BENCHMARK(BM_MlpForward)->Arg(10)->Arg(50);

void BM_MlpForwardDeep(benchmark::State& st) {
  const Mlp net = random_net({8, 32, 32, 4}, 2);
  std::vector<double> work(static_cast<std::size_t>(net.work_size()));
  std::vector<double> x(8, 0.1), y(4);
  for (auto _ : st) {
    net.forward(x, y, work);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_MlpForwardDeep);

// One LM epoch (Jacobian + normal equations + trial steps) for the 3-10-1 net on N samples.
void BM_LmTrain3_10_1(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  SplitMix64 rng(3);
  Eigen::MatrixXd X(3, n), T(1, n);
  for (int s = 0; s < n; ++s) {
    for (int i = 0; i < 3; ++i) X(i, s) = rng.uniform(-1, 1);
    T(0, s) = std::tanh(2 * X(0, s) - X(1, s)) + 0.5 * X(2, s) * X(2, s);
  }
  TrainOptions o;
  o.sizes = {3, 10, 1};
  o.max_epochs = 20;
  o.patience = 1000;
  int epochs = 0;
  for (auto _ : st) {
    TrainResult r;
    std::string err;
    train_lm(X, T, o, r, err);
    epochs += r.epochs;
    benchmark::DoNotOptimize(r.train_rmse);
  }
  st.counters["epochs"] = benchmark::Counter(epochs, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_LmTrain3_10_1)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
