// lookup.table1d / table2d by hand at breakpoints, midpoints and outside; rate.hold / rate.delay
// through the compiler and executor in a two-rate diagram.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
double look(BlockHarness& b, double u) {
  b.set_input(0, u);
  b.step();
  return b.y();
}
}  // namespace

TEST(LookupTable1d, LinearAtBreakpointsMidpointsAndOutside) {
  BlockHarness c("lookup.table1d", {{"breakpoints", "[-1, 0, 2]"}, {"values", "[3, 1, 5]"}});
  ASSERT_TRUE(c.ok()) << c.errors();
  EXPECT_DOUBLE_EQ(look(c, -1), 3);
  EXPECT_DOUBLE_EQ(look(c, 0), 1);
  EXPECT_DOUBLE_EQ(look(c, 2), 5);
  EXPECT_DOUBLE_EQ(look(c, -0.5), 2);
  EXPECT_DOUBLE_EQ(look(c, 1), 3);
  EXPECT_DOUBLE_EQ(look(c, 1.5), 4);
  EXPECT_DOUBLE_EQ(look(c, -7), 3);  // clamp
  EXPECT_DOUBLE_EQ(look(c, 9), 5);
  BlockHarness l("lookup.table1d", {{"breakpoints", "[-1, 0, 2]"}, {"values", "[3, 1, 5]"}, {"extrapolation", "linear"}});
  ASSERT_TRUE(l.ok()) << l.errors();
  EXPECT_DOUBLE_EQ(look(l, -2), 5);  // slope -2 continued
  EXPECT_DOUBLE_EQ(look(l, 4), 9);   // slope 2 continued
  EXPECT_DOUBLE_EQ(look(l, 1), 3);
}

TEST(LookupTable1d, NearestAndPrevious) {
  BlockHarness n("lookup.table1d", {{"breakpoints", "[0, 1, 3]"}, {"values", "[10, 20, 30]"}, {"interpolation", "nearest"}});
  ASSERT_TRUE(n.ok()) << n.errors();
  EXPECT_DOUBLE_EQ(look(n, 0.4), 10);
  EXPECT_DOUBLE_EQ(look(n, 0.5), 20);  // tie -> upper
  EXPECT_DOUBLE_EQ(look(n, 1.9), 20);
  EXPECT_DOUBLE_EQ(look(n, 2.1), 30);
  EXPECT_DOUBLE_EQ(look(n, -5), 10);
  BlockHarness p("lookup.table1d", {{"breakpoints", "[0, 1, 3]"}, {"values", "[10, 20, 30]"}, {"interpolation", "previous"}});
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(look(p, 0.99), 10);
  EXPECT_DOUBLE_EQ(look(p, 1.0), 20);
  EXPECT_DOUBLE_EQ(look(p, 2.99), 20);
  EXPECT_DOUBLE_EQ(look(p, 3.0), 30);
  EXPECT_DOUBLE_EQ(look(p, 100), 30);
  p.set_input(0, kNaN);
  EXPECT_EQ(p.step(), BlockStatus::NonFiniteInput);
}

TEST(LookupTable1d, ErrorsPinned) {
  EXPECT_EQ(build_errors("lookup.table1d", {{"breakpoints", "[0, 2, 2, 1]"}, {"values", "[1, 2, 3]"}}),
            "<test>:1:1: error: block 'b': 'breakpoints' must be strictly increasing; element 2 (2.000000) is not above "
            "element 1 (2.000000)\n"
            "<test>:1:1: error: block 'b': 'breakpoints' must be strictly increasing; element 3 (1.000000) is not above "
            "element 2 (2.000000)\n"
            "<test>:2:1: error: block 'b': 'values' has 3 elements; expected 4, one per breakpoint\n");
  EXPECT_EQ(build_errors("lookup.table1d",
                         {{"breakpoints", "[0, 1]"}, {"values", "[1, 2]"}, {"interpolation", "nearest"}, {"extrapolation", "linear"}}),
            "<test>:4:1: error: block 'b': extrapolation 'linear' needs interpolation 'linear', found 'nearest'; use "
            "extrapolation 'clamp'\n");
  EXPECT_EQ(build_errors("lookup.table1d", {{"breakpoints", "[0]"}, {"values", "[1]"}}),
            "<test>:1:1: error: block 'b': 'breakpoints' has 1 element; expected at least 2\n");
}

