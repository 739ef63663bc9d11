// RLS (math/rls.hpp, adaptive.rls) against the closed-form weighted regularised least-squares
// solution computed with Eigen, plus projection, rate-limit and covariance-bound properties.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "harness.hpp"
#include "plcrt/blocks/math/rls.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void compare_with_batch(double lambda) {
  const int n = 3, N = 300;
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  const VectorXd truth = (VectorXd(3) << 1.5, -0.7, 2.0).finished();
  const double p0 = 50.0;
  std::vector<double> theta(n, 0.0), p(n * n, 0.0), work(2 * n);
  for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i * n + i)] = p0;
  plcrt::rls::RlsConfig c;
  c.n = n;
  c.lambda = lambda;
  MatrixXd A = MatrixXd::Zero(n, n);
  VectorXd rhs = VectorXd::Zero(n);
  for (int k = 0; k < N; ++k) {
    VectorXd phi(n);
    for (int i = 0; i < n; ++i) phi(i) = g(rng);
    const double y = phi.dot(truth) + 0.05 * g(rng);
    plcrt::rls::rls_step(c, std::span<const double>(phi.data(), n), y, theta, p, work);
    A = lambda * A + phi * phi.transpose();
    rhs = lambda * rhs + phi * y;
  }
  const double w = std::pow(lambda, N) / p0;  // lambda^N P0^-1 (theta0 = 0)
  const VectorXd batch = (A + w * MatrixXd::Identity(n, n)).ldlt().solve(rhs);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(theta[static_cast<std::size_t>(i)], batch(i), 1e-9) << "lambda " << lambda;
  for (int i = 0; i < n; ++i) EXPECT_NEAR(theta[static_cast<std::size_t>(i)], truth(i), 0.02);
}

TEST(RlsMath, EqualsRegularisedBatchLeastSquares) { compare_with_batch(1.0); }
TEST(RlsMath, EqualsExponentiallyWeightedBatch) { compare_with_batch(0.98); }

TEST(RlsMath, ProjectionKeepsEstimatesInBounds) {
  const int n = 2;
  const std::vector<double> lo = {-1.0, 0.0}, hi = {1.0, 0.5};
  plcrt::rls::RlsConfig c;
  c.n = n;
  c.theta_min = lo;
  c.theta_max = hi;
  std::vector<double> theta = {0.0, 0.0}, p = {100, 0, 0, 100}, work(4);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  bool projected = false;
  for (int k = 0; k < 500; ++k) {
    const double phi[2] = {g(rng), g(rng)};
    const double y = 3.0 * phi[0] + 0.3 * phi[1];  // first true parameter outside [-1, 1]
    projected |= plcrt::rls::rls_step(c, phi, y, theta, p, work).projected;
    ASSERT_GE(theta[0], -1.0);
    ASSERT_LE(theta[0], 1.0);
    ASSERT_GE(theta[1], 0.0);
    ASSERT_LE(theta[1], 0.5);
  }
  EXPECT_TRUE(projected);
  EXPECT_DOUBLE_EQ(theta[0], 1.0);  // pinned at the bound nearest the truth
}

TEST(RlsMath, RateLimitHolds) {
  const int n = 1;
  const std::vector<double> rate = {2.0};  // per second
  plcrt::rls::RlsConfig c;
  c.n = n;
  c.h_s = 0.01;
  c.rate_max = rate;
  std::vector<double> theta = {0.0}, p = {1e6}, work(2);
  for (int k = 0; k < 100; ++k) {
    const double before = theta[0];
    const double phi[1] = {1.0};
    plcrt::rls::rls_step(c, phi, 5.0, theta, p, work);
    EXPECT_LE(std::abs(theta[0] - before), 2.0 * 0.01 + 1e-15);
  }
  EXPECT_NEAR(theta[0], 2.0, 1e-12);  // 100 steps of 0.02 towards 5
}

TEST(RlsMath, CovarianceBoundStopsBlowUpWithoutExcitation) {
  plcrt::rls::RlsConfig c;
  c.n = 2;
  c.lambda = 0.9;
  c.rho_max = 1e3;
  std::vector<double> theta = {0, 0}, p = {1, 0.2, 0.2, 1}, work(4);
  for (int k = 0; k < 1000; ++k) {
    const double phi[2] = {0.0, 0.0};  // no excitation: plain forgetting would give P ~ 0.9^-k
    plcrt::rls::rls_step(c, phi, 0.0, theta, p, work);
    ASSERT_LE(plcrt::rls::gershgorin_bound(p, 2), 1e3);
  }
  EXPECT_GT(plcrt::rls::gershgorin_bound(p, 2), 0.9e3 - 1e-9);
}

TEST(RlsBlock, IdentifiesLinearRegression) {
  plcrt::testing::BlockHarness b("adaptive.rls", {{"n", "2"}, {"lambda", "0.999"}, {"theta_min", "[-10, -10]"},
                                                  {"theta_max", "[10, 10]"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  EXPECT_FALSE(b.block().feedthrough(0, 0));
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double p1 = g(rng), p2 = std::sin(0.01 * k);
    b.set_input(0, std::vector<double>{p1, p2});
    b.set_input(1, 0.8 * p1 - 2.5 * p2 + 0.01 * g(rng));
    ASSERT_EQ(b.step(), plcrt::BlockStatus::Ok);
  }
  EXPECT_NEAR(b.y(0, 0), 0.8, 0.01);
  EXPECT_NEAR(b.y(0, 1), -2.5, 0.01);
}

TEST(RlsBlock, InitialEstimateOutsideBoundsIsAnError) {
  const std::string e = plcrt::testing::build_errors(
      "adaptive.rls", {{"n", "2"}, {"theta0", "[0, 5]"}, {"theta_min", "-1"}, {"theta_max", "1"}});
  EXPECT_NE(e.find("element 2 of 'theta0' (5) lies outside [theta_min, theta_max] = [-1, 1]"), std::string::npos) << e;
  const std::string e2 = plcrt::testing::build_errors("adaptive.rls", {{"n", "3"}, {"theta0", "[0, 5]"}});
  EXPECT_NE(e2.find("'theta0' has 2 elements; expected 3"), std::string::npos) << e2;
}

}  // namespace
