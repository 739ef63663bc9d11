// Every basic-family type: registered with doc, reference and units, and its example builds and
// runs on zero inputs without a fault, bitwise identically twice (the contract test's property,
// here for this family alone so a failure points at it).
#include <gtest/gtest.h>

#include <cstring>

#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::standard_registry;

namespace {
bool basic_family(const std::string& n) {
  for (const char* p : {"math.", "discrete.", "signal.", "logic.", "lookup.", "rate.", "plant."})
    if (n.rfind(p, 0) == 0) return true;
  return false;
}
std::vector<std::string> basic_names() {
  std::vector<std::string> out;
  for (const auto& n : standard_registry().names())
    if (basic_family(n)) out.push_back(n);
  return out;
}
}  // namespace

TEST(BasicRegistry, AtLeast25TypesWithRequiredNames) {
  const auto names = basic_names();
  EXPECT_GE(names.size(), 25u);
  for (const char* req :
       {"math.product", "math.saturation", "math.dead_band", "math.rate_limiter", "math.abs", "math.sqrt", "math.exp",
        "math.sin", "math.cos", "math.atan2", "math.min", "math.max", "discrete.integrator", "discrete.filter1",
        "discrete.filter2", "signal.mux", "signal.demux", "signal.selector", "logic.switch", "logic.compare_hysteresis",
        "signal.ramp", "signal.sine", "signal.square", "signal.chirp", "signal.noise", "lookup.table1d", "lookup.table2d",
        "rate.hold", "rate.delay"})
    EXPECT_NE(standard_registry().find(req), nullptr) << req;
}

TEST(BasicRegistry, ExamplesRunOnZeroInputsBitwiseReproducibly) {
  for (const auto& name : basic_names()) {
    const plcrt::BlockType* bt = standard_registry().find(name);
    ASSERT_NE(bt, nullptr);
    EXPECT_FALSE(bt->doc.empty()) << name;
    EXPECT_FALSE(bt->reference.empty()) << name;
    for (const auto& p : bt->params) {
      if (p.kind == plcrt::ParamKind::Real || p.kind == plcrt::ParamKind::Vector || p.kind == plcrt::ParamKind::Matrix) {
        EXPECT_FALSE(p.unit.empty()) << name << "." << p.name;
      }
    }
    auto run = [&] {
      BlockHarness b(name, bt->example);
      EXPECT_TRUE(b.ok()) << name << ": " << b.errors();
      std::vector<double> trace;
      if (!b.ok()) return trace;
      for (int k = 0; k < 2000; ++k) {
        const BlockStatus s = b.step();
        if (s != BlockStatus::Ok) {
          ADD_FAILURE() << name << " faulted at scan " << k << ": " << plcrt::block_status_name(s);
          break;
        }
        for (std::size_t o = 0; o < b.block().outputs().size(); ++o)
          trace.insert(trace.end(), b.out(static_cast<int>(o)).begin(), b.out(static_cast<int>(o)).end());
      }
      return trace;
    };
    const auto a = run(), c = run();
    ASSERT_EQ(a.size(), c.size()) << name;
    EXPECT_EQ(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0) << name;
  }
}
