// Levenberg-Marquardt training (plcrt/blocks/math/lm_train.hpp): the analytic Jacobian against
// finite differences, the trainer against Eigen's MINPACK LevenbergMarquardt and a QR least-squares
// solve, fitting a known smooth function, early stopping, seeded reproducibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <unsupported/Eigen/NonLinearOptimization>

#include "plcrt/blocks/math/lm_train.hpp"

namespace plcrt::nn {
namespace {

Mlp make_net(const std::vector<int>& sizes, const std::vector<Activation>& f, std::uint64_t seed) {
  Mlp m;
  SplitMix64 rng(seed);
  for (std::size_t l = 1; l < sizes.size(); ++l) {
    Layer L;
    L.W = Eigen::MatrixXd(sizes[l], sizes[l - 1]);
    L.b = Eigen::VectorXd(sizes[l]);
    for (Eigen::Index i = 0; i < L.W.size(); ++i) L.W.data()[i] = rng.uniform(-1, 1);
    for (Eigen::Index i = 0; i < L.b.size(); ++i) L.b[i] = rng.uniform(-1, 1);
    L.f = f[l - 1];
    m.layers.push_back(L);
  }
  return m;
}

Eigen::MatrixXd uniform_matrix(Eigen::Index r, Eigen::Index c, double lo, double hi, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = rng.uniform(lo, hi);
  return M;
}

TEST(SplitMix64, MatchesReferenceVectors) {
  // First outputs of Vigna's splitmix64.c for seed 1234567 (checked with an independent python
  // implementation of the same recurrence).
  SplitMix64 r(1234567);
  EXPECT_EQ(r.next(), 6457827717110365317ULL);
  EXPECT_EQ(r.next(), 3203168211198807973ULL);
  EXPECT_EQ(r.next(), 9817491932198370423ULL);
  SplitMix64 u(7);
  for (int i = 0; i < 10000; ++i) {
    const double v = u.uniform01();
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 1.0);
    ASSERT_LT(u.below(7), 7u);
  }
}

void check_jacobian(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T) {
  Eigen::VectorXd e;
  Eigen::MatrixXd J;
  residuals_and_jacobian(net, X, T, e, J);
  Eigen::VectorXd e2;
  residuals(net, X, T, e2);
  EXPECT_EQ(e, e2);
  const int P = net.parameter_count();
  ASSERT_EQ(J.cols(), P);
  Eigen::VectorXd th(P);
  net.get_parameters(th);
  Mlp m = net;
  const double h = 1e-6;
  for (int p = 0; p < P; ++p) {
    Eigen::VectorXd tp = th, tm = th;
    tp[p] += h;
    tm[p] -= h;
    Eigen::VectorXd ep, em;
    m.set_parameters(tp);
    residuals(m, X, T, ep);
    m.set_parameters(tm);
    residuals(m, X, T, em);
    const Eigen::VectorXd fd = (ep - em) / (2 * h);
    EXPECT_LT((J.col(p) - fd).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, fd.cwiseAbs().maxCoeff())) << "param " << p;
  }
}

TEST(Jacobian, MatchesCentralDifferencesForEveryActivation) {
  const Mlp net = make_net({3, 4, 3, 2}, {Activation::Tansig, Activation::Logsig, Activation::Purelin}, 11);
  check_jacobian(net, uniform_matrix(3, 6, -1, 1, 12), uniform_matrix(2, 6, -1, 1, 13));
  const Mlp net2 = make_net({2, 5, 1}, {Activation::Logsig, Activation::Tansig}, 21);
  check_jacobian(net2, uniform_matrix(2, 4, -2, 2, 22), uniform_matrix(1, 4, -1, 1, 23));
}

TEST(Jacobian, MatchesCentralDifferencesForRelu) {
  // Away from the kink (finite differences straddling 0 would disagree with the subgradient).
  Mlp net = make_net({2, 4, 1}, {Activation::Relu, Activation::Purelin}, 31);
  const Eigen::MatrixXd X = uniform_matrix(2, 5, -1, 1, 32);
  for (Eigen::Index s = 0; s < X.cols(); ++s) {
    const Eigen::VectorXd n = net.layers[0].W * X.col(s) + net.layers[0].b;
    ASSERT_GT(n.cwiseAbs().minCoeff(), 1e-4);
  }
  check_jacobian(net, X, uniform_matrix(1, 5, -1, 1, 33));
}

// Eigen's MINPACK Levenberg-Marquardt over the same residuals and analytic Jacobian.
struct NetFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  Mlp net;
  Eigen::MatrixXd X, T;
  int inputs() const { return net.parameter_count(); }
  int values() const { return static_cast<int>(T.size()); }
  int operator()(const Eigen::VectorXd& th, Eigen::VectorXd& f) const {
    Mlp m = net;
    m.set_parameters(th);
    residuals(m, X, T, f);
    return 0;
  }
  int df(const Eigen::VectorXd& th, Eigen::MatrixXd& J) const {
    Mlp m = net;
    m.set_parameters(th);
    Eigen::VectorXd e;
    residuals_and_jacobian(m, X, T, e, J);
    return 0;
  }
};

