// The master's fault handling on the in-memory bus, the machine driven by the test: a node that
// stops sending its heartbeat, a node that reboots, malformed and unknown frames and a flood,
// activation against the wrong device, the node's own fail-safe when the master goes away, and
// the scan path without allocation.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "../io/io_spec.hpp"  // signal_value
#include "harness.hpp"
#include "plcrt/io/can/bus.hpp"
#include "plcrt/io/can/canopen.hpp"
#include "plcrt/io/can/canopen_io.hpp"

using namespace plcrt;
using namespace plcrt::can;
using plcrt::testing::compile_yaml;
using plcrt::testing::signal_value;

namespace {

std::string eds_dir() { return std::string(PLCRT_SOURCE_DIR) + "/io/eds/"; }

std::string map_flow() {
  return "{nodes: {io: {id: 2, eds: " + eds_dir() + "plcrt_io401.eds}, enc: {id: 12, eds: " + eds_dir() +
         "plcrt_enc406.eds}}, channels: {valve_cmd: {to: [io.ao1], unit: V, scale: 0.00048828125 V, safe: 5 V}, "
         "position: {from: [enc.position], unit: m}}}";
}

std::string diagram(const std::string& bus, const std::string& extra = "") {
  return "name: hb\nperiod: 1 ms\nduration: 1 s\nblocks:\n  cmd: {type: signal.step, time: 0.05, initial: 5, final: 6}\n"
         "io:\n  cyl:\n    type: canopen.master\n    bus: " + bus + "\n    heartbeat: 10 ms\n    heartbeat_timeout: 30 ms\n" + extra +
         "    map: " + map_flow() + "\n    in: {valve_cmd: cmd.y}\n";
}

// The machine of map_flow() on hub `name`, polled by the test (and by the master's SDO waits).
struct Machine {
  std::shared_ptr<MemHub> hub;
  std::unique_ptr<EmulatedMachine> m;
  int responder = 0;
  bool alive = true;
  explicit Machine(const std::string& name) : hub(mem_hub(name)) {
    Diagnostics d;
    Node plant, map;
    auto file = std::make_shared<const std::string>("<test>");
    EXPECT_TRUE(parse_flow("{type: emulator.cylinder, noise: false}", SourceMark{file, 1, 1}, plant));
    EXPECT_TRUE(parse_flow(map_flow(), SourceMark{file, 1, 1}, map));
    CanMap cm;
    EXPECT_TRUE(parse_can_map(map, "", cm, d)) << d.str();
    auto p = build_plant_module(plant, IoContext{"plant", {}, 0.001, ""}, d);
    EXPECT_TRUE(p) << d.str();
    EXPECT_TRUE(p->configure(d) && p->activate(d));
    m = std::make_unique<EmulatedMachine>(std::move(p), cm, MachineOptions{});
    EXPECT_TRUE(m->check(d)) << d.str();
    std::string err;
    EXPECT_TRUE(m->attach({{"field", &hub->endpoint()}}, 0, err)) << err;
    responder = hub->add_responder([this] { if (alive) m->poll(hub->time()); });
  }
  ~Machine() { hub->remove_responder(responder); }
  void after_scan(std::int64_t t_ns) {
    if (alive) m->poll(t_ns);
  }
};

}  // namespace

