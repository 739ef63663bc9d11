// SocketCanBus against the kernel: two sockets on a virtual CAN interface (vcan) exchange
// frames, filters, time stamps, own-frame suppression, an interface going down, error frames
// and a flood that overruns a small receive buffer. They need a kernel with SocketCAN and the
// interface (env PLCRT_CAN_IFACE, default vcan0); elsewhere they skip with the reason, and
// `bash tools/can_vm.sh -- './build/tests/plcrt_test_can --gtest_filter=SocketCan*'` runs them
// in Debian's own kernel under qemu. The errno mapping and the error-frame decoding are pure and
// always run.
#include <gtest/gtest.h>

#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "plcrt/io/can/socketcan.hpp"

using namespace plcrt::can;

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::string(v) : std::string(fallback);
}

std::int64_t now_ns(clockid_t clk) {
  timespec ts{};
  clock_gettime(clk, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

Frame data_frame(std::uint32_t id, std::vector<std::uint8_t> bytes, bool ext = false) {
  Frame f;
  f.id = id;
  f.ext = ext;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

Frame error_frame(std::uint32_t cls, std::uint8_t crtl = 0) {
  Frame f;
  f.err = true;
  f.id = cls;
  f.len = CAN_ERR_DLC;
  f.data[1] = crtl;
  return f;
}

}  // namespace

// ---- pure: always run -----------------------------------------------------------------------

TEST(SocketCanErrno, TransmitQueueFullIsWouldBlock) {
  EXPECT_EQ(bus_error_of_errno(ENOBUFS), BusError::WouldBlock);
  EXPECT_EQ(bus_error_of_errno(EAGAIN), BusError::WouldBlock);
  EXPECT_EQ(bus_error_of_errno(EWOULDBLOCK), BusError::WouldBlock);
}

TEST(SocketCanErrno, InterfaceDownOrGoneIsDown) {
  for (int e : {ENETDOWN, ENODEV, ENXIO}) {
    EXPECT_EQ(bus_error_of_errno(e), BusError::Down) << e;
    EXPECT_EQ(bus_error_of_errno(e, BusState::Off), BusError::Down) << "a down interface beats bus-off: " << e;
  }
}

TEST(SocketCanErrno, AnyOtherFailureWhileBusOffIsBusOff) {
  EXPECT_EQ(bus_error_of_errno(ENOBUFS, BusState::Off), BusError::BusOff);
  EXPECT_EQ(bus_error_of_errno(EAGAIN, BusState::Off), BusError::BusOff);
  EXPECT_EQ(bus_error_of_errno(EIO, BusState::Off), BusError::BusOff);
  EXPECT_EQ(bus_error_of_errno(ENOBUFS, BusState::Passive), BusError::WouldBlock);
}

TEST(SocketCanErrno, OthersAreIo) {
  for (int e : {EIO, EINVAL, EMSGSIZE, EPERM, EFAULT}) EXPECT_EQ(bus_error_of_errno(e), BusError::Io) << e;
  EXPECT_EQ(bus_error_of_errno(0), BusError::None);
}

TEST(SocketCanErrorFrame, ControllerStatusSetsTheState) {
  const BusState a = BusState::Active;
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING), a), BusState::Warning);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING), a), BusState::Warning);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE), a), BusState::Passive);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE), a), BusState::Passive);
  // Both kinds of bits in one frame (RX warning, TX passive): the worse one.
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_PASSIVE), a),
            BusState::Passive);
  // Going back down is reported too: passive -> warning, warning -> active.
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING), BusState::Passive),
            BusState::Warning);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE), BusState::Warning),
            BusState::Active);
}

TEST(SocketCanErrorFrame, BusOffAndRestart) {
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_BUSOFF), BusState::Passive), BusState::Off);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_RESTARTED), BusState::Off), BusState::Active);
  // A restart frame that also reports the controller's status: the status wins.
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_RESTARTED | CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING),
                                     BusState::Off),
            BusState::Warning);
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE),
                                     BusState::Active),
            BusState::Off);
}

