#include "plcrt/io/can/socketcan.hpp"

// <net/if.h> before any <linux/...> header: the kernel's uapi headers then leave out their own
// copy of struct ifreq and the IFF_* flags.
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <libsocketcan.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace plcrt::can {

namespace {

// recvmmsg() takes up to this many frames per system call.
constexpr std::size_t kBatch = 16;
// Room for the control messages one frame can carry: SCM_TIMESTAMPNS (struct timespec) and
// SO_RXQ_OVFL (a 32-bit drop count), with slack so that a control message the kernel adds in a
// later version truncates nothing (MSG_CTRUNC would lose the time stamp).
constexpr std::size_t kCtlBytes = 2 * (CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)));

// "ENODEV"; thread-safe (glibc >= 2.32, unlike strerror() for unknown values).
std::string errno_name(int e) {
  const char* n = strerrorname_np(e);
  return n != nullptr ? std::string(n) : "errno " + std::to_string(e);
}

// "Network is down (ENETDOWN)"
std::string errno_text(int e) {
  const char* d = strerrordesc_np(e);
  return (d != nullptr ? std::string(d) : std::string("unknown error")) + " (" + errno_name(e) + ")";
}

// Why socket(PF_CAN, SOCK_RAW, CAN_RAW) failed, in the words a user can act on.
std::string socket_error(int e) {
  if (e == EAFNOSUPPORT) return "this kernel has no SocketCAN (socket(PF_CAN) failed: EAFNOSUPPORT)";
  if (e == EPROTONOSUPPORT)
    return "this kernel has SocketCAN but no CAN_RAW protocol (socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: "
           "EPROTONOSUPPORT; is the can-raw module available?)";
  return "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errno_text(e);
}

bool is_down_errno(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }

BusState bus_state_of_can_state(int s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE: return BusState::Active;
    case CAN_STATE_ERROR_WARNING: return BusState::Warning;
    case CAN_STATE_ERROR_PASSIVE: return BusState::Passive;
    case CAN_STATE_BUS_OFF: return BusState::Off;
    default: return BusState::Down;  // CAN_STATE_STOPPED, CAN_STATE_SLEEPING
  }
}

constexpr std::size_t nl_align(std::size_t n) { return (n + 3U) & ~std::size_t{3U}; }

// Calls fn(type, payload, payload_len) for each rtnetlink attribute in [p, p + len).
template <class Fn>
void for_each_attr(const unsigned char* p, std::size_t len, Fn&& fn) {
  while (len >= sizeof(rtattr)) {
    rtattr a{};
    std::memcpy(&a, p, sizeof a);
    if (a.rta_len < sizeof(rtattr) || a.rta_len > len) return;
    const std::size_t hdr = nl_align(sizeof(rtattr));
    fn(static_cast<unsigned>(a.rta_type & NLA_TYPE_MASK), p + hdr, a.rta_len - hdr);
    const std::size_t step = nl_align(a.rta_len);
    if (step >= len) return;
    p += step;
    len -= step;
  }
}

// The rtnetlink link kind of an interface (IFLA_INFO_KIND: "can" for a controller driven by the
// kernel's CAN device layer, "vcan", "vxcan"), "" when it cannot be read. libsocketcan is asked
// only about kind "can": for any other it fails and prints "no link data found" on stderr.
std::string link_kind(unsigned ifindex) {
  const int nl = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (nl < 0) return {};
  timeval tv{1, 0};  // the kernel answers at once; never hang an activation on it
  ::setsockopt(nl, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  struct {
    nlmsghdr h;
    ifinfomsg i;
  } req{};
  req.h.nlmsg_len = sizeof req;
  req.h.nlmsg_type = RTM_GETLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST;
  req.h.nlmsg_seq = 1;
  req.i.ifi_family = AF_UNSPEC;
  req.i.ifi_index = static_cast<int>(ifindex);
  std::string kind;
  if (::send(nl, &req, sizeof req, 0) == static_cast<ssize_t>(sizeof req)) {
    std::vector<unsigned char> buf(32768);
    const ssize_t n = ::recv(nl, buf.data(), buf.size(), 0);
    nlmsghdr h{};
    if (n >= static_cast<ssize_t>(sizeof h)) std::memcpy(&h, buf.data(), sizeof h);
    const std::size_t head = nl_align(sizeof(nlmsghdr)) + nl_align(sizeof(ifinfomsg));
    if (n > 0 && h.nlmsg_type == RTM_NEWLINK && h.nlmsg_len <= static_cast<std::size_t>(n) && h.nlmsg_len > head) {
      for_each_attr(buf.data() + head, h.nlmsg_len - head, [&](unsigned type, const unsigned char* p, std::size_t len) {
        if (type != IFLA_LINKINFO) return;
        for_each_attr(p, len, [&](unsigned t, const unsigned char* q, std::size_t l) {
          if (t != IFLA_INFO_KIND) return;
          const char* k = reinterpret_cast<const char*>(q);
          kind.assign(k, strnlen(k, l));
        });
      });
    }
  }
  ::close(nl);
  return kind;
}

}  // namespace

