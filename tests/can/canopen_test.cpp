// CANopen (CiA 301) codecs and state machines against the byte patterns of the specification,
// and the master and emulated nodes end to end on the in-memory bus on the virtual clock.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <regex>

#include "../io/io_spec.hpp"  // signal_value
#include "harness.hpp"
#include "plcrt/io/can/bus.hpp"
#include "plcrt/io/can/canopen.hpp"
#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/io/module_base.hpp"

using namespace plcrt;
using namespace plcrt::can;
using plcrt::testing::compile_yaml;
using plcrt::testing::signal_value;

namespace {

std::vector<std::uint8_t> bytes(const Frame& f) { return {f.data.begin(), f.data.begin() + f.len}; }

std::string eds(const char* name) { return std::string(PLCRT_SOURCE_DIR) + "/io/eds/" + name; }

}  // namespace

// Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN) schedulability analysis: refuted,
// revisited and revised", Real-Time Systems 35 (2007), eq. (1): worst-case frame lengths
// 55 + 10 n bits (11-bit identifiers) and 80 + 10 n bits (29-bit).
TEST(CanFrame, WorstCaseBitsAreThoseOfThePublishedBound) {
  for (int n = 0; n <= 8; ++n) {
    EXPECT_EQ(frame_bits(n, false), 55 + 10 * n) << n;
    EXPECT_EQ(frame_bits(n, true), 80 + 10 * n) << n;
  }
}

TEST(MemBus, DeliversToEveryOtherEndpointInOrderAndCountsOverflow) {
  MemHub hub("t");
  MemBus& a = hub.endpoint(4);
  MemBus& b = hub.endpoint(4);
  MemBus& c = hub.endpoint(2);
  for (std::uint32_t i = 0; i < 3; ++i) {
    Frame f;
    f.id = 0x100 + i;
    f.len = 1;
    f.data[0] = static_cast<std::uint8_t>(i);
    ASSERT_EQ(a.send(f), BusError::None);
  }
  std::array<Frame, 8> got;
  EXPECT_EQ(a.receive(got), 0u);  // the sender does not hear itself
  ASSERT_EQ(b.receive(got), 3u);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(got[i].id, 0x100 + i);
  EXPECT_EQ(c.receive(got), 2u);  // a ring of 2: the third was dropped and counted
  EXPECT_EQ(c.stats().rx_overflow, 1u);
  c.set_state(BusState::Off);
  EXPECT_EQ(c.send(Frame{}), BusError::BusOff);
  EXPECT_EQ(c.stats().bus_off, 1u);
  Frame big;
  big.len = 9;
  EXPECT_EQ(a.send(big), BusError::TooLong);
}

// CiA 301 §7.2.8.3.1 / §7.2.8.3.2.2 / §7.2.5: the frames byte by byte.
TEST(CanopenCodec, NmtSyncHeartbeatAndEmcyFramesAreTheSpecifiedBytes) {
  Frame n = nmt_frame(NmtCommand::Start, 5);
  EXPECT_EQ(n.id, 0x000u);
  EXPECT_EQ(bytes(n), (std::vector<std::uint8_t>{0x01, 0x05}));
  EXPECT_EQ(bytes(nmt_frame(NmtCommand::ResetComm, 0)), (std::vector<std::uint8_t>{0x82, 0x00}));
  Frame s = sync_frame();
  EXPECT_EQ(s.id, 0x080u);
  EXPECT_EQ(s.len, 0);
  Frame h = heartbeat_frame(0x11, NmtState::Operational);
  EXPECT_EQ(h.id, 0x711u);
  EXPECT_EQ(bytes(h), (std::vector<std::uint8_t>{0x05}));
  EXPECT_EQ(bytes(heartbeat_frame(3, NmtState::PreOperational)), (std::vector<std::uint8_t>{0x7F}));
  Emcy e{0x8130, 0x11, {1, 2, 3, 4, 5}};
  Frame ef = emcy_frame(7, e);
  EXPECT_EQ(ef.id, 0x087u);
  EXPECT_EQ(bytes(ef), (std::vector<std::uint8_t>{0x30, 0x81, 0x11, 1, 2, 3, 4, 5}));
  Emcy back;
  ASSERT_TRUE(decode_emcy(ef, back));
  EXPECT_EQ(back.code, 0x8130);
  EXPECT_EQ(back.error_register, 0x11);
  EXPECT_STREQ(emcy_class(0x8130), "life guard or heartbeat error");
  EXPECT_STREQ(emcy_class(0x3210), "voltage");
  EXPECT_STREQ(emcy_class(0x0000), "error reset or no error");
  ef.len = 7;
  EXPECT_FALSE(decode_emcy(ef, back));  // DLC mismatch
}