TEST(SocketCanErrorFrame, FramesWithoutStateChangeNothing) {
  for (std::uint32_t cls : {CAN_ERR_LOSTARB, CAN_ERR_PROT, CAN_ERR_ACK, CAN_ERR_TRX, CAN_ERR_BUSERROR, CAN_ERR_TX_TIMEOUT})
    EXPECT_EQ(bus_state_of_error_frame(error_frame(cls), BusState::Warning), BusState::Warning) << cls;
  // Controller overflows are controller problems, not a state.
  EXPECT_EQ(bus_state_of_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW), BusState::Passive),
            BusState::Passive);
  // A data frame whose identifier happens to have the bus-off bit is not an error frame.
  EXPECT_EQ(bus_state_of_error_frame(data_frame(CAN_ERR_BUSOFF, {}), BusState::Active), BusState::Active);
}

TEST(SocketCanOpen, BadNamesAreRefusedBeforeAnySocket) {
  std::string err;
  EXPECT_EQ(SocketCanBus::open({.iface = ""}, err), nullptr);
  EXPECT_NE(err.find("not a network interface name"), std::string::npos) << err;
  EXPECT_EQ(SocketCanBus::open({.iface = "a_name_far_too_long_for_linux"}, err), nullptr);
  EXPECT_NE(err.find("1 to 15 characters"), std::string::npos) << err;
}

TEST(SocketCanOpen, WithoutSocketCanTheErrorSaysSo) {
  std::string why;
  if (socketcan_available(why)) {
    EXPECT_TRUE(why.empty()) << why;
    GTEST_SKIP() << "this kernel has SocketCAN";
  }
  EXPECT_FALSE(why.empty());
  std::string err;
  EXPECT_EQ(SocketCanBus::open({.iface = "vcan0"}, err), nullptr);
  EXPECT_EQ(err, why);
  // On a kernel built without CONFIG_CAN (such as the build machine's) the message names the errno.
  if (why.find("EAFNOSUPPORT") != std::string::npos) {
    EXPECT_EQ(why, "this kernel has no SocketCAN (socket(PF_CAN) failed: EAFNOSUPPORT)");
  }
}

// ---- against the kernel: a vcan interface ---------------------------------------------------

namespace {

// Sets or clears IFF_UP (needs CAP_NET_ADMIN). False and errno when refused.
bool set_link_up(const std::string& iface, bool up) {
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  bool ok = ::ioctl(s, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    if (up)
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
    else
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags & ~IFF_UP);
    ok = ::ioctl(s, SIOCSIFFLAGS, &ifr) == 0;
  }
  const int e = errno;
  ::close(s);
  errno = e;
  return ok;
}

class SocketCanVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!socketcan_available(why)) GTEST_SKIP() << why;
    iface_ = env_or("PLCRT_CAN_IFACE", "vcan0");
    if (::if_nametoindex(iface_.c_str()) == 0)
      GTEST_SKIP() << iface_ << ": no such interface (ip link add dev " << iface_ << " type vcan && ip link set "
                   << iface_ << " up; or run the test through tools/can_vm.sh)";
  }

  std::unique_ptr<SocketCanBus> open(SocketCanOptions o = {}) {
    if (o.iface.empty()) o.iface = iface_;
    std::string err;
    auto b = SocketCanBus::open(o, err);
    EXPECT_NE(b, nullptr) << err;
    EXPECT_TRUE(b == nullptr || err.empty()) << err;
    return b;
  }

  // Receives until n frames arrived or timeout_ms passed (wait() in between, as the CANopen
  // master does off the scan path).
  static std::vector<Frame> collect(SocketCanBus& b, std::size_t n, int timeout_ms = 3000) {
    std::vector<Frame> got;
    std::array<Frame, 64> buf{};
    const std::int64_t end = now_ns(CLOCK_MONOTONIC) + std::int64_t{timeout_ms} * 1000000;
    while (got.size() < n && now_ns(CLOCK_MONOTONIC) < end) {
      const std::size_t k = b.receive(std::span<Frame>(buf.data(), std::min(buf.size(), n - got.size())));
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(k));
      if (k == 0) b.wait(10000000);
    }
    return got;
  }

  static void expect_same(const Frame& sent, const Frame& got) {
    EXPECT_EQ(got.id, sent.id);
    EXPECT_EQ(got.ext, sent.ext) << std::hex << sent.id;
    EXPECT_EQ(got.rtr, sent.rtr) << std::hex << sent.id;
    EXPECT_FALSE(got.err);
    EXPECT_EQ(got.len, sent.len) << std::hex << sent.id;
    if (!sent.rtr) {
      for (int i = 0; i < sent.len; ++i) EXPECT_EQ(got.data[i], sent.data[i]) << std::hex << sent.id << " byte " << i;
    }
    for (int i = sent.rtr ? 0 : sent.len; i < 8; ++i) EXPECT_EQ(got.data[i], 0) << "bytes past len are zero";
  }

  std::string iface_;
};

}  // namespace

TEST_F(SocketCanVcan, TwoBusesExchangeStandardExtendedRemoteAndEmptyFrames) {
  auto a = open({.bitrate = 500000});
  auto b = open();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->name(), iface_);
  EXPECT_EQ(a->state(), BusState::Active);
  EXPECT_FALSE(a->controller()) << "a vcan is not a CAN controller";
  EXPECT_EQ(a->bitrate(), 500000U) << "a vcan has no bit timing: the configured rate";
  EXPECT_GE(a->fd(), 0);

  std::vector<Frame> sent;
  sent.push_back(data_frame(0x123, {1, 2, 3, 4, 5, 6, 7, 8}));
  sent.push_back(data_frame(0x7FF, {}));
  sent.push_back(data_frame(0x000, {0xAA}));
  sent.push_back(data_frame(0x1ABCDE0F, {0xDE, 0xAD, 0xBE, 0xEF, 0, 0xFF, 0x10, 0x20}, true));
  sent.push_back(data_frame(0x00000123, {}, true));  // the same number as the first, but a 29-bit identifier
  Frame r = data_frame(0x701, {});
  r.rtr = true;
  r.len = 1;  // a remote frame asks for one byte (a CANopen node guarding request)
  sent.push_back(r);
  Frame re = data_frame(0x18FF00AA, {}, true);
  re.rtr = true;
  re.len = 8;
  sent.push_back(re);
  for (const Frame& f : sent) ASSERT_EQ(a->send(f), BusError::None) << std::hex << f.id;
  EXPECT_EQ(a->stats().tx, sent.size());

  const std::vector<Frame> got = collect(*b, sent.size());
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    SCOPED_TRACE(i);
    expect_same(sent[i], got[i]);
  }
  EXPECT_EQ(b->stats().rx, sent.size());
  EXPECT_EQ(b->stats().rx_overflow, 0U);
  EXPECT_EQ(b->stats().error_frames, 0U);

  // And back the other way.
  ASSERT_EQ(b->send(data_frame(0x321, {9, 8, 7})), BusError::None);
  const auto back = collect(*a, 1);
  ASSERT_EQ(back.size(), 1U);
  expect_same(data_frame(0x321, {9, 8, 7}), back[0]);
}

TEST_F(SocketCanVcan, TooLongIsRefusedAndCounted) {
  auto a = open();
  ASSERT_TRUE(a);
  Frame f = data_frame(0x100, {});
  f.len = 9;
  EXPECT_EQ(a->send(f), BusError::TooLong);
  EXPECT_EQ(a->stats().tx, 0U);
  EXPECT_EQ(a->stats().tx_dropped, 1U);
}

