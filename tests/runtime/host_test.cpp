// The IoHost: modules owned apart from compiled diagrams, kept across re-attachment, the
// lifecycle with ordered rollback, safe values written before every deactivation; and the
// executor's image <-> arena copies at the scan boundaries.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/io_host.hpp"

using namespace plcrt;

namespace {

std::vector<std::string> g_log;  // lifecycle calls, in order, "name:call"

class Device final : public IoModule {
 public:
  Device(const std::string& name, bool fail_configure, bool fail_activate, double safe)
      : IoModule(name), fail_configure_(fail_configure), fail_activate_(fail_activate) {
    out_ = add_channel({"cmd", Direction::Output, 2, "V", "command", safe});
    in_ = add_channel({"meas", Direction::Input, 1, "m", "measurement", 0.0});
  }
  bool configure(Diagnostics& d) override {
    g_log.push_back(name() + ":configure");
    if (fail_configure_) d.error({}, name() + ": no such device");
    return !fail_configure_;
  }
  bool activate(Diagnostics& d) override {
    g_log.push_back(name() + ":activate");
    if (fail_activate_) d.error({}, name() + ": refused to start");
    return !fail_activate_;
  }
  void deactivate() override { g_log.push_back(name() + ":deactivate"); }
  void cleanup() override { g_log.push_back(name() + ":cleanup"); }
  IoStatus read(const ScanInfo& si) override {
    slot(in_)[0] = 100.0 + static_cast<double>(si.k);
    return IoStatus::Ok;
  }
  IoStatus write(const ScanInfo&) override {
    last = {slot(out_)[0], slot(out_)[1]};
    return IoStatus::Ok;
  }
  IoStatus write_safe(const ScanInfo&) override {
    g_log.push_back(name() + ":safe");
    const double s = channels()[static_cast<std::size_t>(out_)].safe_value;
    last = {s, s};
    return IoStatus::Ok;
  }
  void emergency_safe() noexcept override { emergencies.fetch_add(1); }
  std::vector<double> last;
  std::atomic<int> emergencies{0};

 private:
  bool fail_configure_, fail_activate_;
  int out_, in_;
};

const IoRegistry& device_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    x.add({.name = "test.device",
           .summary = "a device with a lifecycle",
           .params = {bool_param("fail_configure", "").def("false"), bool_param("fail_activate", "").def("false"),
                      real_param("safe", "V", "").def("0"), real_param("gain", "1", "").def("1")},
           .factory = [](const ParamSet& p, const IoContext& c, Diagnostics&) {
             return std::unique_ptr<IoModule>(
                 new Device(c.instance, p.boolean("fail_configure"), p.boolean("fail_activate"), p.real("safe")));
           }});
    return x;
  }();
  return r;
}

std::unique_ptr<Diagram> compile(const std::string& yaml) {
  Diagnostics diag;
  Node root;
  DiagramDoc doc;
  EXPECT_TRUE(read_yaml_text(yaml, "d.yaml", root, diag)) << diag.str();
  EXPECT_TRUE(load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) << diag.str();
  auto d = build_diagram(doc, plcrt::testing::standard_registry(), &device_io(), diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

const char* kTwo = R"(
blocks:
  c: {type: math.constant, value: [1, 2]}
io:
  a: {type: test.device, safe: -1, in: {cmd: c.y}}
  b: {type: test.device, safe: -2, in: {cmd: c.y}}
)";

}  // namespace

TEST(IoHost, CompilingBuildsNoDeviceTheHostDoes) {
  g_log.clear();
  auto d = compile(kTwo);
  ASSERT_TRUE(d);
  EXPECT_TRUE(g_log.empty());  // compile learned the channels; it configured nothing
  ASSERT_EQ(d->modules().size(), 2u);
  EXPECT_EQ(d->modules()[0].channels.size(), 2u);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*d, diag)) << diag.str();
  EXPECT_EQ(g_log, (std::vector<std::string>{"a:configure", "b:configure", "a:activate", "b:activate"}));
  EXPECT_EQ(host.state("a"), ModuleState::Active);
}

TEST(IoHost, TheExecutorCopiesImagesAtTheScanBoundaries) {
  auto d = compile(R"(
blocks:
  g: {type: math.gain, k: 2, in: a.meas}
  m: {type: signal.mux, sizes: [1, 1], in: [g.y, g.y]}
io:
  a: {type: test.device, in: {cmd: m.y}}
)");
  ASSERT_TRUE(d);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*d, diag)) << diag.str();
  Executor ex(*d, host);
  auto& dev = dynamic_cast<Device&>(*host.find("a"));
  ex.scan();  // read: meas = 100 + k, g = 2 * meas, written to cmd at the end of the same scan
  EXPECT_EQ(dev.last, (std::vector<double>{200.0, 200.0}));
  ex.scan();
  EXPECT_EQ(dev.last, (std::vector<double>{202.0, 202.0}));
  EXPECT_EQ(ex.module_read_status(0), IoStatus::Ok);
}

