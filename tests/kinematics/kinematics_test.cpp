// Linear delta robot kinematics (seed 000 §3): roundtrips, the closed-form arm-length check, the
// printed eq (9), finite differences of the Jacobian, symmetry, singularities, stroke limits, the
// kin.* blocks and the `plcrt kin` command.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "env.hpp"
#include "harness.hpp"
#include "plcrt/blocks/math/delta_kinematics.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
namespace math = plcrt::math;
using math::KinResult;
using math::Vec3;

namespace {

const math::DeltaGeometry G{};  // Table 1
const double kS3 = std::sqrt(3.0);

// Random points inside the workspace: uniform q in the stroke, kept when FK succeeds.
std::vector<std::pair<Vec3, Vec3>> random_poses(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uq(G.q_min, G.q_max);
  std::vector<std::pair<Vec3, Vec3>> out;
  while (static_cast<int>(out.size()) < n) {
    Vec3 q{uq(rng), uq(rng), uq(rng)}, p;
    if (math::delta_fk(G, q, p) == KinResult::Ok) out.push_back({q, p});
  }
  return out;
}

// Seed 000 eq (9), the three rows exactly as printed (positive root).
Vec3 eq9(const Vec3& p) {
  const double x = p[0], y = p[1], z = p[2], r = G.r, l = G.l;
  return {x + r + std::sqrt(l * l - y * y - z * z),
          0.5 * (2 * r - x + kS3 * y + std::sqrt(4 * l * l - 3 * x * x - 2 * kS3 * x * y - y * y - 4 * z * z)),
          0.5 * (2 * r - x - kS3 * y + std::sqrt(4 * l * l - 3 * x * x + 2 * kS3 * x * y - y * y - 4 * z * z))};
}

int cli(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  const int rc = plcrt::cli::run_cli(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}

}  // namespace

TEST(DeltaKinematics, FkThenIkRoundtrip) {
  double worst = 0;
  for (const auto& [q, p] : random_poses(2000, 7)) {
    Vec3 q2;
    ASSERT_EQ(math::delta_ik(G, p, q2), KinResult::Ok);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(q2[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i)]));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(DeltaKinematics, IkThenFkRoundtripOnRandomWorkspacePoints) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-0.45, 0.45), uz(-0.67, -0.05);
  int tried = 0, inside = 0;
  double worst = 0;
  while (inside < 2000 && tried < 1000000) {
    ++tried;
    const Vec3 p{ux(rng), ux(rng), uz(rng)};
    Vec3 q, p2;
    if (math::delta_ik(G, p, q) != KinResult::Ok) continue;
    ++inside;
    ASSERT_EQ(math::delta_fk(G, q, p2), KinResult::Ok) << p[0] << " " << p[1] << " " << p[2];
    for (std::size_t i = 0; i < 3; ++i) worst = std::max(worst, std::abs(p2[i] - p[i]));
  }
  EXPECT_EQ(inside, 2000);
  EXPECT_LT(worst, 1e-9);
}

TEST(DeltaKinematics, EveryArmHasLengthLAfterIk) {
  // Closed-form geometry, written out here: A_i = q_i u_i, B_i = p + r u_i, |B_i - A_i| = l.
  for (const auto& [q0, p] : random_poses(500, 3)) {
    Vec3 q;
    ASSERT_EQ(math::delta_ik(G, p, q), KinResult::Ok);
    for (int i = 0; i < 3; ++i) {
      const double ang = 2.0 * std::numbers::pi / 3.0 * i;
      const double ux = std::cos(ang), uy = std::sin(ang);
      const double qi = q[static_cast<std::size_t>(i)];
      const double dx = p[0] + G.r * ux - qi * ux, dy = p[1] + G.r * uy - qi * uy, dz = p[2];
      EXPECT_NEAR(std::sqrt(dx * dx + dy * dy + dz * dz), G.l, 1e-12);
      // The assembly branch: the slider lies radially beyond its platform joint.
      EXPECT_GT(qi, G.r + ux * p[0] + uy * p[1]);
    }
    (void)q0;
  }
}

TEST(DeltaKinematics, MatchesEquation9AsPrinted) {
  for (const auto& [q0, p] : random_poses(500, 5)) {
    Vec3 q;
    ASSERT_EQ(math::delta_ik(G, p, q), KinResult::Ok);
    const Vec3 e = eq9(p);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(q[i], e[i], 1e-12);
    (void)q0;
  }
}

