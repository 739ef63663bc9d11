#include "plcrt/blocks/math/lm_train.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace plcrt::nn {

// ---------------------------------------------------------------------------------------------
// SplitMix64: the reference constants (Vigna, splitmix64.c).

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double SplitMix64::uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

std::size_t SplitMix64::below(std::size_t n) {
  const std::uint64_t m = static_cast<std::uint64_t>(n);
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % m;
  std::uint64_t v = next();
  while (v >= limit) v = next();
  return static_cast<std::size_t>(v % m);
}

// ---------------------------------------------------------------------------------------------
// Residuals and Jacobian

namespace {

// Forward pass of one sample keeping every layer's net input n_l and output a_l.
struct Trace {
  std::vector<Eigen::VectorXd> n, a;  // a[0] = input, a[l+1] = output of layer l
  explicit Trace(const Mlp& net) : n(net.layers.size()), a(net.layers.size() + 1) {}
  void run(const Mlp& net, const Eigen::Ref<const Eigen::VectorXd>& x) {
    a[0] = x;
    for (std::size_t l = 0; l < net.layers.size(); ++l) {
      const Layer& L = net.layers[l];
      n[l].noalias() = L.W * a[l];
      n[l] += L.b;
      a[l + 1].resize(n[l].size());
      for (Eigen::Index i = 0; i < n[l].size(); ++i) a[l + 1][i] = activate(L.f, n[l][i]);
    }
  }
};

}  // namespace

void residuals(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, Eigen::VectorXd& e) {
  const Eigen::Index S = net.outputs(), N = X.cols();
  e.resize(S * N);
  Trace tr(net);
  for (Eigen::Index s = 0; s < N; ++s) {
    tr.run(net, X.col(s));
    e.segment(s * S, S) = tr.a.back() - T.col(s);
  }
}

void residuals_and_jacobian(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, Eigen::VectorXd& e,
                            Eigen::MatrixXd& J) {
  const Eigen::Index S = net.outputs(), N = X.cols(), P = net.parameter_count();
  const std::size_t L = net.layers.size();
  e.resize(S * N);
  J.setZero(S * N, P);
  // Offsets of each layer's W and b in theta (Mlp::get_parameters order).
  std::vector<Eigen::Index> off(L);
  Eigen::Index o = 0;
  for (std::size_t l = 0; l < L; ++l) {
    off[l] = o;
    o += net.layers[l].W.size() + net.layers[l].b.size();
  }
  Trace tr(net);
  std::vector<Eigen::VectorXd> d(L);  // d[l] = de_{s,out}/dn_l
  for (Eigen::Index s = 0; s < N; ++s) {
    tr.run(net, X.col(s));
    e.segment(s * S, S) = tr.a.back() - T.col(s);
    for (Eigen::Index out = 0; out < S; ++out) {
      // Backpropagation: d_L = f'_L(n_L) * unit(out); d_{l-1} = f'_{l-1}(n_{l-1}) .* (W_l' d_l);
      // de/dW_l = d_l a_{l-1}', de/db_l = d_l.
      d[L - 1].setZero(S);
      d[L - 1][out] = activate_derivative(net.layers[L - 1].f, tr.n[L - 1][out], tr.a[L][out]);
      for (std::size_t l = L - 1; l > 0; --l) {
        d[l - 1].noalias() = net.layers[l].W.transpose() * d[l];
        for (Eigen::Index i = 0; i < d[l - 1].size(); ++i)
          d[l - 1][i] *= activate_derivative(net.layers[l - 1].f, tr.n[l - 1][i], tr.a[l][i]);
      }
      auto row = J.row(s * S + out);
      for (std::size_t l = 0; l < L; ++l) {
        const Layer& Ly = net.layers[l];
        const Eigen::Index rows = Ly.W.rows(), cols = Ly.W.cols();
        // W column-major: entry (i, j) at off + j*rows + i.
        for (Eigen::Index j = 0; j < cols; ++j)
          row.segment(off[l] + j * rows, rows) = d[l] * tr.a[l][j];
        row.segment(off[l] + rows * cols, rows) = d[l];
      }
    }
  }
}

void init_nguyen_widrow(Mlp& net, SplitMix64& rng) {
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    Layer& L = net.layers[l];
    const Eigen::Index S = L.W.rows(), R = L.W.cols();
    if (l + 1 == net.layers.size()) {
      for (Eigen::Index j = 0; j < R; ++j)
        for (Eigen::Index i = 0; i < S; ++i) L.W(i, j) = rng.uniform(-0.5, 0.5);
      for (Eigen::Index i = 0; i < S; ++i) L.b[i] = rng.uniform(-0.5, 0.5);
      continue;
    }
    const double beta = 0.7 * std::pow(static_cast<double>(S), 1.0 / static_cast<double>(R));
    for (Eigen::Index i = 0; i < S; ++i) {
      for (Eigen::Index j = 0; j < R; ++j) L.W(i, j) = rng.uniform(-1.0, 1.0);
      const double norm = L.W.row(i).norm();
      if (norm > 0.0) L.W.row(i) *= beta / norm;
      L.b[i] = rng.uniform(-beta, beta);
    }
  }
}