TEST_F(SocketCanVcan, ReceiveOnAnEmptySocketReturnsAtOnce) {
  auto b = open();
  ASSERT_TRUE(b);
  std::array<Frame, 32> buf{};
  const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
  std::size_t n = 0;
  for (int i = 0; i < 100; ++i) n += b->receive(buf);
  const std::int64_t dt = now_ns(CLOCK_MONOTONIC) - t0;
  EXPECT_EQ(n, 0U);
  EXPECT_EQ(b->stats().last_errno, 0) << "EAGAIN is not an error";
  // 100 empty receives: a few hundred microseconds on hardware, a few milliseconds under qemu's
  // emulation; a blocking read would never return.
  EXPECT_LT(dt, 200000000) << "ns for 100 receive() calls";
  std::cout << "[ info     ] empty receive(): " << dt / 100 << " ns per call\n";
  EXPECT_EQ(b->receive(std::span<Frame>()), 0U) << "an empty span takes nothing";
}

TEST_F(SocketCanVcan, WaitReturnsWhenAFrameArrivesOrAfterTheTimeout) {
  auto a = open();
  auto b = open();
  ASSERT_TRUE(a && b);
  std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
  b->wait(50000000);
  std::int64_t dt = now_ns(CLOCK_MONOTONIC) - t0;
  EXPECT_GE(dt, 45000000) << "nothing arrived: waits out the 50 ms";
  ASSERT_EQ(a->send(data_frame(0x10, {1})), BusError::None);
  t0 = now_ns(CLOCK_MONOTONIC);
  b->wait(5000000000);
  dt = now_ns(CLOCK_MONOTONIC) - t0;
  EXPECT_LT(dt, 2000000000) << "a frame is waiting: returns at once";
  std::array<Frame, 4> buf{};
  EXPECT_EQ(b->receive(buf), 1U);
}

TEST_F(SocketCanVcan, FiltersDeliverOnlyMatchingIdentifiers) {
  auto a = open();
  // 0x100 exactly, standard frames only (the EFF flag in the mask); the block 0x580..0x5FF (SDO
  // responses); one extended identifier exactly.
  auto b = open({.filters = {{0x100, CAN_SFF_MASK | Filter::kEff},
                             {0x580, 0x780},
                             {0x18DA00F1 | Filter::kEff, CAN_EFF_MASK | Filter::kEff}}});
  ASSERT_TRUE(a && b);
  const std::vector<Frame> all = {
      data_frame(0x100, {1}),       data_frame(0x101, {2}),       data_frame(0x100, {3}, true),
      data_frame(0x581, {4}),       data_frame(0x5FF, {5}),       data_frame(0x600, {6}),
      data_frame(0x18DA00F1, {7}, true), data_frame(0x18DA00F2, {8}, true), data_frame(0x0F1, {9}),
      data_frame(0x100, {10}),  // the last one passes: when it is here, everything before was filtered
  };
  for (const Frame& f : all) ASSERT_EQ(a->send(f), BusError::None);
  // Five pass; asking for six also proves (by waiting out the timeout) that no sixth one comes.
  const std::vector<Frame> got = collect(*b, 6, 500);
  std::vector<std::uint8_t> tags;
  for (const Frame& f : got) tags.push_back(f.data[0]);
  EXPECT_EQ(tags, std::vector<std::uint8_t>({1, 4, 5, 7, 10}));
  EXPECT_EQ(b->stats().rx, 5U);
}

