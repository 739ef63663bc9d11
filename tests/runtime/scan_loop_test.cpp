// The one scan loop on a FakeClock: overrun detection and attribution, skipped deadlines, the
// three policies, and the true elapsed time blocks see after a skip. A test module stands in
// for a slow scan by advancing the fake clock inside read() by a programmed cost.
#include <gtest/gtest.h>

#include <functional>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/watchdog.hpp"

using namespace plcrt;

namespace {

FakeClock* g_clock = nullptr;
std::function<std::int64_t(std::int64_t)> g_cost;  // scan k -> ns the scan takes

class CostModule final : public IoModule {
 public:
  CostModule() : IoModule("cost") { add_channel({"k", Direction::Input, 1, "1", "scan tick", 0.0}); }
  IoStatus read(const ScanInfo& si) override {
    slot(0)[0] = static_cast<double>(si.k);
    if (g_clock && g_cost) g_clock->advance(g_cost(si.k));
    return IoStatus::Ok;
  }
  IoStatus write(const ScanInfo&) override { return IoStatus::Ok; }
  IoStatus write_safe(const ScanInfo&) override { return IoStatus::Ok; }
};

const IoRegistry& cost_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    x.add({.name = "test.cost", .summary = "programmed scan cost", .factory = [](const ParamSet&, const IoContext&, Diagnostics&) {
             return std::unique_ptr<IoModule>(new CostModule());
           }});
    return x;
  }();
  return r;
}

// A 1 ms diagram: an integrator of 1 (its output is the time it has integrated, forward Euler
// with the dt the executor passes), a 3 ms task counting its own elapsed time the same way.
std::unique_ptr<Diagram> diagram() {
  Diagnostics diag;
  Node root;
  DiagramDoc doc;
  const std::string yaml = R"(
period: 1 ms
tasks: {slow: 3 ms}
blocks:
  one: {type: math.constant, value: 1}
  time: {type: signal.ramp, slope: 1}
  clock: {type: discrete.integrator, gain: 1, method: forward_euler, in: one.y}
  hold: {type: rate.hold, task: slow, in: one.y}
  slow_clock: {type: discrete.integrator, task: slow, gain: 1, method: forward_euler, in: hold.y}
io:
  cost: {type: test.cost}
)";
  EXPECT_TRUE(read_yaml_text(yaml, "d.yaml", root, diag)) << diag.str();
  EXPECT_TRUE(load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) << diag.str();
  auto d = build_diagram(doc, plcrt::testing::standard_registry(), &cost_io(), diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

double value(const Executor& ex, const std::string& ref) {
  int s, e;
  std::string err;
  EXPECT_TRUE(ex.diagram().resolve_signal(ref, s, e, err)) << err;
  return ex.value(s);
}

struct Fixture {
  std::unique_ptr<Diagram> d = diagram();
  IoHost host;
  std::unique_ptr<Executor> ex;
  FakeClock clock;
  Fixture() {
    Diagnostics diag;
    EXPECT_TRUE(host.bring_up(*d, diag)) << diag.str();
    ex = std::make_unique<Executor>(*d, host);
    ex->set_profile_clock(&clock);
    g_clock = &clock;
  }
  ~Fixture() {
    g_clock = nullptr;
    g_cost = nullptr;
  }
};

constexpr std::int64_t kMs = 1000000;

}  // namespace

TEST(ScanLoop, OnTimeScansHaveNoOverrunsAndTheirLatencyIsMeasured) {
  Fixture f;
  g_cost = [](std::int64_t) { return 300000; };  // 0.3 ms of a 1 ms period
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 100;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_EQ(r.scans, 100u);
  EXPECT_EQ(st.overruns(), 0u);
  EXPECT_EQ(st.skipped_deadlines(), 0u);
  EXPECT_EQ(st.scan_ns.max(), 300000);
  EXPECT_EQ(st.scan_ns.min(), 300000);
  EXPECT_EQ(st.latency_ns.max(), 0);  // the fake clock wakes exactly on the deadline
  EXPECT_EQ(f.ex->tick(), 100);
  // The module's time is charged to the module, not to a block.
  EXPECT_NEAR(st.module_cost(0).mean_ns, 300000, 1e-9);
}