TEST(CanopenFaults, ANodeWhoseHeartbeatStopsIsLostWithinTheTimeoutPlusOneScanAndFaultsTheDiagram) {
  Machine mc("hb-lost");
  auto d = compile_yaml(diagram("mem:hb-lost"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  int k = 0;
  for (; k < 200; ++k) {
    r.ex().scan();
    mc.after_scan((r.ex().tick() - 1) * 1000000);
    ASSERT_FALSE(r.ex().fault().active) << k << ": " << r.ex().fault_message();
  }
  EXPECT_EQ(signal_value(r.ex(), "cyl", "health", 0), 0.0);
  EXPECT_GT(signal_value(r.ex(), "cyl", "position"), 0.0);
  // The machine falls silent after scan 199 (its last heartbeat was at or before 199 ms).
  mc.alive = false;
  int lost_at = -1;
  for (; k < 400 && lost_at < 0; ++k) {
    r.ex().scan();
    if (r.ex().fault().active) lost_at = k;
  }
  ASSERT_GE(lost_at, 0);
  // Heartbeats every 10 ms from t = 0: the last one went out at 190 ms and arrived in scan 191
  // (the master stamps a heartbeat with the scan that read it). Lost at the first scan more than
  // 30 ms after it: 222 = heartbeat_timeout + one scan after the last arrival.
  EXPECT_EQ(lost_at, 222);
  EXPECT_NE(r.ex().fault_message().find("CANopen node 'io' (id 2): heartbeat lost"), std::string::npos) << r.ex().fault_message();
  EXPECT_EQ(signal_value(r.ex(), "cyl", "health", 0), 4.0);  // lost
}

TEST(CanopenFaults, ActivationRefusesADeviceThatIsNotTheOneItsEdsDescribes) {
  // The machine's io node is the 406 encoder's EDS, the master expects a 401 module at id 2.
  auto hub = mem_hub("wrong-device");
  Diagnostics d;
  Node map;
  auto file = std::make_shared<const std::string>("<test>");
  const std::string swapped = "{nodes: {io: {id: 2, eds: " + eds_dir() + "plcrt_enc406.eds}}, channels: {position: {from: [io.position], unit: m}}}";
  ASSERT_TRUE(parse_flow(swapped, SourceMark{file, 1, 1}, map));
  CanMap cm;
  ASSERT_TRUE(parse_can_map(map, "", cm, d)) << d.str();
  Node plant;
  ASSERT_TRUE(parse_flow("{type: emulator.cylinder}", SourceMark{file, 1, 1}, plant));
  auto p = build_plant_module(plant, IoContext{"plant", {}, 0.001, ""}, d);
  ASSERT_TRUE(p && p->configure(d) && p->activate(d));
  EmulatedMachine m(std::move(p), cm, MachineOptions{});
  std::string err;
  ASSERT_TRUE(m.attach({{"field", &hub->endpoint()}}, 0, err));
  const int h = hub->add_responder([&] { m.poll(0); });
  auto dg = compile_yaml(diagram("mem:wrong-device"), d);
  ASSERT_TRUE(dg) << d.str();
  IoHost host;
  Diagnostics bd;
  EXPECT_FALSE(host.bring_up(*dg, bd));
  EXPECT_NE(bd.str().find("node 'io' (id 2 on mem:wrong-device): device type 00080196h, its EDS"), std::string::npos) << bd.str();
  hub->remove_responder(h);
}

TEST(CanopenFaults, NoAnswerAtActivationIsAClearErrorNotAHang) {
  auto dg = compile_yaml(diagram("mem:nobody", "    sdo_timeout: 20 ms\n"));
  ASSERT_TRUE(dg);
  IoHost host;
  Diagnostics bd;
  EXPECT_FALSE(host.bring_up(*dg, bd));
  // The first thing a node is asked is its reset (nmt_reset: communication by default).
  EXPECT_NE(bd.str().find("node 'io' (id 2 on mem:nobody): no boot-up within 0.02 s of the NMT command 'reset communication'"),
            std::string::npos)
      << bd.str();
  // Without the reset, the first SDO request is the one that goes unanswered.
  auto dg2 = compile_yaml(diagram("mem:nobody", "    sdo_timeout: 20 ms\n    nmt_reset: none\n"));
  ASSERT_TRUE(dg2);
  IoHost host2;
  Diagnostics bd2;
  EXPECT_FALSE(host2.bring_up(*dg2, bd2));
  EXPECT_NE(bd2.str().find("node 'io' (id 2 on mem:nobody): node 2: SDO upload 1000h sub 0: no answer within 20 ms"), std::string::npos) << bd2.str();
}

// Activation resets each node first (CiA 302-2), so that what a previous master wrote into its
// communication objects is gone before plcrt configures it: on the wire (the hub's log, an
// observer like candump) the reset, the node's boot-up, pre-operational, then the SDO
// configuration come in that order; the boot-up is not taken for a reboot in the run after.
TEST(CanopenFaults, ActivationResetsEachNodeAndAwaitsItsBootUp) {
  Machine mc("nmt-reset");
  mc.hub->record(true);
  auto d = compile_yaml(diagram("mem:nmt-reset"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  const auto& log = mc.hub->log();
  // Per node: reset communication (000h: 82h, id), then its boot-up (700h + id: 00h), then
  // pre-operational (000h: 80h, id) before the first SDO request.
  for (std::uint8_t id : {std::uint8_t{2}, std::uint8_t{12}}) {
    std::size_t reset = log.size(), boot = log.size(), preop = log.size(), sdo = log.size();
    for (std::size_t i = 0; i < log.size(); ++i) {
      const Frame& f = log[i];
      if (reset == log.size() && f.id == 0 && f.len == 2 && f.data[0] == 0x82 && f.data[1] == id) reset = i;
      if (reset < i && boot == log.size() && f.id == 0x700u + id && f.len == 1 && f.data[0] == 0) boot = i;
      if (boot < i && preop == log.size() && f.id == 0 && f.len == 2 && f.data[0] == 0x80 && f.data[1] == id) preop = i;
      if (preop < i && sdo == log.size() && f.id == 0x600u + id) sdo = i;
    }
    EXPECT_LT(reset, boot) << "node " << int(id);
    EXPECT_LT(boot, preop) << "node " << int(id);
    EXPECT_LT(preop, sdo) << "node " << int(id);
  }
  for (int k = 0; k < 50; ++k) {
    r.ex().scan();
    mc.after_scan((r.ex().tick() - 1) * 1000000);
    ASSERT_FALSE(r.ex().fault().active) << k << ": " << r.ex().fault_message();
  }
  EXPECT_EQ(signal_value(r.ex(), "cyl", "health", 0), 0.0);
}

// Over a bus to a machine the module does not own (another process in real use), a reset of the
// executor before the first scan (as `plcrt sim` does) keeps the first exchange's inputs as
// scan 0's: scan 0 reads the machine, healthy; scan 1 reads the answer to scan 0's SYNC.
TEST(CanopenFaults, AResetBeforeTheFirstScanKeepsTheFirstExchangesInputs) {
  Machine mc("reset-first");
  auto d = compile_yaml(diagram("mem:reset-first"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  r.ex().reset();
  for (int k = 0; k < 20; ++k) {
    r.ex().scan();
    mc.after_scan((r.ex().tick() - 1) * 1000000);
    ASSERT_EQ(signal_value(r.ex(), "cyl", "health", 0), 0.0) << "scan " << k;
    ASSERT_GT(signal_value(r.ex(), "cyl", "position", 0), 0.0) << "scan " << k;
  }
}

TEST(CanopenFaults, MalformedUnknownAndFloodedFramesNeitherCrashNorFaultTheDiagram) {
  Machine mc("flood");
  auto d = compile_yaml(diagram("mem:flood", "    rx_budget: 256\n"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  MemBus& evil = mc.hub->endpoint(16);
  for (int k = 0; k < 300; ++k) {
    // 20 frames per 1 ms scan = 20,000 frames/s: unknown ids, a TPDO of the wrong length, RTR,
    // extended ids, a short heartbeat.
    for (int i = 0; i < 20; ++i) {
      Frame f;
      f.id = static_cast<std::uint32_t>((k * 20 + i) * 7919 % 0x800);
      f.len = static_cast<std::uint8_t>(i % 9);
      f.ext = i == 3;
      f.rtr = i == 4;
      if (i == 5) { f.id = 0x18C; f.len = 2; }  // enc's TPDO1 with 2 bytes instead of 4
      if (i == 6) { f.id = 0x70C; f.len = 0; }  // a heartbeat without its state byte
      if (f.id == 0x18C && i != 5) f.id = 0x7FF;
      (void)evil.send(f);
    }
    r.ex().scan();
    mc.after_scan((r.ex().tick() - 1) * 1000000);
    ASSERT_FALSE(r.ex().fault().active) << k << ": " << r.ex().fault_message();
  }
  EXPECT_EQ(signal_value(r.ex(), "cyl", "health", 0), 0.0);
}

TEST(CanopenFaults, AMasterThatGoesAwayLeavesTheOutputsAtTheirSafeValuesOnTheDevice) {
  Machine mc("master-lost");
  auto d = compile_yaml(diagram("mem:master-lost"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  for (int k = 0; k < 200; ++k) {
    r.ex().scan();
    mc.after_scan((r.ex().tick() - 1) * 1000000);
  }
  IoModule& plant = mc.m->plant();
  const int ch = plant.channel_index("valve_cmd");
  EXPECT_DOUBLE_EQ(plant.image(ch)[0], 6.0);  // the diagram's command
  // The master stops (killed): no more heartbeats or SYNCs. The node's consumer (1016h, 30 ms)
  // notices, sends EMCY 8130h and drives the error value 6444h = the safe 5 V written at
  // activation; the machine, free-running, takes it.
  for (int t = 200; t < 260; ++t) {
    mc.m->poll(static_cast<std::int64_t>(t) * 1000000);
    mc.m->free_step(static_cast<std::int64_t>(t) * 1000000);
  }
  EXPECT_EQ(mc.m->stats().master_lost, 1u);  // the I/O module watches the master (the encoder's EDS has no 1016h)
  EXPECT_DOUBLE_EQ(plant.image(ch)[0], 5.0);
}

TEST(CanopenFaults, TheScanPathDoesNotAllocate) {
  auto d = compile_yaml(diagram("mem:alloc", "    emulate: {plant: {type: emulator.cylinder}}\n"));
  ASSERT_TRUE(d);
  plcrt::testing::Rig r(*d);
  for (int k = 0; k < 100; ++k) r.ex().scan();
  long long allocs = 0;
  {
    plcrt::testing::CountAllocations count;
    for (int k = 0; k < 2000; ++k) r.ex().scan();
    allocs = count.count();
  }
  EXPECT_EQ(allocs, 0);
  EXPECT_EQ(signal_value(r.ex(), "cyl", "health", 0), 0.0);
}
