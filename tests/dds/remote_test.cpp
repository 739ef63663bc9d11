// RemoteGate: what a remote command may do to a running diagram, without the network. The
// diagram runs on the virtual clock between commands, as the service thread sees it: a command
// is validated at once, and takes effect at the next scan boundary.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "plcrt/runtime/remote.hpp"

using namespace plcrt;
using plcrt::testing::compile_yaml;

namespace {

const char* kLoop = R"(
period: 1 ms
blocks:
  r: {type: signal.step, time: 0, final: 1.0}
  pid: {type: control.pid, kp: 1.2, ki: 2.0, u_min: -5, u_max: 5, in: {r: r.y, y: plant.y}}
  plant: {type: plant.fopdt, gain: 2.0, tau: 0.5 s, delay: 10 ms, in: pid.u}
  big: {type: math.gain, k: 10, in: r.y}
)";

RemotePolicy policy() {
  RemotePolicy p;
  p.writable = {"pid.kp", "pid.ki"};
  p.forcible = {"r.y"};
  p.rate_limit = 5;
  return p;
}

RemoteCommand cmd(RemoteKind k, std::string target = "", std::string value = "", std::string client = "tester@host:1") {
  return {std::move(client), k, std::move(target), std::move(value)};
}

}  // namespace

TEST(RemoteGate, APolicyNamingWhatTheDiagramLacksOrCannotTuneIsRefusedEntryByEntry) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  RemotePolicy p;
  p.writable = {"pid.kp", "pid.u_min", "piid.kp", "pid.gain", "kp"};
  p.forcible = {"r.y", "r.z", "nosuch"};
  const auto errs = RemoteGate::check(p, *d);
  ASSERT_EQ(errs.size(), 6u);
  EXPECT_TRUE(errs[0].writable);
  EXPECT_EQ(errs[0].index, 1u);
  EXPECT_NE(errs[0].message.find("structural, not tunable"), std::string::npos) << errs[0].message;
  EXPECT_EQ(errs[1].index, 2u);
  EXPECT_NE(errs[1].message.find("did you mean 'pid'"), std::string::npos) << errs[1].message;
  EXPECT_EQ(errs[2].index, 3u);
  EXPECT_NE(errs[2].message.find("has no parameter 'gain'"), std::string::npos) << errs[2].message;
  EXPECT_EQ(errs[3].index, 4u);
  EXPECT_NE(errs[3].message.find("expected block.param"), std::string::npos) << errs[3].message;
  EXPECT_FALSE(errs[4].writable);
  EXPECT_EQ(errs[4].index, 1u);
  EXPECT_FALSE(errs[5].writable);
  EXPECT_EQ(errs[5].index, 2u);
  EXPECT_TRUE(RemoteGate::check(policy(), *d).empty());
}

TEST(RemoteGate, ASetOfAWritableParameterIsAppliedAtTheNextScanAndAnythingElseIsRefused) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager st(ex);
  RemoteGate g(policy());
  for (int k = 0; k < 10; ++k) ex.scan();
  const int pid = d->find_block("pid");
  auto o = g.handle(cmd(RemoteKind::Set, "pid.kp", "1.5"), ex, st, 0.0);
  ASSERT_TRUE(o.accepted) << o.reason;
  EXPECT_EQ(o.old_value, "1.2");
  EXPECT_EQ(o.new_value, "1.5");
  EXPECT_EQ(st.pending(), 1u);
  ex.scan();
  EXPECT_EQ(st.pending(), 0u);
  EXPECT_EQ(st.params(pid).real("kp"), 1.5);
  EXPECT_NE(&ex.active_block(pid), d->blocks()[static_cast<std::size_t>(pid)].block.get());

  // Tunable but not listed: read-only remotely.
  o = g.handle(cmd(RemoteKind::Set, "pid.kd", "0.1"), ex, st, 0.1);
  EXPECT_FALSE(o.accepted);
  EXPECT_NE(o.reason.find("read-only remotely"), std::string::npos) << o.reason;
  // Listed, but the value does not convert: the stager's reason.
  o = g.handle(cmd(RemoteKind::Set, "pid.ki", "fast"), ex, st, 0.2);
  EXPECT_FALSE(o.accepted);
  EXPECT_FALSE(o.reason.empty());
  o = g.handle(cmd(RemoteKind::Set, "pid.ki", "3 m"), ex, st, 0.3);
  EXPECT_FALSE(o.accepted) << "a length is not 1/s";
  EXPECT_EQ(st.params(pid).real("ki"), 2.0);
}

