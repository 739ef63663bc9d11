// Online change: the diff of two diagrams, the state carried by Executor::adopt, bumpless gain
// changes on the emulated cylinder, and the scan loop's swap, commit and rollback on a FakeClock.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "harness.hpp"
#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/sim.hpp"

using namespace plcrt;

namespace {

using plcrt::testing::compile_yaml;
std::unique_ptr<Diagram> compile(const std::string& yaml) { return compile_yaml(yaml); }

std::string read(const std::string& rel) {
  std::ifstream f(std::string(PLCRT_SOURCE_DIR) + "/" + rel);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

double value(const Executor& ex, const std::string& ref) {
  int s = -1, e = -1;
  std::string err;
  EXPECT_TRUE(ex.diagram().resolve_signal(ref, s, e, err)) << err;
  return ex.value(s, std::max(e, 0));
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  if (p != std::string::npos) s.replace(p, a.size(), b);
  return s;
}

const char* kBase = R"(
period: 1 ms
tasks: {slow: 5 ms}
blocks:
  one: {type: math.constant, value: 1}
  i: {type: discrete.integrator, gain: 1, method: forward_euler, in: one.y}
  hold: {type: rate.hold, task: slow, in: i.y}
  slow_i: {type: discrete.integrator, task: slow, gain: 1, method: forward_euler, in: hold.y}
  pid: {type: control.pid, kp: 1, ki: 5, in: {r: one.y, y: i.y}}
  gone: {type: discrete.unit_delay, in: i.y}
  mx: {type: signal.mux, sizes: [1, 1], in: [i.y, one.y]}
  vec: {type: discrete.filter1, tau: 10 ms, width: 2, in: mx.y}
)";

}  // namespace

TEST(Changeover, DiffSaysWhatIsCarriedReinitialisedAddedAndRemoved) {
  auto a = compile(kBase);
  std::string b_text = replace(kBase, "pid: {type: control.pid, kp: 1,", "pid: {type: control.pid, kp: 3,");   // a gain change
  b_text = replace(b_text, "  gone: {type: discrete.unit_delay, in: i.y}\n", "  f: {type: discrete.filter1, tau: 5 ms, in: i.y}\n");  // removed, added
  b_text = replace(b_text, "sizes: [1, 1], in: [i.y, one.y]", "sizes: [1, 1, 1], in: [i.y, one.y, one.y]");
  b_text = replace(b_text, "width: 2, in: mx.y", "width: 3, in: mx.y");  // the state size changed
  auto b = compile(b_text);
  ASSERT_TRUE(a && b);
  const StateDiff d = diff_diagrams(*a, *b);
  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(d.carried), (std::vector<std::string>{"hold", "i", "mx", "one", "pid", "slow_i"}));
  EXPECT_EQ(d.reinitialised, std::vector<std::string>{"vec"});
  ASSERT_EQ(d.reasons.size(), 1u);
  EXPECT_NE(d.reasons[0].find("state was {y[2]}, is {y[3]}"), std::string::npos) << d.reasons[0];
  EXPECT_EQ(d.added, std::vector<std::string>{"f"});
  EXPECT_EQ(d.removed, std::vector<std::string>{"gone"});
  EXPECT_FALSE(d.modules_changed);
  EXPECT_NE(summarize(d).find("re-initialised 1 (vec)"), std::string::npos) << summarize(d);
  // Another type under the same name is re-initialised too.
  auto c = compile(replace(kBase, "gone: {type: discrete.unit_delay, in: i.y}", "gone: {type: discrete.filter1, tau: 1 ms, in: i.y}"));
  const StateDiff dc = diff_diagrams(*a, *c);
  EXPECT_EQ(dc.reinitialised, std::vector<std::string>{"gone"});
  EXPECT_NE(dc.reasons[0].find("was a discrete.unit_delay, is a discrete.filter1"), std::string::npos) << dc.reasons[0];
}