TEST(CanopenCodec, ValuesAreLittleEndianTwosComplementAndIeeeAndSaturate) {
  EXPECT_EQ(encode_value(DataType::Integer16, -1), 0xFFFFu);
  EXPECT_EQ(encode_value(DataType::Integer16, 1e9), 0x7FFFu);
  EXPECT_EQ(encode_value(DataType::Integer16, -1e9), 0x8000u);
  bool clipped = false;
  EXPECT_EQ(encode_value(DataType::Unsigned8, -3, &clipped), 0u);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(encode_value(DataType::Unsigned8, std::nan(""), &clipped), 0u);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(encode_value(DataType::Real32, 1.0), 0x3F800000u);
  EXPECT_EQ(decode_value(DataType::Real32, 0xC0490FDBu), static_cast<double>(-3.14159274f));
  EXPECT_EQ(decode_value(DataType::Integer16, 0x8000), -32768.0);
  EXPECT_EQ(decode_value(DataType::Integer32, 0xFFFFFFFEu), -2.0);
  EXPECT_EQ(decode_value(DataType::Unsigned32, 0xFFFFFFFEu), 4294967294.0);
  std::uint8_t b[4];
  put_le(b, 4, 0x12345678);
  EXPECT_EQ(b[0], 0x78);
  EXPECT_EQ(b[3], 0x12);
  EXPECT_EQ(get_le(b, 4), 0x12345678u);
}

namespace {
ObjectDictionary small_od() {
  ObjectDictionary od;
  od.add(0x1017, 0, OdEntry{DataType::Unsigned16, Access::RW, false, "Producer heartbeat time", {0x64, 0x00}});
  od.add(0x1018, 1, OdEntry{DataType::Unsigned32, Access::RO, false, "Vendor-ID", {0x78, 0x56, 0x34, 0x12}});
  od.add(0x1008, 0, OdEntry{DataType::VisibleString, Access::RW, false, "Device name", {}});
  return od;
}
}  // namespace

