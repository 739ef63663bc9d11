#pragma once
// CANopen application layer, the CiA 301 (v4.2) subset a master of remote I/O needs, as pure
// codecs and state machines over can::Frame: nothing here touches a socket or a clock, so the
// same code runs on SocketCAN, on the in-memory bus and in unit tests on the virtual clock.
// - The predefined connection set (CiA 301 §7.3.5): COB-IDs of NMT, SYNC, EMCY, PDOs, SDO and
//   heartbeat from the node id.
// - NMT commands and states (§7.2.8.3.1), the heartbeat (§7.2.8.3.2.2), SYNC (§7.2.5), EMCY
//   (§7.2.7: error code classes of table 21).
// - The object dictionary of a node (built from its EDS), and the SDO protocol (§7.2.4.3):
//   expedited and segmented download and upload, with the abort codes of table 22, as a client
//   (the master) and a server (the emulated node).
// - PDO mapping (§7.2.2.4, objects 1400h-1BFFh): which object bits travel in which frame, packed
//   little-endian in mapping order.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/io/can/bus.hpp"
#include "plcrt/io/can/eds.hpp"

namespace plcrt::can {

// ---- the predefined connection set ------------------------------------------------------------
inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
inline constexpr std::uint32_t kCobEmcy = 0x080;  // + node id
inline constexpr std::uint32_t kCobTpdo[4] = {0x180, 0x280, 0x380, 0x480};  // + node id (node -> master)
inline constexpr std::uint32_t kCobRpdo[4] = {0x200, 0x300, 0x400, 0x500};  // + node id (master -> node)
inline constexpr std::uint32_t kCobSdoTx = 0x580;  // + node id (server -> client)
inline constexpr std::uint32_t kCobSdoRx = 0x600;  // + node id (client -> server)
inline constexpr std::uint32_t kCobHeartbeat = 0x700;  // + node id
// COB-ID bit 31 in 1400h/1800h sub 1: the PDO is not valid (disabled).
inline constexpr std::uint32_t kPdoInvalid = 0x80000000u;

// ---- NMT ----------------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t { Start = 0x01, Stop = 0x02, PreOperational = 0x80, ResetNode = 0x81, ResetComm = 0x82 };
enum class NmtState : std::uint8_t { BootUp = 0x00, Stopped = 0x04, Operational = 0x05, PreOperational = 0x7F, Unknown = 0xFF };
const char* nmt_state_name(NmtState s);
const char* nmt_command_name(NmtCommand c);

Frame nmt_frame(NmtCommand c, std::uint8_t node);  // node 0: every node
Frame sync_frame();
Frame heartbeat_frame(std::uint8_t node, NmtState s);

// ---- EMCY ---------------------------------------------------------------------------------------
struct Emcy {
  std::uint16_t code = 0;          // emergency error code (table 21); 0x0000 = error reset / no error
  std::uint8_t error_register = 0; // object 1001h
  std::array<std::uint8_t, 5> vendor{};
};
Frame emcy_frame(std::uint8_t node, const Emcy& e);
// False when the frame is not an 8-byte EMCY (DLC mismatch).
bool decode_emcy(const Frame& f, Emcy& out);
// The class of an error code (CiA 301 table 21 and the 81xxh communication codes).
const char* emcy_class(std::uint16_t code);
// Codes the emulated nodes send.
inline constexpr std::uint16_t kEmcyReset = 0x0000;
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;   // life guard / heartbeat error
inline constexpr std::uint16_t kEmcyPdoLength = 0x8210;   // PDO not processed: length error
inline constexpr std::uint16_t kEmcyDevice = 0x5000;      // device hardware
inline constexpr std::uint16_t kEmcyMonitoring = 0x8000;  // monitoring (generic)

// ---- values -------------------------------------------------------------------------------------
std::uint64_t get_le(const std::uint8_t* p, int bytes);
void put_le(std::uint8_t* p, int bytes, std::uint64_t v);
// A raw little-endian value of `t` (<= 64 bits) as a number, and back (rounded, saturated to
// the type's range; `clipped` says so). Booleans are 0/1; REAL32/REAL64 are IEEE 754.
double decode_value(DataType t, std::uint64_t raw);
std::uint64_t encode_value(DataType t, double v, bool* clipped = nullptr);

// ---- object dictionary --------------------------------------------------------------------------
struct OdEntry {
  DataType type = DataType::Unsigned8;
  Access access = Access::RO;
  bool pdo_mapping = false;
  std::string name;
  std::vector<std::uint8_t> bytes;  // the value, little-endian; strings and domains any length
};

// SDO abort codes (CiA 301 table 22) the server and client use.
namespace abort_code {
inline constexpr std::uint32_t kToggle = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kCommand = 0x05040001;
inline constexpr std::uint32_t kUnsupported = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kLength = 0x06070010;
inline constexpr std::uint32_t kNoSub = 0x06090011;
inline constexpr std::uint32_t kValue = 0x06090030;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kState = 0x08000022;
}  // namespace abort_code
const char* sdo_abort_text(std::uint32_t code);

class ObjectDictionary {
 public:
  ObjectDictionary() = default;
  // Every variable of the EDS with its default value (0 / empty when it has none).
  static ObjectDictionary from_eds(const Eds& eds);
  OdEntry* find(std::uint16_t index, std::uint8_t sub);
  const OdEntry* find(std::uint16_t index, std::uint8_t sub) const;
  bool has_index(std::uint16_t index) const;
  void add(std::uint16_t index, std::uint8_t sub, OdEntry e) { entries_[{index, sub}] = std::move(e); }
  // SDO access: 0 on success, else an abort code. `check` runs before a write is stored (the
  // node's validation of PDO parameters); it returns 0 or an abort code.
  std::uint32_t read(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out) const;
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data);
  std::function<std::uint32_t(std::uint16_t, std::uint8_t, std::span<const std::uint8_t>)> check;
  std::function<void(std::uint16_t, std::uint8_t)> written;
  std::uint64_t u(std::uint16_t index, std::uint8_t sub, std::uint64_t fallback = 0) const;
  void set_u(std::uint16_t index, std::uint8_t sub, std::uint64_t v);
  const std::map<std::pair<std::uint16_t, std::uint8_t>, OdEntry>& entries() const { return entries_; }

