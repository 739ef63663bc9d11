// The runtime's threaded pieces with their real threads: the snapshot ring between a scanning
// thread and a draining one, statistics read while written, tunable changes posted while the
// executor scans, the watchdog thread. This executable links plcrt_runtime alone (two blocks of
// its own, a diagram built as a DiagramSpec), so tools/test.sh can build it and run it under
// ThreadSanitizer in a minute.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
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

// A rate transition (zero-order hold), an integrator x += u dt (y = x before the update), and a
// block that takes `ms` of wall time (a job that misses its deadline).
class Hold final : public Block {
 public:
  Hold() {
    add_input("u", 1);
    add_output("y", 1);
    mark_rate_transition();
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    y[0][0] = u[0][0];
    return BlockStatus::Ok;
  }
};

class Integ final : public Block {
 public:
  Integ() {
    add_input("u", 1);
    add_output("y", 1);
    set_no_feedthrough();
    declare_state({{"x", 1}});
  }
  void initialize(State s) const override { s.x[0] = 0; }
  BlockStatus output(const ScanInfo&, In, ConstState x, Out y, std::span<double>) const override {
    y[0][0] = x.x[0];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo& si, In u, State x) const override { x.x[0] += u[0][0] * si.dt; }
};

class Slow final : public Block {
 public:
  explicit Slow(double ms) : ms_(ms) {
    add_input("u", 1);
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(ms_);
    while (std::chrono::steady_clock::now() < until) {
    }
    y[0][0] = u[0][0];
    return BlockStatus::Ok;
  }

 private:
  double ms_;
};