TEST(Changeover, AdoptCarriesStateSignalsTicksAndForcesExactly) {
  auto a = compile(kBase);
  auto b = compile(replace(kBase, "pid: {type: control.pid, kp: 1,", "pid: {type: control.pid, kp: 3,"));
  Executor ea(*a), ref(*a);
  for (int k = 0; k < 333; ++k) {
    ea.scan();
    ref.scan();
  }
  int s = -1, e = -1;
  std::string err;
  ASSERT_TRUE(a->resolve_signal("one.y", s, e, err));
  ea.force(s, 0, 2.0);
  ref.force(s, 0, 2.0);
  Executor eb(*b);
  const StateDiff d = diff_diagrams(*a, *b);
  eb.adopt(ea, d);
  EXPECT_EQ(eb.tick(), 333);
  int sb = -1;
  ASSERT_TRUE(b->resolve_signal("one.y", sb, e, err));
  EXPECT_TRUE(eb.forced(sb, 0));
  // Carried blocks continue exactly as without the change; the slow task's output was carried
  // (rate.hold runs every 5th scan; between its runs its value stays what it was).
  EXPECT_EQ(value(eb, "hold.y"), value(ref, "hold.y"));
  for (int k = 0; k < 7; ++k) {
    eb.scan();
    ref.scan();
    EXPECT_EQ(value(eb, "i.y"), value(ref, "i.y")) << k;
    EXPECT_EQ(value(eb, "slow_i.y"), value(ref, "slow_i.y")) << k;
    EXPECT_EQ(value(eb, "hold.y"), value(ref, "hold.y")) << k;
  }
}

// The emulated DGC-25-500 under PID (diagrams/examples/online_change): kp 40 -> 60 V/m at 1 s,
// mid-move. With the PID's state carried the valve command moves at the swap only as it moves
// from scan to scan anyway (the PID absorbs the gain change in its integral, Astrom & Hagglund
// §13.5); with the state re-initialised it jumps by the lost integral.
TEST(Changeover, AGainChangeOnTheEmulatedCylinderIsBumpless) {
  const std::string base = read("diagrams/examples/online_change/cylinder_pid.yaml");
  const std::string kp60 = read("diagrams/examples/online_change/cylinder_pid_kp60.yaml");
  auto a = compile(base);
  auto b = compile(kp60);
  ASSERT_TRUE(a && b);
  auto largest_step_at_swap = [&](bool carry, double& typical) {
    IoHost host;
    Diagnostics diag;
    EXPECT_TRUE(host.bring_up(*a, diag)) << diag.str();
    Executor ea(*a, host);
    double last = 5.0, step = 0;
    typical = 0;
    for (int k = 0; k < 1000; ++k) {
      ea.scan();
      const double u = value(ea, "cmd.y");
      if (k > 900) typical = std::max(typical, std::abs(u - last));
      last = u;
    }
    PreparedChange pc;
    EXPECT_TRUE(prepare_change(*a, *b, host, pc, diag)) << diag.str();
    if (carry) pc.ex->adopt(ea, pc.diff);
    else pc.ex->skip(ea.tick());  // the same time, every block from its initial state
    for (int k = 0; k < 5; ++k) {
      pc.ex->scan();
      const double u = value(*pc.ex, "cmd.y");
      step = std::max(step, std::abs(u - last));
      last = u;
    }
    return step;
  };
  double typical_carried = 0, typical_cold = 0;
  const double carried = largest_step_at_swap(true, typical_carried);
  const double cold = largest_step_at_swap(false, typical_cold);
  EXPECT_EQ(typical_carried, typical_cold);  // the same run up to the swap
  RecordProperty("step_carried_V", std::to_string(carried));
  RecordProperty("step_cold_V", std::to_string(cold));
  RecordProperty("typical_step_V", std::to_string(typical_carried));
  std::printf("valve command step at the swap: carried %.4g V, re-initialised %.4g V (scan-to-scan before: %.4g V)\n", carried,
              cold, typical_carried);
  EXPECT_LE(carried, 3 * typical_carried + 1e-3);
  EXPECT_GT(cold, 10 * carried);
}

namespace {

// Posts a changeover into the slot after scan `at` (on the scan thread, as the service would
// from its own).
class PostAt final : public ScanHooks {
 public:
  PostAt(std::atomic<Changeover*>& slot, Changeover* c, std::int64_t at) : slot_(slot), c_(c), at_(at) {}
  void after_scan(Executor& ex, std::int64_t, ScanResult) override {
    if (ex.tick() == at_) slot_.store(c_);
  }