TEST(IoHost, AFailedActivationRollsBackTheOnesBeforeInReverseOrder) {
  g_log.clear();
  auto d = compile(R"(
blocks:
  c: {type: math.constant, value: [1, 2]}
io:
  a: {type: test.device, in: {cmd: c.y}}
  b: {type: test.device, in: {cmd: c.y}}
  z: {type: test.device, fail_activate: true, in: {cmd: c.y}}
)");
  ASSERT_TRUE(d);
  IoHost host;
  Diagnostics diag;
  EXPECT_FALSE(host.bring_up(*d, diag));
  EXPECT_NE(diag.str().find("z: refused to start"), std::string::npos);
  EXPECT_EQ(g_log, (std::vector<std::string>{"a:configure", "b:configure", "z:configure", "a:activate", "b:activate",
                                             "z:activate", "b:safe", "b:deactivate", "a:safe", "a:deactivate"}));
  EXPECT_EQ(host.state("a"), ModuleState::Inactive);
  EXPECT_EQ(host.state("z"), ModuleState::Error);
}

TEST(IoHost, AFailedConfigurationCleansUpTheOnesBefore) {
  g_log.clear();
  auto d = compile(R"(
blocks:
  c: {type: math.constant, value: [1, 2]}
io:
  a: {type: test.device, in: {cmd: c.y}}
  z: {type: test.device, fail_configure: true, in: {cmd: c.y}}
)");
  IoHost host;
  Diagnostics diag;
  EXPECT_FALSE(host.bring_up(*d, diag));
  EXPECT_EQ(g_log, (std::vector<std::string>{"a:configure", "z:configure", "a:cleanup"}));
}

TEST(IoHost, StopWritesSafeValuesThenDeactivatesLastFirst) {
  auto d = compile(kTwo);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*d, diag));
  Executor ex(*d, host);
  ex.scan();
  g_log.clear();
  host.stop(ScanInfo{});
  EXPECT_EQ(g_log, (std::vector<std::string>{"b:safe", "b:deactivate", "a:safe", "a:deactivate"}));
  EXPECT_EQ(dynamic_cast<Device&>(*host.find("a")).last, (std::vector<double>{-1.0, -1.0}));
  g_log.clear();
  host.stop(ScanInfo{});  // idempotent
  EXPECT_TRUE(g_log.empty());
  host.finalize(ScanInfo{});
  EXPECT_EQ(g_log, (std::vector<std::string>{"b:cleanup", "a:cleanup"}));
  EXPECT_EQ(host.state("a"), ModuleState::Finalized);
}

TEST(IoHost, ModulesOutliveADiagramAndAreRebuiltOnlyWhenTheirDeclarationChanged) {
  auto d1 = compile(kTwo);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*d1, diag));
  IoModule* a = host.find("a");
  IoModule* b = host.find("b");
  // The same declarations, another diagram (an online change of the blocks only): same instances.
  auto d2 = compile(R"(
blocks:
  c: {type: math.constant, value: [3, 4]}
io:
  a: {type: test.device, safe: -1, in: {cmd: c.y}}
  b: {type: test.device, safe: -5, in: {cmd: c.y}}
)");
  g_log.clear();
  ASSERT_TRUE(host.attach(*d2, diag));
  EXPECT_EQ(host.find("a"), a);
  EXPECT_NE(host.find("b"), b);  // b's parameters changed: rebuilt, the old one stopped first
  EXPECT_EQ(g_log, (std::vector<std::string>{"b:safe", "b:deactivate", "b:cleanup"}));
  EXPECT_EQ(host.state("b"), ModuleState::Unconfigured);
  ASSERT_TRUE(host.configure(diag) && host.activate(diag));
  Executor ex(*d2, host);
  ex.scan();
  EXPECT_EQ(dynamic_cast<Device&>(*host.find("a")).last, (std::vector<double>{3.0, 4.0}));
  // A diagram without b: b is stopped and dropped.
  auto d3 = compile(R"(
blocks:
  c: {type: math.constant, value: [3, 4]}
io:
  a: {type: test.device, safe: -1, in: {cmd: c.y}}
)");
  ASSERT_TRUE(host.attach(*d3, diag));
  g_log.clear();
  host.drop_unused(*d3, ScanInfo{});
  EXPECT_EQ(g_log, (std::vector<std::string>{"b:safe", "b:deactivate", "b:cleanup"}));
  EXPECT_EQ(host.find("b"), nullptr);
  EXPECT_EQ(host.size(), 1u);
}

TEST(IoHost, EmergencySafeReachesEveryModule) {
  auto d = compile(kTwo);
  IoHost host;
  Diagnostics diag;
  ASSERT_TRUE(host.bring_up(*d, diag));
  host.emergency_safe_all();
  EXPECT_EQ(dynamic_cast<Device&>(*host.find("a")).emergencies.load(), 1);
  EXPECT_EQ(dynamic_cast<Device&>(*host.find("b")).emergencies.load(), 1);
}

TEST(IoHost, AnExecutorWithoutItsModulesIsRefusedAtConstruction) {
  auto d = compile(kTwo);
  EXPECT_THROW(Executor ex(*d), std::invalid_argument);
}
