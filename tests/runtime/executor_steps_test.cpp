// The executor's finite safety net on every output of a block, whatever the block's output count
// (the check goes by cases of the count), and the simple blocks' sums in their fixed order, to
// the bit (-0 included).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "harness.hpp"
#include "plcrt/runtime/executor.hpp"

using namespace plcrt;

namespace {

using plcrt::testing::compile_yaml;

int sig(const Diagram& d, const std::string& ref) {
  int s, e;
  std::string err;
  EXPECT_TRUE(d.resolve_signal(ref, s, e, err)) << err;
  return s;
}

std::string vec(int n, double v) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(v + i);
  return s + "]";
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

}  // namespace

TEST(ExecutorSteps, ANonFiniteValueInAnyOutputElementFaultsItsBlock) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (int w = 1; w <= 7; ++w) {
    auto d = compile_yaml("blocks:\n  a: {type: math.constant, value: " + vec(w, 1) +
                          "}\n  g: {type: math.gain, k: 2, width: " + std::to_string(w) +
                          ", in: a.y}\n  h: {type: math.gain, k: 3, width: " + std::to_string(w) + ", in: g.y}\n");
    ASSERT_TRUE(d);
    for (int pos = 0; pos < w; ++pos) {
      for (double v : bad) {
        Executor ex(*d);
        ASSERT_EQ(ex.scan(), ScanResult::Ok);
        // Forced after 'a' ran, so 'a' passes; g's product is not finite at `pos`.
        ex.force(sig(*d, "a.y"), pos, v);
        EXPECT_EQ(ex.scan(), ScanResult::Faulted) << "width " << w << " element " << pos;
        ASSERT_TRUE(ex.fault().active);
        EXPECT_EQ(d->blocks()[static_cast<std::size_t>(ex.fault().block)].name, "g") << "width " << w << " element " << pos;
        EXPECT_EQ(ex.fault().status, BlockStatus::NonFiniteOutput);
      }
    }
  }
}

TEST(ExecutorSteps, ExtremeFiniteOutputsPass) {
  for (int w : {1, 2, 3, 4, 5, 8}) {
    auto d = compile_yaml("blocks:\n  a: {type: math.constant, value: " + vec(w, 0) + "}\n  g: {type: math.gain, k: 1, width: " +
                          std::to_string(w) + ", in: a.y}\n");
    ASSERT_TRUE(d);
    Executor ex(*d);
    const double vals[] = {std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::denorm_min(), -0.0};
    for (int e = 0; e < w; ++e) ex.force(sig(*d, "a.y"), e, vals[e % 4]);
    EXPECT_EQ(ex.scan(), ScanResult::Ok) << "width " << w;
    EXPECT_FALSE(ex.fault().active);
  }
}

TEST(ExecutorSteps, SumsAddFromZeroInInputOrder) {
  auto d = compile_yaml(R"(
blocks:
  a: {type: math.constant, value: [0, 0]}
  b: {type: math.constant, value: [0, 0]}
  c: {type: math.constant, value: [0, 0]}
  e: {type: math.constant, value: [0, 0]}
  s2: {type: math.sum, signs: "+-", width: 2, in: [a.y, b.y]}
  s3: {type: math.sum, signs: "++-", width: 2, in: [a.y, b.y, c.y]}
  s4: {type: math.sum, signs: "+-++", width: 2, in: [a.y, b.y, c.y, e.y]}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  // -0 everywhere: 0 + (-0) - (-0) ... is +0, never -0. Large and small values: the order shows.
  const double va[] = {-0.0, 1e16}, vb[] = {0.0, -1.0}, vc[] = {-0.0, -1e16}, ve[] = {-0.0, 1.0};
  for (int k = 0; k < 2; ++k) {
    ex.force(sig(*d, "a.y"), k, va[k]);
    ex.force(sig(*d, "b.y"), k, vb[k]);
    ex.force(sig(*d, "c.y"), k, vc[k]);
    ex.force(sig(*d, "e.y"), k, ve[k]);
  }
  ASSERT_EQ(ex.scan(), ScanResult::Ok);
  for (int k = 0; k < 2; ++k) {
    double s2 = 0, s3 = 0, s4 = 0;
    s2 += 1.0 * va[k];
    s2 += -1.0 * vb[k];
    s3 += 1.0 * va[k];
    s3 += 1.0 * vb[k];
    s3 += -1.0 * vc[k];
    s4 += 1.0 * va[k];
    s4 += -1.0 * vb[k];
    s4 += 1.0 * vc[k];
    s4 += 1.0 * ve[k];
    EXPECT_EQ(bits(ex.value(sig(*d, "s2.y"), k)), bits(s2)) << k;
    EXPECT_EQ(bits(ex.value(sig(*d, "s3.y"), k)), bits(s3)) << k;
    EXPECT_EQ(bits(ex.value(sig(*d, "s4.y"), k)), bits(s4)) << k;
  }
  EXPECT_FALSE(std::signbit(ex.value(sig(*d, "s2.y"), 0)));
}

TEST(ExecutorSteps, MatrixGainRowsAddFromZeroInColumnOrder) {
  auto d = compile_yaml(R"(
blocks:
  a: {type: math.constant, value: [1, 1, 1]}
  g3: {type: math.gain, in: a.y, k: [[1e16, 1, -1e16], [1, 1e16, -1e16], [-0.0, -0.0, -0.0]]}
  b: {type: math.constant, value: [1, 1]}
  g2: {type: math.gain, in: b.y, k: [[1e16, 1], [-0.0, -0.0]]}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  ASSERT_EQ(ex.scan(), ScanResult::Ok);
  const double k3[3][3] = {{1e16, 1, -1e16}, {1, 1e16, -1e16}, {-0.0, -0.0, -0.0}}, u3[3] = {1, 1, 1};
  for (int r = 0; r < 3; ++r) {
    double s = 0;
    for (int c = 0; c < 3; ++c) s += k3[r][c] * u3[c];
    EXPECT_EQ(bits(ex.value(sig(*d, "g3.y"), r)), bits(s)) << r;
  }
  EXPECT_EQ(ex.value(sig(*d, "g3.y"), 0), 0.0);  // (1e16 + 1) - 1e16, in that order
  EXPECT_EQ(ex.value(sig(*d, "g3.y"), 1), 0.0);
  EXPECT_FALSE(std::signbit(ex.value(sig(*d, "g3.y"), 2)));  // 0 + -0 + -0 + -0
  EXPECT_EQ(ex.value(sig(*d, "g2.y"), 0), 1e16 + 1.0);
  EXPECT_FALSE(std::signbit(ex.value(sig(*d, "g2.y"), 1)));
}