 private:
  std::atomic<Changeover*>& slot_;
  Changeover* c_;
  std::int64_t at_;
};

const char* kLoop = R"(
period: 1 ms
blocks:
  t: {type: signal.ramp, slope: 1}
  i: {type: discrete.integrator, gain: 1, method: forward_euler, in: t.y}
)";

}  // namespace

TEST(Changeover, TheScanLoopSwapsAtABoundaryAndCommitsAfterTheWindow) {
  auto a = compile(kLoop);
  auto b = compile(std::string(kLoop) + "  g: {type: math.gain, k: 2, in: i.y}\n");
  Executor ea(*a), eb(*b);
  const StateDiff d = diff_diagrams(*a, *b);
  std::atomic<Changeover*> slot{nullptr};
  Changeover c;
  c.next = &eb;
  c.diff = &d;
  c.watch_scans = 50;
  PostAt post(slot, &c, 100);
  c.hooks = nullptr;
  FakeClock clock;
  LoopOptions opt;
  opt.max_scans = 300;
  ScanStats stats(a->blocks().size(), 0);
  c.profile = std::make_unique<ScanStats::Profile>(b->blocks().size(), 0);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(ea, clock, opt, &stats, &post, stop, nullptr, &slot);
  EXPECT_EQ(c.status.load(), Changeover::Committed);
  EXPECT_EQ(c.previous, &ea);
  EXPECT_EQ(c.swap_tick, 100);
  EXPECT_EQ(c.end_tick, 150);
  EXPECT_EQ(r.current, &eb);
  EXPECT_EQ(stats.epoch(), 1u);
  EXPECT_EQ(stats.blocks(), b->blocks().size());
  EXPECT_EQ(eb.tick(), 300);
  // The integral carried on: i = sum of t over 300 scans, as one diagram would have it.
  Executor ref(*a);
  for (int k = 0; k < 300; ++k) ref.scan();
  EXPECT_EQ(value(eb, "i.y"), value(ref, "i.y"));
  EXPECT_DOUBLE_EQ(value(eb, "g.y"), 2 * value(ref, "i.y"));
}

TEST(Changeover, ANewDiagramThatFaultsInItsWindowIsRolledBack) {
  auto a = compile(kLoop);
  // From t = 0.12 s the gain overflows: a non-finite output faults the diagram.
  auto b = compile(std::string(kLoop) +
                   "  late: {type: signal.step, time: 120 ms, initial: 0, final: 1e308}\n"
                   "  boom: {type: math.gain, k: 1e10, in: late.y}\n");
  ASSERT_TRUE(a && b);
  Executor ea(*a), eb(*b);
  const StateDiff d = diff_diagrams(*a, *b);
  std::atomic<Changeover*> slot{nullptr};
  Changeover c;
  c.next = &eb;
  c.diff = &d;
  c.watch_scans = 100;
  PostAt post(slot, &c, 100);
  c.profile = std::make_unique<ScanStats::Profile>(b->blocks().size(), 0);
  FakeClock clock;
  LoopOptions opt;
  opt.max_scans = 300;
  ScanStats stats(a->blocks().size(), 0);
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(ea, clock, opt, &stats, &post, stop, nullptr, &slot);
  EXPECT_EQ(c.status.load(), Changeover::RolledBack);
  EXPECT_TRUE(eb.fault().active);
  EXPECT_EQ(r.current, &ea);
  EXPECT_FALSE(r.diagram_faulted);
  EXPECT_FALSE(ea.fault().active);
  EXPECT_EQ(stats.epoch(), 2u);  // swapped in, swapped back
  EXPECT_EQ(stats.blocks(), a->blocks().size());
  EXPECT_EQ(c.swap_tick, 100);
  EXPECT_EQ(c.end_tick - c.swap_tick, 21);  // scans 100..120; the one at t = 0.12 s faulted
  // The old diagram resumed from its state at the swap, at the true time.
  EXPECT_EQ(ea.tick(), 300);
  Executor ref(*a);
  for (int k = 0; k < 100; ++k) ref.scan();
  ref.skip(21);
  for (int k = 0; k < 179; ++k) ref.scan();
  EXPECT_EQ(value(ea, "i.y"), value(ref, "i.y"));
}