// ---- the pure pieces ------------------------------------------------------------------------

BusError bus_error_of_errno(int err, BusState state) {
  if (err == 0) return BusError::None;
  // The interface is down or gone (net/can/af_can.c, can_send(): ENETDOWN for an interface that
  // is not up; net/can/raw.c, raw_sendmsg(): ENXIO once the bound interface was unregistered):
  // bringing it up is the remedy, whatever the controller said before.
  if (is_down_errno(err)) return BusError::Down;
  // A bus-off controller sends nothing: its queue fills and the kernel answers ENOBUFS; the
  // caller needs to know that the reason is the controller, not a momentary burst.
  if (state == BusState::Off) return BusError::BusOff;
  // ENOBUFS: the interface's transmit queue (txqueuelen) is full, the queueing discipline
  // dropped the frame (can_send() turns NET_XMIT_DROP into ENOBUFS); EAGAIN (== EWOULDBLOCK): the
  // socket's send buffer is full. Either way the frame was not queued: try again next scan.
  if (err == ENOBUFS || err == EAGAIN) return BusError::WouldBlock;
  return BusError::Io;
}

BusState bus_state_of_error_frame(const Frame& f, BusState current) {
  if (!f.err) return current;
  // linux/can/error.h: the error class is in the identifier, the controller status in data[1].
  // The CAN device layer (drivers/net/can/dev: can_change_state) reports every change, down as
  // well as up: error-passive -> error-warning comes with the WARNING bits, -> error-active with
  // CAN_ERR_CRTL_ACTIVE. So the frame says what the state is now, not the worst it has been.
  BusState s = current;
  if ((f.id & CAN_ERR_RESTARTED) != 0U) s = BusState::Active;
  if ((f.id & CAN_ERR_CRTL) != 0U) {
    const std::uint8_t c = f.data[1];
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0)
      s = BusState::Passive;
    else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0)
      s = BusState::Warning;
    else if ((c & CAN_ERR_CRTL_ACTIVE) != 0)
      s = BusState::Active;
  }
  if ((f.id & CAN_ERR_BUSOFF) != 0U) s = BusState::Off;
  return s;
}

bool socketcan_available(std::string& why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    why = socket_error(errno);
    return false;
  }
  ::close(fd);
  why.clear();
  return true;
}

// ---- the socket -----------------------------------------------------------------------------

struct SocketCanBus::RxBuffers {
  std::array<mmsghdr, kBatch> msgs{};
  std::array<iovec, kBatch> iov{};
  std::array<can_frame, kBatch> frames{};
  struct alignas(cmsghdr) Ctl {
    std::array<unsigned char, kCtlBytes> bytes;
  };
  std::array<Ctl, kBatch> ctl{};

  RxBuffers() {
    for (std::size_t i = 0; i < kBatch; ++i) {
      iov[i].iov_base = &frames[i];
      iov[i].iov_len = sizeof(can_frame);
      msghdr& h = msgs[i].msg_hdr;
      h.msg_iov = &iov[i];
      h.msg_iovlen = 1;
      h.msg_control = ctl[i].bytes.data();
    }
  }
};

