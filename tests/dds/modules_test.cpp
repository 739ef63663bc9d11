// dds.publish and dds.subscribe in one process, driven as the executor drives them (write() at
// the end of a scan, read() at the start), over a loopback DDS domain of the test's own: the
// values arrive unchanged, a missing sample becomes Stale by the requested deadline and then
// the fault policy, a publisher that is gone or sends safe values is seen as such, a sample of
// the wrong width is refused, lockstep takes scan k - lag, and the scan side allocates nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>

#include "alloc_counter.hpp"
#include "dds_test_env.hpp"
#include "proc.hpp"
#include "plcrt/dds/modules.hpp"

using namespace plcrt;
namespace fs = std::filesystem;

namespace {

constexpr double kPeriod = 0.001;

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

const IoRegistry& registry() {
  static const IoRegistry r = [] {
    IoRegistry x;
    dds::register_dds_modules(x);
    return x;
  }();
  return r;
}

// A module of `type` with these parameters (flow text), on this test's domain, configured and
// active.
std::unique_ptr<IoModule> make(const std::string& type, std::vector<std::pair<std::string, std::string>> params, bool start = true) {
  IoModuleType t = *registry().find(type);
  params.emplace_back("domain", plcrt_dds_test::test_domain());
  t.example = params;
  Diagnostics diag;
  auto m = build_example(t, kPeriod, diag);
  EXPECT_TRUE(m) << diag.str();
  if (!m || !start) return m;
  EXPECT_TRUE(m->configure(diag)) << diag.str();
  EXPECT_TRUE(m->activate(diag)) << diag.str();
  return m;
}

std::string topic() { return std::string("t_") + ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

ScanInfo scan(std::int64_t k, std::int64_t t_ns = -1) {
  ScanInfo si;
  si.k = k;
  si.t = static_cast<double>(k) * kPeriod;
  si.dt = kPeriod;
  si.t_ns = t_ns >= 0 ? t_ns : mono_ns();
  return si;
}

void publish(IoModule& pub, std::int64_t k, std::vector<double> v) {
  auto slot = pub.image(0);
  std::copy(v.begin(), v.end(), slot.begin());
  pub.write(scan(k));
}

// Reads `sub` scan after scan (1 ms apart, wall time) until `done` holds or 5 s passed.
template <class F>
bool read_until(IoModule& sub, F done, std::int64_t k0 = 0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (std::int64_t k = k0; std::chrono::steady_clock::now() < until; ++k) {
    sub.read(scan(k));
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

double health(const IoModule& m) { return m.image(1)[0]; }

class DdsModules : public ::testing::Test {
 protected:
  void SetUp() override { plcrt_dds_test::use_loopback(); }
};

}  // namespace

TEST_F(DdsModules, ValuesArriveUnchangedAndTheDeadlineTurnsASilentPublisherIntoStaleThenAFault) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"width", "2"}, {"deadline", "20 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"width", "2"}, {"deadline", "50 ms"}, {"initial", "[7, 8]"}});
  ASSERT_TRUE(pub && sub);
  // Before the first sample: the initial values, Stale, no fault (startup_timeout is 5 s).
  sub->read(scan(0));
  EXPECT_EQ(sub->image(0)[0], 7.0);
  EXPECT_EQ(sub->image(0)[1], 8.0);
  EXPECT_EQ(health(*sub), 1.0);
  EXPECT_FALSE(sub->fault_requested());
  // A value no decimal rounding would keep: the wire carries the double as it is.
  const double x = 0.1 + 0.2;
  std::int64_t k = 0;
  const bool arrived = read_until(*sub, [&] {
    publish(*pub, k++, {x, -1e-300});
    return sub->image(0)[0] == x;
  });
  ASSERT_TRUE(arrived) << "no sample came within 5 s";
  EXPECT_EQ(sub->image(0)[1], -1e-300);
  EXPECT_EQ(health(*sub), 0.0);
  EXPECT_FALSE(sub->fault_requested());

  // The publisher falls silent: within the 50 ms deadline nothing happens, then the channel is
  // Stale and fault_policy (fault, the default) faults the diagram with the reason.
  ASSERT_TRUE(read_until(*sub, [&] { return sub->fault_requested(); }, 1000));
  EXPECT_EQ(health(*sub), 1.0);
  EXPECT_EQ(sub->image(0)[0], 7.0) << "under fault_policy fault the initial values replace the stale ones";
  EXPECT_NE(std::string(sub->fault_reason()).find("within its deadline (0.05 s)"), std::string::npos) << sub->fault_reason();
  EXPECT_NE(std::string(sub->fault_reason()).find("plcrt_signal_" + topic()), std::string::npos) << sub->fault_reason();
}

TEST_F(DdsModules, UnderHoldAStaleLinkKeepsTheLastValuesAndOnlyTheHealthSaysSo) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"deadline", "10 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"deadline", "30 ms"}, {"fault_policy", "hold"}});
  ASSERT_TRUE(pub && sub);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {42.5});
    return sub->image(0)[0] == 42.5 && health(*sub) == 0.0;
  }));
  ASSERT_TRUE(read_until(*sub, [&] { return health(*sub) == 1.0; }, 1000));
  EXPECT_EQ(sub->image(0)[0], 42.5);
  EXPECT_FALSE(sub->fault_requested());
  // A fresh sample clears it.
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {43.5});
    return sub->image(0)[0] == 43.5 && health(*sub) == 0.0;
  }, 2000));
}