TEST(Changeover, AChangeOntoAFaultedDiagramIsRefused) {
  auto a = compile(std::string(kLoop) + "  bad: {type: math.gain, k: 1e308, in: t.y}\n  worse: {type: math.gain, k: 1e308, in: bad.y}\n");
  auto b = compile(kLoop);
  Executor ea(*a), eb(*b);
  const StateDiff d = diff_diagrams(*a, *b);
  std::atomic<Changeover*> slot{nullptr};
  Changeover c;
  c.next = &eb;
  c.diff = &d;
  FakeClock clock;
  LoopOptions opt;
  opt.max_scans = 50;
  std::atomic<bool> stop{false};
  // Faulted from the second scan (1e308 * 1e308 * t overflows); the change comes after scan 10.
  PostAt post(slot, &c, 10);
  const LoopResult r = run_scan_loop(ea, clock, opt, nullptr, &post, stop, nullptr, &slot);
  EXPECT_EQ(c.status.load(), Changeover::Refused);
  EXPECT_EQ(r.current, &ea);
}

TEST(Changeover, ModulesThatWouldBeReplacedRefuseTheChangeAndAddedOnesStart) {
  const std::string base = read("diagrams/examples/online_change/cylinder_pid.yaml");
  auto a = compile(base);
  auto b = compile(replace(base, "temperature: 20 degC", "temperature: 30 degC"));
  ASSERT_TRUE(a && b);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*a, diag)) << diag.str();
  Executor ea(*a, host);
  PreparedChange pc;
  Diagnostics cd;
  EXPECT_FALSE(prepare_change(*a, *b, host, pc, cd));
  EXPECT_NE(cd.str().find("I/O module 'cyl' changes its parameters"), std::string::npos) << cd.str();
  EXPECT_FALSE(pc.ex);
  EXPECT_EQ(host.find("cyl"), ea.modules()[0]);  // untouched
  EXPECT_EQ(host.state("cyl"), ModuleState::Active);
  auto period = compile(replace(base, "period: 1 ms", "period: 2 ms"));
  Diagnostics pd;
  EXPECT_FALSE(prepare_change(*a, *period, host, pc, pd));
  EXPECT_NE(pd.str().find("base period changes"), std::string::npos) << pd.str();
}

// A rollback on the emulated cylinder: the new diagram faults at once, the old one goes on
// driving the plant as if the change had not been tried (one scan of safe values between).
TEST(Changeover, ARollbackOnTheEmulatedCylinderLeavesThePlantWhole) {
  const std::string base = read("diagrams/examples/online_change/cylinder_pid.yaml");
  std::string faulting = base;
  faulting.replace(faulting.find("\nio:\n"), 5,
                   "\n  huge: {type: math.gain, k: 1e308, in: centre.y}\n  inf: {type: math.gain, k: 1e308, in: huge.y}\n\nio:\n");
  auto a = compile(base);
  auto b = compile(faulting);
  ASSERT_TRUE(a && b);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*a, diag)) << diag.str();
  Executor ea(*a, host);
  PreparedChange pc;
  ASSERT_TRUE(prepare_change(*a, *b, host, pc, diag)) << diag.str();
  std::atomic<Changeover*> slot{nullptr};
  Changeover c;
  c.next = pc.ex.get();
  c.diff = &pc.diff;
  c.watch_scans = 100;
  PostAt post(slot, &c, 500);
  FakeClock clock;
  LoopOptions opt;
  opt.max_scans = 2000;
  std::atomic<bool> stop{false};
  const LoopResult r = run_scan_loop(ea, clock, opt, nullptr, &post, stop, nullptr, &slot);
  EXPECT_EQ(c.status.load(), Changeover::RolledBack);
  EXPECT_EQ(r.current, &ea);
  EXPECT_FALSE(ea.fault().active) << ea.fault_message();
  EXPECT_FALSE(r.diagram_faulted);
  EXPECT_TRUE(std::isfinite(value(ea, "cyl.position")));
}
