// Riccati/LQR (seed 002 §2.2): SLICOT-based solver against SciPy references generated offline by
// tools/oracles/riccati_ref.py (tests/data/lqr), closed forms, residuals recomputed here, the
// refusals, the lqr.gain and control.state_feedback blocks and the `plcrt lqr` command.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "env.hpp"
#include "harness.hpp"
#include "plcrt/blocks/math/riccati.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;
namespace math = plcrt::math;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(PLCRT_SOURCE_DIR) + "/tests/data/lqr/";

// The test's own CSV reader (not the CLI's), so the data path is checked independently.
Eigen::MatrixXd csv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    rows.emplace_back();
    while (std::getline(ss, cell, ',')) rows.back().push_back(std::stod(cell));
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return m;
}

struct Case {
  std::string name, domain;
  double dt = 0;
  math::LqrProblem p;
};

Case load(const std::string& name) {
  Case c;
  c.name = name;
  const std::string d = kData + name + "/";
  c.p.A = csv(d + "A.csv");
  c.p.B = csv(d + "B.csv");
  c.p.Q = csv(d + "Q.csv");
  c.p.R = csv(d + "R.csv");
  if (fs::exists(d + "N.csv")) c.p.N = csv(d + "N.csv");
  std::ifstream in(d + "case.txt");
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string k;
    ss >> k;
    if (k == "domain") ss >> c.domain;
    if (k == "dt") ss >> c.dt;
  }
  return c;
}