TEST(ScanLoop, AnOverrunSkipsTheDeadlinesItMissedAndBlocksSeeTheTrueElapsedTime) {
  Fixture f;
  // Scan 10 takes 3.5 ms: it ends 2.5 ms past the next deadline (11 ms), so the deadlines at
  // 11, 12 and 13 ms are passed over and the next scan runs at 14 ms as tick 14.
  g_cost = [](std::int64_t k) { return k == 10 ? 3500000 : 100000; };
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 20;
  o.start_now = true;  // scan k at k ms
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_EQ(st.overruns(), 1u);
  EXPECT_EQ(st.skipped_deadlines(), 3u);
  EXPECT_EQ(f.ex->tick(), 23);  // 20 scans + 3 deadlines passed over
  // Time is true time after the skip: the last scan ran at tick 22, t = 22 ms.
  EXPECT_NEAR(value(*f.ex, "time.y"), 0.022, 1e-12);
  // The standard blocks are discretised at their task period and advance one step per run
  // (docs/runtime.md): the 1 ms integrator ran 11 + 8 times before the last output = 19 ms.
  EXPECT_NEAR(value(*f.ex, "clock.y"), 0.019, 1e-12);
  // The 3 ms task ran at its own ticks 0, 3, 6, 9; tick 12 was skipped, so it waited for its
  // next one, 15, then 18 and 21: six updates before the last output = 18 ms.
  EXPECT_NEAR(value(*f.ex, "slow_clock.y"), 0.018, 1e-12);
  const auto rec = st.recent_overruns();
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].tick, 10);
  EXPECT_EQ(rec[0].scan_ns, 3500000);
  EXPECT_EQ(rec[0].late_ns, 2500000);
  EXPECT_EQ(rec[0].block, -1);  // the module took the time, no block did
}

TEST(ScanLoop, SkipPolicyLeavesOneMorePeriodFree) {
  Fixture f;
  g_cost = [](std::int64_t k) { return k == 5 ? 1500000 : 100000; };
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 10;
  o.start_now = true;
  o.policy = OverrunPolicy::Skip;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_EQ(st.overruns(), 1u);
  EXPECT_EQ(st.skipped_deadlines(), 2u);  // log would skip 1
}

TEST(ScanLoop, FaultPolicyStopsAfterNOverrunsInARowAndNamesIt) {
  Fixture f;
  g_cost = [](std::int64_t k) { return k >= 4 ? 1200000 : 100000; };
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 100;
  o.policy = OverrunPolicy::Fault;
  o.fault_after = 3;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_TRUE(r.overrun_fault);
  EXPECT_EQ(r.scans, 7u);  // scans 0..3 on time, then three overruns in a row
  EXPECT_EQ(st.overruns(), 3u);
  EXPECT_EQ(st.max_consecutive_overruns(), 3u);
  EXPECT_EQ(r.last_overrun.scan_ns, 1200000);
}

TEST(ScanLoop, LogPolicyKeepsRunningThroughOverruns) {
  Fixture f;
  g_cost = [](std::int64_t k) { return k % 2 == 0 ? 1200000 : 100000; };
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 50;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_FALSE(r.overrun_fault);
  EXPECT_EQ(r.scans, 50u);
  EXPECT_GT(st.overruns(), 0u);
}

TEST(ScanLoop, TheVirtualClockNeverOverrunsAndCountsEveryScan) {
  Fixture f;
  g_cost = nullptr;
  VirtualClock vc;
  LoopOptions o;
  o.period_ns = kMs;
  o.max_scans = 1000;
  o.start_now = true;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  run_scan_loop(*f.ex, vc, o, &st, nullptr, stop);
  EXPECT_EQ(st.overruns(), 0u);
  EXPECT_EQ(f.ex->tick(), 1000);
  EXPECT_EQ(vc.now_ns(), 999 * kMs);
}

TEST(ScanLoop, MaxTimeEndsTheRunOnTheClock) {
  Fixture f;
  g_cost = [](std::int64_t) { return 1000; };
  LoopOptions o;
  o.period_ns = kMs;
  o.max_time_ns = 50 * kMs;
  ScanStats st(f.d->blocks().size(), 1);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(*f.ex, f.clock, o, &st, nullptr, stop);
  EXPECT_EQ(r.scans, 50u);  // deadlines 1 .. 50 ms
}

TEST(Watchdog, TripsOnceWhenNoScanCompletesWithinTheTimeout) {
  FakeClock c;
  std::atomic<std::int64_t> beat{0};
  int trips = 0;
  std::int64_t silent = 0;
  Watchdog wd(c, beat, 10 * kMs, [&](std::int64_t s) {
    ++trips;
    silent = s;
  });
  wd.arm();
  c.advance(9 * kMs);
  EXPECT_FALSE(wd.check());
  beat.store(c.now_ns());  // a scan completed
  c.advance(10 * kMs);
  EXPECT_FALSE(wd.check());  // exactly the timeout: still fine
  c.advance(1);
  EXPECT_TRUE(wd.check());
  EXPECT_EQ(silent, 10 * kMs + 1);
  c.advance(50 * kMs);
  EXPECT_FALSE(wd.check());  // latched: one trip
  EXPECT_EQ(trips, 1);
  EXPECT_TRUE(wd.tripped());
}
