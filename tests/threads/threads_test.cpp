// The runtime's threaded pieces with their real threads: the snapshot ring between a scanning
// thread and a draining one, statistics read while written, tunable changes posted while the
// executor scans, the watchdog thread. This executable links plcrt_runtime alone (two blocks of
// its own, a diagram built as a DiagramSpec), so tools/test.sh can build it and run it under
// ThreadSanitizer in a minute.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/observer.hpp"
#include "plcrt/runtime/registry.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/tuning.hpp"
#include "plcrt/runtime/watchdog.hpp"

using namespace plcrt;

namespace {

class Ramp final : public Block {
 public:
  Ramp() { add_output("y", 1); }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    y[0][0] = si.t;
    return BlockStatus::Ok;
  }
};

class Gain final : public Block {
 public:
  explicit Gain(double k) : k_(k) {
    add_input("u", 1);
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    y[0][0] = k_ * u[0][0];
    return BlockStatus::Ok;
  }

 private:
  double k_;
};

const Registry& registry() {
  static const Registry r = [] {
    Registry x;
    x.add({.name = "t.ramp", .summary = "y = t", .factory = [](const ParamSet&, const BlockContext&, Diagnostics&) {
             return std::unique_ptr<Block>(new Ramp());
           }});
    x.add({.name = "t.gain",
           .summary = "y = k u",
           .params = {real_param("k", "1", "gain").def("1").tune()},
           .factory = [](const ParamSet& p, const BlockContext&, Diagnostics&) { return std::unique_ptr<Block>(new Gain(p.real("k"))); }});
    return x;
  }();
  return r;
}

