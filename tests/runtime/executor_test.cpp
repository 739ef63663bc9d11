// The executor: multi-rate phase alignment, forcing, fault latching with safe outputs, reset.
#include <gtest/gtest.h>

#include <cmath>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/probe.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/sim.hpp"

using namespace plcrt;

namespace {

std::unique_ptr<Diagram> compile_text(const std::string& yaml, const IoRegistry* io = nullptr) {
  Diagnostics diag;
  Node root;
  DiagramDoc doc;
  EXPECT_TRUE(read_yaml_text(yaml, "d.yaml", root, diag)) << diag.str();
  EXPECT_TRUE(load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) << diag.str();
  auto d = build_diagram(doc, plcrt::testing::standard_registry(), io, diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

int sig(const Diagram& d, const std::string& ref) {
  int s, e;
  std::string err;
  EXPECT_TRUE(d.resolve_signal(ref, s, e, err)) << err;
  return s;
}

// A module that records what it was given, for the scan-boundary contract.
class Recorder final : public IoModule {
 public:
  Recorder() : IoModule("rec") {
    out_ = add_channel({"cmd", Direction::Output, 1, "V", "command", -1.0});
    in_ = add_channel({"meas", Direction::Input, 1, "m", "measurement", 0.0});
  }
  IoStatus read(const ScanInfo& si) override {
    slot(in_)[0] = static_cast<double>(si.k);  // the diagram sees k during scan k
    return IoStatus::Ok;
  }
  IoStatus write(const ScanInfo&) override {
    written.push_back(slot(out_)[0]);
    return IoStatus::Ok;
  }
  IoStatus write_safe(const ScanInfo&) override {
    written.push_back(channels()[static_cast<std::size_t>(out_)].safe_value);
    return IoStatus::Ok;
  }
  std::vector<double> written;

 private:
  int out_, in_;
};

const IoRegistry& recorder_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    x.add({.name = "test.recorder", .summary = "records commands", .factory = [](const ParamSet&, const IoContext&, Diagnostics&) {
             return std::unique_ptr<IoModule>(new Recorder());
           }});
    return x;
  }();
  return r;
}

}  // namespace