TEST_F(DdsModules, APublisherWhoseDiagramIsFaultedSendsItsSafeValuesAndTheSubscriberKnows) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"safe_values", "5"}, {"deadline", "20 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"deadline", "1 s"}, {"fault_policy", "safe"}, {"initial", "[-1]"}});
  ASSERT_TRUE(pub && sub);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {3.0});
    return sub->image(0)[0] == 3.0;
  }));
  ASSERT_TRUE(read_until(*sub, [&] {
    pub->write_safe(scan(k++));
    return health(*sub) == 1.0;
  }));
  // fault_policy safe: the subscriber's own initial values, not the publisher's safe ones.
  EXPECT_EQ(sub->image(0)[0], -1.0);
  EXPECT_FALSE(sub->fault_requested());
}

TEST_F(DdsModules, APublisherThatIsGoneIsLostAndFaultsTheDiagram) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"deadline", "1 s"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"deadline", "10 s"}});
  ASSERT_TRUE(pub && sub);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {1.0});
    return sub->image(0)[0] == 1.0;
  }));
  pub->deactivate();
  pub->cleanup();
  pub.reset();
  // Long before the 10 s deadline: the writer's deletion unmatches it.
  ASSERT_TRUE(read_until(*sub, [&] { return sub->fault_requested(); }));
  EXPECT_EQ(health(*sub), 4.0);
  EXPECT_NE(std::string(sub->fault_reason()).find("is gone"), std::string::npos) << sub->fault_reason();
}

TEST_F(DdsModules, SamplesOfTheWrongWidthAreRefusedAndSaySo) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"width", "3"}, {"deadline", "20 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"width", "2"}, {"deadline", "1 s"}, {"initial", "[9]"}});
  ASSERT_TRUE(pub && sub);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {1, 2, 3});
    return sub->fault_requested();
  }));
  EXPECT_EQ(health(*sub), 4.0);
  EXPECT_EQ(sub->image(0)[0], 9.0);
  EXPECT_NE(std::string(sub->fault_reason()).find("do not have 2 values"), std::string::npos) << sub->fault_reason();
}

TEST_F(DdsModules, NoPublisherWithinTheStartupTimeoutIsLost) {
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"startup_timeout", "2 s"}, {"initial", "[4]"}});
  ASSERT_TRUE(sub);
  // Time comes from the scan (ScanInfo::t_ns), so this is judged without waiting.
  sub->read(scan(0, 1'000'000'000));
  sub->read(scan(1, 2'900'000'000));
  EXPECT_EQ(health(*sub), 1.0);
  EXPECT_FALSE(sub->fault_requested());
  EXPECT_EQ(sub->image(0)[0], 4.0);
  sub->read(scan(2, 3'000'000'001));
  EXPECT_EQ(health(*sub), 4.0);
  EXPECT_TRUE(sub->fault_requested());
  EXPECT_NE(std::string(sub->fault_reason()).find("within startup_timeout (2 s)"), std::string::npos) << sub->fault_reason();
}

TEST_F(DdsModules, ARequestedDeadlineShorterThanTheOfferedOneNeverMatchesAndIsReported) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"deadline", "100 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"deadline", "10 ms"}});
  ASSERT_TRUE(pub && sub);
  std::string c;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, 0, {1.0});
    c = sub->counters().at(0).second;
    return c.find("incompatible QoS") != std::string::npos;
  })) << c;
  EXPECT_NE(c.find("0 samples received"), std::string::npos) << c;
}