// r: t.ramp; g: t.gain k, in r.y; base period 1 ms.
std::unique_ptr<Diagram> ramp_diagram(const char* k = "2") {
  auto file = std::make_shared<const std::string>("<threads>");
  SourceMark m{file, 1, 1};
  DiagramSpec s;
  s.name = "ramp";
  s.base_period = 0.001;
  BlockSpec r;
  r.name = "r";
  r.type = "t.ramp";
  r.mark = m;
  BlockSpec g;
  g.name = "g";
  g.type = "t.gain";
  g.mark = m;
  g.params.push_back({"k", m, Node::scalar(k, m)});
  g.inputs.push_back({"u", -1, PortRef{"r", "y", m}});
  s.blocks = {r, g};
  Diagnostics diag;
  auto d = Compiler(registry()).compile(s, diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

int signal_of(const Diagram& d, const std::string& ref) {
  int s, e;
  std::string err;
  EXPECT_TRUE(d.resolve_signal(ref, s, e, err)) << err;
  return s;
}

class Collect final : public Observer {
 public:
  void on_snapshot(const Snapshot& s) override {
    ticks.push_back(s.tick);
    values.push_back(s.values[0]);
  }
  std::vector<std::int64_t> ticks;
  std::vector<double> values;
};

}  // namespace

TEST(Threaded, SnapshotRingDeliversEveryScanInOrderOrCountsWhatItDropped) {
  auto d = ramp_diagram();
  Executor ex(*d);
  const auto& g = d->signals()[static_cast<std::size_t>(signal_of(*d, "g.y"))];
  SnapshotRing ring({g.offset}, 256);
  RingHooks hooks(ring);
  VirtualClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.max_scans = 200000;
  o.start_now = true;
  std::atomic<bool> stop{false}, done{false};
  Collect c;
  Observer* obs[] = {&c};
  std::thread consumer([&] {
    while (!done.load(std::memory_order_acquire)) ring.drain(obs);
    ring.drain(obs);
  });
  run_scan_loop(ex, clock, o, nullptr, &hooks, stop);
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_EQ(c.ticks.size() + ring.dropped(), 200000u);
  for (std::size_t i = 1; i < c.ticks.size(); ++i) ASSERT_LT(c.ticks[i - 1], c.ticks[i]);
  // Each snapshot is whole: g = 2 * ramp = 2 * t at its own tick.
  for (std::size_t i = 0; i < c.ticks.size(); ++i)
    ASSERT_DOUBLE_EQ(c.values[i], 2.0 * static_cast<double>(c.ticks[i]) * 1e-3) << i;
}

TEST(Threaded, StatisticsReadWhileTheScanThreadWritesThem) {
  auto d = ramp_diagram();
  Executor ex(*d);
  MonotonicClock clock;
  ex.set_profile_clock(&clock);
  ScanStats st(d->blocks().size(), 0);
  LoopOptions o;
  o.period_ns = 100000;  // 0.1 ms
  o.max_scans = 3000;
  std::atomic<bool> stop{false}, done{false};
  std::thread reader([&] {
    std::uint64_t seen = 0;
    while (!done.load()) {
      const auto n = st.scans();
      EXPECT_GE(n, seen);
      seen = n;
      (void)st.latency_ns.percentile(0.99);
      (void)st.block_cost(0);
      (void)st.recent_overruns();
    }
  });
  run_scan_loop(ex, clock, o, &st, nullptr, stop);
  done.store(true);
  reader.join();
  EXPECT_EQ(st.scans(), 3000u);
  EXPECT_GT(st.block_cost(1).runs, 0u);
}

TEST(Threaded, TunableChangesPostedWhileScanningAreAllApplied) {
  auto d = ramp_diagram();
  Executor ex(*d);
  ParamStager stager(ex);
  std::atomic<bool> stop{false};
  VirtualClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.start_now = true;
  std::thread scanner([&] { run_scan_loop(ex, clock, o, nullptr, nullptr, stop); });
  int accepted = 0;
  for (int i = 1; i <= 500; ++i) {
    TuneResult r = stager.set("g", "k", std::to_string(i));
    if (r.accepted) ++accepted;
    else std::this_thread::yield();  // mailbox full: the scanner will make room
    stager.collect();
  }
  while (stager.pending() > 0) std::this_thread::yield();
  stop.store(true);
  scanner.join();
  stager.collect();
  EXPECT_GT(accepted, 0);
  EXPECT_EQ(ex.swaps_applied(), static_cast<std::uint64_t>(accepted));
  // The last accepted gain is the one that runs.
  ex.scan();
  const double k = stager.params(d->find_block("g")).real("k");
  EXPECT_DOUBLE_EQ(ex.value(signal_of(*d, "g.y")), k * ex.value(signal_of(*d, "r.y")));
}

TEST(Threaded, WatchdogThreadTripsWhenScansStop) {
  MonotonicClock clock;
  std::atomic<std::int64_t> beat{clock.now_ns()};
  std::atomic<int> trips{0};
  Watchdog wd(clock, beat, 250 * 1000000, [&](std::int64_t) { trips.fetch_add(1); });
  wd.start();
  // Beat for 300 ms (every 1 ms, far inside the 250 ms limit), then stop beating.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(300)) {
    beat.store(clock.now_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(trips.load(), 0);
  const auto t1 = std::chrono::steady_clock::now();
  while (trips.load() == 0 && std::chrono::steady_clock::now() - t1 < std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  wd.stop();
  EXPECT_EQ(trips.load(), 1);
}

// An online change handed over by another thread while the scan thread runs: taken at a
// boundary, watched, committed; the statistics are read all along while their profile is swapped.
TEST(Threaded, OnlineChangePostedWhileScanningIsTakenAtABoundaryAndCommitted) {
  auto a = ramp_diagram("2");
  auto b = ramp_diagram("3");
  Executor ea(*a), eb(*b);
  const StateDiff diff = diff_diagrams(*a, *b);
  const auto& gb = b->signals()[static_cast<std::size_t>(signal_of(*b, "g.y"))];
  SnapshotRing ring({gb.offset}, 1 << 16);
  RingHooks hooks_b(ring);
  Changeover c;
  c.next = &eb;
  c.diff = &diff;
  c.hooks = &hooks_b;
  c.watch_scans = 500;
  c.profile = std::make_unique<ScanStats::Profile>(b->blocks().size(), 0);
  std::atomic<Changeover*> slot{nullptr};
  MonotonicClock mono;
  ea.set_profile_clock(&mono);
  eb.set_profile_clock(&mono);
  ScanStats st(a->blocks().size(), 0);
  VirtualClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.max_scans = 100000;
  o.start_now = true;
  std::atomic<bool> stop{false}, done{false};
  std::thread service([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    slot.store(&c, std::memory_order_release);
    while (!done.load(std::memory_order_acquire)) {
      (void)st.block_cost(1);
      (void)st.blocks();
      (void)c.status.load(std::memory_order_acquire);
    }
  });
  const LoopResult r = run_scan_loop(ea, clock, o, &st, nullptr, stop, nullptr, &slot);
  done.store(true, std::memory_order_release);
  service.join();
  ASSERT_EQ(c.status.load(), Changeover::Committed);
  EXPECT_EQ(r.current, &eb);
  EXPECT_EQ(c.end_tick - c.swap_tick, 500);
  // Every scan after the swap ran the new gain, at the tick the old one would have had.
  Collect col;
  Observer* obs[] = {&col};
  ring.drain(obs);
  ASSERT_EQ(col.ticks.size() + ring.dropped(), static_cast<std::size_t>(100000 - c.swap_tick));  // a full ring drops
  EXPECT_EQ(col.ticks.front(), c.swap_tick);
  for (std::size_t i = 0; i < col.ticks.size(); ++i)
    ASSERT_DOUBLE_EQ(col.values[i], 3.0 * static_cast<double>(col.ticks[i]) * 1e-3) << i;
}