TEST(LookupTable2d, BilinearByHand) {
  // f(r, c) = 10 r + c + r c on the grid is reproduced exactly by bilinear interpolation inside
  // each cell (bilinear forms are the interpolant's own space).
  BlockHarness b("lookup.table2d", {{"row_breakpoints", "[0, 1, 3]"},
                                    {"col_breakpoints", "[0, 2]"},
                                    {"table", "[[0, 2], [10, 14], [30, 38]]"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  auto f = [](double r, double c) { return 10 * r + c + r * c; };
  auto at = [&](double r, double c) {
    b.set_input(0, r);
    b.set_input(1, c);
    b.step();
    return b.y();
  };
  EXPECT_DOUBLE_EQ(at(1, 2), 14);
  EXPECT_DOUBLE_EQ(at(0.5, 1), f(0.5, 1));
  EXPECT_DOUBLE_EQ(at(2, 0.5), f(2, 0.5));
  EXPECT_DOUBLE_EQ(at(2.9, 1.7), f(2.9, 1.7));
  EXPECT_DOUBLE_EQ(at(5, -1), 30);   // clamped to (3, 0)
  EXPECT_DOUBLE_EQ(at(-1, 9), 2);    // clamped to (0, 2)
  BlockHarness l("lookup.table2d", {{"row_breakpoints", "[0, 1, 3]"},
                                    {"col_breakpoints", "[0, 2]"},
                                    {"table", "[[0, 2], [10, 14], [30, 38]]"},
                                    {"extrapolation", "linear"}});
  l.set_input(0, 4);
  l.set_input(1, 3);
  l.step();
  EXPECT_DOUBLE_EQ(l.y(), f(4, 3));  // the edge cell's bilinear surface continued
  EXPECT_EQ(build_errors("lookup.table2d",
                         {{"row_breakpoints", "[0, 1]"}, {"col_breakpoints", "[0, 1, 2]"}, {"table", "[[1, 2], [3, 4]]"}}),
            "<test>:3:1: error: block 'b': 'table' is 2x2; expected 2x3 (one row per row breakpoint, one column per "
            "column breakpoint)\n");
}

TEST(RateBlocks, MarkedAsRateTransitions) {
  BlockHarness h("rate.hold", {{"width", "2"}});
  BlockHarness d("rate.delay", {{"width", "2"}, {"initial", "[1, 2]"}});
  ASSERT_TRUE(h.ok() && d.ok()) << h.errors() << d.errors();
  EXPECT_TRUE(h.block().is_rate_transition());
  EXPECT_TRUE(d.block().is_rate_transition());
  EXPECT_TRUE(h.block().feedthrough(0, 0));
  EXPECT_FALSE(d.block().feedthrough(0, 0));
  h.set_input(0, {3, 4});
  h.step();
  EXPECT_EQ(h.out(), (std::vector<double>{3, 4}));
  d.set_input(0, {3, 4});
  d.step();
  EXPECT_EQ(d.out(), (std::vector<double>{1, 2}));
  d.step();
  EXPECT_EQ(d.out(), (std::vector<double>{3, 4}));
  EXPECT_EQ(build_errors("rate.delay", {{"width", "2"}, {"initial", "[1, 2, 3]"}}),
            "<test>:2:1: error: block 'b': parameter 'initial' has 3 elements; expected 2 (or 1, used for every element)\n");
}

#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"

namespace {
plcrt::BlockSpec block(const std::string& name, const std::string& type, const std::string& task,
                       std::vector<std::pair<std::string, std::string>> params, std::vector<std::string> inputs) {
  auto file = std::make_shared<const std::string>("<rate>");
  plcrt::BlockSpec b;
  b.name = name;
  b.type = type;
  b.task = task;
  b.mark = b.type_mark = b.task_mark = {file, 1, 1};
  for (auto& [k, v] : params) {
    plcrt::Node n;
    EXPECT_TRUE(plcrt::parse_flow(v, b.mark, n));
    b.params.push_back({k, b.mark, n});
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    plcrt::InputSpec in;
    in.index = static_cast<int>(i);
    in.source.block = inputs[i];
    in.source.mark = b.mark;
    b.inputs.push_back(in);
  }
  return b;
}

plcrt::DiagramSpec two_rate(bool with_transitions) {
  plcrt::DiagramSpec s;
  s.name = "two_rate";
  s.base_period = 0.001;
  s.tasks.push_back({"slow", 0.005, {}});
  // ramp y = k (slope 1000/s at 1 ms), read by the slow task through a hold and a delay, and
  // the hold's output read back by a fast gain.
  s.blocks.push_back(block("ramp", "signal.ramp", "", {{"slope", "1000"}}, {}));
  if (with_transitions) {
    s.blocks.push_back(block("hold", "rate.hold", "slow", {}, {"ramp"}));
    s.blocks.push_back(block("delay", "rate.delay", "slow", {}, {"ramp"}));
    s.blocks.push_back(block("fast", "math.gain", "", {{"k", "1"}}, {"hold"}));
  } else {
    s.blocks.push_back(block("slow_gain", "math.gain", "slow", {{"k", "1"}}, {"ramp"}));
  }
  return s;
}
}  // namespace

TEST(RateBlocks, TwoRateDiagramThroughExecutor) {
  plcrt::Compiler comp(plcrt::testing::standard_registry());
  plcrt::Diagnostics diag;
  auto d = comp.compile(two_rate(true), diag);
  ASSERT_TRUE(d) << diag.str();
  plcrt::Executor ex(*d);
  int hold = -1, delay = -1, fast = -1, e = 0;
  std::string err;
  ASSERT_TRUE(d->resolve_signal("hold", hold, e, err)) << err;
  ASSERT_TRUE(d->resolve_signal("delay", delay, e, err)) << err;
  ASSERT_TRUE(d->resolve_signal("fast", fast, e, err)) << err;
  for (int k = 0; k < 40; ++k) {
    ASSERT_EQ(ex.scan(), plcrt::ScanResult::Ok) << ex.fault_message();
    const int last_slow = (k / 5) * 5;
    EXPECT_NEAR(ex.value(hold), last_slow, 1e-9) << k;  // sampled at the slow tick, held
    EXPECT_NEAR(ex.value(fast), last_slow, 1e-9) << k;
    EXPECT_NEAR(ex.value(delay), k < 5 ? 0.0 : last_slow - 5, 1e-9) << k;  // one slow period late
  }
  // Without a rate-transition block the cross-rate connection is rejected.
  plcrt::Diagnostics d2;
  EXPECT_FALSE(comp.compile(two_rate(false), d2));
  EXPECT_TRUE(d2.has_errors());
}