TEST(LmTrain, LinearNetReachesTheLeastSquaresSolutionLikeEigenAndQr) {
  // One purelin layer: a linear least-squares problem with a unique minimum.
  const Eigen::MatrixXd X = uniform_matrix(3, 60, -2, 2, 41);
  Eigen::MatrixXd A(2, 3);
  A << 1.5, -0.7, 0.2, 0.3, 0.9, -1.1;
  const Eigen::Vector2d c(0.4, -0.25);
  Eigen::MatrixXd T = (A * X).colwise() + c;
  T += 0.05 * uniform_matrix(2, 60, -1, 1, 42);
  TrainOptions o;
  o.sizes = {3, 2};
  o.output = Activation::Purelin;
  o.split = 1.0;
  o.normalize = false;
  o.max_epochs = 200;
  o.min_grad = 0.0;
  TrainResult r;
  std::string err;
  ASSERT_TRUE(train_lm(X, T, o, r, err)) << err;
  // QR least squares on [X' 1] per output row.
  Eigen::MatrixXd Z(60, 4);
  Z << X.transpose(), Eigen::VectorXd::Ones(60);
  const Eigen::MatrixXd sol = Z.colPivHouseholderQr().solve(T.transpose());  // 4 x 2
  EXPECT_LT((r.net.layers[0].W - sol.topRows(3).transpose()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.net.layers[0].b - sol.row(3).transpose()).cwiseAbs().maxCoeff(), 1e-9);
  // Eigen's LM from the same initial weights lands on the same point.
  NetFunctor f{r.initial, X, T};
  Eigen::VectorXd th(f.inputs());
  r.initial.get_parameters(th);
  Eigen::LevenbergMarquardt<NetFunctor> lm(f);
  lm.minimize(th);
  Eigen::VectorXd mine(f.inputs());
  r.net.get_parameters(mine);
  EXPECT_LT((th - mine).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(LmTrain, ZeroResidualNonlinearProblemSolvedLikeEigen) {
  // Data generated by a 1-2-1 tansig net: both solvers must drive the error to ~0 from the same
  // start (the minimum value is known: 0).
  Mlp truth = make_net({1, 2, 1}, {Activation::Tansig, Activation::Purelin}, 51);
  const Eigen::MatrixXd X = uniform_matrix(1, 40, -1, 1, 52);
  Eigen::MatrixXd T(1, 40);
  for (Eigen::Index s = 0; s < 40; ++s) T(0, s) = truth(X.col(s))[0];
  TrainOptions o;
  o.sizes = {1, 2, 1};
  o.split = 1.0;
  o.normalize = false;
  o.min_grad = 0.0;
  o.max_epochs = 500;
  o.seed = 3;
  TrainResult r;
  std::string err;
  ASSERT_TRUE(train_lm(X, T, o, r, err)) << err;
  EXPECT_LT(r.train_mse.back(), 1e-15) << r.stop_reason;
  EXPECT_LT(r.train_mse.back(), r.train_mse.front() * 1e-12);
  NetFunctor f{r.initial, X, T};
  Eigen::VectorXd th(f.inputs());
  r.initial.get_parameters(th);
  Eigen::LevenbergMarquardt<NetFunctor> lm(f);
  lm.minimize(th);
  // MINPACK stops on its default relative tolerances (sqrt(eps)), so a little earlier.
  EXPECT_LT(lm.fvec.squaredNorm() / 40.0, 1e-10);
  // Both reproduce the generating function away from the samples (the weights may differ by the
  // network's symmetries, the function may not).
  Mlp eig = r.initial;
  eig.set_parameters(th);
  for (double x = -0.95; x < 1.0; x += 0.1) {
    const Eigen::VectorXd xv = Eigen::VectorXd::Constant(1, x);
    EXPECT_NEAR(r.net(xv)[0], truth(xv)[0], 1e-6) << x;
    EXPECT_NEAR(eig(xv)[0], truth(xv)[0], 1e-4) << x;
  }
}

Eigen::MatrixXd smooth_target(const Eigen::MatrixXd& X) {
  Eigen::MatrixXd T(1, X.cols());
  for (Eigen::Index s = 0; s < X.cols(); ++s) T(0, s) = std::sin(X(0, s)) + X(1, s) * X(1, s);
  return T;
}

TEST(LmTrain, FitsSinPlusSquareOnHeldOutData) {
  const Eigen::MatrixXd X = uniform_matrix(2, 400, -2, 2, 61);
  const Eigen::MatrixXd T = smooth_target(X);
  TrainOptions o;
  o.sizes = {2, 10, 1};
  o.seed = 5;
  TrainResult r;
  std::string err;
  ASSERT_TRUE(train_lm(X, T, o, r, err)) << err;
  EXPECT_EQ(r.train_index.size(), 200u);
  EXPECT_EQ(r.test_index.size(), 200u);
  // Target range is about [-0.9, 4.9]; a 2-10-1 net fits it to a few thousandths.
  EXPECT_LT(r.test_rmse, 0.01) << r.stop_reason << " epochs " << r.epochs;
  EXPECT_LT(r.train_rmse, 0.01);
  EXPECT_LT(r.test_rmse, 0.1 * r.initial_test_rmse);
  // Reported RMSE agrees with an independent evaluation over fresh points of the same function.
  const Eigen::MatrixXd Xf = uniform_matrix(2, 300, -1.9, 1.9, 62);
  std::vector<int> all(300);
  for (int i = 0; i < 300; ++i) all[static_cast<std::size_t>(i)] = i;
  EXPECT_LT(rmse(r.net, Xf, smooth_target(Xf), all), 0.02);
}

TEST(LmTrain, SplitIsADisjointCoverOfTheSamples) {
  const Eigen::MatrixXd X = uniform_matrix(2, 11, -1, 1, 71);
  TrainOptions o;
  o.sizes = {2, 3, 1};
  o.max_epochs = 2;
  TrainResult r;
  std::string err;
  ASSERT_TRUE(train_lm(X, smooth_target(X), o, r, err)) << err;
  EXPECT_EQ(r.train_index.size(), 6u);  // round(0.5 * 11)
  EXPECT_EQ(r.test_index.size(), 5u);
  std::set<int> all(r.train_index.begin(), r.train_index.end());
  all.insert(r.test_index.begin(), r.test_index.end());
  EXPECT_EQ(all.size(), 11u);
}

TEST(LmTrain, SameSeedGivesBitwiseIdenticalWeights) {
  const Eigen::MatrixXd X = uniform_matrix(3, 120, -1, 1, 81);
  Eigen::MatrixXd T(1, 120);
  for (Eigen::Index s = 0; s < 120; ++s) T(0, s) = std::tanh(X(0, s) - 2 * X(1, s)) + 0.3 * X(2, s);
  TrainOptions o;
  o.sizes = {3, 10, 1};
  o.seed = 99;
  TrainResult a, b, c;
  std::string err;
  ASSERT_TRUE(train_lm(X, T, o, a, err));
  ASSERT_TRUE(train_lm(X, T, o, b, err));
  o.seed = 100;
  ASSERT_TRUE(train_lm(X, T, o, c, err));
  Eigen::VectorXd ta(a.net.parameter_count()), tb(ta.size()), tc(ta.size());
  a.net.get_parameters(ta);
  b.net.get_parameters(tb);
  c.net.get_parameters(tc);
  EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), sizeof(double) * static_cast<std::size_t>(ta.size())));
  EXPECT_EQ(a.train_index, b.train_index);
  EXPECT_EQ(a.epochs, b.epochs);
  EXPECT_NE(ta, tc);
  EXPECT_NE(a.train_index, c.train_index);
}

