#pragma once
// A CAN bus as the CANopen layer sees it: classic CAN 2.0 frames (11- or 29-bit identifiers, at
// most 8 data bytes), sent and received without blocking. Two implementations:
// - MemBus (here): an in-memory bus shared by the endpoints of one process. Deterministic (frames
//   are delivered in the order they were sent, to every endpoint but the sender), so the
//   CANopen master, the node emulator and their tests run on the virtual clock.
// - SocketCanBus (socketcan.hpp): a Linux raw CAN socket (PF_CAN/CAN_RAW) on an interface such as
//   can0 or vcan0.
// Both are used from the scan thread: send() and receive() never block, never allocate after
// construction and never throw; every failure becomes a BusError value and a counter.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace plcrt::can {

struct Frame {
  std::uint32_t id = 0;           // 11-bit (or 29-bit when ext) identifier
  std::uint8_t len = 0;           // data length code, 0..8
  bool ext = false;               // 29-bit identifier
  bool rtr = false;               // remote transmission request
  bool err = false;               // an error frame (SocketCAN CAN_ERR_FLAG): id holds the error class
  std::array<std::uint8_t, 8> data{};
  std::int64_t ts_ns = 0;         // receive time stamp (kernel's, or the MemBus's clock), 0 = none
};

// What the bus controller says of itself (ISO 11898-1 fault confinement).
enum class BusState : std::uint8_t { Active = 0, Warning, Passive, Off, Down };
const char* bus_state_name(BusState s);

// Why a send or receive did not happen.
enum class BusError : std::uint8_t {
  None = 0,
  WouldBlock,  // transmit queue full (ENOBUFS / EAGAIN): the frame was not sent, try next scan
  BusOff,      // the controller is bus-off: nothing is sent until it restarts
  Down,        // the interface is down or gone (ENETDOWN, ENODEV, ENXIO)
  TooLong,     // len > 8
  Io,          // any other errno (kept in BusStats::last_errno)
};
const char* bus_error_name(BusError e);

struct BusStats {
  std::uint64_t tx = 0, rx = 0;           // frames sent / received
  std::uint64_t tx_dropped = 0;           // send() refused (WouldBlock, BusOff, Down, Io)
  std::uint64_t rx_overflow = 0;          // frames the receive side lost (kernel drop counter, MemBus ring full)
  std::uint64_t error_frames = 0;         // error frames received
  std::uint64_t bus_off = 0;              // times the controller went bus-off
  int last_errno = 0;
};

class Bus {
 public:
  virtual ~Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  // Non-blocking send of one frame.
  virtual BusError send(const Frame& f) = 0;
  // Non-blocking: up to out.size() frames that are waiting, oldest first; returns how many.
  // Error frames are delivered like others (Frame::err) and also update state()/stats().
  virtual std::size_t receive(std::span<Frame> out) = 0;
  virtual BusState state() const = 0;
  virtual const BusStats& stats() const = 0;
  // The interface's name ("vcan0", "mem:bus0") for messages.
  virtual const std::string& name() const = 0;
  // Bit rate [bit/s] when known (0 = unknown): for the bus-load check.
  virtual std::uint32_t bitrate() const { return 0; }
  // Off the scan path (activation, SDO transfers): waits up to timeout_ns for a frame to arrive.
  // The default sleeps; a socket polls its descriptor; the in-memory bus runs the responders
  // attached to its hub (the emulated nodes of the same process) and returns at once.
  virtual void wait(std::int64_t timeout_ns);

 protected:
  Bus() = default;
};

// Bits one classic data frame occupies on the wire, worst case with bit stuffing (CiA / Bosch
// CAN 2.0: 47 + 8n bits for an 11-bit identifier, 67 + 8n for 29-bit, plus at most
// floor((34 + 8n - 1) / 4) resp. floor((54 + 8n - 1) / 4) stuff bits).
int frame_bits(int data_bytes, bool ext = false);

// ---- the in-memory bus ------------------------------------------------------------------------

class MemHub;

// One endpoint (a node's controller) on a MemHub. Frames sent by one endpoint reach every other
// endpoint's receive queue (a fixed ring; overflow drops the newest and counts it).
class MemBus final : public Bus {
 public:
  BusError send(const Frame& f) override;
  std::size_t receive(std::span<Frame> out) override;
  BusState state() const override { return state_; }
  const BusStats& stats() const override { return stats_; }
  const std::string& name() const override { return name_; }
  std::uint32_t bitrate() const override;
  void wait(std::int64_t timeout_ns) override;
  // Test hooks: force the controller state (bus-off, down), as a real controller would report.
  void set_state(BusState s);
  std::size_t pending() const { return count_; }

 private:
  friend class MemHub;
  MemBus(MemHub* hub, std::string name, std::size_t depth);
  void deliver(const Frame& f);
  MemHub* hub_;
  std::string name_;
  std::vector<Frame> ring_;
  std::size_t head_ = 0, count_ = 0;
  BusState state_ = BusState::Active;
  BusStats stats_;
};

// The wire of an in-memory bus. Endpoints are owned by the hub and live as long as it does.
class MemHub {
 public:
  explicit MemHub(std::string name, std::uint32_t bitrate = 1000000) : name_(std::move(name)), bitrate_(bitrate) {}
  MemBus& endpoint(std::size_t depth = 1024);
  const std::string& name() const { return name_; }
  std::uint32_t bitrate() const { return bitrate_; }
  // Time stamp given to delivered frames (the virtual clock of the test or simulation).
  void set_time(std::int64_t t_ns) { now_ns_ = t_ns; }
  std::int64_t time() const { return now_ns_; }
  // Every frame that crossed the wire, in order (an observer such as candump); off by default.
  // Recording allocates: tests and off-line tools only, never on a real-time scan.
  void record(bool on) { record_ = on; }
  const std::vector<Frame>& log() const { return log_; }
  // Responders: the emulated nodes of this process. MemBus::wait() runs them, so a master's
  // SDO transfer at activation gets its answers without a second thread.
  // add_responder returns a handle for remove_responder (a module that goes away must remove its own).
  int add_responder(std::function<void()> f);
  void remove_responder(int handle);
  void run_responders();

 private:
  friend class MemBus;
  std::string name_;
  std::uint32_t bitrate_;
  std::int64_t now_ns_ = 0;
  bool record_ = false;
  std::vector<Frame> log_;
  std::vector<std::unique_ptr<MemBus>> ends_;
  std::vector<std::pair<int, std::function<void()>>> responders_;
  int next_responder_ = 1;
  bool in_responders_ = false;
};

}  // namespace plcrt::can

namespace plcrt::can {

// The in-memory hubs of this process by name ("mem:field" in a diagram names hub "field"), so a
// master module and an emulated node built separately by the IoHost meet on one wire. Created on
// first use and shared by whoever holds them: the hub goes away with its last holder, so the
// next diagram run in the same process (a test, a sweep) starts on a fresh wire. Not for the
// scan path.
std::shared_ptr<MemHub> mem_hub(const std::string& name, std::uint32_t bitrate = 1000000);

}  // namespace plcrt::can
