#pragma once
// SocketCAN, wrapped once: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface.
// - Non-blocking (O_NONBLOCK): send() and receive() never wait; a full transmit queue (ENOBUFS,
//   EAGAIN) is BusError::WouldBlock, the frame is dropped and counted.
// - Receive filters (CAN_RAW_FILTER) so the kernel hands over only the identifiers asked for.
// - Error frames (CAN_RAW_ERR_FILTER, CAN_ERR_MASK): controller problems (warning, passive),
//   bus-off, restarts, lost arbitration, protocol violations; they update state() and stats().
// - Kernel receive time stamps (SO_TIMESTAMPNS, read with recvmsg()), and the kernel's count of
//   frames dropped for a full socket buffer (SO_RXQ_OVFL).
// - Interface state and bit rate through libsocketcan (can_get_state, can_get_bittiming,
//   can_do_restart) where the interface is a real CAN controller (rtnetlink kind "can") and the
//   process may ask; a virtual interface (vcan, vxcan) has neither: bitrate() is then the
//   configured one, and state() follows the interface flags and the errors seen.
// Every errno becomes a BusError and a message; nothing on the scan path throws or allocates.
// The reference is the kernel's Documentation/networking/can.rst ("can.rst" below).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/io/can/bus.hpp"

namespace plcrt::can {

struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  // CAN_RAW_FILTER semantics: received when (frame.id & mask) == (id & mask)
  // Handed to the kernel as they are (struct can_filter): id and mask may carry the kernel's flag
  // bits to tell standard from extended frames (kEff in the mask: the frame's kind must equal
  // id's) or data from remote frames (kRtr); kInvert in id inverts the filter. Without them a
  // filter {0x123, 0x7FF} also passes an extended frame whose low 11 bits are 0x123.
  // (can.rst, "RAW socket option CAN_RAW_FILTER")
  static constexpr std::uint32_t kEff = 0x80000000U;     // CAN_EFF_FLAG
  static constexpr std::uint32_t kRtr = 0x40000000U;     // CAN_RTR_FLAG
  static constexpr std::uint32_t kInvert = 0x20000000U;  // CAN_INV_FILTER
};

struct SocketCanOptions {
  std::string iface;                 // "can0", "vcan0"
  std::vector<Filter> filters;       // empty = every frame (at most 512, CAN_RAW_FILTER_MAX)
  bool error_frames = true;          // subscribe to error frames
  bool timestamps = true;            // kernel receive time stamps
  bool own_frames = false;           // CAN_RAW_RECV_OWN_MSGS (off: a process never sees what it sent)
  int rcvbuf_bytes = 0;              // SO_RCVBUF, 0 = the kernel's default
  std::uint32_t bitrate = 0;         // what bitrate() says when libsocketcan cannot tell (vcan)
};

// Whether this kernel has SocketCAN at all (socket(PF_CAN) works); `why` says what is missing.
bool socketcan_available(std::string& why);

// The BusError of a failed write() of a CAN frame: ENOBUFS/EAGAIN -> WouldBlock (the transmit
// queue is full), ENETDOWN/ENODEV/ENXIO -> Down, anything while the controller is bus-off ->
// BusOff (the controller, not the socket, is the reason), any other errno -> Io.
BusError bus_error_of_errno(int err, BusState state = BusState::Active);

// The controller state an error frame (Frame::err; id = the error class of linux/can/error.h,
// data[1] = the controller status) reports: CAN_ERR_BUSOFF -> Off, CAN_ERR_RESTARTED -> Active,
// CAN_ERR_CRTL with RX/TX_PASSIVE -> Passive, RX/TX_WARNING -> Warning, CAN_ERR_CRTL_ACTIVE ->
// Active; `current` when the frame says nothing about the state (lost arbitration, protocol
// violations, missing ACK, controller overflows).
BusState bus_state_of_error_frame(const Frame& f, BusState current);

class SocketCanBus final : public Bus {
 public:
  // Opens and binds the socket (off the scan path). nullptr and `error` on failure
  // ("vcan0: no such CAN interface (ENODEV)",
  //  "this kernel has no SocketCAN (socket(PF_CAN) failed: EAFNOSUPPORT)").
  static std::unique_ptr<SocketCanBus> open(const SocketCanOptions& o, std::string& error);
  ~SocketCanBus() override;

  // Frame::err and ts_ns are not sent (error frames come from a controller, not from a socket).
  BusError send(const Frame& f) override;
  // Data and remote frames count in stats().rx, error frames in stats().error_frames. ts_ns is
  // the kernel's receive time stamp on CLOCK_REALTIME (SO_TIMESTAMPNS), 0 without timestamps.
  std::size_t receive(std::span<Frame> out) override;
  BusState state() const override { return state_; }
  const BusStats& stats() const override { return stats_; }
  const std::string& name() const override { return opts_.iface; }
  std::uint32_t bitrate() const override { return bitrate_; }
  // Off the scan path: poll()s the socket until a frame is waiting or timeout_ns has passed.
  void wait(std::int64_t timeout_ns) override;

  // Asks the controller to restart after bus-off (libsocketcan can_do_restart; needs
  // CAP_NET_ADMIN and a real controller). Off the scan path. True when the controller runs or
  // will run again: restarted, not bus-off (nothing to do; state() refreshed), or restarted by
  // the kernel itself (restart-ms set). False and `error` when it cannot: a virtual interface,
  // the interface down, permission refused.
  bool restart(std::string& error);
  // Re-reads the controller state through libsocketcan (off the scan path); error frames keep
  // state() current in between. An interface that is not up is Down.
  void poll_state();
  int fd() const { return fd_; }
  // Whether the interface is a CAN controller driven by the kernel's CAN device layer
  // (rtnetlink kind "can": state, bit rate and restart through libsocketcan), as opposed to a
  // virtual one (vcan, vxcan).
  bool controller() const { return controller_; }

 private:
  struct RxBuffers;  // recvmmsg() headers, frames and control buffers, allocated by open()
  SocketCanBus();
  SocketCanOptions opts_;
  int fd_ = -1;
  BusState state_ = BusState::Active;
  BusStats stats_;
  std::uint32_t bitrate_ = 0;
  std::uint32_t kernel_drops_ = 0;  // last SO_RXQ_OVFL value seen
  bool controller_ = false;
  std::unique_ptr<RxBuffers> rx_;
};

}  // namespace plcrt::can