TEST(LmTrain, EarlyStoppingKeepsTheBestTestEpoch) {
  // Few noisy samples and a large net overfit: the test error must stop improving.
  const Eigen::MatrixXd X = uniform_matrix(1, 40, -1, 1, 91);
  Eigen::MatrixXd T(1, 40);
  const Eigen::MatrixXd noise = uniform_matrix(1, 40, -0.5, 0.5, 92);
  for (Eigen::Index s = 0; s < 40; ++s) T(0, s) = std::sin(3 * X(0, s)) + noise(0, s);
  TrainOptions o;
  o.sizes = {1, 30, 1};
  o.seed = 2;
  o.patience = 6;
  TrainResult r;
  std::string err;
  ASSERT_TRUE(train_lm(X, T, o, r, err)) << err;
  EXPECT_EQ(r.stop_reason, "test error did not improve for 6 epochs");
  EXPECT_EQ(r.best_epoch, r.epochs - 6);
  const auto best = std::min_element(r.test_mse.begin(), r.test_mse.end()) - r.test_mse.begin();
  EXPECT_EQ(best, r.best_epoch);
  // Training error kept falling after the kept epoch (that is what overfitting means here).
  EXPECT_LT(r.train_mse.back(), r.train_mse[static_cast<std::size_t>(r.best_epoch)]);
}

TEST(LmTrain, RejectsUnusableInput) {
  TrainOptions o;
  o.sizes = {3, 10, 1};
  TrainResult r;
  std::string err;
  EXPECT_FALSE(train_lm(Eigen::MatrixXd::Zero(2, 10), Eigen::MatrixXd::Zero(1, 10), o, r, err));
  EXPECT_NE(err.find("the data has 2 input and 1 target rows"), std::string::npos) << err;
  o.sizes = {2, 1};
  o.split = 0.0;
  EXPECT_FALSE(train_lm(Eigen::MatrixXd::Zero(2, 10), Eigen::MatrixXd::Zero(1, 10), o, r, err));
  EXPECT_NE(err.find("split must be in (0, 1]"), std::string::npos) << err;
  o.split = 0.5;
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 10);
  bad(1, 3) = std::nan("");
  EXPECT_FALSE(train_lm(bad, Eigen::MatrixXd::Zero(1, 10), o, r, err));
  EXPECT_NE(err.find("non-finite"), std::string::npos) << err;
}

}  // namespace
}  // namespace plcrt::nn