// CiA 301 §7.2.4.3.3 (initiate SDO download, expedited) and §7.2.4.3.6 (initiate upload).
TEST(Sdo, ExpeditedTransfersAreTheSpecifiedBytes) {
  SdoClient c(5);
  Frame f = c.start_download(0x1017, 0, std::vector<std::uint8_t>{0xE8, 0x03});
  EXPECT_EQ(f.id, 0x605u);
  EXPECT_EQ(bytes(f), (std::vector<std::uint8_t>{0x2B, 0x17, 0x10, 0x00, 0xE8, 0x03, 0x00, 0x00}));
  ObjectDictionary od = small_od();
  SdoServer srv(od, 5);
  Frame resp;
  ASSERT_TRUE(srv.on_frame(f, resp));
  EXPECT_EQ(resp.id, 0x585u);
  EXPECT_EQ(bytes(resp), (std::vector<std::uint8_t>{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  Frame next;
  EXPECT_EQ(c.on_frame(resp, next), SdoClient::Step::Done);
  EXPECT_EQ(od.u(0x1017, 0), 1000u);

  Frame up = c.start_upload(0x1018, 1);
  EXPECT_EQ(bytes(up), (std::vector<std::uint8_t>{0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}));
  ASSERT_TRUE(srv.on_frame(up, resp));
  EXPECT_EQ(bytes(resp), (std::vector<std::uint8_t>{0x43, 0x18, 0x10, 0x01, 0x78, 0x56, 0x34, 0x12}));
  EXPECT_EQ(c.on_frame(resp, next), SdoClient::Step::Done);
  EXPECT_EQ(c.data(), (std::vector<std::uint8_t>{0x78, 0x56, 0x34, 0x12}));
}

TEST(Sdo, SegmentedTransfersAlternateTheToggleAndCarrySevenBytesASegment) {
  ObjectDictionary od = small_od();
  SdoServer srv(od, 2);
  SdoClient c(2);
  const std::string name = "plcrt emulated I/O of 30 bytes";  // 30 bytes: segments of 7, 7, 7, 7, 2
  std::vector<std::uint8_t> data(name.begin(), name.end());
  Frame f = c.start_download(0x1008, 0, data);
  EXPECT_EQ(f.data[0], 0x21);  // initiate, segmented, size indicated
  EXPECT_EQ(get_le(&f.data[4], 4), 30u);
  std::vector<std::uint8_t> cmds;
  Frame resp, next = f;
  for (int guard = 0; guard < 20; ++guard) {
    ASSERT_TRUE(srv.on_frame(next, resp));
    const auto step = c.on_frame(resp, next);
    if (step == SdoClient::Step::Done) break;
    ASSERT_EQ(step, SdoClient::Step::Send);
    cmds.push_back(next.data[0]);
  }
  // t n n n c: 0x00, 0x10, 0x00, 0x10, then the last with n = 5 unused bytes and c: 0x0B.
  EXPECT_EQ(cmds, (std::vector<std::uint8_t>{0x00, 0x10, 0x00, 0x10, 0x0B}));
  const OdEntry* e = od.find(0x1008, 0);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(std::string(e->bytes.begin(), e->bytes.end()), name);

  Frame up = c.start_upload(0x1008, 0);
  next = up;
  std::vector<std::uint8_t> server_cmds;
  for (int guard = 0; guard < 20; ++guard) {
    ASSERT_TRUE(srv.on_frame(next, resp));
    server_cmds.push_back(resp.data[0]);
    const auto step = c.on_frame(resp, next);
    if (step == SdoClient::Step::Done) break;
    ASSERT_EQ(step, SdoClient::Step::Send);
  }
  EXPECT_EQ(server_cmds, (std::vector<std::uint8_t>{0x41, 0x00, 0x10, 0x00, 0x10, 0x0B}));
  EXPECT_EQ(c.data(), data);
}

// An empty value cannot go expedited (n, the unused bytes of 4, has two bits): it goes as a
// segmented transfer of size 0 with one last segment that carries nothing (n = 7, c = 1).
TEST(Sdo, AnEmptyValueGoesAsOneEmptySegmentBothWays) {
  ObjectDictionary od = small_od();
  SdoServer srv(od, 2);
  SdoClient c(2);
  auto run = [&](Frame next) {
    std::vector<std::uint8_t> seen;  // client frame, server answer, ...
    Frame resp;
    for (int guard = 0; guard < 8; ++guard) {
      seen.push_back(next.data[0]);
      if (!srv.on_frame(next, resp)) break;
      seen.push_back(resp.data[0]);
      const auto step = c.on_frame(resp, next);
      if (step != SdoClient::Step::Send) {
        EXPECT_EQ(step, SdoClient::Step::Done) << "abort " << std::hex << c.abort();
        break;
      }
    }
    return seen;
  };
  const std::vector<std::uint8_t> none;
  Frame f = c.start_download(0x1008, 0, none);
  EXPECT_EQ(get_le(&f.data[4], 4), 0u);
  EXPECT_EQ(run(f), (std::vector<std::uint8_t>{0x21, 0x60, 0x0F, 0x20}));
  ASSERT_NE(od.find(0x1008, 0), nullptr);
  EXPECT_TRUE(od.find(0x1008, 0)->bytes.empty());
  EXPECT_EQ(run(c.start_upload(0x1008, 0)), (std::vector<std::uint8_t>{0x40, 0x41, 0x60, 0x0F}));
  EXPECT_TRUE(c.data().empty());
  EXPECT_FALSE(c.busy());
}

TEST(Sdo, ProtocolErrorsAndAccessViolationsAbortWithTheirCodes) {
  ObjectDictionary od = small_od();
  SdoServer srv(od, 2);
  SdoClient c(2);
  Frame resp, next;
  auto code = [](const Frame& f) { return static_cast<std::uint32_t>(get_le(&f.data[4], 4)); };
  ASSERT_TRUE(srv.on_frame(c.start_download(0x1018, 1, std::vector<std::uint8_t>{1, 2, 3, 4}), resp));
  EXPECT_EQ(resp.data[0], 0x80);
  EXPECT_EQ(code(resp), 0x06010002u);  // attempt to write a read only object
  EXPECT_EQ(c.on_frame(resp, next), SdoClient::Step::Aborted);
  EXPECT_TRUE(c.abort_by_server());
  EXPECT_EQ(c.abort(), 0x06010002u);
  ASSERT_TRUE(srv.on_frame(c.start_upload(0x2000, 0), resp));
  EXPECT_EQ(code(resp), 0x06020000u);  // object does not exist
  ASSERT_TRUE(srv.on_frame(c.start_upload(0x1018, 9), resp));
  EXPECT_EQ(code(resp), 0x06090011u);  // sub-index does not exist
  ASSERT_TRUE(srv.on_frame(c.start_download(0x1017, 0, std::vector<std::uint8_t>{1, 2, 3, 4}), resp));
  EXPECT_EQ(code(resp), 0x06070010u);  // length does not match
  // A download segment with the wrong toggle.
  Frame f = c.start_download(0x1008, 0, std::vector<std::uint8_t>(20, 'x'));
  ASSERT_TRUE(srv.on_frame(f, resp));
  Frame seg;
  seg.id = 0x602;
  seg.len = 8;
  seg.data[0] = 0x10;  // toggle 1 where 0 is due
  ASSERT_TRUE(srv.on_frame(seg, resp));
  EXPECT_EQ(code(resp), 0x05030000u);
  // A block transfer request (not supported): command specifier not valid.
  Frame blk;
  blk.id = 0x602;
  blk.len = 8;
  blk.data[0] = 0xC0;
  ASSERT_TRUE(srv.on_frame(blk, resp));
  EXPECT_EQ(code(resp), 0x05040001u);
  EXPECT_STREQ(sdo_abort_text(0x06020000), "object does not exist in the object dictionary");
}

TEST(Sdo, TheBlockingClientTimesOutWithAClearMessage) {
  MemHub hub("sdo-timeout");
  MemBus& a = hub.endpoint();
  (void)hub.endpoint();
  std::vector<std::uint8_t> v;
  std::string err;
  EXPECT_EQ(sdo_read(a, 9, 0x1000, 0, v, 20'000'000, err), abort_code::kTimeout);
  EXPECT_NE(err.find("node 9: SDO upload 1000h sub 0: no answer within 20 ms"), std::string::npos) << err;
}

namespace {
CanMap map_of(const std::string& yaml_flow, Diagnostics& d) {
  Node n;
  EXPECT_TRUE(parse_flow(yaml_flow, SourceMark{std::make_shared<const std::string>("<map>"), 1, 1}, n));
  CanMap m;
  parse_can_map(n, std::string(PLCRT_SOURCE_DIR) + "/io/eds", m, d);
  return m;
}
}  // namespace

TEST(CanMap, ObjectsResolveByProfileAndPdosPackInMapOrder) {
  Diagnostics d;
  CanMap m = map_of("{nodes: {io: {id: 3, eds: plcrt_io401.eds}, enc: {id: 11, eds: plcrt_enc406.eds}}, "
                    "channels: {u: {to: [io.ao1, io.ao2, io.ao3], unit: V, scale: 0.5 mV}, "
                    "p: {from: [io.ai1, io.ai2, io.ai3, io.ai4, io.ai5], unit: Pa, scale: 30 Pa}, "
                    "x: {from: [enc.position], unit: m}, sw: {from: [io.di1, io.di3]}}}",
                    d);
  ASSERT_FALSE(d.has_errors()) << d.str();
  ASSERT_EQ(m.channels.size(), 4u);
  EXPECT_EQ(m.channels[0].objs[2].index, 0x6411);
  EXPECT_EQ(m.channels[0].objs[2].sub, 3);
  EXPECT_DOUBLE_EQ(m.channels[0].scale, 0.5e-3);
  EXPECT_EQ(m.channels[3].objs[1].index, 0x6000);
  EXPECT_EQ(m.channels[3].objs[1].bit, 2);
  EXPECT_DOUBLE_EQ(m.channels[2].scale, 1e-6);  // 6005h sub 1 = 1000 nm in the EDS
  std::vector<PdoLayout> t, r;
  ASSERT_TRUE(layout_pdos(m, t, r, d, {}));
  // io: 5 x 16-bit inputs (4 in TPDO1, 1 + the DI byte in TPDO2); enc: the 32-bit position.
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].cob, 0x183u);
  EXPECT_EQ(t[0].len, 8);
  EXPECT_EQ(t[1].cob, 0x283u);
  EXPECT_EQ(t[1].len, 3);
  EXPECT_EQ(mapping_word(t[1].mapping[1]), 0x60000108u);
  EXPECT_EQ(t[2].cob, 0x18Bu);
  EXPECT_EQ(mapping_word(t[2].mapping[0]), 0x60040020u);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].cob, 0x203u);
  EXPECT_EQ(r[0].len, 6);
  // Bus load by hand (Davis et al. bits): SYNC 55, TPDOs 135 + 85 + 95, RPDO 115, heartbeats of
  // two nodes and the master at 50 ms in a 1 ms period: 3 * 65 * 0.02.
  const auto load = bus_load(m, t, r, 0.001, 1e6, 0.05, true);
  ASSERT_EQ(load.size(), 1u);
  EXPECT_NEAR(load[0].bits_per_period, 55 + 135 + 85 + 95 + 115 + 3 * 65 * 0.02, 1e-9);
  EXPECT_EQ(load[0].frames_per_period, 5);
}