const Registry& registry() {
  static const Registry r = [] {
    Registry x;
    x.add({.name = "t.hold", .summary = "rate transition", .factory = [](const ParamSet&, const BlockContext&, Diagnostics&) {
             return std::unique_ptr<Block>(new Hold());
           }});
    x.add({.name = "t.integ", .summary = "x += u dt", .factory = [](const ParamSet&, const BlockContext&, Diagnostics&) {
             return std::unique_ptr<Block>(new Integ());
           }});
    x.add({.name = "t.slow",
           .summary = "y = u after ms of wall time",
           .params = {real_param("ms", "1", "wall time").def("0")},
           .factory = [](const ParamSet& p, const BlockContext&, Diagnostics&) { return std::unique_ptr<Block>(new Slow(p.real("ms"))); }});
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

// r: t.ramp (base, 1 ms); a threaded task `slow` of 5 ms: in: t.hold of r.y -> acc: t.integ ->
// spin: t.slow (`ms` of wall time) -> g: t.gain k; back in the base task, out: t.hold of g.y.
std::unique_ptr<Diagram> threaded_diagram(const char* k = "2", const char* ms = "0") {
  auto file = std::make_shared<const std::string>("<threads>");
  SourceMark m{file, 1, 1};
  DiagramSpec s;
  s.name = "threaded";
  s.base_period = 0.001;
  TaskSpec slow{"slow", 0.005, m};
  slow.thread = true;
  s.tasks = {slow};
  auto block = [&](const char* name, const char* type, const char* task, const char* from) {
    BlockSpec b;
    b.name = name;
    b.type = type;
    b.mark = m;
    b.task = task;
    b.task_mark = m;
    if (from) b.inputs.push_back({"u", -1, PortRef{from, "y", m}});
    return b;
  };
  BlockSpec g = block("g", "t.gain", "slow", "spin");
  g.params.push_back({"k", m, Node::scalar(k, m)});
  BlockSpec spin = block("spin", "t.slow", "slow", "acc");
  spin.params.push_back({"ms", m, Node::scalar(ms, m)});
  s.blocks = {block("r", "t.ramp", "", nullptr), block("in", "t.hold", "slow", "r"), block("acc", "t.integ", "slow", "in"),
              spin, g, block("out", "t.hold", "", "g")};
  Diagnostics diag;
  auto d = Compiler(registry()).compile(s, diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

// What out.y must read at tick n, derived from the transfer rules alone (executor.hpp): job i is
// released at tick 5i with r = 5i ms and dt = 5 ms, its integrator gives the sum of the earlier
// inputs times dt, and it is published at tick 5(i + 1), so out.y(n) = k(i) x_i with i = n/5 - 1.
double expected_out(std::int64_t n, const std::function<double(std::int64_t)>& gain_of_job) {
  const std::int64_t i = n / 5 - 1;
  if (i < 0) return 0.0;
  double x = 0;
  for (std::int64_t m = 0; m < i; ++m) x += (static_cast<double>(5 * m) * 1e-3) * 0.005;
  return gain_of_job(i) * x;
}

// Paces a test: before a scan that publishes the threaded job, wait until the job has ended, so
// that the numbers do not depend on how the threads were scheduled.
void wait_for_jobs(const Executor& ex) {
  if (ex.tick() % 5 != 0) return;  // the task's due ticks (divisor 5)
  while (!ex.at_hand_over_point()) std::this_thread::yield();
}

// The same in a scan loop, after each scan (so that an online change finds the job done too).
class WaitForJobs final : public ScanHooks {
 public:
  void after_scan(Executor& ex, std::int64_t, ScanResult) override {
    ++scans;
    wait_for_jobs(ex);
  }
  std::atomic<std::int64_t> scans{0};
};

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

// A threaded task's job on its own thread gives the numbers the inline job gives (sim), and both
// give the deterministic transfer derived by hand.
TEST(Threaded, ATaskOnItsOwnThreadGivesTheInlineNumbersBitForBit) {
  auto d = threaded_diagram();
  const int out = signal_of(*d, "out.y");
  Executor inl(*d), thr(*d);
  EXPECT_TRUE(thr.start_task_threads(0).empty());
  EXPECT_TRUE(thr.task_threads_running());
  EXPECT_FALSE(inl.task_threads_running());
  for (std::int64_t n = 0; n < 2000; ++n) {
    inl.scan();
    wait_for_jobs(thr);
    thr.scan();
    const double want = expected_out(n, [](std::int64_t) { return 2.0; });
    ASSERT_EQ(inl.value(out), want) << "tick " << n;
    ASSERT_EQ(thr.value(out), want) << "tick " << n;
  }
  EXPECT_EQ(thr.task_late(1), 0u);
  // The state the scan thread sees is the published one: acc's x after job 398, published at
  // tick 1995 (job 399, released then, is still in flight).
  double x = 0;
  for (int m = 0; m <= 398; ++m) x += (5.0 * m * 1e-3) * 0.005;
  EXPECT_EQ(thr.state_reals()[0], x);
  EXPECT_EQ(inl.state_reals()[0], x);
}

// A job longer than its task's period misses deadlines: the others keep its last outputs, it is
// published when it ends, and with a limit set the misses in a row latch a fault that says so.
TEST(Threaded, AJobThatOutlastsItsPeriodIsLateThenFaults) {
  auto d = threaded_diagram("2", "20");  // 20 ms of work in a 5 ms task
  const int out = signal_of(*d, "out.y");
  {
    Executor ex(*d);
    ex.start_task_threads(0);
    // Scans as fast as the scan thread can go: every due tick finds the job still running.
    double last = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(150)) {
      ASSERT_EQ(ex.scan(), ScanResult::Ok);
      const double v = ex.value(out);
      ASSERT_GE(v, last);  // published values only ever move forward
      last = v;
    }
    EXPECT_GT(ex.task_late(1), 0u);
    EXPECT_GT(last, 0.0);  // late jobs were still published
    EXPECT_FALSE(ex.fault().active);
  }
  Executor ex(*d);
  ex.set_task_fault_after(3);
  ex.start_task_threads(0);
  ScanResult r = ScanResult::Ok;
  for (int i = 0; i < 2000000 && r == ScanResult::Ok; ++i) r = ex.scan();
  ASSERT_EQ(r, ScanResult::Faulted);
  EXPECT_EQ(ex.fault().task, 1);
  EXPECT_NE(ex.fault_message().find("threaded task 'slow' missed 3 deadlines in a row"), std::string::npos) << ex.fault_message();
}

// Tunable changes of a block in the threaded task, posted while the scan loop runs with the job
// on its own thread: every one applied, none freed while a job may still run it (the sanitizers
// would see it), and the last one runs.
TEST(Threaded, TuningABlockOfAThreadedTaskWhileItsJobRuns) {
  auto d = threaded_diagram();
  Executor ex(*d);
  ex.start_task_threads(0);
  ParamStager stager(ex);
  std::atomic<bool> stop{false};
  VirtualClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.start_now = true;
  WaitForJobs pace;
  std::thread scanner([&] { run_scan_loop(ex, clock, o, nullptr, &pace, stop); });
  int accepted = 0;
  for (int i = 1; i <= 300; ++i) {
    // A full mailbox refuses a change: the scanner makes room, and the same value is posted again.
    while (!stager.set("g", "k", std::to_string(i)).accepted) {
      stager.collect();
      std::this_thread::yield();
    }
    ++accepted;
    stager.collect();
  }
  while (stager.pending() > 0) std::this_thread::yield();
  stop.store(true);
  scanner.join();
  stager.collect();
  EXPECT_EQ(ex.swaps_applied(), static_cast<std::uint64_t>(accepted));
  // Enough due ticks for the last gain to be released with a job and published, on inputs > 0.
  for (int i = 0; i < 30; ++i) {
    wait_for_jobs(ex);
    ex.scan();
  }
  const double k = stager.params(d->find_block("g")).real("k");
  EXPECT_GT(ex.value(signal_of(*d, "out.y")), 0.0);
  EXPECT_EQ(k, 300.0);
  EXPECT_DOUBLE_EQ(ex.value(signal_of(*d, "g.y")), k * ex.value(signal_of(*d, "spin.y")));
}

// An online change of a diagram with a threaded task, posted while the scan thread runs: taken at
// a boundary where the job is due (so nothing is lost), and every job released after it runs the
// new gain; the numbers are those of one run whose gain changed at that tick.
TEST(Threaded, OnlineChangeWithAThreadedTaskIsTakenWhereItsJobIsDue) {
  auto a = threaded_diagram("2");
  auto b = threaded_diagram("3");
  Executor ea(*a), eb(*b);
  ea.start_task_threads(0);
  eb.start_task_threads(0);
  const StateDiff diff = diff_diagrams(*a, *b);
  const auto& ob = b->signals()[static_cast<std::size_t>(signal_of(*b, "out.y"))];
  const auto& oa = a->signals()[static_cast<std::size_t>(signal_of(*a, "out.y"))];
  SnapshotRing ring_a({oa.offset}, 1 << 18), ring_b({ob.offset}, 1 << 18);
  std::atomic<std::int64_t> scans{0};
  struct Paced final : public ScanHooks {
    Paced(SnapshotRing& r, std::atomic<std::int64_t>& n) : ring(r), scans(n) {}
    void after_scan(Executor& ex, std::int64_t t, ScanResult r) override {
      ring.after_scan(ex, t, r);
      scans.fetch_add(1);
      wait_for_jobs(ex);
    }
    RingHooks ring;
    std::atomic<std::int64_t>& scans;
  } hooks_a(ring_a, scans), hooks_b(ring_b, scans);
  Changeover c;
  c.next = &eb;
  c.diff = &diff;
  c.hooks = &hooks_b;
  c.watch_scans = 100;
  std::atomic<Changeover*> slot{nullptr};
  VirtualClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.max_scans = 2000000;  // a bound only: the service thread stops the loop
  o.start_now = true;
  std::atomic<bool> stop{false};
  std::thread service([&] {
    // Posted while the loop runs: after its 1000th scan, at whatever boundary that is; then the
    // loop runs on for 1000 scans after the change committed, however the threads were scheduled.
    while (scans.load() < 1000) std::this_thread::yield();
    slot.store(&c, std::memory_order_release);
    while (c.status.load(std::memory_order_acquire) != Changeover::Committed && scans.load() < 1000000) std::this_thread::yield();
    const std::int64_t at = scans.load();
    while (scans.load() < at + 1000) std::this_thread::yield();
    stop.store(true);
  });
  const LoopResult r = run_scan_loop(ea, clock, o, nullptr, &hooks_a, stop, nullptr, &slot);
  service.join();
  ASSERT_EQ(c.status.load(), Changeover::Committed);
  EXPECT_EQ(r.current, &eb);
  EXPECT_EQ(c.swap_tick % 5, 0) << c.swap_tick;
  const std::int64_t s = c.swap_tick;
  auto gain = [s](std::int64_t i) { return 5 * i >= s ? 3.0 : 2.0; };
  Collect ca, cb;
  Observer* oa_[] = {&ca};
  Observer* ob_[] = {&cb};
  ring_a.drain(oa_);
  ring_b.drain(ob_);
  ASSERT_EQ(ring_a.dropped() + ring_b.dropped(), 0u);
  ASSERT_EQ(ca.ticks.size() + cb.ticks.size(), r.scans);
  EXPECT_GE(cb.ticks.size(), 1000u);
  for (std::size_t i = 0; i < ca.ticks.size(); ++i) ASSERT_EQ(ca.values[i], expected_out(ca.ticks[i], gain)) << ca.ticks[i];
  for (std::size_t i = 0; i < cb.ticks.size(); ++i) ASSERT_EQ(cb.values[i], expected_out(cb.ticks[i], gain)) << cb.ticks[i];
  EXPECT_EQ(cb.ticks.front(), s);
}
