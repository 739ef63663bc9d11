// ModuleBase through the compiler and executor, on the loopback NI cards: quantized readback,
// health channel, non-finite guard, the three fault policies, write_safe, reset.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io_spec.hpp"
#include "plcrt/io/devices/daq.hpp"

using namespace plcrt;
using namespace plcrt::testing;

namespace {
int signal_index(const Diagram& d, const std::string& name) {
  for (std::size_t s = 0; s < d.signals().size(); ++s)
    if (d.signals()[s].name == name) return static_cast<int>(s);
  return -1;
}
}  // namespace

TEST(Ni9263, QuantizedReadbackOneScanLater) {
  SpecBuilder b;
  b.block("u", "math.constant", {{"value", "[3.3]"}})
      .block("w", "math.constant", {{"value", "[12]"}})
      .module("ao", "ni.9263", {}, {{"ao0", "u"}, {"ao1", "w"}, {"ao2", "u"}, {"ao3", "u"}});
  Diagnostics d;
  auto dia = b.compile(d);
  ASSERT_TRUE(dia) << d.str();
  plcrt::testing::Rig rig(*dia);
    Executor& ex = rig.ex();
  ex.scan();
  EXPECT_EQ(signal_value(ex, "ao", "ao0_rb"), 0.0);  // safe value before the first write
  ex.scan();
  const dev::Converter dac = dev::ni9263_dac();
  EXPECT_DOUBLE_EQ(signal_value(ex, "ao", "ao0_rb"), 10106 * 21.4 / 65536.0);  // 3.3 / 326.54 uV = 10106.0
  EXPECT_DOUBLE_EQ(signal_value(ex, "ao", "ao1_rb"), dac.max_value());           // saturated
  // health: [module, ao0, ao1, ao2, ao3, rb0..rb3]; ao1 clipped = out of range (2).
  EXPECT_EQ(signal_value(ex, "ao", "health", 0), 2.0);
  EXPECT_EQ(signal_value(ex, "ao", "health", 1), 0.0);
  EXPECT_EQ(signal_value(ex, "ao", "health", 2), 2.0);
}

namespace {
struct Policy {
  std::unique_ptr<Diagram> d;
  std::unique_ptr<IoHost> host;
  std::unique_ptr<Executor> ex;
  int u = -1;
};
Policy make(const std::string& policy) {
  SpecBuilder b;
  b.block("u", "math.constant", {{"value", "[2]"}})
      .module("ao", "ni.9263", {{"fault_policy", policy}, {"safe_ao0", "-1.5 V"}}, {{"ao0", "u"}, {"ao1", "u"}, {"ao2", "u"}, {"ao3", "u"}});
  Diagnostics diag;
  Policy p;
  p.d = b.compile(diag);
  EXPECT_TRUE(p.d) << diag.str();
  p.host = std::make_unique<IoHost>();
  EXPECT_TRUE(p.host->bring_up(*p.d, diag)) << diag.str();
  p.ex = std::make_unique<Executor>(*p.d, *p.host);
  p.u = signal_index(*p.d, "u.y");
  if (p.u < 0) p.u = 0;
  return p;
}
const double kNan = std::numeric_limits<double>::quiet_NaN();
const dev::Converter kDac = dev::ni9263_dac();
}  // namespace

TEST(FaultPolicy, NonFiniteNeverReachesTheDevice) {
  for (const char* pol : {"hold", "safe", "fault"}) {
    Policy p = make(pol);
    p.ex->scan();
    p.ex->scan();
    EXPECT_DOUBLE_EQ(signal_value(*p.ex, "ao", "ao0_rb"), kDac.quantize(2.0));
    p.ex->force(p.u, 0, kNan);
    p.ex->scan();  // NaN written
    p.ex->scan();  // read back
    const double rb = signal_value(*p.ex, "ao", "ao0_rb");
    EXPECT_TRUE(std::isfinite(rb)) << pol;
    if (std::string(pol) == "hold") {
      EXPECT_DOUBLE_EQ(rb, kDac.quantize(2.0));
      EXPECT_FALSE(p.ex->fault().active);
    } else {
      EXPECT_DOUBLE_EQ(rb, kDac.quantize(-1.5)) << pol;
    }
    if (std::string(pol) == "fault") {
      EXPECT_TRUE(p.ex->fault().active);
      EXPECT_EQ(p.ex->fault().module, 0);
      EXPECT_NE(p.ex->fault_message().find("ao0"), std::string::npos) << p.ex->fault_message();
    } else {
      EXPECT_FALSE(p.ex->fault().active) << pol;
      EXPECT_EQ(signal_value(*p.ex, "ao", "health", 1), 2.0) << pol;  // ao0 out of range
    }
    // Recovery: a finite value again clears the channel (policy hold/safe).
    p.ex->unforce_all();
    if (std::string(pol) != "fault") {
      p.ex->scan();
      p.ex->scan();
      EXPECT_DOUBLE_EQ(signal_value(*p.ex, "ao", "ao0_rb"), kDac.quantize(2.0));
      EXPECT_EQ(signal_value(*p.ex, "ao", "health", 0), 0.0);
    }
    // reset() clears everything, including the latched fault request.
    p.ex->reset();
    p.ex->scan();
    EXPECT_FALSE(p.ex->fault().active);
  }
}