TEST(DeltaKinematics, JacobianEqualsCentralDifferencesOfIk) {
  const double h = 1e-6;
  for (const auto& [q, p] : random_poses(300, 9)) {
    math::Mat3 J;
    ASSERT_EQ(math::delta_jacobian(G, p, q, J), KinResult::Ok);
    for (int c = 0; c < 3; ++c) {
      Vec3 pp = p, pm = p, qp, qm;
      pp[static_cast<std::size_t>(c)] += h;
      pm[static_cast<std::size_t>(c)] -= h;
      math::delta_ik_unlimited(G, pp, qp);
      math::delta_ik_unlimited(G, pm, qm);
      for (int r = 0; r < 3; ++r) {
        const double fd = (qp[static_cast<std::size_t>(r)] - qm[static_cast<std::size_t>(r)]) / (2 * h);
        EXPECT_NEAR(J[static_cast<std::size_t>(3 * r + c)], fd, 1e-6 * std::max(1.0, std::abs(fd)));
      }
    }
  }
}

TEST(DeltaKinematics, PrintedH32WouldFailTheDifferenceCheck) {
  // The extracted eq (20) has h32 = sqrt3 q2 - sqrt3 r + 2y; with q2 != q3 that disagrees with the
  // derivative of IK, which is why the implementation uses q3 (eq (17)).
  const Vec3 p{0.08, -0.05, -0.6};
  Vec3 q;
  ASSERT_EQ(math::delta_ik(G, p, q), KinResult::Ok);
  ASSERT_GT(std::abs(q[1] - q[2]), 0.05);
  const double d33 = -2 * q[2] + 2 * G.r - p[0] - kS3 * p[1];
  const double printed = (kS3 * q[1] - kS3 * G.r + 2 * p[1]) / d33;
  const double h = 1e-6;
  Vec3 qp, qm;
  math::delta_ik_unlimited(G, {p[0], p[1] + h, p[2]}, qp);
  math::delta_ik_unlimited(G, {p[0], p[1] - h, p[2]}, qm);
  const double fd = (qp[2] - qm[2]) / (2 * h);
  math::Mat3 J;
  math::delta_jacobian(G, p, q, J);
  EXPECT_NEAR(J[7], fd, 1e-7);
  EXPECT_GT(std::abs(printed - fd), 0.05);
}

TEST(DeltaKinematics, RotatingBy120DegreesPermutesQ) {
  const double c = std::cos(2 * std::numbers::pi / 3), s = std::sin(2 * std::numbers::pi / 3);
  for (const auto& [q0, p] : random_poses(300, 13)) {
    const Vec3 pr{c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]};
    Vec3 q, qr;
    ASSERT_EQ(math::delta_ik_unlimited(G, p, q), KinResult::Ok);
    ASSERT_EQ(math::delta_ik_unlimited(G, pr, qr), KinResult::Ok);
    // Rail 2 sees the rotated point as rail 1 saw the original: q(R p) = (q3, q1, q2).
    EXPECT_NEAR(qr[0], q[2], 1e-12);
    EXPECT_NEAR(qr[1], q[0], 1e-12);
    EXPECT_NEAR(qr[2], q[1], 1e-12);
    (void)q0;
  }
}

TEST(DeltaKinematics, SingularitiesAreDetected) {
  Vec3 p, q;
  // Eq (25): q1 = q2 = q3 = r, the FK denominator of (12)-(13) vanishes.
  EXPECT_EQ(math::delta_fk_unlimited(G, {G.r, G.r, G.r}, p), KinResult::Singular);
  // An arm perpendicular to its rail (d11 = 0, IK singular): l^2 - y^2 - z^2 = 0.
  p = {0.1, 0.0, -G.l};
  math::delta_ik_unlimited(G, p, q);
  math::Mat3 J;
  EXPECT_EQ(math::delta_jacobian(G, p, q, J), KinResult::Singular);
  EXPECT_NEAR(math::delta_margins(G, p, q).ik, 0.0, 1e-12);
  // Eq (24): z = 0, det H = 0 (platform in the base plane).
  p = {0.05, 0.02, 0.0};
  ASSERT_EQ(math::delta_ik_unlimited(G, p, q), KinResult::Ok);
  EXPECT_NEAR(math::delta_margins(G, p, q).fk, 0.0, 1e-15);
  // FK from those q: the solution has z = 0, not below the base.
  EXPECT_EQ(math::delta_fk_unlimited(G, q, p), KinResult::AboveBase);
  // A regular pose has both margins well away from 0.
  p = {0.0, 0.0, -0.6};
  math::delta_ik(G, p, q);
  const auto m = math::delta_margins(G, p, q);
  EXPECT_GT(m.ik, 0.3);
  EXPECT_GT(m.fk, 0.01);
}

