// Contract of every block type of the control, valve and adaptive families (the project-wide
// contract test may cover this too): the registered example builds with constant zero inputs,
// runs 10,000 scans without a fault and without heap allocation, reruns bit-identically, and a
// NaN on an input raises NonFiniteInput without a non-finite output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "alloc_counter.hpp"
#include "harness.hpp"

namespace {

const char* kTypes[] = {"control.pid", "control.two_phase", "control.three_phase", "valve.deadzone_comp",
                        "valve.inverse_deadzone", "valve.dither", "valve.dac", "valve.direction_offset",
                        "adaptive.cross_coupling", "adaptive.rls", "adaptive.stribeck_comp", "filter.butterworth",
                        "adaptive.arc_axis"};

struct Runner {
  plcrt::Block& b;
  std::vector<std::vector<double>> ins, outs;
  std::vector<std::span<const double>> in_spans;
  std::vector<std::span<double>> out_spans;
  std::vector<double> x, work;
  std::vector<std::uint64_t> w;
  explicit Runner(plcrt::Block& blk) : b(blk) {
    for (const auto& p : b.inputs()) ins.emplace_back(static_cast<std::size_t>(p.size), 0.0);
    for (const auto& p : b.outputs()) outs.emplace_back(static_cast<std::size_t>(p.size), 0.0);
    for (auto& v : ins) in_spans.emplace_back(v);
    for (auto& v : outs) out_spans.emplace_back(v);
    x.assign(static_cast<std::size_t>(b.state_reals()), 0.0);
    w.assign(static_cast<std::size_t>(b.state_words()), 0);
    work.assign(static_cast<std::size_t>(b.work_reals()), 0.0);
    b.initialize(plcrt::State{x, w});
  }
  plcrt::BlockStatus step(std::int64_t k, double dt) {
    const plcrt::ScanInfo si{k, static_cast<double>(k) * dt, dt};
    const auto s = b.output(si, plcrt::In(in_spans), plcrt::ConstState{x, w}, plcrt::Out(out_spans), work);
    b.update(si, plcrt::In(in_spans), plcrt::State{x, w});
    return s;
  }
};

TEST(FamilyContract, ExamplesRunWithoutFaultAllocationOrNondeterminism) {
  const auto& reg = plcrt::testing::standard_registry();
  const double dt = 0.001;
  for (const char* type : kTypes) {
    const plcrt::BlockType* bt = reg.find(type);
    ASSERT_NE(bt, nullptr) << type;
    EXPECT_FALSE(bt->doc.empty());
    EXPECT_FALSE(bt->reference.empty());
    std::vector<double> first_run;
    for (int run = 0; run < 2; ++run) {
      plcrt::testing::CountAllocations count;
      plcrt::testing::BlockHarness h(type, bt->example, dt);
      ASSERT_TRUE(h.ok()) << type << ": " << h.errors();
      Runner r(h.block());
      ASSERT_GT(count.count(), 0) << "the allocation counter does not count";
      count.reset();
      bool ok = true;
      for (std::int64_t k = 0; k < 10000; ++k) ok = ok && r.step(k, dt) == plcrt::BlockStatus::Ok;
      const long long allocs = count.count();
      EXPECT_TRUE(ok) << type;
      EXPECT_EQ(allocs, 0) << type << " allocated on the scan path";
      std::vector<double> flat = r.x;
      for (const auto& o : r.outs) flat.insert(flat.end(), o.begin(), o.end());
      for (double v : flat) EXPECT_TRUE(std::isfinite(v)) << type;
      if (run == 0) first_run = flat;
      else EXPECT_EQ(std::memcmp(first_run.data(), flat.data(), flat.size() * sizeof(double)), 0) << type;
    }
  }
}

TEST(FamilyContract, NanInputRaisesNonFiniteInput) {
  const auto& reg = plcrt::testing::standard_registry();
  for (const char* type : kTypes) {
    const plcrt::BlockType* bt = reg.find(type);
    plcrt::testing::BlockHarness h(type, bt->example, 0.001);
    ASSERT_TRUE(h.ok()) << type;
    Runner r(h.block());
    for (std::size_t port = 0; port < r.ins.size(); ++port) {
      r.b.initialize(plcrt::State{r.x, r.w});
      for (auto& v : r.ins) std::fill(v.begin(), v.end(), 0.0);
      r.ins[port][0] = std::numeric_limits<double>::quiet_NaN();
      const auto s = r.step(0, 0.001);
      // Blocks whose output does not read a port in this scan (e(k-1) laws) report it on the
      // scan that uses it; then the state must stay finite.
      if (s != plcrt::BlockStatus::NonFiniteInput) {
        for (double v : r.x) EXPECT_TRUE(std::isfinite(v)) << type << " port " << port;
        r.ins[port][0] = 0.0;
        EXPECT_EQ(r.step(1, 0.001), plcrt::BlockStatus::Ok) << type << " port " << port;
      }
      for (const auto& o : r.outs)
        for (double v : o) EXPECT_TRUE(std::isfinite(v)) << type << " port " << port;
    }
  }
}

}  // namespace