TEST(CanMap, MistakesAreReportedWhereTheyAreWritten) {
  auto errors = [](const std::string& flow) {
    Diagnostics d;
    (void)map_of(flow, d);
    return d.str();
  };
  EXPECT_NE(errors("{nodes: {io: {id: 300, eds: plcrt_io401.eds}}, channels: {u: {to: [io.ao1]}}}").find("'id' must be a CANopen node id 1..127, found '300'"),
            std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [io.ai1]}}}").find("is ro, a 'to' channel needs it writable"),
            std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [iio.ao1]}}}").find("unknown node 'iio'; did you mean 'io'?"),
            std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [io.ao9]}}}").find("has no object 6411h sub 9"), std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [io.xx]}}}").find("expected ai1..ai8, ao1..ao8"), std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [io.ao1], from: [io.ai1]}}}").find("give exactly one of 'to'"),
            std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: nope.eds}}, channels: {u: {to: [io.ao1]}}}").find("nope.eds"), std::string::npos);
  EXPECT_NE(errors("{nodes: {a: {id: 1, eds: plcrt_io401.eds}, b: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [a.ao1]}}}")
                .find("node id 1 is already used on bus 'field'"),
            std::string::npos);
  EXPECT_NE(errors("{nodes: {io: {id: 1, eds: plcrt_io401.eds}}, channels: {u: {to: [io.ao1]}, v: {to: [io.ao1]}}}").find("is already channel 'u'"),
            std::string::npos);
}