TEST(DeltaKinematics, ReachAndStrokeLimits) {
  Vec3 q, p;
  EXPECT_EQ(math::delta_ik(G, {0, 0, -0.8}, q), KinResult::OutOfReach);  // farther than l
  EXPECT_EQ(math::delta_ik(G, {0, 0, -0.2}, q), KinResult::BeyondStroke);  // q = r + sqrt(l^2 - z^2) = 0.70
  EXPECT_EQ(math::delta_ik(G, {-0.3, 0, -0.6}, q), KinResult::BelowStroke);  // q1 = -0.24 + 0.298 = 0.058 < 0.065
  EXPECT_EQ(math::delta_fk(G, {0.6, 0.3, 0.3}, p), KinResult::BeyondStroke);
  // The trajectories of seed 000 §5 stay inside: star vertices at z = -60 cm, helix at -65..-60 cm.
  for (const Vec3& v : {Vec3{0.10, 0, -0.6}, Vec3{-0.081, 0.059, -0.6}, Vec3{0.031, -0.095, -0.6},
                        Vec3{0.031, 0.095, -0.6}, Vec3{-0.081, -0.059, -0.6}, Vec3{0, 0.1, -0.65}, Vec3{0.1, 0, -0.60}})
    EXPECT_EQ(math::delta_ik(G, v, q), KinResult::Ok) << v[0] << "," << v[1] << "," << v[2];
}

TEST(DeltaBlocks, IkFkJacobianThroughTheHarness) {
  BlockHarness ik("kin.delta_ik", {{"frame_offset", "[0, 0, -0.6]"}, {"q_zero", "[0.1, 0.1, 0.1]"}});
  ASSERT_TRUE(ik.ok()) << ik.errors();
  ik.set_input(0, {0.05, -0.02, 0.01});
  ASSERT_EQ(ik.step(), BlockStatus::Ok);
  Vec3 q;
  math::delta_ik(G, {0.05, -0.02, -0.59}, q);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ik.y(0, i), q[static_cast<std::size_t>(i)] - 0.1, 1e-15);
  BlockHarness fk("kin.delta_fk", {{"frame_offset", "[0, 0, -0.6]"}, {"q_zero", "[0.1, 0.1, 0.1]"}});
  ASSERT_TRUE(fk.ok()) << fk.errors();
  fk.set_input(0, ik.out());
  ASSERT_EQ(fk.step(), BlockStatus::Ok);
  EXPECT_NEAR(fk.y(0, 0), 0.05, 1e-12);
  EXPECT_NEAR(fk.y(0, 1), -0.02, 1e-12);
  EXPECT_NEAR(fk.y(0, 2), 0.01, 1e-12);
  // Out of stroke: DomainError with a finite, clamped q.
  ik.set_input(0, {0.0, 0.0, 0.4});
  EXPECT_EQ(ik.step(), BlockStatus::DomainError);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(ik.y(0, i)));
  ik.set_input(0, {0.0, 0.0, -0.3});  // |p| = 0.9 > l
  EXPECT_EQ(ik.step(), BlockStatus::DomainError);
  ik.set_input(0, {std::nan(""), 0.0, 0.0});
  EXPECT_EQ(ik.step(), BlockStatus::NonFiniteInput);
  BlockHarness jb("kin.delta_jacobian", {{"frame_offset", "[0, 0, -0.6]"}});
  ASSERT_TRUE(jb.ok()) << jb.errors();
  jb.set_input(0, {0.05, -0.02, 0.01});
  ASSERT_EQ(jb.step(), BlockStatus::Ok);
  math::Mat3 J;
  math::delta_ik(G, {0.05, -0.02, -0.59}, q);
  math::delta_jacobian(G, {0.05, -0.02, -0.59}, q, J);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(jb.y(0, i), J[static_cast<std::size_t>(i)]);
  EXPECT_GT(jb.y(1, 0), 0.0);
  EXPECT_EQ(plcrt::testing::build_errors("kin.delta_ik", {{"q_min", "0.5"}, {"q_max", "0.4"}}),
            "<test>:2:1: error: block 'b': q_max = 0.4 is not above q_min = 0.5; expected q_min < q_max\n");
}