SocketCanBus::SocketCanBus() = default;

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<SocketCanBus> SocketCanBus::open(const SocketCanOptions& o, std::string& error) {
  error.clear();
  const std::string& n = o.iface;
  if (n.empty() || n.size() >= IFNAMSIZ) {
    error = "'" + n + "': not a network interface name (1 to " + std::to_string(IFNAMSIZ - 1) + " characters)";
    return nullptr;
  }
  if (o.filters.size() > CAN_RAW_FILTER_MAX) {
    error = n + ": " + std::to_string(o.filters.size()) + " receive filters, the kernel takes at most " +
            std::to_string(CAN_RAW_FILTER_MAX) + " (CAN_RAW_FILTER_MAX)";
    return nullptr;
  }
  // can.rst, "How to use SocketCAN": socket(PF_CAN, SOCK_RAW, CAN_RAW), then bind() to the
  // interface index. SOCK_NONBLOCK: the scan thread must never sleep in read() or write().
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error = socket_error(errno);
    return nullptr;
  }
  std::unique_ptr<SocketCanBus> b(new SocketCanBus());
  b->fd_ = fd;  // closed by the destructor on every early return below
  b->opts_ = o;

  const unsigned idx = ::if_nametoindex(n.c_str());
  if (idx == 0) {
    const int e = errno;
    error = e == ENODEV ? n + ": no such CAN interface (ENODEV)" : n + ": if_nametoindex() failed: " + errno_text(e);
    return nullptr;
  }
  // bind() would refuse a non-CAN interface with ENODEV too, which reads like a typo in the name;
  // say what it is instead. (SIOCGIFHWADDR on a CAN socket falls through to the device ioctls.)
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, n.c_str(), n.size() + 1);
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    error = n + ": not a CAN interface (link type " + std::to_string(ifr.ifr_hwaddr.sa_family) +
            ", a CAN interface is " + std::to_string(ARPHRD_CAN) + ")";
    return nullptr;
  }

  const auto opt = [&](int level, int name, const void* v, socklen_t len, const char* what) {
    if (::setsockopt(fd, level, name, v, len) == 0) return true;
    error = n + ": setsockopt(" + what + ") failed: " + errno_text(errno);
    return false;
  };
  // can.rst, "RAW socket option CAN_RAW_FILTER": the default is one filter that passes every
  // frame; a list replaces it. The kernel checks the filters per device at reception, so frames
  // nobody asked for never reach this socket's buffer.
  if (!o.filters.empty()) {
    std::vector<can_filter> kf(o.filters.size());
    for (std::size_t i = 0; i < kf.size(); ++i) {
      kf[i].can_id = o.filters[i].id;
      kf[i].can_mask = o.filters[i].mask;
    }
    if (!opt(SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), static_cast<socklen_t>(kf.size() * sizeof(can_filter)),
             "CAN_RAW_FILTER"))
      return nullptr;
  }
  // can.rst, "RAW socket option CAN_RAW_ERR_FILTER": error frames are off by default; the mask
  // selects the error classes of linux/can/error.h, CAN_ERR_MASK all of them.
  if (o.error_frames) {
    const can_err_mask_t m = CAN_ERR_MASK;
    if (!opt(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof m, "CAN_RAW_ERR_FILTER")) return nullptr;
  }
  // can.rst, "RAW socket option CAN_RAW_RECV_OWN_MSGS": loopback stays on (other sockets on this
  // host, candump, see what we send); whether this socket sees its own frames is the option.
  const int own = o.own_frames ? 1 : 0;
  if (!opt(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS")) return nullptr;
  const int on = 1;
  // socket(7): SO_TIMESTAMPNS attaches the receive time (struct timespec, CLOCK_REALTIME) to
  // every datagram as an SCM_TIMESTAMPNS control message; SO_RXQ_OVFL attaches the socket's
  // cumulative count of datagrams dropped for a full receive buffer.
  if (o.timestamps && !opt(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS")) return nullptr;
  if (!opt(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL")) return nullptr;
  if (o.rcvbuf_bytes > 0) {
    if (!opt(SOL_SOCKET, SO_RCVBUF, &o.rcvbuf_bytes, sizeof o.rcvbuf_bytes, "SO_RCVBUF")) return nullptr;
    // SO_RCVBUF is capped at net.core.rmem_max; SO_RCVBUFFORCE (CAP_NET_ADMIN) is not. The
    // kernel doubles the value for its bookkeeping, so half of what it reports is what we asked.
    int got = 0;
    socklen_t len = sizeof got;
    if (::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &got, &len) == 0 && got / 2 < o.rcvbuf_bytes)
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &o.rcvbuf_bytes, sizeof o.rcvbuf_bytes);
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    error = e == ENODEV ? n + ": no such CAN interface (ENODEV)" : n + ": bind() failed: " + errno_text(e);
    return nullptr;
  }

  b->rx_ = std::make_unique<RxBuffers>();
  b->controller_ = link_kind(idx) == "can";
  b->bitrate_ = o.bitrate;
  if (b->controller_) {
    can_bittiming bt{};
    if (::can_get_bittiming(n.c_str(), &bt) == 0 && bt.bitrate > 0) b->bitrate_ = bt.bitrate;
  }
  b->poll_state();
  return b;
}

BusError SocketCanBus::send(const Frame& f) {
  if (f.len > CAN_MAX_DLEN) {
    ++stats_.tx_dropped;
    return BusError::TooLong;
  }
  // can.rst, "How to use SocketCAN": one write() of a struct can_frame; the flags live in the
  // identifier's top bits. Identifier bits beyond 11 (29) are not ours to send: masked.
  can_frame cf{};
  cf.can_id = f.ext ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) cf.can_id |= CAN_RTR_FLAG;
  cf.len = f.len;  // for a remote frame: the length asked for; no data on the wire
  if (!f.rtr) std::memcpy(cf.data, f.data.data(), f.len);
  const ssize_t r = ::write(fd_, &cf, sizeof cf);
  if (r == static_cast<ssize_t>(sizeof cf)) {
    ++stats_.tx;
    if (state_ == BusState::Down) state_ = BusState::Active;  // the interface is up again
    return BusError::None;
  }
  const int e = r < 0 ? errno : EIO;  // a short write of a datagram: not expected, but not a frame either
  stats_.last_errno = e;
  ++stats_.tx_dropped;
  const BusError be = bus_error_of_errno(e, state_);
  if (be == BusError::Down) state_ = BusState::Down;
  return be;
}

std::size_t SocketCanBus::receive(std::span<Frame> out) {
  RxBuffers& rx = *rx_;
  std::size_t got = 0;
  while (got < out.size()) {
    const std::size_t want = std::min(kBatch, out.size() - got);
    for (std::size_t i = 0; i < want; ++i) {
      // recvmmsg() writes the lengths back; the rest of each header was set up once.
      rx.msgs[i].msg_hdr.msg_controllen = kCtlBytes;
      rx.msgs[i].msg_hdr.msg_flags = 0;
      rx.msgs[i].msg_len = 0;
    }
    const int r = ::recvmmsg(fd_, rx.msgs.data(), static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (r < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e != EAGAIN) {
        // A raw socket reports ENETDOWN once when its interface goes down, ENODEV when it is
        // unregistered (net/can/raw.c, raw_notify).
        stats_.last_errno = e;
        if (is_down_errno(e)) state_ = BusState::Down;
      }
      break;
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(r); ++i) {
      const msghdr& h = rx.msgs[i].msg_hdr;
      for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(const_cast<msghdr*>(&h), c)) {
        if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SO_RXQ_OVFL) continue;
        // Cumulative for the socket since it was opened, and carried by the frames queued after
        // a drop: the difference to the last value is what was lost since (wrapping at 2^32).
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        stats_.rx_overflow += static_cast<std::uint32_t>(drops - kernel_drops_);
        kernel_drops_ = drops;
      }
      if (rx.msgs[i].msg_len != CAN_MTU) continue;  // not a classic frame (CAN FD is not enabled)
      const can_frame& cf = rx.frames[i];
      Frame& f = out[got];
      f = Frame{};
      f.err = (cf.can_id & CAN_ERR_FLAG) != 0U;
      f.ext = !f.err && (cf.can_id & CAN_EFF_FLAG) != 0U;
      f.rtr = !f.err && (cf.can_id & CAN_RTR_FLAG) != 0U;
      f.id = f.err ? (cf.can_id & CAN_ERR_MASK) : f.ext ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & CAN_SFF_MASK);
      f.len = std::min<std::uint8_t>(cf.len, CAN_MAX_DLEN);
      if (!f.rtr) std::memcpy(f.data.data(), cf.data, f.len);
      for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(const_cast<msghdr*>(&h), c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          f.ts_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
        }
      }
      if (f.err) {
        ++stats_.error_frames;
        const BusState s = bus_state_of_error_frame(f, state_);
        if (s == BusState::Off && state_ != BusState::Off) ++stats_.bus_off;
        state_ = s;
      } else {
        ++stats_.rx;
      }
      ++got;
    }
    if (static_cast<std::size_t>(r) < want) break;  // the queue is empty
  }
  return got;
}