TEST_F(SocketCanVcan, KernelTimeStampsAreSetAndMonotonic) {
  auto a = open();
  auto b = open();
  auto c = open({.timestamps = false});
  ASSERT_TRUE(a && b && c);
  const std::int64_t before = now_ns(CLOCK_REALTIME);
  constexpr int kN = 50;
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(a->send(data_frame(0x200, {static_cast<std::uint8_t>(i)})), BusError::None);
    if (i % 10 == 0) ::usleep(1000);
  }
  const auto got = collect(*b, kN);
  const std::int64_t after = now_ns(CLOCK_REALTIME);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)].data[0], i) << "in order";
    EXPECT_GT(got[static_cast<std::size_t>(i)].ts_ns, 0);
    if (i > 0) {
      EXPECT_GE(got[static_cast<std::size_t>(i)].ts_ns, got[static_cast<std::size_t>(i) - 1].ts_ns);
    }
  }
  // The kernel stamps on CLOCK_REALTIME (socket(7), SO_TIMESTAMPNS).
  EXPECT_GE(got.front().ts_ns, before);
  EXPECT_LE(got.back().ts_ns, after);
  EXPECT_GT(got.back().ts_ns, got.front().ts_ns) << "a millisecond slept in between";
  const auto plain = collect(*c, kN);
  ASSERT_EQ(plain.size(), static_cast<std::size_t>(kN));
  for (const Frame& f : plain) EXPECT_EQ(f.ts_ns, 0) << "time stamps off";
}

TEST_F(SocketCanVcan, OwnFramesOffMeansTheSenderDoesNotSeeThem) {
  auto a = open();                      // own_frames off (the default)
  auto b = open();
  auto c = open({.own_frames = true});  // sees its own
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->send(data_frame(0x301, {1})), BusError::None);
  ASSERT_EQ(c->send(data_frame(0x302, {2})), BusError::None);
  const auto at_b = collect(*b, 2);
  ASSERT_EQ(at_b.size(), 2U) << "both reach the other socket";
  // b has both, so the kernel has delivered them to every socket on the interface.
  std::array<Frame, 8> buf{};
  const std::size_t at_a = a->receive(buf);
  ASSERT_EQ(at_a, 1U) << "a sees c's frame, not its own";
  EXPECT_EQ(buf[0].id, 0x302U);
  const auto at_c = collect(*c, 2);
  ASSERT_EQ(at_c.size(), 2U) << "c sees a's frame and its own";
  EXPECT_EQ(at_c[0].id, 0x301U);
  EXPECT_EQ(at_c[1].id, 0x302U);
}

TEST_F(SocketCanVcan, OpeningWhatIsNotThereGivesAClearError) {
  std::string err;
  EXPECT_EQ(SocketCanBus::open({.iface = "plcrtnone0"}, err), nullptr);
  EXPECT_EQ(err, "plcrtnone0: no such CAN interface (ENODEV)");
  EXPECT_EQ(SocketCanBus::open({.iface = "lo"}, err), nullptr);
  EXPECT_EQ(err.rfind("lo: not a CAN interface (link type 772", 0), 0U) << err;
  std::vector<Filter> many(513, Filter{0x100, CAN_SFF_MASK});
  EXPECT_EQ(SocketCanBus::open({.iface = iface_, .filters = many}, err), nullptr);
  EXPECT_NE(err.find("at most 512"), std::string::npos) << err;
}