namespace {
// A valve step on the single-cylinder emulator, in process or behind CANopen devices on the
// in-memory bus. The valve scale 2^-11 V makes every command of the step exact in the 16-bit
// object, so the machine receives the same commands either way.
std::string cylinder_diagram(bool over_can, const std::string& bus = "mem:cyl") {
  std::string io = over_can ? "  cyl:\n"
                              "    type: canopen.master\n"
                              "    bus: " + bus + "\n"
                              "    map:\n"
                              "      nodes:\n"
                              "        io: {id: 2, eds: " + eds("plcrt_io401.eds") + "}\n"
                              "        enc: {id: 12, eds: " + eds("plcrt_enc406.eds") + "}\n"
                              "      channels:\n"
                              "        valve_cmd: {to: [io.ao1], unit: V, scale: 0.00048828125 V, safe: 5 V}\n"
                              "        position: {from: [enc.position], unit: m}\n"
                              "        p_a: {from: [io.ai1], unit: Pa, scale: 32 Pa}\n"
                              "    emulate: {plant: {type: emulator.cylinder, noise: false}}\n"
                            : "  cyl:\n    type: emulator.cylinder\n    noise: false\n";
  return "name: cyl\nperiod: 1 ms\nduration: 1 s\nblocks:\n"
         "  cmd: {type: signal.step, time: 0.1, initial: 5, final: 7.5}\n"
         "io:\n" + io + "    in: {valve_cmd: cmd.y}\n";
}
}  // namespace

TEST(CanopenMaster, OverTheBusTheMachineIsTheInProcessOneOneSyncLater) {
  auto local = compile_yaml(cylinder_diagram(false));
  auto can = compile_yaml(cylinder_diagram(true));
  ASSERT_TRUE(local && can);
  plcrt::testing::Rig a(*local), b(*can);
  std::vector<double> qa;
  for (int k = 0; k < 600; ++k) {
    a.ex().scan();
    b.ex().scan();
    qa.push_back(signal_value(a.ex(), "cyl", "position"));
    if (k == 0) {
      // The first exchange at activation sampled the machine as it starts.
      EXPECT_NEAR(signal_value(b.ex(), "cyl", "position"), qa[0], 1e-12);
      EXPECT_EQ(signal_value(b.ex(), "cyl", "health", 0), 0.0);
      continue;
    }
    // Equal but for the rounding of counts * 1 um in double (the emulator's own quantization is
    // the same 1 um step).
    ASSERT_NEAR(signal_value(b.ex(), "cyl", "position"), qa[static_cast<std::size_t>(k - 1)], 1e-12) << "scan " << k;
    ASSERT_EQ(signal_value(b.ex(), "cyl", "health", 0), 0.0) << "scan " << k;
  }
  EXPECT_GT(qa.back() - qa.front(), 0.01);  // the slider moved: the comparison is not of constants
}