TEST(RemoteGate, AForceHoldsTheSignalFromTheNextScanUntilUnforced) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager st(ex);
  RemoteGate g(policy());
  int ry = -1, el = -1;
  std::string err;
  ASSERT_TRUE(d->resolve_signal("r.y", ry, el, err));
  ex.scan();
  EXPECT_EQ(ex.value(ry), 1.0);
  auto o = g.handle(cmd(RemoteKind::Force, "r.y", "0.25"), ex, st, 0.0);
  ASSERT_TRUE(o.accepted) << o.reason;
  EXPECT_EQ(o.old_value, "not forced");
  EXPECT_EQ(o.new_value, "0.25");
  EXPECT_FALSE(ex.forced(ry, 0)) << "not before the scan boundary";
  ex.scan();
  EXPECT_TRUE(ex.forced(ry, 0));
  EXPECT_EQ(ex.value(ry), 0.25);
  ex.scan();
  EXPECT_EQ(ex.value(ry), 0.25);
  o = g.handle(cmd(RemoteKind::Force, "r.y", "0.5"), ex, st, 0.5);
  ASSERT_TRUE(o.accepted);
  EXPECT_EQ(o.old_value, "0.25");
  o = g.handle(cmd(RemoteKind::Unforce, "r.y"), ex, st, 1.0);
  ASSERT_TRUE(o.accepted) << o.reason;
  EXPECT_EQ(o.old_value, "0.5");
  EXPECT_EQ(o.new_value, "not forced");
  ex.scan();
  EXPECT_FALSE(ex.forced(ry, 0));
  EXPECT_EQ(ex.value(ry), 1.0);

  // Not listed, unknown, not a number, not finite.
  o = g.handle(cmd(RemoteKind::Force, "pid.u", "1"), ex, st, 2.0);
  EXPECT_FALSE(o.accepted);
  EXPECT_NE(o.reason.find("may not be forced remotely"), std::string::npos) << o.reason;
  o = g.handle(cmd(RemoteKind::Force, "r.q", "1"), ex, st, 3.0);
  EXPECT_FALSE(o.accepted);
  o = g.handle(cmd(RemoteKind::Force, "r.y", "lots"), ex, st, 4.0);
  EXPECT_FALSE(o.accepted);
  o = g.handle(cmd(RemoteKind::Force, "r.y", "inf"), ex, st, 5.0);
  EXPECT_FALSE(o.accepted);
  ex.scan();
  EXPECT_FALSE(ex.forced(ry, 0));
}

TEST(RemoteGate, AnAckClearsALatchedFaultAtTheNextScan) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager st(ex);
  RemotePolicy p = policy();
  RemoteGate g(p);
  int ry = -1, el = -1;
  std::string err;
  ASSERT_TRUE(d->resolve_signal("r.y", ry, el, err));
  // 1e308 through a gain of 10 is not finite: the diagram faults and stays faulted.
  ASSERT_TRUE(g.handle(cmd(RemoteKind::Force, "r.y", "1e308"), ex, st, 0.0).accepted);
  ex.scan();
  ASSERT_TRUE(ex.fault().active);
  ASSERT_TRUE(g.handle(cmd(RemoteKind::Unforce, "r.y"), ex, st, 1.0).accepted);
  ex.scan();
  EXPECT_TRUE(ex.fault().active) << "a fault latches until acknowledged";
  auto o = g.handle(cmd(RemoteKind::Ack), ex, st, 2.0);
  ASSERT_TRUE(o.accepted) << o.reason;
  EXPECT_TRUE(ex.fault().active);
  ex.scan();
  EXPECT_FALSE(ex.fault().active);
  EXPECT_EQ(ex.value(ry), 1.0);
}

TEST(RemoteGate, EachClientIsRateLimitedOnItsOwn) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager st(ex);
  RemoteGate g(policy());  // 5 a second, a burst of 5
  int accepted = 0;
  for (int i = 0; i < 8; ++i) accepted += g.handle(cmd(RemoteKind::Ack), ex, st, 10.0).accepted ? 1 : 0;
  EXPECT_EQ(accepted, 5);
  auto o = g.handle(cmd(RemoteKind::Ack), ex, st, 10.0);
  EXPECT_NE(o.reason.find("rate limited"), std::string::npos) << o.reason;
  // Another client has its own budget; the first one's comes back at 5 a second.
  EXPECT_TRUE(g.handle(cmd(RemoteKind::Ack, "", "", "other@host:2"), ex, st, 10.0).accepted);
  EXPECT_FALSE(g.handle(cmd(RemoteKind::Ack), ex, st, 10.1).accepted);
  EXPECT_TRUE(g.handle(cmd(RemoteKind::Ack), ex, st, 10.25).accepted);
  ex.scan();  // (the executor's queue holds up to 64: every accepted ack fits)
}

TEST(RemoteGate, TheAuditLineSaysWhoWhatOldNewAndTheOutcome) {
  RemoteOutcome ok{true, "applied at the next scan", "1.2", "1.5"};
  EXPECT_EQ(RemoteGate::audit_line(cmd(RemoteKind::Set, "pid.kp", "1.5", "ann@pc:7"), ok),
            "audit: ann@pc:7 set pid.kp 1.2 -> 1.5: accepted");
  RemoteOutcome no{false, "'pid.kd' is read-only remotely", "", ""};
  EXPECT_EQ(RemoteGate::audit_line(cmd(RemoteKind::Set, "pid.kd", "0.1", "ann@pc:7"), no),
            "audit: ann@pc:7 set pid.kd = 0.1: refused: 'pid.kd' is read-only remotely");
  RemoteOutcome ack{true, "cleared", "", ""};
  EXPECT_EQ(RemoteGate::audit_line(cmd(RemoteKind::Ack, "", "", "bob@pc:9"), ack), "audit: bob@pc:9 ack: accepted");
}

TEST(ExecutorRequests, AFullQueueRefusesInsteadOfBlockingAndBadSignalsAreRefused) {
  auto d = compile_yaml(kLoop);
  ASSERT_TRUE(d);
  Executor ex(*d);
  Executor::Request r;
  r.kind = Executor::Request::Kind::ClearFault;
  int n = 0;
  while (n < 1000 && ex.post(r)) ++n;
  EXPECT_EQ(n, 64);
  ex.scan();
  EXPECT_EQ(ex.requests_applied(), 64u);
  EXPECT_TRUE(ex.post(r));
  Executor::Request bad;
  bad.signal = 9999;
  EXPECT_FALSE(ex.post(bad));
  bad.signal = 0;
  bad.element = 5;  // r.y has one element
  EXPECT_FALSE(ex.post(bad));
}