TEST_F(SocketCanVcan, ErrorFramesUpdateStateAndCounters) {
  auto b = open();                          // subscribes to error frames (the default)
  auto quiet = open({.error_frames = false});
  ASSERT_TRUE(b && quiet);
  // A vcan has no controller to make error frames; a raw socket may write one, and the kernel
  // delivers it to the sockets whose CAN_RAW_ERR_FILTER asks for its class, as it would a
  // driver's.
  const int inj = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  ASSERT_GE(inj, 0) << std::strerror(errno);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(iface_.c_str()));
  ASSERT_EQ(::bind(inj, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
  const auto inject = [&](canid_t cls, std::uint8_t crtl) {
    can_frame cf{};
    cf.can_id = CAN_ERR_FLAG | cls;
    cf.len = CAN_ERR_DLC;
    cf.data[1] = crtl;
    return ::write(inj, &cf, sizeof cf) == static_cast<ssize_t>(sizeof cf);
  };
  ASSERT_TRUE(inject(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING)) << std::strerror(errno);
  auto got = collect(*b, 1);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(got[0].err);
  EXPECT_EQ(got[0].id, CAN_ERR_CRTL);
  EXPECT_EQ(got[0].data[1], CAN_ERR_CRTL_TX_WARNING);
  EXPECT_EQ(b->state(), BusState::Warning);
  ASSERT_TRUE(inject(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE));
  ASSERT_EQ(collect(*b, 1).size(), 1U);
  EXPECT_EQ(b->state(), BusState::Passive);
  ASSERT_TRUE(inject(CAN_ERR_BUSOFF, 0));
  ASSERT_EQ(collect(*b, 1).size(), 1U);
  EXPECT_EQ(b->state(), BusState::Off);
  EXPECT_EQ(b->stats().bus_off, 1U);
  ASSERT_TRUE(inject(CAN_ERR_RESTARTED, 0));
  ASSERT_EQ(collect(*b, 1).size(), 1U);
  EXPECT_EQ(b->state(), BusState::Active);
  ASSERT_TRUE(inject(CAN_ERR_PROT | CAN_ERR_BUSERROR, 0));
  ASSERT_EQ(collect(*b, 1).size(), 1U);
  EXPECT_EQ(b->state(), BusState::Active) << "a protocol error is no state";
  EXPECT_EQ(b->stats().error_frames, 5U);
  EXPECT_EQ(b->stats().rx, 0U) << "error frames are not data";
  ::close(inj);

  std::array<Frame, 8> buf{};
  EXPECT_EQ(quiet->receive(buf), 0U) << "not subscribed to error frames";
  EXPECT_EQ(quiet->state(), BusState::Active);
  EXPECT_EQ(quiet->stats().error_frames, 0U);

  // A virtual interface has nothing to restart.
  std::string err;
  EXPECT_FALSE(b->restart(err));
  EXPECT_NE(err.find("virtual"), std::string::npos) << err;
}

TEST_F(SocketCanVcan, AnInterfaceGoingDownIsDownAndComesBack) {
  const std::string other = env_or("PLCRT_CAN_IFACE2", "vcan1");
  if (::if_nametoindex(other.c_str()) == 0) GTEST_SKIP() << other << ": no such interface";
  if (::geteuid() != 0) GTEST_SKIP() << "taking " << other << " down needs root";
  auto a = open({.iface = other});
  auto b = open({.iface = other});
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->state(), BusState::Active);
  ASSERT_TRUE(set_link_up(other, false)) << std::strerror(errno);
  EXPECT_EQ(a->send(data_frame(0x111, {1})), BusError::Down);
  EXPECT_EQ(a->state(), BusState::Down);
  EXPECT_EQ(a->stats().last_errno, ENETDOWN);
  EXPECT_EQ(a->stats().tx_dropped, 1U);
  std::array<Frame, 8> buf{};
  EXPECT_EQ(b->receive(buf), 0U);
  EXPECT_EQ(b->state(), BusState::Down) << "the socket is told once: ENETDOWN";
  b->poll_state();
  EXPECT_EQ(b->state(), BusState::Down);
  auto c = open({.iface = other});  // a down interface opens (the kernel binds to it), and says so
  ASSERT_TRUE(c);
  EXPECT_EQ(c->state(), BusState::Down);
  ASSERT_TRUE(set_link_up(other, true)) << std::strerror(errno);
  a->poll_state();
  b->poll_state();
  c->poll_state();
  EXPECT_EQ(a->state(), BusState::Active);
  EXPECT_EQ(b->state(), BusState::Active);
  EXPECT_EQ(c->state(), BusState::Active);
  EXPECT_EQ(a->send(data_frame(0x112, {2})), BusError::None);
  const auto got = collect(*b, 1);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].id, 0x112U);
}