double rmse(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, const std::vector<int>& columns) {
  if (columns.empty()) return 0.0;
  std::vector<double> work(static_cast<std::size_t>(net.work_size()));
  Eigen::VectorXd y(net.outputs());
  Eigen::VectorXd x(X.rows());
  double sse = 0.0;
  for (int c : columns) {
    x = X.col(c);
    net.forward(std::span<const double>(x.data(), static_cast<std::size_t>(x.size())),
                std::span<double>(y.data(), static_cast<std::size_t>(y.size())), work);
    sse += (y - T.col(c)).squaredNorm();
  }
  return std::sqrt(sse / static_cast<double>(columns.size() * static_cast<std::size_t>(T.rows())));
}

// ---------------------------------------------------------------------------------------------
// Training

namespace {

Eigen::MatrixXd columns_of(const Eigen::MatrixXd& M, const std::vector<int>& idx) {
  Eigen::MatrixXd out(M.rows(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = M.col(idx[i]);
  return out;
}

Eigen::MatrixXd apply_map(const std::optional<MapMinMax>& m, const Eigen::MatrixXd& M) {
  if (!m) return M;
  Eigen::MatrixXd out(M.rows(), M.cols());
  for (Eigen::Index c = 0; c < M.cols(); ++c) {
    const auto n = static_cast<std::size_t>(M.rows());
    m->apply(std::span<const double>(M.col(c).data(), n), std::span<double>(out.col(c).data(), n));
  }
  return out;
}

double mse(const Eigen::VectorXd& e) { return e.size() ? e.squaredNorm() / static_cast<double>(e.size()) : 0.0; }

}  // namespace

namespace {
// 4000 weights: J'J is 128 MB and one epoch's Cholesky 2e10 flops, minutes at most.
constexpr long long kMaxLmParameters = 4000;
// 5e7 Jacobian entries: 400 MB.
constexpr long long kMaxLmJacobian = 50'000'000;
}  // namespace

bool train_lm(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, const TrainOptions& opt, TrainResult& out,
              std::string& error) {
  out = TrainResult();
  if (opt.sizes.size() < 2) {
    error = "layer sizes need at least an input and an output size, like 3,10,1";
    return false;
  }
  for (int s : opt.sizes) {
    if (s < 1) {
      error = "every layer size must be at least 1, found " + std::to_string(s);
      return false;
    }
  }
  if (X.rows() != opt.sizes.front() || T.rows() != opt.sizes.back()) {
    error = "the data has " + std::to_string(X.rows()) + " input and " + std::to_string(T.rows()) +
            " target rows; the layers " + std::to_string(opt.sizes.front()) + ",...," +
            std::to_string(opt.sizes.back()) + " expect " + std::to_string(opt.sizes.front()) + " and " +
            std::to_string(opt.sizes.back());
    return false;
  }
  if (X.cols() != T.cols()) {
    error = "inputs and targets have different sample counts";
    return false;
  }
  {
    // Levenberg-Marquardt holds the Jacobian (outputs * samples) x P and J'J, P x P, where P is
    // the number of weights and biases (Hagan & Menhaj 1994): both are bounded before anything
    // is allocated, so a large net is refused with its sizes, not ended by std::bad_alloc.
    double P = 0;
    for (std::size_t l = 1; l < opt.sizes.size(); ++l)
      P += static_cast<double>(opt.sizes[l]) * (static_cast<double>(opt.sizes[l - 1]) + 1.0);
    const double rows = static_cast<double>(T.rows()) * static_cast<double>(X.cols());
    if (P > static_cast<double>(kMaxLmParameters)) {
      error = "the layers have " + std::to_string(static_cast<long long>(P)) + " weights and biases; Levenberg-Marquardt "
              "solves a P x P system each epoch and accepts at most " + std::to_string(kMaxLmParameters) +
              " (use fewer or smaller hidden layers)";
      return false;
    }
    if (rows * P > static_cast<double>(kMaxLmJacobian)) {
      error = "the Jacobian would hold " + std::to_string(static_cast<long long>(rows)) + " x " +
              std::to_string(static_cast<long long>(P)) + " entries; at most " + std::to_string(kMaxLmJacobian) +
              " are accepted (use fewer samples or a smaller net)";
      return false;
    }
  }
  if (!(opt.split > 0.0 && opt.split <= 1.0)) {
    error = "split must be in (0, 1], the fraction of samples used for training";
    return false;
  }
  if (opt.max_epochs < 0 || opt.patience < 1 || !(opt.mu > 0.0) || !(opt.mu_inc > 1.0) || !(opt.mu_dec > 0.0) ||
      !(opt.mu_dec < 1.0) || !(opt.mu_max > opt.mu)) {
    error = "bad training options: need epochs >= 0, patience >= 1, mu > 0, mu_inc > 1, 0 < mu_dec < 1, mu_max > mu";
    return false;
  }
  if (!X.allFinite() || !T.allFinite()) {
    error = "the data holds non-finite values";
    return false;
  }
  const int N = static_cast<int>(X.cols());
  const int n_train = std::max(1, static_cast<int>(std::lround(opt.split * N)));
  if (N < 2 && opt.split < 1.0) {
    error = "need at least 2 samples to split into training and test sets, found " + std::to_string(N);
    return false;
  }

  SplitMix64 rng(opt.seed);
  // Split: Fisher-Yates shuffle of the sample indices (MATLAB dividerand in spirit), then the first
  // n_train are the training set. Each set is kept in file order for reproducible reports.
  std::vector<int> idx(static_cast<std::size_t>(N));
  std::iota(idx.begin(), idx.end(), 0);
  for (std::size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[rng.below(i)]);
  out.train_index.assign(idx.begin(), idx.begin() + n_train);
  out.test_index.assign(idx.begin() + n_train, idx.end());
  std::sort(out.train_index.begin(), out.train_index.end());
  std::sort(out.test_index.begin(), out.test_index.end());

  Mlp net;
  for (std::size_t l = 1; l < opt.sizes.size(); ++l) {
    Layer L;
    L.W.resize(opt.sizes[l], opt.sizes[l - 1]);
    L.b.resize(opt.sizes[l]);
    L.f = l + 1 == opt.sizes.size() ? opt.output : opt.hidden;
    net.layers.push_back(std::move(L));
  }
  const Eigen::MatrixXd Xtr = columns_of(X, out.train_index), Ttr = columns_of(T, out.train_index);
  const Eigen::MatrixXd Xte = columns_of(X, out.test_index), Tte = columns_of(T, out.test_index);
  if (opt.normalize) {
    // Settings from the training set only, so the test set stays unseen.
    net.input_map = MapMinMax::fit(Xtr);
    net.output_map = MapMinMax::fit(Ttr);
  }
  init_nguyen_widrow(net, rng);
  out.initial = net;
  const Eigen::MatrixXd Xn = apply_map(net.input_map, Xtr), Tn = apply_map(net.output_map, Ttr);
  const Eigen::MatrixXd Xvn = apply_map(net.input_map, Xte), Tvn = apply_map(net.output_map, Tte);
  const bool validate = !out.test_index.empty();

  const Eigen::Index P = net.parameter_count();
  Eigen::VectorXd theta(P), best(P), trial(P), e, ev;
  Eigen::MatrixXd J;
  net.get_parameters(theta);
  best = theta;
  residuals_and_jacobian(net, Xn, Tn, e, J);
  double perf = mse(e);
  double best_v = std::numeric_limits<double>::infinity();
  if (validate) {
    residuals(net, Xvn, Tvn, ev);
    best_v = mse(ev);
  }
  out.train_mse.push_back(perf);
  out.test_mse.push_back(validate ? best_v : 0.0);
  double mu = opt.mu;
  int fails = 0;
  out.stop_reason = "maximum epochs reached";
  Mlp trial_net = net;
  for (int epoch = 1; epoch <= opt.max_epochs; ++epoch) {
    if (perf <= opt.goal) {
      out.stop_reason = "performance goal met";
      break;
    }
    const Eigen::MatrixXd jj = J.transpose() * J;
    const Eigen::VectorXd je = J.transpose() * e;
    if (je.norm() / static_cast<double>(e.size()) < opt.min_grad) {
      out.stop_reason = "minimum gradient reached";
      break;
    }
    bool accepted = false;
    double perf2 = perf;
    while (mu <= opt.mu_max) {
      Eigen::MatrixXd A = jj;
      A.diagonal().array() += mu;
      Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
      if (ldlt.info() == Eigen::Success) {
        trial = theta - ldlt.solve(je);
        trial_net.set_parameters(trial);
        residuals(trial_net, Xn, Tn, ev);
        perf2 = mse(ev);
        if (std::isfinite(perf2) && perf2 < perf) {
          accepted = true;
          mu *= opt.mu_dec;
          break;
        }
      }
      mu *= opt.mu_inc;
    }
    if (!accepted) {
      out.stop_reason = "maximum mu reached";
      break;
    }
    theta = trial;
    net.set_parameters(theta);
    residuals_and_jacobian(net, Xn, Tn, e, J);
    perf = mse(e);
    out.epochs = epoch;
    double v = 0.0;
    if (validate) {
      residuals(net, Xvn, Tvn, ev);
      v = mse(ev);
      if (v < best_v) {
        best_v = v;
        best = theta;
        out.best_epoch = epoch;
        fails = 0;
      } else {
        ++fails;
      }
    } else {
      best = theta;
      out.best_epoch = epoch;
    }
    out.train_mse.push_back(perf);
    out.test_mse.push_back(v);
    if (validate && fails >= opt.patience) {
      out.stop_reason = "test error did not improve for " + std::to_string(opt.patience) + " epochs";
      break;
    }
  }
  net.set_parameters(best);
  out.net = std::move(net);
  out.train_rmse = rmse(out.net, X, T, out.train_index);
  out.test_rmse = rmse(out.net, X, T, out.test_index);
  out.initial_train_rmse = rmse(out.initial, X, T, out.train_index);
  out.initial_test_rmse = rmse(out.initial, X, T, out.test_index);
  return true;
}

}  // namespace plcrt::nn
