// Cost per call of the delta robot kinematics (seed 000 §3) as run in a scan, and of one LQR solve
// (compile time / tune path, for scale). Run: build/bench/bench_kinematics
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "plcrt/blocks/math/delta_kinematics.hpp"
#include "plcrt/blocks/math/riccati.hpp"
#include "plcrt/blocks/math/trajectory.hpp"

namespace {

namespace math = plcrt::math;

// A fixed set of reachable points (FK of seeded random slider positions).
std::vector<math::Vec3> points(std::vector<math::Vec3>* qs) {
  const math::DeltaGeometry g;
  std::uint64_t st = 1;
  std::vector<math::Vec3> ps;
  while (ps.size() < 1024) {
    math::Vec3 q, p;
    for (auto& qi : q) qi = g.q_min + (g.q_max - g.q_min) * static_cast<double>(math::splitmix64(st) >> 11) * 0x1.0p-53;
    if (math::delta_fk(g, q, p) == math::KinResult::Ok) {
      ps.push_back(p);
      if (qs) qs->push_back(q);
    }
  }
  return ps;
}

void BM_DeltaIk(benchmark::State& s) {
  const math::DeltaGeometry g;
  const auto ps = points(nullptr);
  std::size_t i = 0;
  math::Vec3 q;
  for (auto _ : s) {
    benchmark::DoNotOptimize(math::delta_ik(g, ps[i++ & 1023], q));
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_DeltaIk);

void BM_DeltaFk(benchmark::State& s) {
  const math::DeltaGeometry g;
  std::vector<math::Vec3> qs;
  points(&qs);
  std::size_t i = 0;
  math::Vec3 p;
  for (auto _ : s) {
    benchmark::DoNotOptimize(math::delta_fk(g, qs[i++ & 1023], p));
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_DeltaFk);

void BM_DeltaJacobian(benchmark::State& s) {
  const math::DeltaGeometry g;
  std::vector<math::Vec3> qs;
  const auto ps = points(&qs);
  std::size_t i = 0;
  math::Mat3 J;
  for (auto _ : s) {
    const std::size_t k = i++ & 1023;
    benchmark::DoNotOptimize(math::delta_jacobian(g, ps[k], qs[k], J));
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_DeltaJacobian);

void BM_StarEval(benchmark::State& s) {
  math::StarLoop star;
  math::Pva3 o;
  double t = 0;
  for (auto _ : s) {
    star.eval(t, o);
    t += 1e-3;
    if (t > 10) t = 0;
    benchmark::DoNotOptimize(o);
  }
}
BENCHMARK(BM_StarEval);

void BM_LqrSolveAngleManipulator(benchmark::State& s) {
  // Seed 002 eq (2.1.2) with the illustrative numbers of tests/data/lqr/README.md.
  math::LqrProblem p;
  p.A = Eigen::Matrix3d{{0, 0, 16.08}, {1, 0, 0}, {-1.93, 0, 0}};
  p.B = Eigen::Vector3d{0, 0, 1};
  p.Q = Eigen::Vector3d{0, 100, 0.01}.asDiagonal();
  p.R = Eigen::MatrixXd::Constant(1, 1, 0.1);
  math::RiccatiSolution sol;
  std::vector<math::RiccatiIssue> issues;
  for (auto _ : s) benchmark::DoNotOptimize(math::solve_lqr(p, math::RiccatiDomain::Continuous, sol, issues));
}
BENCHMARK(BM_LqrSolveAngleManipulator);

}  // namespace

BENCHMARK_MAIN();