TEST(Executor, SlowTaskRunsOnItsTicksPhaseAligned) {
  auto d = compile_text(R"(
period: 1 ms
tasks: {slow: 3 ms}
blocks:
  one: {type: math.constant, value: 1}
  hold: {type: rate.hold, task: slow, in: one.y}
  count: {type: discrete.integrator, task: slow, gain: 1, method: forward_euler, in: hold.y}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  const int c = sig(*d, "count.y");
  std::vector<double> seen;
  for (int k = 0; k < 9; ++k) {
    ex.scan();
    seen.push_back(ex.value(c));
  }
  // Forward Euler in a 3 ms task: y_k = y_{k-1} + 0.003 * 1 at k = 0, 3, 6 (the output holds
  // between its ticks).
  const double h = 0.003;
  EXPECT_NEAR(seen[0], 0.0, 1e-15);
  EXPECT_NEAR(seen[2], 0.0, 1e-15);
  EXPECT_NEAR(seen[3], h, 1e-15);
  EXPECT_NEAR(seen[5], h, 1e-15);
  EXPECT_NEAR(seen[6], 2 * h, 1e-15);
  EXPECT_NEAR(seen[8], 2 * h, 1e-15);
}

TEST(Executor, ForcingOverridesABlockOutputUntilReleased) {
  auto d = compile_text(R"(
blocks:
  a: {type: math.constant, value: 1}
  g: {type: math.gain, k: 10, in: a.y}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  ex.scan();
  EXPECT_EQ(ex.value(sig(*d, "g.y")), 10.0);
  ex.force(sig(*d, "a.y"), 0, 2.0);
  ex.scan();
  EXPECT_EQ(ex.value(sig(*d, "g.y")), 20.0);
  ex.unforce(sig(*d, "a.y"), 0);
  ex.scan();
  EXPECT_EQ(ex.value(sig(*d, "g.y")), 10.0);
}

TEST(Executor, NonFiniteOutputFaultsAndDrivesSafeOutputs) {
  auto d = compile_text(R"(
blocks:
  a: {type: math.constant, value: 1}
  g: {type: math.gain, k: 10, in: a.y}
io:
  rec: {type: test.recorder, in: {cmd: g.y}}
)", &recorder_io());
  ASSERT_TRUE(d);
  IoHost host;
  Diagnostics hd;
  ASSERT_TRUE(host.bring_up(*d, hd)) << hd.str();
  Executor ex(*d, host);
  Recorder& rec = dynamic_cast<Recorder&>(*host.find("rec"));
  ex.scan();
  ex.force(sig(*d, "a.y"), 0, std::numeric_limits<double>::quiet_NaN());
  // The forced NaN passes through 'a' (forcing is applied after the block), then g computes
  // 10 * NaN and the executor's finite check on g's output raises the fault.
  EXPECT_EQ(ex.scan(), ScanResult::Faulted);
  ASSERT_TRUE(ex.fault().active);
  EXPECT_EQ(d->blocks()[static_cast<std::size_t>(ex.fault().block)].name, "g");
  EXPECT_EQ(ex.fault_message(), "block 'g' (math.gain) faulted at t = 0.001000 s (scan 1): non-finite output; outputs driven to their safe values");
  EXPECT_EQ(ex.scan(), ScanResult::Halted);
  ASSERT_EQ(rec.written.size(), 3u);
  EXPECT_EQ(rec.written[1], -1.0);  // safe value, in the faulted scan already
  EXPECT_EQ(rec.written[2], -1.0);
  ex.unforce_all();
  ex.clear_fault();
  EXPECT_EQ(ex.scan(), ScanResult::Ok);
}

TEST(Executor, ResetRestoresInitialStateAndReplaysBitIdentically) {
  auto d = compile_text(R"(
blocks:
  n: {type: signal.noise, stddev: 1, seed: 7}
  f: {type: plant.fopdt, tau: 0.1 s, delay: 5 ms, in: n.y}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  std::vector<double> a, b;
  for (int k = 0; k < 500; ++k) { ex.scan(); a.push_back(ex.value(sig(*d, "f.y"))); }
  ex.reset();
  for (int k = 0; k < 500; ++k) { ex.scan(); b.push_back(ex.value(sig(*d, "f.y"))); }
  EXPECT_EQ(a, b);
}

TEST(Probe, MetricsOnAKnownSignal) {
  // A ramp y = t sampled at 1 ms for 1 s (t = 0 .. 0.999).
  auto d = compile_text(R"(
blocks:
  r: {type: signal.ramp, slope: 1}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  Diagnostics diag;
  std::vector<MetricProbe> p(5);
  MetricSpec m;
  m.signal = "r.y";
  m.kind = MetricKind::Max;
  p[0].bind(*d, m, diag);
  m.kind = MetricKind::Mean;
  p[1].bind(*d, m, diag);
  m.kind = MetricKind::Rms;
  p[2].bind(*d, m, diag);
  m.kind = MetricKind::SettlingTime;  // |t - 1| <= 0.5 from t = 0.5 on: settles at 0.5
  m.target = 1;
  m.band = 0.5;
  p[3].bind(*d, m, diag);
  m.kind = MetricKind::ValueAt;
  m.at = 0.25;
  p[4].bind(*d, m, diag);
  ASSERT_FALSE(diag.has_errors()) << diag.str();
  auto arena = ex.arena();
  run_virtual(ex, 1000, {}, [&](double t) { for (auto& x : p) x.sample(t, arena); });
  EXPECT_NEAR(p[0].value(), 0.999, 1e-12);
  EXPECT_NEAR(p[1].value(), 0.4995, 1e-12);                                      // mean of k/1000
  EXPECT_NEAR(p[2].value(), std::sqrt(999.0 * 1000.0 * 1999.0 / 6.0 / 1e9), 1e-12);  // sqrt(sum k^2 / n) / 1000
  EXPECT_NEAR(p[3].value(), 0.5, 1e-12);
  EXPECT_NEAR(p[4].value(), 0.25, 1e-12);
}

TEST(Probe, SettlingTimeWithHoldRefusesARunThatEndsWithTheWindow) {
  // A square wave of period 0.2 s (1 for 0.1 s, then 0 for 0.1 s), sampled at 1 ms for 1 s:
  // inside the band |x - 0| <= 0.5 from t = 0.9 to 0.999 (the last half period). Without hold
  // that is "settled at 0.9"; a hold of 0.1 s (the run lasts 0.099 s) refuses it, 0.05 s accepts.
  auto d = compile_text(R"(
blocks:
  w: {type: signal.square, frequency: 5 Hz, amplitude: 0.5, bias: 0.5}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  Diagnostics diag;
  std::vector<MetricProbe> p(3);
  MetricSpec m;
  m.signal = "w.y";
  m.kind = MetricKind::SettlingTime;
  m.target = 0;
  m.band = 0.5;
  p[0].bind(*d, m, diag);
  m.hold = 0.1;
  p[1].bind(*d, m, diag);
  m.hold = 0.05;
  p[2].bind(*d, m, diag);
  ASSERT_FALSE(diag.has_errors()) << diag.str();
  auto arena = ex.arena();
  run_virtual(ex, 1000, {}, [&](double t) { for (auto& x : p) x.sample(t, arena); });
  EXPECT_NEAR(p[0].value(), 0.9, 1e-12);
  EXPECT_EQ(p[1].value(), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(p[2].value(), 0.9, 1e-12);
}

TEST(ScanLoop, MonotonicClockRunsTheRequestedScansAndStopsOnRequest) {
  auto d = compile_text(R"(
blocks:
  a: {type: math.constant, value: 1}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  MonotonicClock clock;
  LoopOptions o;
  o.period_ns = 1000000;
  o.max_scans = 20;
  std::atomic<bool> stop{false};
  ScanStats st(d->blocks().size(), 0);
  LoopResult r = run_scan_loop(ex, clock, o, &st, nullptr, stop);
  EXPECT_EQ(r.scans, 20u);
  EXPECT_EQ(st.scans(), 20u);
  // Every deadline is either scanned or skipped: the tick counts both.
  EXPECT_EQ(static_cast<std::uint64_t>(ex.tick()), 20u + st.skipped_deadlines());
  EXPECT_EQ(st.latency_ns.count(), 20u);
  stop = true;
  LoopResult none = run_scan_loop(ex, clock, o, &st, nullptr, stop);
  EXPECT_EQ(none.scans, 0u);
  EXPECT_TRUE(none.stopped);
}

TEST(Probe, UnboundOrUnresolvedProbeReadsNothing) {
  // A probe that was never bound, or whose signal did not resolve, must not touch the arena
  // (it used to read arena[-1]; run under ASan this test catches that).
  MetricProbe unbound;
  const std::vector<double> arena{1.0, 2.0};
  unbound.sample(0.0, std::span<const double>(arena.data() + 1, 1));
  unbound.sample(0.001, std::span<const double>());
  EXPECT_TRUE(std::isnan(unbound.value()));
  auto d = compile_text("blocks:\n  r: {type: signal.ramp, slope: 1}\n");
  ASSERT_TRUE(d);
  Diagnostics diag;
  MetricSpec m;
  m.signal = "r.nope";
  m.kind = MetricKind::Max;
  MetricProbe bad;
  EXPECT_FALSE(bad.bind(*d, m, diag));
  EXPECT_TRUE(diag.has_errors());
  bad.sample(0.0, std::span<const double>());
  EXPECT_TRUE(std::isnan(bad.value()));
}