void SocketCanBus::wait(std::int64_t timeout_ns) {
  if (timeout_ns <= 0) return;
  pollfd p{};
  p.fd = fd_;
  p.events = POLLIN;
  const timespec ts{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
  ::ppoll(&p, 1, &ts, nullptr);
}

void SocketCanBus::poll_state() {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, opts_.iface.c_str(), opts_.iface.size() + 1);
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) {
    stats_.last_errno = errno;  // ENODEV: the interface is gone
    state_ = BusState::Down;
    return;
  }
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    state_ = BusState::Down;
    return;
  }
  if (controller_) {
    // can.rst, "Netlink interface to set/get devices properties": the controller's state and
    // bit timing are link attributes (IFLA_CAN_STATE, IFLA_CAN_BITTIMING).
    int s = 0;
    if (::can_get_state(opts_.iface.c_str(), &s) == 0) {
      const BusState b = bus_state_of_can_state(s);
      if (b == BusState::Off && state_ != BusState::Off) ++stats_.bus_off;
      state_ = b;
    }
    can_bittiming bt{};
    if (::can_get_bittiming(opts_.iface.c_str(), &bt) == 0 && bt.bitrate > 0) bitrate_ = bt.bitrate;
    return;
  }
  // A virtual interface has no controller: up is error-active.
  if (state_ == BusState::Down) state_ = BusState::Active;
}