TEST(KinCli, IkFkJacobianAndErrors) {
  std::string out, err;
  ASSERT_EQ(cli({"kin", "ik", "0", "0", "-0.6"}, out, err), 0) << err;
  const double q0 = 0.06 + std::sqrt(0.67 * 0.67 - 0.36);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", q0);
  EXPECT_EQ(out, "q1,q2,q3\n" + std::string(buf) + "," + buf + "," + buf + "\n");
  ASSERT_EQ(cli({"kin", "fk", buf, buf, buf}, out, err), 0) << err;
  std::stringstream ss(out);
  std::string header, row;
  std::getline(ss, header);
  std::getline(ss, row);
  EXPECT_EQ(header, "x,y,z");
  double x, y, z;
  ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf", &x, &y, &z), 3);
  EXPECT_NEAR(x, 0, 1e-12);
  EXPECT_NEAR(y, 0, 1e-12);
  EXPECT_NEAR(z, -0.6, 1e-12);
  ASSERT_EQ(cli({"kin", "jacobian", "--", "0.05", "-0.02", "-0.59"}, out, err), 0) << err;
  EXPECT_EQ(std::count(out.begin(), out.end(), ','), 16);  // header + one row of nine
  // Out of reach: exit 2 naming the point.
  EXPECT_EQ(cli({"kin", "ik", "0", "0", "-0.9"}, out, err), 2);
  EXPECT_EQ(err, "point: error: point p = (0, 0, -0.9) m: out of reach of the arms; expected a point the arms (l = 0.67 m) "
                 "reach with 0.065 <= q_i <= 0.5 m\n");
  // A file with a header, one good and one out-of-stroke point.
  const auto path = (std::filesystem::temp_directory_path() / ("plcrt_kin_" + std::to_string(::getpid()) + ".csv")).string();
  std::ofstream(path) << "x,y,z\n0,0,-0.6\n0,0,-0.2\n";
  EXPECT_EQ(cli({"kin", "ik", "--input", path}, out, err), 2);
  EXPECT_EQ(err, path + ":3: point 2: error: point p = (0, 0, -0.2) m: beyond the stroke (q > q_max); expected a point the "
                        "arms (l = 0.67 m) reach with 0.065 <= q_i <= 0.5 m\n");
  std::ofstream(path) << "x,y,z\n0,0,-0.6\n0.05,0.05,-0.62\n";
  ASSERT_EQ(cli({"kin", "ik", "--input", path, "--l", "0.7"}, out, err), 0) << err;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3);
  std::filesystem::remove(path);
  EXPECT_EQ(cli({"kin", "ik", "0", "0"}, out, err), 2);
}

TEST(KinCli, MonteCarloWorkspaceIsSeededAndFeasible) {
  const auto dir = std::filesystem::temp_directory_path() / ("plcrt_ws_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "a.csv").string(), b = (dir / "b.csv").string();
  std::string out, err;
  ASSERT_EQ(cli({"kin", "workspace", "--samples", "20000", "--seed", "5", "-o", a}, out, err), 0) << err;
  ASSERT_EQ(cli({"kin", "workspace", "--samples", "20000", "--seed", "5", "-o", b}, out, err), 0) << err;
  std::ifstream fa(a), fb(b);
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  // Every row is reachable: the IK of its point (9 significant digits) is inside the stroke and
  // reproduces its q columns.
  std::stringstream rows(sa.str());
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "x,y,z,q1,q2,q3");
  int n = 0;
  while (std::getline(rows, line)) {
    Vec3 p, qf, q;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &p[0], &p[1], &p[2], &qf[0], &qf[1], &qf[2]), 6);
    math::delta_ik_unlimited(G, p, q);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(q[i], qf[i], 1e-6);
      EXPECT_GE(q[i], G.q_min - 1e-6);
      EXPECT_LE(q[i], G.q_max + 1e-6);
    }
    ++n;
  }
  EXPECT_GT(n, 100);
  EXPECT_NE(out.find(std::to_string(n) + " of 20000 samples"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}