TEST(Ni9215, SimultaneousQuantizedLoopback) {
  SpecBuilder b;
  b.block("v", "math.constant", {{"value", "[1]"}})
      .block("big", "math.constant", {{"value", "[-10.5]"}})
      .module("ai", "ni.9215", {}, {{"ai0_src", "v"}, {"ai1_src", "big"}, {"ai2_src", "v"}, {"ai3_src", "v"}});
  Diagnostics d;
  auto dia = b.compile(d);
  ASSERT_TRUE(dia) << d.str();
  plcrt::testing::Rig rig(*dia);
    Executor& ex = rig.ex();
  ex.scan();
  ex.scan();
  EXPECT_DOUBLE_EQ(signal_value(ex, "ai", "ai0"), 3151 * 20.8 / 65536.0);
  EXPECT_DOUBLE_EQ(signal_value(ex, "ai", "ai1"), -32768 * 20.8 / 65536.0);
  EXPECT_EQ(signal_value(ex, "ai", "health", 6), 2.0);  // ai1: channels ai0_src..ai3_src, ai0, ai1
}

TEST(Ni9411, ThresholdsAndQuadratureCount) {
  SpecBuilder b;
  b.block("lv", "math.constant", {{"value", "[0, 0.8, 1.5, 2.0, 5, 24]"}})
      .block("x", "math.constant", {{"value", "[0.0123456789]"}})
      .module("di", "ni.9411", {}, {{"di_src", "lv"}, {"enc_src", "x"}});
  Diagnostics d;
  auto dia = b.compile(d);
  ASSERT_TRUE(dia) << d.str();
  plcrt::testing::Rig rig(*dia);
    Executor& ex = rig.ex();
  ex.scan();
  ex.scan();
  const double want[6] = {0, 0, 0, 1, 1, 1};  // 1.5 V undefined: previous level (0) held
  for (int i = 0; i < 6; ++i) EXPECT_EQ(signal_value(ex, "di", "di", i), want[i]) << i;
  EXPECT_EQ(signal_value(ex, "di", "count"), 12345.0);
  EXPECT_DOUBLE_EQ(signal_value(ex, "di", "position"), 12345e-6);
  EXPECT_EQ(signal_value(ex, "di", "health", 3), 2.0);  // di: out of range (undefined band)
}

TEST(IoRegistry, EveryModuleBuildsFromItsExampleAndRerunsBitwise) {
  const IoRegistry& r = standard_io();
  for (const auto& name : r.names()) {
    const IoModuleType* t = r.find(name);
    SpecBuilder b;
    Diagnostics d;
    // Build once alone to learn the channels, then wire every output channel to a constant of
    // its safe value.
    auto probe = build_example(*t, 0.001, d, PLCRT_SOURCE_DIR);
    ASSERT_TRUE(probe) << name << ": " << d.str();
    std::vector<std::pair<std::string, std::string>> ins;
    int k = 0;
    for (const auto& c : probe->channels()) {
      if (c.dir != Direction::Output) continue;
      std::string v = "[";
      for (int e = 0; e < c.size; ++e) v += (e ? ", " : "") + std::to_string(c.safe_value);
      v += "]";
      const std::string bn = "c" + std::to_string(k++);
      b.block(bn, "math.constant", {{"value", v}});
      ins.push_back({c.name, bn});
    }
    b.module("m", name, t->example, ins);
    auto dia = b.compile(d);
    ASSERT_TRUE(dia) << name << ": " << d.str();
    plcrt::testing::Rig rig(*dia);
    Executor& ex = rig.ex();
    auto run = [&] {
      ex.reset();
      for (int i = 0; i < 10000; ++i) EXPECT_EQ(ex.scan(), ScanResult::Ok) << name;
      return std::vector<double>(ex.arena().begin(), ex.arena().end());
    };
    const auto a = run(), c = run();
    EXPECT_EQ(a, c) << name;
    for (double x : a) EXPECT_TRUE(std::isfinite(x)) << name;
  }
}