TEST_F(SocketCanVcan, AFloodOverrunsASmallBufferAndEveryFrameIsAccountedFor) {
  auto a = open();
  // The smallest buffer the kernel allows (it doubles the value and keeps a minimum of about
  // 2 kB): a handful of frames fit, the rest of each burst is dropped and counted.
  auto b = open({.rcvbuf_bytes = 1024});
  ASSERT_TRUE(a && b);
  constexpr std::uint32_t kFrames = 10000;
  constexpr std::uint32_t kBurst = 200;
  std::vector<Frame> got;
  got.reserve(kFrames);
  std::array<Frame, 64> buf{};
  const auto drain = [&] {
    for (std::size_t k; (k = b->receive(buf)) > 0;)
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(k));
  };
  std::uint64_t would_block = 0;
  const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    Frame f = data_frame(0x400, {});
    f.len = 4;
    std::memcpy(f.data.data(), &i, 4);
    BusError e;
    while ((e = a->send(f)) == BusError::WouldBlock) {  // the sender's buffer: retry, as a scan would next cycle
      ++would_block;
      drain();
    }
    ASSERT_EQ(e, BusError::None) << i;
    if (i % kBurst == kBurst - 1) drain();
  }
  drain();
  const std::int64_t dt = now_ns(CLOCK_MONOTONIC) - t0;
  // SO_RXQ_OVFL rides on the frames queued after a drop: one more frame brings the final count.
  Frame last = data_frame(0x401, {});
  ASSERT_EQ(a->send(last), BusError::None);
  const auto tail = collect(*b, 1);
  ASSERT_EQ(tail.size(), 1U);
  got.push_back(tail[0]);

  const BusStats& s = b->stats();
  EXPECT_EQ(a->stats().tx, kFrames + 1);
  EXPECT_EQ(s.rx, got.size());
  EXPECT_GT(s.rx_overflow, 0U) << "a " << kBurst << "-frame burst into a 2 kB buffer must drop";
  EXPECT_EQ(s.rx + s.rx_overflow, a->stats().tx) << "received + dropped = sent";
  // What arrived arrived in order, without duplicates.
  std::uint32_t prev = 0;
  for (std::size_t i = 0; i + 1 < got.size(); ++i) {
    std::uint32_t v = 0;
    std::memcpy(&v, got[i].data.data(), 4);
    if (i > 0) {
      EXPECT_GT(v, prev) << i;
    }
    prev = v;
  }
  EXPECT_EQ(got.back().id, 0x401U);
  std::cout << "[ info     ] flood: " << kFrames << " frames in " << dt / 1000000 << " ms, received " << s.rx
            << ", dropped (SO_RXQ_OVFL) " << s.rx_overflow << ", sender would-block " << would_block << "\n";
}

TEST_F(SocketCanVcan, SendToReceiveLatency) {
  auto a = open();
  auto b = open();
  ASSERT_TRUE(a && b);
  constexpr int kN = 2000;
  std::vector<std::int64_t> lat;
  lat.reserve(kN);
  std::array<Frame, 4> buf{};
  for (int i = 0; i < kN; ++i) {
    const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
    ASSERT_EQ(a->send(data_frame(0x80, {static_cast<std::uint8_t>(i)})), BusError::None);
    std::size_t k = 0;
    for (int spin = 0; spin < 1000000 && k == 0; ++spin) k = b->receive(buf);
    const std::int64_t t1 = now_ns(CLOCK_MONOTONIC);
    ASSERT_EQ(k, 1U) << i;
    lat.push_back(t1 - t0);
  }
  std::sort(lat.begin(), lat.end());
  const auto pct = [&](double p) { return lat[static_cast<std::size_t>(p * (kN - 1))] / 1000.0; };
  std::cout << "[ info     ] send() -> receive() on " << iface_ << " (" << kN << " frames): median " << pct(0.5)
            << " us, 99% " << pct(0.99) << " us, max " << pct(1.0) << " us\n";
  EXPECT_EQ(b->stats().rx, static_cast<std::uint64_t>(kN));
}