TEST_F(DdsModules, LockstepScanKTakesThePublishersScanKMinusLagAndWaitsNoLongerThanItsWait) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"width", "2"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"width", "2"}, {"wait", "5 s"}, {"lag", "1"}, {"initial", "[-1]"}});
  ASSERT_TRUE(pub && sub);
  // Scan 0 of the subscriber comes before the publisher's first scan: the initial values.
  sub->read(scan(0));
  EXPECT_EQ(sub->image(0)[0], -1.0);
  EXPECT_EQ(health(*sub), 0.0);
  for (std::int64_t k = 0; k < 20; ++k) publish(*pub, k, {static_cast<double>(k), static_cast<double>(10 * k)});
  for (std::int64_t k = 1; k <= 20; ++k) {
    sub->read(scan(k));
    ASSERT_EQ(sub->image(0)[0], static_cast<double>(k - 1)) << "scan " << k;
    ASSERT_EQ(sub->image(0)[1], static_cast<double>(10 * (k - 1)));
    ASSERT_EQ(health(*sub), 0.0);
  }
  // The publisher's scan 20 never comes: the wait runs out, Lost, and the fault policy.
  auto sub2 = make("dds.subscribe", {{"topic", topic()}, {"width", "2"}, {"wait", "200 ms"}, {"lag", "0"}});
  ASSERT_TRUE(sub2);
  const auto t0 = std::chrono::steady_clock::now();
  sub2->read(scan(25));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.19);
  EXPECT_EQ(health(*sub2), 4.0);
  EXPECT_TRUE(sub2->fault_requested());
  EXPECT_NE(std::string(sub2->fault_reason()).find("lockstep"), std::string::npos) << sub2->fault_reason();
}

TEST_F(DdsModules, TheScanSideAllocatesNothing) {
  auto pub = make("dds.publish", {{"topic", topic()}, {"width", "4"}, {"deadline", "20 ms"}});
  auto sub = make("dds.subscribe", {{"topic", topic()}, {"width", "4"}, {"deadline", "1 s"}});
  ASSERT_TRUE(pub && sub);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {1, 2, 3, 4});
    return sub->image(0)[3] == 4.0;
  }));
  long long allocations = 0;
  for (int i = 0; i < 200; ++i) {
    auto slot = pub->image(0);
    slot[0] = static_cast<double>(i);
    const ScanInfo si = scan(k++);
    plcrt::testing::CountAllocations count;
    pub->write(si);
    sub->read(si);
    allocations += count.count();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_EQ(allocations, 0);
}

TEST_F(DdsModules, ATopicThatIsNotAnIdentifierIsRefusedWhereItIsWritten) {
  IoModuleType t = *registry().find("dds.subscribe");
  t.example = {{"topic", "\"bad topic/x\""}};
  Diagnostics diag;
  EXPECT_FALSE(build_example(t, kPeriod, diag));
  EXPECT_NE(diag.str().find("topic 'bad topic/x': expected letters, digits and '_'"), std::string::npos) << diag.str();
  EXPECT_NE(diag.str().find(":1:1:"), std::string::npos) << diag.str();
}

namespace {

// The second column of a `t,signal` trace, every row.
std::vector<double> column(const fs::path& csv) {
  std::istringstream in(plcrt_service::slurp(csv));
  std::string line;
  std::getline(in, line);
  std::vector<double> v;
  while (std::getline(in, line)) v.push_back(std::stod(line.substr(line.find(',') + 1)));
  return v;
}

}  // namespace

