// The scan statistics: histogram percentiles against an exact nearest-rank computation on the
// same samples (within the bucket width, 1/64), extremes exact; overrun log order.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "plcrt/runtime/stats.hpp"

using namespace plcrt;

TEST(Histogram, BucketsCoverEveryValueWithinOneSixtyFourth) {
  for (std::int64_t v : std::vector<std::int64_t>{0, 1, 63, 64, 65, 127, 128, 1000, 123456, 999999999, std::int64_t{1} << 40, INT64_MAX / 2}) {
    const int b = Histogram::bucket_of(v);
    ASSERT_GE(b, 0);
    ASSERT_LT(b, Histogram::kBuckets);
    const std::int64_t hi = Histogram::bucket_upper(b);
    EXPECT_GE(hi, v) << v;
    EXPECT_LE(static_cast<double>(hi - v), static_cast<double>(v) / 64.0 + 1e-9) << v;
    if (b > 0) {
      EXPECT_LT(Histogram::bucket_upper(b - 1), v) << v;  // v is not in the bucket below
    }
  }
}

TEST(Histogram, PercentilesMatchNearestRankOnTheSameSamples) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(10.0, 1.0);  // a latency-like tail around 22 us
  Histogram h;
  std::vector<std::int64_t> xs;
  for (int i = 0; i < 100000; ++i) {
    const auto v = static_cast<std::int64_t>(dist(rng));
    xs.push_back(v);
    h.record(v);
  }
  std::sort(xs.begin(), xs.end());
  auto exact = [&](double q) { return xs[static_cast<std::size_t>(std::ceil(q * static_cast<double>(xs.size()))) - 1]; };
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double e = static_cast<double>(exact(q));
    const double got = static_cast<double>(h.percentile(q));
    EXPECT_GE(got, e) << q;
    EXPECT_LE(got, e * (1.0 + 1.0 / 64.0) + 1.0) << q;
  }
  EXPECT_EQ(h.min(), xs.front());
  EXPECT_EQ(h.max(), xs.back());
  EXPECT_EQ(h.percentile(1.0), xs.back());
  EXPECT_EQ(h.count(), 100000u);
  double sum = 0;
  for (auto v : xs) sum += static_cast<double>(v);
  EXPECT_NEAR(h.mean(), sum / 100000.0, 1e-6 * sum / 100000.0);
}

TEST(Histogram, EmptyAndNegative) {
  Histogram h;
  EXPECT_EQ(h.percentile(0.99), 0);
  EXPECT_EQ(h.min(), 0);
  h.record(-5);  // a clock that stepped backwards counts as zero latency
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.count(), 1u);
}

TEST(ScanStats, OverrunLogKeepsTheNewestInOrderAndCountsTheLongestBlock) {
  ScanStats st(3, 0);
  for (int i = 0; i < 100; ++i) st.add_overrun({.tick = i, .scan_ns = 1000 + i, .late_ns = 10, .wake_ns = 0, .block = i % 3, .block_ns = 500}, 1);
  const auto rec = st.recent_overruns();
  ASSERT_EQ(rec.size(), ScanStats::kOverrunLog - 1);
  EXPECT_EQ(rec.front().tick, 100 - static_cast<std::int64_t>(ScanStats::kOverrunLog - 1));
  EXPECT_EQ(rec.back().tick, 99);
  EXPECT_EQ(st.overruns(), 100u);
  EXPECT_EQ(st.block_cost(0).longest_in_overrun, 34u);
  EXPECT_EQ(st.block_cost(1).longest_in_overrun, 33u);
}

TEST(ScanStats, ProfileAccumulatesMeanAndMaxPerBlock) {
  ScanStats st(2, 1);
  const std::int64_t b1[] = {100, 0}, b2[] = {300, 50}, m[] = {7};
  st.add_profile(b1, m);
  st.add_profile(b2, m);
  EXPECT_DOUBLE_EQ(st.block_cost(0).mean_ns, 200.0);
  EXPECT_EQ(st.block_cost(0).max_ns, 300);
  EXPECT_EQ(st.block_cost(1).runs, 1u);  // 0 = did not run in that scan
  EXPECT_EQ(st.module_cost(0).max_ns, 7);
}