TEST(CanopenMaster, RerunsAreBitIdenticalAndResetStartsOver) {
  auto d = compile_yaml(cylinder_diagram(true, "mem:rerun"));
  ASSERT_TRUE(d);
  std::vector<double> first;
  {
    plcrt::testing::Rig r(*d);
    for (int k = 0; k < 300; ++k) {
      r.ex().scan();
      first.push_back(signal_value(r.ex(), "cyl", "position"));
    }
  }
  plcrt::testing::Rig r(*d);
  for (int k = 0; k < 300; ++k) {
    r.ex().scan();
    ASSERT_EQ(signal_value(r.ex(), "cyl", "position"), first[static_cast<std::size_t>(k)]) << k;
  }
}

// SYNC per task: with sync_period 5 ms on a 1 ms scan the master sends PDOs and SYNC every
// fifth scan, the plant steps 5 ms per SYNC, and the diagram sees the machine of a 5 ms loop
// one SYNC late: scans 5j+1 .. 5j+5 read what the in-process 5 ms loop reads at its scan j.
// The inputs stay fresh (health ok) between SYNCs; the bus load is judged per 5 ms.
TEST(CanopenMaster, SyncPerTaskSendsEveryNthScanAndTheMachineStepsWithIt) {
  std::string slow = std::regex_replace(cylinder_diagram(false), std::regex("period: 1 ms"), "period: 5 ms");
  std::string can = std::regex_replace(cylinder_diagram(true, "mem:cyl10"), std::regex("    bus: mem:cyl10\n"),
                                       "    bus: mem:cyl10\n    sync_period: 5 ms\n");
  auto a_d = compile_yaml(slow);
  Diagnostics d;
  auto b_d = compile_yaml(can, d);
  ASSERT_TRUE(a_d && b_d) << d.str();
  plcrt::testing::Rig a(*a_d), b(*b_d);
  std::vector<double> qa;
  for (int j = 0; j < 120; ++j) {
    a.ex().scan();
    qa.push_back(signal_value(a.ex(), "cyl", "position"));
  }
  for (int k = 0; k < 600; ++k) {
    b.ex().scan();
    ASSERT_EQ(signal_value(b.ex(), "cyl", "health", 0), 0.0) << "scan " << k;
    const std::size_t j = k == 0 ? 0 : static_cast<std::size_t>((k - 1) / 5);
    ASSERT_NEAR(signal_value(b.ex(), "cyl", "position"), qa[j], 1e-12) << "scan " << k;
  }
  EXPECT_GT(qa.back() - qa.front(), 0.01);  // the slider moved
  std::string notes;
  for (const auto& n : b_d->modules()[0].check_notes) notes += n + "\n";
  EXPECT_NE(notes.find("per 0.005 s SYNC period"), std::string::npos) << notes;

  Diagnostics bad;
  EXPECT_FALSE(compile_yaml(std::regex_replace(can, std::regex("sync_period: 5 ms"), "sync_period: 2.5 ms"), bad));
  EXPECT_NE(bad.str().find("'sync_period' (0.0025 s) must be a whole multiple of the base period (0.001 s)"), std::string::npos) << bad.str();
}

TEST(CanopenMaster, TheBusLoadIsReportedAndAConfigurationThatCannotFitIsRefused) {
  Diagnostics d;
  std::string y = cylinder_diagram(true);
  auto ok = compile_yaml(y, d);
  ASSERT_TRUE(ok) << d.str();
  // 10 kbit/s cannot carry SYNC + 3 PDOs per 1 ms.
  const std::string slow = std::regex_replace(y, std::regex("    bus: mem:cyl\n"), "    bus: mem:cyl\n    bitrate: 10000\n");
  Diagnostics d2;
  EXPECT_FALSE(compile_yaml(slow, d2));
  EXPECT_NE(d2.str().find("the PDOs do not fit"), std::string::npos) << d2.str();
  EXPECT_NE(d2.str().find("% of 10 kbit/s"), std::string::npos) << d2.str();
}