TEST_F(DdsModules, InSecureModeOnlyParticipantsOfTheSameCaExchangeSamples) {
  const std::string dir = (plcrt_service::tmpdir() / "pki").string(), other = (plcrt_service::tmpdir() / "other").string();
  const std::string script = std::string(PLCRT_SOURCE_DIR) + "/tools/dds_certs.sh";
  ASSERT_EQ(std::system(("bash " + script + " " + dir + " axis coordinator > /dev/null").c_str()), 0);
  ASSERT_EQ(std::system(("bash " + script + " " + other + " intruder > /dev/null").c_str()), 0);
  const std::string t = topic(), t2 = topic() + "_2", dom = plcrt_dds_test::test_domain();
  // Others, each in a process of its own (Cyclone joins a domain in one process either secured
  // or not, and delivers inside a process without asking): without a certificate, a subscriber
  // on the secure publisher's topic and a publisher on a topic the secure subscriber listens
  // to; with a certificate of another CA, a subscriber on the secure topic. Their subscribers'
  // values are traced.
  auto other_process = [&](const std::string& name, const std::string& security) {
    const fs::path f = plcrt_service::write(name + ".yaml", "period: 1 ms\nblocks:\n  c: {type: math.constant, value: [3.5]}\nio:\n"
                                                           "  tx: {type: dds.publish, topic: " + t2 + "_" + name + ", deadline: 1 s, in: {values: c.y}" + security + "}\n"
                                                           "  rx: {type: dds.subscribe, topic: " + t + ", deadline: 10 s, startup_timeout: 60 s" +
                                                           security + "}\n");
    return plcrt_service::start({"run", f.string(), "--duration", "3 s", "--trace", (plcrt_service::tmpdir() / (name + ".csv")).string(), "--signals",
                                 "rx.values", "--set", "tx.domain=" + dom, "--set", "rx.domain=" + dom});
  };
  plcrt_service::Proc plain = other_process("plain", "");
  plcrt_service::Proc intruder = other_process("intruder", ", security: " + other + ", identity: intruder");
  auto pub = make("dds.publish", {{"topic", t}, {"deadline", "1 s"}, {"security", dir}, {"identity", "coordinator"}});
  auto sub = make("dds.subscribe", {{"topic", t}, {"deadline", "10 s"}, {"security", dir}, {"identity", "axis"}});
  auto sub2 = make("dds.subscribe", {{"topic", t2 + "_plain"}, {"deadline", "10 s"}, {"security", dir}, {"identity", "axis"}});
  ASSERT_TRUE(pub && sub && sub2);
  std::int64_t k = 0;
  ASSERT_TRUE(read_until(*sub, [&] {
    publish(*pub, k++, {2.5});
    return sub->image(0)[0] == 2.5;
  })) << "the secure pair never met";
  // Until the other processes end (3 s of publishing on every side), they get nothing, and the
  // secure subscriber nothing of the plain publisher.
  while (waitpid(plain.pid, nullptr, WNOHANG) == 0) {
    publish(*pub, k++, {2.5});
    sub2->read(scan(k));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  intruder.wait(std::chrono::seconds(30));
  for (const auto* name : {"plain", "intruder"}) {
    const auto v = column(plcrt_service::tmpdir() / (std::string(name) + ".csv"));
    EXPECT_GT(v.size(), 1000u) << name;
    EXPECT_EQ(std::count(v.begin(), v.end(), 2.5), 0) << name << " got the secure publisher's samples";
  }
  EXPECT_NE(intruder.stdout_text.find("0 samples received"), std::string::npos) << intruder.stdout_text << intruder.stderr_text;
  EXPECT_EQ(sub2->image(0)[0], 0.0);
  EXPECT_NE(sub2->counters().at(0).second.find("0 samples received"), std::string::npos) << sub2->counters().at(0).second;
}

TEST_F(DdsModules, SecureModeSettingsAreCheckedWhenTheDiagramIsCompiled) {
  IoModuleType t = *registry().find("dds.subscribe");
  t.example = {{"topic", "x"}, {"security", "/nonexistent/pki"}, {"identity", "axis"}};
  Diagnostics diag;
  EXPECT_FALSE(build_example(t, kPeriod, diag));
  EXPECT_NE(diag.str().find("secure mode: the identity CA certificate /nonexistent/pki/identity_ca.pem is not there"), std::string::npos)
      << diag.str();
  Diagnostics d2;
  t.example = {{"topic", "x"}, {"identity", "axis"}};
  EXPECT_FALSE(build_example(t, kPeriod, d2));
  EXPECT_NE(d2.str().find("'identity' needs 'security'"), std::string::npos) << d2.str();
}