 private:
  std::map<std::pair<std::uint16_t, std::uint8_t>, OdEntry> entries_;
};

// ---- SDO ----------------------------------------------------------------------------------------
// The client side of one transfer at a time (the master talks to one node's server). Feed it the
// frames that arrive on 580h + node; it says what to send next.
class SdoClient {
 public:
  enum class Step : std::uint8_t { Send, Done, Aborted, Ignored };
  explicit SdoClient(std::uint8_t node = 1) : node_(node) {}
  Frame start_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data);
  Frame start_upload(std::uint16_t index, std::uint8_t sub);
  // A frame from the server. Send: `next` holds the frame to send. Done: the transfer ended
  // (uploaded bytes in data()). Aborted: by the server (its code) or by a protocol error here
  // (then `next` holds the abort frame to send). Ignored: not for this transfer.
  Step on_frame(const Frame& f, Frame& next);
  // The client gave up waiting: the abort frame (SDO protocol timed out) to send.
  Frame timeout();
  bool busy() const { return state_ != State::Idle; }
  const std::vector<std::uint8_t>& data() const { return data_; }
  std::uint32_t abort() const { return abort_; }
  bool abort_by_server() const { return abort_by_server_; }
  std::uint8_t node() const { return node_; }

 private:
  enum class State : std::uint8_t { Idle, DownInit, DownSeg, UpInit, UpSeg };
  Frame frame(std::uint8_t cmd) const;
  Frame abort_frame(std::uint32_t code);
  Frame next_segment();
  std::uint8_t node_;
  State state_ = State::Idle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  bool toggle_ = false;
  std::size_t pos_ = 0, size_ = 0;
  bool size_known_ = false;
  std::vector<std::uint8_t> data_;
  std::uint32_t abort_ = 0;
  bool abort_by_server_ = false;
};

// The server side, answering requests on 600h + node from an object dictionary.
class SdoServer {
 public:
  SdoServer(ObjectDictionary& od, std::uint8_t node) : od_(&od), node_(node) {}
  // A request; false when it asks for no answer (not an SDO request of this node).
  bool on_frame(const Frame& req, Frame& resp);

 private:
  Frame frame(std::uint8_t cmd, std::uint16_t index, std::uint8_t sub) const;
  Frame abort_frame(std::uint16_t index, std::uint8_t sub, std::uint32_t code);
  ObjectDictionary* od_;
  std::uint8_t node_;
  enum class State : std::uint8_t { Idle, Down, Up } state_ = State::Idle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  bool toggle_ = false;
  std::vector<std::uint8_t> buf_;
  std::size_t pos_ = 0;
};

// Runs one SDO transfer to completion off the scan path: sends, waits on the bus (wait() runs
// an in-memory bus's responders), feeds the answers, gives up after timeout_ns of wall time or,
// on the in-memory bus, after `max_polls` waits. Returns 0 or the abort code; `error` says what
// happened in words ("node 3: SDO upload 1018h sub 1: object does not exist (06020000h)").
std::uint32_t sdo_transfer(Bus& bus, SdoClient& c, const Frame& first, std::int64_t timeout_ns, std::string& error,
                           int max_polls = 64);
std::uint32_t sdo_read(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out,
                       std::int64_t timeout_ns, std::string& error);
std::uint32_t sdo_write(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                        std::int64_t timeout_ns, std::string& error);
std::uint32_t sdo_write_u(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint64_t v, int bytes,
                          std::int64_t timeout_ns, std::string& error);

// ---- PDO mapping --------------------------------------------------------------------------------
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  // a multiple of 8 here: plcrt maps whole bytes
};
inline std::uint32_t mapping_word(const PdoEntry& e) {
  return (static_cast<std::uint32_t>(e.index) << 16) | (static_cast<std::uint32_t>(e.sub) << 8) | e.bits;
}
inline PdoEntry mapping_entry(std::uint32_t w) {
  return {static_cast<std::uint16_t>(w >> 16), static_cast<std::uint8_t>((w >> 8) & 0xFF), static_cast<std::uint8_t>(w & 0xFF)};
}
int pdo_bytes(std::span<const PdoEntry> m);

}  // namespace plcrt::can