// The Riccati residual written out again here (not riccati_residual()).
double residual(const math::LqrProblem& p, bool discrete, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd N = p.N.size() ? p.N : Eigen::MatrixXd::Zero(p.A.rows(), p.B.cols());
  Eigen::MatrixXd res, scale;
  if (!discrete) {
    const Eigen::MatrixXd G = P * p.B + N;
    res = p.A.transpose() * P + P * p.A - G * p.R.inverse() * G.transpose() + p.Q;
    return res.norm() / ((p.A.transpose() * P).norm() * 2 + (G * p.R.inverse() * G.transpose()).norm() + p.Q.norm());
  }
  const Eigen::MatrixXd G = p.A.transpose() * P * p.B + N;
  const Eigen::MatrixXd S = p.R + p.B.transpose() * P * p.B;
  const Eigen::MatrixXd T = G * S.inverse() * G.transpose();
  res = p.A.transpose() * P * p.A - P - T + p.Q;
  return res.norm() / ((p.A.transpose() * P * p.A).norm() + P.norm() + T.norm() + p.Q.norm());
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

int cli(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  const int rc = plcrt::cli::run_cli(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}

}  // namespace

class ScipyReference : public ::testing::TestWithParam<std::string> {};

TEST_P(ScipyReference, MatchesKAndPWithSmallResidualAndStableLoop) {
  Case c = load(GetParam());
  math::LqrProblem p = c.p;
  const bool discrete = c.domain != "continuous";
  if (c.domain == "zoh") {
    math::discretize_zoh(c.p.A, c.p.B, c.dt, p.A, p.B);
    // ZOH against SciPy's expm of the same augmented matrix.
    EXPECT_LT(rel(p.A, csv(kData + c.name + "/Ad_ref.csv")), 1e-13);
    EXPECT_LT(rel(p.B, csv(kData + c.name + "/Bd_ref.csv")), 1e-13);
  }
  math::RiccatiSolution s;
  std::vector<math::RiccatiIssue> issues;
  ASSERT_TRUE(math::solve_lqr(p, discrete ? math::RiccatiDomain::Discrete : math::RiccatiDomain::Continuous, s, issues))
      << (issues.empty() ? "" : issues[0].message);
  const Eigen::MatrixXd Kref = csv(kData + c.name + "/K_ref.csv");
  const Eigen::MatrixXd Pref = csv(kData + c.name + "/P_ref.csv");
  EXPECT_LT(rel(s.K, Kref), 1e-8) << "K =\n" << s.K << "\nscipy:\n" << Kref;
  EXPECT_LT(rel(s.P, Pref), 1e-8) << "P =\n" << s.P << "\nscipy:\n" << Pref;
  // Residual ~ 1e-10 relative or better, recomputed independently.
  EXPECT_LT(residual(p, discrete, s.P), 1e-10);
  EXPECT_NEAR(s.residual, residual(p, discrete, s.P), 1e-12);
  // P symmetric positive semidefinite.
  EXPECT_LT((s.P - s.P.transpose()).norm(), 1e-14 * std::max(1.0, s.P.norm()));
  EXPECT_GE(math::symmetric_eigenvalues(s.P).minCoeff(), -1e-10 * s.P.norm());
  // Closed loop stable, computed here from A - BK.
  // (Eigen's EigenSolver, behind math::eigenvalues so that only riccati.cpp instantiates it.)
  const Eigen::VectorXcd cl = math::eigenvalues(p.A - p.B * s.K);
  for (Eigen::Index i = 0; i < cl.size(); ++i) {
    const auto z = cl(i);
    if (discrete)
      EXPECT_LT(std::abs(z), 1.0);
    else
      EXPECT_LT(z.real(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, ScipyReference,
                         ::testing::Values("double_integrator", "angle_manipulator", "random4_cross",
                                           "double_integrator_zoh", "random3_discrete_cross", "angle_manipulator_zoh",
                                           "angle_manipulator_si"));

TEST(Riccati, DoubleIntegratorClosedForm) {
  // x1' = x2, x2' = u, Q = I, R = 1: K = [1, sqrt(3)], P = [[sqrt3, 1], [1, sqrt3]].
  Case c = load("double_integrator");
  math::RiccatiSolution s;
  std::vector<math::RiccatiIssue> issues;
  ASSERT_TRUE(math::solve_lqr(c.p, math::RiccatiDomain::Continuous, s, issues));
  EXPECT_NEAR(s.K(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(s.K(0, 1), std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(s.P(0, 0), std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(s.P(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(s.P(1, 1), std::sqrt(3.0), 1e-12);
  // Closed-loop poles: s^2 + sqrt3 s + 1 = 0 -> -sqrt3/2 +- i/2.
  EXPECT_NEAR(s.closed_loop(0).real(), -std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(std::abs(s.closed_loop(0).imag()), 0.5, 1e-12);
}

// The same plant with a tiny R, in closed form: p12 = sqrt(r), p22 = sqrt(r (1 + 2 p12)),
// p11 = p12 p22 / r, K = [p12, p22] / r. At r = 1e-14 the Schur solution alone is 4e-4 off
// (B R^-1 B' is 1e14); the Newton refinement (Kleinman) must bring K and P to rounding, and
// leave a well-conditioned problem (r = 1) as exact as before.
TEST(Riccati, TinyRIsSolvedToRoundingByTheNewtonRefinement) {
  for (double r : {1e-14, 1e-10, 1e-4, 1.0, 1e6}) {
    math::LqrProblem p{Eigen::Matrix2d{{0, 1}, {0, 0}}, Eigen::Vector2d{0, 1}, Eigen::Matrix2d::Identity(),
                       Eigen::Matrix<double, 1, 1>{r}, {}};
    math::RiccatiSolution s;
    std::vector<math::RiccatiIssue> issues;
    ASSERT_TRUE(math::solve_lqr(p, math::RiccatiDomain::Continuous, s, issues)) << r;
    const double p12 = std::sqrt(r), p22 = std::sqrt(r * (1 + 2 * p12)), p11 = p12 * p22 / r;
    EXPECT_NEAR(s.K(0, 0) / (p12 / r), 1.0, 1e-9) << "r = " << r;
    EXPECT_NEAR(s.K(0, 1) / (p22 / r), 1.0, 1e-9) << "r = " << r;
    EXPECT_NEAR(s.P(0, 0) / p11, 1.0, 1e-9) << "r = " << r;
    EXPECT_NEAR(s.P(0, 1) / p12, 1.0, 1e-9) << "r = " << r;
    EXPECT_NEAR(s.P(1, 1) / p22, 1.0, 1e-9) << "r = " << r;
    EXPECT_LT(residual(p, false, s.P), 1e-9) << "r = " << r;
    // The DARE of the same plant sampled at 1 ms (Hewer's iteration): no closed form, the
    // test's own residual instead.
    math::LqrProblem pd = p;
    math::discretize_zoh(p.A, p.B, 1e-3, pd.A, pd.B);
    ASSERT_TRUE(math::solve_lqr(pd, math::RiccatiDomain::Discrete, s, issues)) << r;
    EXPECT_LT(residual(pd, true, s.P), 1e-9) << "discrete, r = " << r;
  }
}

TEST(Riccati, CrossTermEqualsCompletedSquare) {
  // With N, the gain equals K0 + R^-1 N' where K0 solves the problem without N for
  // Abar = A - B R^-1 N', Qbar = Q - N R^-1 N' (a property independent of the solver's pencil).
  Case c = load("random4_cross");
  math::RiccatiSolution s, s0;
  std::vector<math::RiccatiIssue> issues;
  ASSERT_TRUE(math::solve_lqr(c.p, math::RiccatiDomain::Continuous, s, issues));
  const Eigen::MatrixXd RiNt = c.p.R.inverse() * c.p.N.transpose();
  math::LqrProblem q{c.p.A - c.p.B * RiNt, c.p.B, c.p.Q - c.p.N * RiNt, c.p.R, {}};
  q.Q = 0.5 * (q.Q + q.Q.transpose());
  ASSERT_TRUE(math::solve_lqr(q, math::RiccatiDomain::Continuous, s0, issues));
  EXPECT_LT(rel(s.P, s0.P), 1e-10);
  EXPECT_LT(rel(s.K, s0.K + RiNt), 1e-10);
}

TEST(Riccati, RefusesWithTheReason) {
  Case ns = load("not_stabilizable");
  math::RiccatiSolution s;
  std::vector<math::RiccatiIssue> issues;
  EXPECT_FALSE(math::solve_lqr(ns.p, math::RiccatiDomain::Continuous, s, issues));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].message,
            "the pair (A, B) is not stabilizable: the eigenvalue 1 of A is not in the open left half-plane and not "
            "controllable (PBH: rank [A - lambda I, B] < 2); no feedback u = -Kx can stabilize it");
  Case nd = load("not_detectable");
  EXPECT_FALSE(math::solve_lqr(nd.p, math::RiccatiDomain::Continuous, s, issues));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].message,
            "the pair (Q, A) is not detectable: the eigenvalue 1 of A is not stable and not seen by the state weight Q "
            "(PBH: rank [A - lambda I; Q] < 2); weight that mode in Q so that a stabilizing solution exists");
  // A discrete integrator (eigenvalue 1 on the unit circle) that B cannot reach.
  math::LqrProblem d{Eigen::Matrix2d{{1, 0}, {0, 0.5}}, Eigen::Vector2d{0, 1}, Eigen::Matrix2d::Identity(),
                     Eigen::Matrix<double, 1, 1>{1.0}, {}};
  EXPECT_FALSE(math::solve_lqr(d, math::RiccatiDomain::Discrete, s, issues));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].message.find("not inside the unit circle"), std::string::npos) << issues[0].message;
}

TEST(Riccati, ShapeChecksReportEveryProblem) {
  math::LqrProblem p{Eigen::Matrix2d{{0, 1}, {0, 0}}, Eigen::Vector2d{0, 1}, Eigen::Matrix2d{{1, 2}, {0, 1}},
                     Eigen::Matrix<double, 1, 1>{-1.0}, {}};
  auto issues = math::check_lqr_shape(p);
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].matrix, "Q");
  EXPECT_EQ(issues[0].message, "Q is not symmetric (max |Q - Q'| = 2); expected a symmetric positive semidefinite matrix");
  EXPECT_EQ(issues[1].matrix, "R");
  EXPECT_EQ(issues[1].message, "R is not positive definite (smallest eigenvalue -1); expected a symmetric positive definite matrix");
  math::LqrProblem w{Eigen::Matrix2d::Zero(), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                     Eigen::Matrix<double, 1, 1>{1.0}, {}};
  issues = math::check_lqr_shape(w);
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].message, "B is 3x1; expected 2 x m with m >= 1 (as many rows as A)");
  EXPECT_EQ(issues[1].message, "Q is 3x3; expected 2x2 like A");
}

TEST(LqrGainBlock, SolvesAtBuildAppliesMinusKxAndTunes) {
  BlockHarness b("lqr.gain", {{"a", "[[0, 1], [0, 0]]"}, {"b", "[[0], [1]]"}, {"q", "[[1, 0], [0, 1]]"}, {"r", "1"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  b.set_input(0, {1.0, 2.0});
  EXPECT_EQ(b.step(), BlockStatus::Ok);
  EXPECT_NEAR(b.y(), -(1.0 + 2.0 * std::sqrt(3.0)), 1e-12);
  auto d = b.block().derived();
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d[0].first, "K");
  ASSERT_EQ(d[0].second.substr(0, 2), "[[");
  EXPECT_NEAR(std::stod(d[0].second.substr(2)), 1.0, 1e-12);  // K(0,0) = 1
  // Tune Q = 4 I: closed form of the double integrator K = [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))] = [2, 2 sqrt2].
  std::string why;
  ASSERT_TRUE(b.tune("q", "[[4, 0], [0, 4]]", &why)) << why;
  b.set_input(0, {1.0, 0.0});
  b.step();
  EXPECT_NEAR(b.y(), -2.0, 1e-11);
  b.set_input(0, {0.0, 1.0});
  b.step();
  EXPECT_NEAR(b.y(), -2.0 * std::sqrt(2.0), 1e-11);
  // Q = diag(0, 1) leaves the position (a double eigenvalue 0) undetectable: rejected, gain kept.
  EXPECT_FALSE(b.tune("q", "[[0, 0], [0, 1]]", &why));
  EXPECT_NE(why.find("not detectable"), std::string::npos) << why;
  b.step();
  EXPECT_NEAR(b.y(), -2.0 * std::sqrt(2.0), 1e-11);
  // NaN on the input: fault, u = 0.
  b.set_input(0, {std::nan(""), 0.0});
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
  EXPECT_EQ(b.y(), 0.0);
}

TEST(LqrGainBlock, ZohDomainMatchesScipyAndRegulatesThePlant) {
  BlockHarness b("lqr.gain", {{"a", "[[0, 1], [0, 0]]"}, {"b", "[[0], [1]]"}, {"q", "[[1, 0], [0, 1]]"}, {"r", "1"},
                              {"domain", "zoh"}, {"reference", "true"}},
                 0.01);
  ASSERT_TRUE(b.ok()) << b.errors();
  const Eigen::MatrixXd Kref = csv(kData + "double_integrator_zoh/K_ref.csv");
  const Eigen::MatrixXd Ad = csv(kData + "double_integrator_zoh/Ad_ref.csv");
  const Eigen::MatrixXd Bd = csv(kData + "double_integrator_zoh/Bd_ref.csv");
  b.set_input(0, {1.0, 0.0});
  b.set_input(1, {0.0, 0.0});
  b.step();
  EXPECT_NEAR(b.y(), -Kref(0, 0), 1e-9 * Kref.norm());
  // Closed loop with the sampled plant: x -> x_ref.
  Eigen::Vector2d x{0.3, -0.2};
  const Eigen::Vector2d xr{1.0, 0.0};
  for (int k = 0; k < 3000; ++k) {
    b.set_input(0, {x(0), x(1)});
    b.set_input(1, {xr(0), xr(1)});
    ASSERT_EQ(b.step(), BlockStatus::Ok);
    x = Ad * x + Bd * b.y();
  }
  EXPECT_NEAR(x(0), 1.0, 1e-6);
  EXPECT_NEAR(x(1), 0.0, 1e-6);
}

TEST(LqrGainBlock, RefusesNonStabilizableAtBuild) {
  EXPECT_EQ(build_errors("lqr.gain", {{"a", "[[1, 0], [0, -1]]"}, {"b", "[[0], [1]]"}, {"q", "[[1, 0], [0, 1]]"}, {"r", "1"}}),
            "<test>: error: block 'b': the pair (A, B) is not stabilizable: the eigenvalue 1 of A is not in the open "
            "left half-plane and not controllable (PBH: rank [A - lambda I, B] < 2); no feedback u = -Kx can stabilize "
            "it\n");
  // Bad shapes point at the parameter (line 3 = 'q', line 4 = 'r' in the harness).
  EXPECT_EQ(build_errors("lqr.gain", {{"a", "[[0, 1], [0, 0]]"}, {"b", "[[0], [1]]"}, {"q", "[[1, 2], [0, 1]]"}, {"r", "0"}}),
            "<test>:3:1: error: block 'b': Q is not symmetric (max |Q - Q'| = 2); expected a symmetric positive "
            "semidefinite matrix\n"
            "<test>:4:1: error: block 'b': R is not positive definite (smallest eigenvalue 0); expected a symmetric "
            "positive definite matrix\n");
}

// Seed 002 eq (2.1.2) in SI units (pressure in Pa; diagrams/seeds/angle_manipulator_lqr.yaml uses
// bar): entries 11 decades apart. The block balances the state before the PBH tests and the solve,
// so it accepts this stabilizable, detectable problem (it used to refuse it as "not stabilizable")
// and gives SciPy's gain: solve_continuous_are, SciPy 1.10.1, K = [18.263387582482252,
// 50.000000000000085, 5.4307983401449194e-05], eigenvalues -156.365, -10.2868, -3.76557.
TEST(LqrGainBlock, BalancesABadlyScaledModelInSIUnits) {
  BlockHarness b("lqr.gain", {{"a", "[[0, 0, 3.8603904e-5], [1, 0, 0], [-6.1242116e5, 0, 0]]"},
                              {"b", "[[0], [0], [3.1379859e6]]"},
                              {"q", "[[8, 0, 0], [0, 100, 0], [0, 0, 1e-10]]"},
                              {"r", "0.04"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  const double kref[3] = {18.263387582482252, 50.000000000000085, 5.4307983401449194e-05};
  for (int j = 0; j < 3; ++j) {
    std::vector<double> x(3, 0.0);
    x[static_cast<std::size_t>(j)] = 1.0;
    b.set_input(0, x);
    ASSERT_EQ(b.step(), BlockStatus::Ok);
    EXPECT_NEAR(-b.y(), kref[j], 1e-9 * std::abs(kref[j])) << j;
  }
  // The same problem in bar (x3 / 1e5) gives K3 * 1e-5 per Pa: the scaling is undone exactly.
  BlockHarness bar("lqr.gain", {{"a", "[[0, 0, 3.8603904], [1, 0, 0], [-6.1242116, 0, 0]]"},
                                {"b", "[[0], [0], [31.379859]]"},
                                {"q", "[[8, 0, 0], [0, 100, 0], [0, 0, 1]]"},
                                {"r", "0.04"}});
  ASSERT_TRUE(bar.ok()) << bar.errors();
  bar.set_input(0, {0.0, 0.0, 1.0});
  bar.step();
  EXPECT_NEAR(-bar.y() * 1e-5, kref[2], 1e-9 * kref[2]);
  // derived(): the residual is that of the problem as given, and the eigenvalues SciPy's.
  bool residual = false, eig = false;
  for (const auto& [k, v] : b.block().derived()) {
    if (k == "riccati_residual") {
      residual = true;
      EXPECT_LT(std::stod(v), 1e-9) << v;
    }
    if (k == "closed_loop_eigenvalues") {
      eig = true;
      EXPECT_NE(v.find("-156.365"), std::string::npos) << v;
      EXPECT_NE(v.find("-3.76557"), std::string::npos) << v;
    }
  }
  EXPECT_TRUE(residual && eig);
  // Still refused when truly uncontrollable, however it is scaled.
  EXPECT_NE(build_errors("lqr.gain", {{"a", "[[1e6, 0], [0, -1e-6]]"}, {"b", "[[0], [1e-3]]"}, {"q", "[[1, 0], [0, 1]]"},
                                      {"r", "1"}})
                .find("not stabilizable"),
            std::string::npos);
}

TEST(StateFeedbackBlock, ModesAndErrors) {
  BlockHarness n("control.state_feedback", {{"k", "[[1, 2], [3, 4]]"}});
  ASSERT_TRUE(n.ok()) << n.errors();
  n.set_input(0, {1.0, -1.0});
  n.step();
  EXPECT_EQ(n.out(), (std::vector<double>{1.0, 1.0}));
  BlockHarness s("control.state_feedback", {{"k", "[[1, 2]]"}, {"reference", "state"}});
  ASSERT_TRUE(s.ok()) << s.errors();
  s.set_input(0, {1.0, 1.0});
  s.set_input(1, {2.0, 0.5});
  s.step();
  EXPECT_DOUBLE_EQ(s.y(), -(1.0 * -1.0 + 2.0 * 0.5));
  // Nbar for unit DC gain of the double integrator with K = [1, sqrt3], y = x1:
  // Nbar = -(C (A - BK)^-1 B)^-1 = 1, so the steady state of x1 equals r.
  BlockHarness f("control.state_feedback", {{"k", "[[1, 1.7320508075688772]]"}, {"reference", "nbar"}, {"nbar", "1"}});
  ASSERT_TRUE(f.ok()) << f.errors();
  double x1 = 0, x2 = 0;
  const double dt = 1e-3;
  for (int k = 0; k < 20000; ++k) {  // semi-implicit Euler of x1' = x2, x2' = u
    f.set_input(0, {x1, x2});
    f.set_input(1, 0.7);
    f.step();
    x2 += dt * f.y();
    x1 += dt * x2;
  }
  EXPECT_NEAR(x1, 0.7, 1e-6);
  EXPECT_EQ(build_errors("control.state_feedback", {{"k", "[[1, 2]]"}, {"reference", "nbar"}}),
            "<test>: error: block 'b': reference 'nbar' needs the matrix 'nbar' (m x p); found none\n");
}

TEST(LqrCli, PrintsJsonMatchingScipy) {
  for (const std::string name :
       {"double_integrator", "angle_manipulator", "random4_cross", "double_integrator_zoh", "angle_manipulator_si"}) {
    Case c = load(name);
    const std::string d = kData + name + "/";
    std::vector<std::string> args{"lqr", "--A", d + "A.csv", "--B", d + "B.csv", "--Q", d + "Q.csv", "--R", d + "R.csv", "--json"};
    if (c.p.N.size()) args.insert(args.end(), {"--N", d + "N.csv"});
    if (c.domain == "zoh") args.insert(args.end(), {"--dt", std::to_string(c.dt)});
    std::string out, err;
    ASSERT_EQ(cli(args, out, err), 0) << err;
    const auto j = nlohmann::json::parse(out);
    const Eigen::MatrixXd Kref = csv(d + "K_ref.csv"), Pref = csv(d + "P_ref.csv");
    Eigen::MatrixXd K(Kref.rows(), Kref.cols()), P(Pref.rows(), Pref.cols());
    for (Eigen::Index r = 0; r < K.rows(); ++r)
      for (Eigen::Index cc = 0; cc < K.cols(); ++cc) K(r, cc) = j["K"][static_cast<std::size_t>(r)][static_cast<std::size_t>(cc)];
    for (Eigen::Index r = 0; r < P.rows(); ++r)
      for (Eigen::Index cc = 0; cc < P.cols(); ++cc) P(r, cc) = j["P"][static_cast<std::size_t>(r)][static_cast<std::size_t>(cc)];
    EXPECT_LT(rel(K, Kref), 1e-8) << name;
    EXPECT_LT(rel(P, Pref), 1e-8) << name;
    ASSERT_EQ(j["eigenvalues"].size(), static_cast<std::size_t>(c.p.A.rows()));
    for (const auto& e : j["eigenvalues"]) {
      if (c.domain == "zoh")
        EXPECT_LT(std::hypot(e[0].get<double>(), e[1].get<double>()), 1.0);
      else
        EXPECT_LT(e[0].get<double>(), 0.0);
    }
  }
}

TEST(LqrCli, TextOutputAndExitCodes) {
  const std::string d = kData + "double_integrator/";
  std::string out, err;
  ASSERT_EQ(cli({"lqr", "--A", d + "A.csv", "--B", d + "B.csv", "--Q", d + "Q.csv", "--R", d + "R.csv"}, out, err), 0) << err;
  EXPECT_NE(out.find("K (1x2) ="), std::string::npos) << out;
  EXPECT_NE(out.find("1.7320508075688"), std::string::npos) << out;
  EXPECT_NE(out.find("closed-loop eigenvalues"), std::string::npos) << out;

  const std::string ns = kData + "not_stabilizable/";
  EXPECT_EQ(cli({"lqr", "--A", ns + "A.csv", "--B", ns + "B.csv", "--Q", ns + "Q.csv", "--R", ns + "R.csv"}, out, err), 2);
  EXPECT_EQ(err,
            "error: the pair (A, B) is not stabilizable: the eigenvalue 1 of A is not in the open left half-plane and "
            "not controllable (PBH: rank [A - lambda I, B] < 2); no feedback u = -Kx can stabilize it\n");

  // Bad inputs: non-symmetric Q, R not PD, wrong size, unreadable and malformed files.
  const fs::path tmp = fs::temp_directory_path() / ("plcrt_lqr_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  auto write = [&](const std::string& n, const std::string& text) {
    std::ofstream(tmp / n) << text;
    return (tmp / n).string();
  };
  const std::string qbad = write("Qbad.csv", "1,2\n0,1\n"), rbad = write("Rbad.csv", "-1\n"),
                    b3 = write("B3.csv", "0\n1\n1\n"), junk = write("junk.csv", "1,2\n3,x4\n"),
                    ragged = write("ragged.csv", "1,2\n3\n");
  EXPECT_EQ(cli({"lqr", "--A", d + "A.csv", "--B", d + "B.csv", "--Q", qbad, "--R", rbad}, out, err), 2);
  EXPECT_EQ(err, qbad + ": error: Q is not symmetric (max |Q - Q'| = 2); expected a symmetric positive semidefinite matrix\n" +
                     rbad + ": error: R is not positive definite (smallest eigenvalue -1); expected a symmetric positive definite matrix\n");
  EXPECT_EQ(cli({"lqr", "--A", d + "A.csv", "--B", b3, "--Q", d + "Q.csv", "--R", d + "R.csv"}, out, err), 2);
  EXPECT_EQ(err, b3 + ": error: B is 3x1; expected 2 x m with m >= 1 (as many rows as A)\n");
  EXPECT_EQ(cli({"lqr", "--A", junk, "--B", d + "B.csv", "--Q", d + "Q.csv", "--R", d + "R.csv"}, out, err), 2);
  EXPECT_EQ(err, junk + ":2:3: error: CSV column 2: found 'x4'; expected a finite number\n");
  EXPECT_EQ(cli({"lqr", "--A", ragged, "--B", d + "B.csv", "--Q", d + "Q.csv", "--R", d + "R.csv"}, out, err), 2);
  EXPECT_EQ(err, ragged + ":2:1: error: row has 1 values; expected 2 like the first row (line 1)\n");
  const std::string missing = (tmp / "nope.csv").string();
  EXPECT_EQ(cli({"lqr", "--A", missing, "--B", d + "B.csv", "--Q", d + "Q.csv", "--R", d + "R.csv"}, out, err), 2);
  EXPECT_EQ(err, missing + ": error: cannot open '" + missing + "': no such file\n");
  fs::remove_all(tmp);
}