bool SocketCanBus::restart(std::string& error) {
  error.clear();
  const std::string& n = opts_.iface;
  if (!controller_) {
    error = n + ": a virtual CAN interface has no controller to restart";
    return false;
  }
  // libsocketcan's can_do_restart() checks the same two conditions but says why only on stderr.
  int s = 0;
  if (::can_get_state(n.c_str(), &s) != 0) {
    error = n + ": cannot read the controller state (rtnetlink IFLA_CAN_STATE)";
    return false;
  }
  if (s == CAN_STATE_STOPPED || s == CAN_STATE_SLEEPING) {
    error = n + ": the interface is down (ip link set " + n + " up), not bus-off";
    state_ = BusState::Down;
    return false;
  }
  if (s != CAN_STATE_BUS_OFF) {  // running: nothing to do
    state_ = bus_state_of_can_state(s);
    return true;
  }
  __u32 restart_ms = 0;
  if (::can_get_restart_ms(n.c_str(), &restart_ms) == 0 && restart_ms > 0) {
    // can.rst, "Starting and Stopping the CAN Network Device": with restart-ms the kernel
    // restarts the controller itself after that delay; a manual restart is refused.
    return true;
  }
  errno = 0;
  if (::can_do_restart(n.c_str()) != 0) {
    const int e = errno;
    stats_.last_errno = e;
    error = n + ": restart refused" + (e != 0 ? ": " + errno_text(e) : std::string()) +
            (e == EPERM ? "; restarting a CAN controller needs CAP_NET_ADMIN" : "");
    return false;
  }
  state_ = BusState::Active;
  return true;
}

}  // namespace plcrt::can
