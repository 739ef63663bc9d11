#include "plcrt/io/can/canopen.hpp"

#include <time.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace plcrt::can {

const char* nmt_state_name(NmtState s) {
  switch (s) {
    case NmtState::BootUp: return "boot-up";
    case NmtState::Stopped: return "stopped";
    case NmtState::Operational: return "operational";
    case NmtState::PreOperational: return "pre-operational";
    case NmtState::Unknown: return "unknown";
  }
  return "unknown";
}

const char* nmt_command_name(NmtCommand c) {
  switch (c) {
    case NmtCommand::Start: return "start";
    case NmtCommand::Stop: return "stop";
    case NmtCommand::PreOperational: return "enter pre-operational";
    case NmtCommand::ResetNode: return "reset node";
    case NmtCommand::ResetComm: return "reset communication";
  }
  return "?";
}

Frame nmt_frame(NmtCommand c, std::uint8_t node) {
  Frame f;
  f.id = kCobNmt;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = node;
  return f;
}

Frame sync_frame() {
  Frame f;
  f.id = kCobSync;
  f.len = 0;  // without the optional counter (1006h/1019h sub 0 = 0)
  return f;
}

Frame heartbeat_frame(std::uint8_t node, NmtState s) {
  Frame f;
  f.id = kCobHeartbeat + node;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

Frame emcy_frame(std::uint8_t node, const Emcy& e) {
  Frame f;
  f.id = kCobEmcy + node;
  f.len = 8;
  put_le(f.data.data(), 2, e.code);
  f.data[2] = e.error_register;
  std::copy(e.vendor.begin(), e.vendor.end(), f.data.begin() + 3);
  return f;
}

bool decode_emcy(const Frame& f, Emcy& out) {
  if (f.len != 8 || f.rtr) return false;
  out.code = static_cast<std::uint16_t>(get_le(f.data.data(), 2));
  out.error_register = f.data[2];
  std::copy(f.data.begin() + 3, f.data.end(), out.vendor.begin());
  return true;
}

const char* emcy_class(std::uint16_t code) {
  // CiA 301 table 21 (emergency error codes), by the high byte; 81xxh/82xxh communication.
  if (code == 0x0000) return "error reset or no error";
  if (code == 0x8110) return "CAN overrun (objects lost)";
  if (code == 0x8120) return "CAN in error passive mode";
  if (code == 0x8130) return "life guard or heartbeat error";
  if (code == 0x8140) return "recovered from bus off";
  if (code == 0x8150) return "CAN-ID collision";
  if (code == 0x8210) return "PDO not processed due to length error";
  if (code == 0x8220) return "PDO length exceeded";
  if (code == 0x8240) return "unexpected SYNC data length";
  if (code == 0x8250) return "RPDO timeout";
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code >> 8) == 0x81 || (code >> 8) == 0x82 ? "communication" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return (code >> 8) == 0xFF ? "device specific" : "additional functions";
    default: return "unknown error class";
  }
}

std::uint64_t get_le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

void put_le(std::uint8_t* p, int n, std::uint64_t v) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

namespace {

std::int64_t sign_extend(std::uint64_t raw, int bits) {
  if (bits >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t m = std::uint64_t{1} << (bits - 1);
  raw &= (std::uint64_t{1} << bits) - 1;
  return static_cast<std::int64_t>((raw ^ m) - m);
}

bool is_signed(DataType t) {
  return t == DataType::Integer8 || t == DataType::Integer16 || t == DataType::Integer32 || t == DataType::Integer64;
}

}  // namespace

double decode_value(DataType t, std::uint64_t raw) {
  const int bits = data_type_bits(t);
  switch (t) {
    case DataType::Real32: return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)));
    case DataType::Real64: return std::bit_cast<double>(raw);
    case DataType::Boolean: return (raw & 1) ? 1.0 : 0.0;
    default: break;
  }
  if (bits <= 0) return 0.0;
  if (is_signed(t)) return static_cast<double>(sign_extend(raw, bits));
  if (bits < 64) raw &= (std::uint64_t{1} << bits) - 1;
  return static_cast<double>(raw);
}

std::uint64_t encode_value(DataType t, double v, bool* clipped) {
  if (clipped) *clipped = false;
  switch (t) {
    case DataType::Real32: {
      const double lim = static_cast<double>(std::numeric_limits<float>::max());
      if (std::fabs(v) > lim) {
        if (clipped) *clipped = true;
        v = v > 0 ? lim : -lim;
      }
      return std::bit_cast<std::uint32_t>(static_cast<float>(v));
    }
    case DataType::Real64: return std::bit_cast<std::uint64_t>(v);
    case DataType::Boolean: return v > 0.5 ? 1 : 0;
    default: break;
  }
  const int bits = data_type_bits(t);
  if (bits <= 0) return 0;
  double lo = 0, hi = 0;
  if (is_signed(t)) {
    lo = -std::ldexp(1.0, bits - 1);
    hi = std::ldexp(1.0, bits - 1) - 1;
  } else {
    hi = std::ldexp(1.0, bits) - 1;
  }
  double r = std::nearbyint(v);
  if (!(r >= lo)) { r = lo; if (clipped) *clipped = true; }  // NaN lands here too
  if (r > hi) { r = hi; if (clipped) *clipped = true; }
  // 64-bit types: hi is 2^63 - 1 or 2^64 - 1, not representable; keep inside the integer range.
  if (bits == 64) {
    if (is_signed(t)) {
      if (r >= 9.2233720368547758e18) return static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(r));
    }
    if (r >= 1.8446744073709552e19) return std::numeric_limits<std::uint64_t>::max();
    return static_cast<std::uint64_t>(r);
  }
  if (is_signed(t)) return static_cast<std::uint64_t>(static_cast<std::int64_t>(r)) & ((std::uint64_t{1} << bits) - 1);
  return static_cast<std::uint64_t>(r);
}

// ---- object dictionary --------------------------------------------------------------------------

ObjectDictionary ObjectDictionary::from_eds(const Eds& eds) {
  ObjectDictionary od;
  for (const auto& [key, o] : eds.objects) {
    OdEntry e;
    e.type = o.type;
    e.access = o.access;
    e.pdo_mapping = o.pdo_mapping;
    e.name = o.name;
    const int bits = data_type_bits(o.type);
    if (bits > 0) {
      e.bytes.assign(static_cast<std::size_t>((bits + 7) / 8), 0);
      if (auto v = eds.integer_default(key.first, key.second)) put_le(e.bytes.data(), static_cast<int>(e.bytes.size()), static_cast<std::uint64_t>(*v));
      else if (!o.default_value.empty() && (o.type == DataType::Real32 || o.type == DataType::Real64)) {
        const double d = std::strtod(o.default_value.c_str(), nullptr);
        put_le(e.bytes.data(), static_cast<int>(e.bytes.size()), encode_value(o.type, d));
      }
    } else {
      e.bytes.assign(o.default_value.begin(), o.default_value.end());
    }
    od.entries_[key] = std::move(e);
  }
  return od;
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) {
  auto it = entries_.find({index, sub});
  return it == entries_.end() ? nullptr : &it->second;
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const {
  auto it = entries_.find({index, sub});
  return it == entries_.end() ? nullptr : &it->second;
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  auto it = entries_.lower_bound({index, 0});
  return it != entries_.end() && it->first.first == index;
}

std::uint32_t ObjectDictionary::read(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out) const {
  const OdEntry* e = find(index, sub);
  if (!e) return has_index(index) ? abort_code::kNoSub : abort_code::kNoObject;
  if (!readable(e->access)) return abort_code::kWriteOnly;
  out = e->bytes;
  return 0;
}

std::uint32_t ObjectDictionary::write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data) {
  OdEntry* e = find(index, sub);
  if (!e) return has_index(index) ? abort_code::kNoSub : abort_code::kNoObject;
  if (!writable(e->access)) return abort_code::kReadOnly;
  const int bits = data_type_bits(e->type);
  if (bits > 0 && data.size() != static_cast<std::size_t>((bits + 7) / 8)) return abort_code::kLength;
  if (check) {
    if (const std::uint32_t a = check(index, sub, data)) return a;
  }
  e->bytes.assign(data.begin(), data.end());
  if (written) written(index, sub);
  return 0;
}

std::uint64_t ObjectDictionary::u(std::uint16_t index, std::uint8_t sub, std::uint64_t fallback) const {
  const OdEntry* e = find(index, sub);
  if (!e || e->bytes.empty() || e->bytes.size() > 8) return fallback;
  return get_le(e->bytes.data(), static_cast<int>(e->bytes.size()));
}

void ObjectDictionary::set_u(std::uint16_t index, std::uint8_t sub, std::uint64_t v) {
  OdEntry* e = find(index, sub);
  if (!e || e->bytes.empty() || e->bytes.size() > 8) return;
  put_le(e->bytes.data(), static_cast<int>(e->bytes.size()), v);
}

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case 0x05030000: return "toggle bit not alternated";
    case 0x05040000: return "SDO protocol timed out";
    case 0x05040001: return "client/server command specifier not valid or unknown";
    case 0x05040005: return "out of memory";
    case 0x06010000: return "unsupported access to an object";
    case 0x06010001: return "attempt to read a write only object";
    case 0x06010002: return "attempt to write a read only object";
    case 0x06020000: return "object does not exist in the object dictionary";
    case 0x06040041: return "object cannot be mapped to the PDO";
    case 0x06040042: return "the number and length of the objects to be mapped would exceed PDO length";
    case 0x06040043: return "general parameter incompatibility";
    case 0x06060000: return "access failed due to a hardware error";
    case 0x06070010: return "data type does not match, length of service parameter does not match";
    case 0x06070012: return "data type does not match, length of service parameter too high";
    case 0x06070013: return "data type does not match, length of service parameter too low";
    case 0x06090011: return "sub-index does not exist";
    case 0x06090030: return "invalid value for parameter";
    case 0x06090031: return "value of parameter written too high";
    case 0x06090032: return "value of parameter written too low";
    case 0x08000000: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000021: return "data cannot be transferred because of local control";
    case 0x08000022: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

// ---- SDO client ---------------------------------------------------------------------------------
// Command bytes (CiA 301 §7.2.4.3.3 ff.). Client: ccs<<5 with ccs 1 initiate download, 0
// download segment, 2 initiate upload, 3 upload segment, 4 abort. Server: scs 3 initiate download
// response, 1 download segment response, 2 initiate upload response, 0 upload segment response.
// In initiate frames n (bits 3..2) = bytes of 4 that hold no data, e (bit 1) expedited, s (bit 0)
// size indicated; in segments t (bit 4) toggle, n (bits 3..1) bytes of 7 without data, c (bit 0)
// last segment.

Frame SdoClient::frame(std::uint8_t cmd) const {
  Frame f;
  f.id = kCobSdoRx + node_;
  f.len = 8;
  f.data[0] = cmd;
  put_le(&f.data[1], 2, index_);
  f.data[3] = sub_;
  return f;
}

Frame SdoClient::abort_frame(std::uint32_t code) {
  Frame f = frame(0x80);
  put_le(&f.data[4], 4, code);
  abort_ = code;
  abort_by_server_ = false;
  state_ = State::Idle;
  return f;
}

Frame SdoClient::start_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data) {
  index_ = index;
  sub_ = sub;
  abort_ = 0;
  data_.assign(data.begin(), data.end());
  pos_ = 0;
  toggle_ = false;
  // Expedited carries 1..4 bytes (n, the bytes without data, has two bits: 0..3); an empty
  // value goes segmented: size 0 announced, then one last segment with no data.
  if (!data.empty() && data.size() <= 4) {
    const auto n = static_cast<std::uint8_t>(4 - data.size());
    Frame f = frame(static_cast<std::uint8_t>(0x20 | (n << 2) | 0x02 | 0x01));
    std::copy(data.begin(), data.end(), f.data.begin() + 4);
    state_ = State::DownInit;
    size_ = data.size();
    return f;
  }
  Frame f = frame(0x21);  // segmented, size indicated
  put_le(&f.data[4], 4, data.size());
  state_ = State::DownInit;
  size_ = data.size();
  return f;
}

Frame SdoClient::start_upload(std::uint16_t index, std::uint8_t sub) {
  index_ = index;
  sub_ = sub;
  abort_ = 0;
  data_.clear();
  toggle_ = false;
  state_ = State::UpInit;
  return frame(0x40);
}

Frame SdoClient::next_segment() {
  Frame f;
  f.id = kCobSdoRx + node_;
  f.len = 8;
  const std::size_t left = data_.size() - pos_;
  const std::size_t take = std::min<std::size_t>(7, left);
  const bool last = pos_ + take == data_.size();
  f.data[0] = static_cast<std::uint8_t>((toggle_ ? 0x10 : 0) | ((7 - take) << 1) | (last ? 1 : 0));
  std::copy(data_.begin() + static_cast<std::ptrdiff_t>(pos_), data_.begin() + static_cast<std::ptrdiff_t>(pos_ + take), f.data.begin() + 1);
  pos_ += take;
  return f;
}

Frame SdoClient::timeout() { return abort_frame(abort_code::kTimeout); }

SdoClient::Step SdoClient::on_frame(const Frame& f, Frame& next) {
  if (state_ == State::Idle || f.id != kCobSdoTx + node_ || f.rtr) return Step::Ignored;
  if (f.len != 8) {
    next = abort_frame(abort_code::kCommand);
    return Step::Aborted;
  }
  const std::uint8_t cmd = f.data[0];
  const std::uint8_t cs = cmd >> 5;
  if (cs == 4) {  // the server aborted
    abort_ = static_cast<std::uint32_t>(get_le(&f.data[4], 4));
    abort_by_server_ = true;
    state_ = State::Idle;
    return Step::Aborted;
  }
  const auto idx = static_cast<std::uint16_t>(get_le(&f.data[1], 2));
  switch (state_) {
    case State::DownInit:
      if (cs != 3 || idx != index_ || f.data[3] != sub_) { next = abort_frame(abort_code::kCommand); return Step::Aborted; }
      if (size_ >= 1 && size_ <= 4) { state_ = State::Idle; return Step::Done; }  // expedited
      state_ = State::DownSeg;
      next = next_segment();
      return Step::Send;
    case State::DownSeg: {
      if (cs != 1) { next = abort_frame(abort_code::kCommand); return Step::Aborted; }
      const bool t = (cmd & 0x10) != 0;
      if (t != toggle_) { next = abort_frame(abort_code::kToggle); return Step::Aborted; }
      toggle_ = !toggle_;
      if (pos_ == data_.size()) { state_ = State::Idle; return Step::Done; }
      next = next_segment();
      return Step::Send;
    }
    case State::UpInit: {
      if (cs != 2 || idx != index_ || f.data[3] != sub_) { next = abort_frame(abort_code::kCommand); return Step::Aborted; }
      const bool e = (cmd & 0x02) != 0, s = (cmd & 0x01) != 0;
      if (e) {
        const std::size_t n = s ? 4 - ((cmd >> 2) & 3) : 4;
        data_.assign(f.data.begin() + 4, f.data.begin() + 4 + static_cast<std::ptrdiff_t>(n));
        state_ = State::Idle;
        return Step::Done;
      }
      size_known_ = s;
      size_ = s ? static_cast<std::size_t>(get_le(&f.data[4], 4)) : 0;
      // A server may announce any size; plcrt's objects are small. Refuse what cannot be meant
      // rather than reserve it.
      if (size_ > (1u << 20)) { next = abort_frame(abort_code::kGeneral); return Step::Aborted; }
      state_ = State::UpSeg;
      next = frame(static_cast<std::uint8_t>(0x60));
      next.data.fill(0);
      next.data[0] = 0x60;
      return Step::Send;
    }
    case State::UpSeg: {
      if (cs != 0) { next = abort_frame(abort_code::kCommand); return Step::Aborted; }
      const bool t = (cmd & 0x10) != 0;
      if (t != toggle_) { next = abort_frame(abort_code::kToggle); return Step::Aborted; }
      const std::size_t n = 7 - ((cmd >> 1) & 7);
      data_.insert(data_.end(), f.data.begin() + 1, f.data.begin() + 1 + static_cast<std::ptrdiff_t>(n));
      if (data_.size() > (1u << 20)) { next = abort_frame(abort_code::kGeneral); return Step::Aborted; }
      toggle_ = !toggle_;
      if (cmd & 0x01) {
        state_ = State::Idle;
        if (size_known_ && data_.size() != size_) { abort_ = abort_code::kLength; return Step::Aborted; }
        return Step::Done;
      }
      next = Frame{};
      next.id = kCobSdoRx + node_;
      next.len = 8;
      next.data[0] = static_cast<std::uint8_t>(0x60 | (toggle_ ? 0x10 : 0));
      return Step::Send;
    }
    case State::Idle: break;
  }
  return Step::Ignored;
}

// ---- SDO server ---------------------------------------------------------------------------------

Frame SdoServer::frame(std::uint8_t cmd, std::uint16_t index, std::uint8_t sub) const {
  Frame f;
  f.id = kCobSdoTx + node_;
  f.len = 8;
  f.data[0] = cmd;
  put_le(&f.data[1], 2, index);
  f.data[3] = sub;
  return f;
}

Frame SdoServer::abort_frame(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  Frame f = frame(0x80, index, sub);
  put_le(&f.data[4], 4, code);
  state_ = State::Idle;
  return f;
}

bool SdoServer::on_frame(const Frame& req, Frame& resp) {
  if (req.id != kCobSdoRx + node_ || req.rtr) return false;
  if (req.len != 8) {
    // CiA 301 fixes the SDO frame at 8 bytes; a shorter one is a protocol error worth an abort.
    resp = abort_frame(0, 0, abort_code::kCommand);
    return true;
  }
  const std::uint8_t cmd = req.data[0];
  const std::uint8_t ccs = cmd >> 5;
  const auto idx = static_cast<std::uint16_t>(get_le(&req.data[1], 2));
  const std::uint8_t sub = req.data[3];
  switch (ccs) {
    case 4:  // abort by the client: forget the transfer, no answer
      state_ = State::Idle;
      return false;
    case 1: {  // initiate download
      const bool e = (cmd & 0x02) != 0, s = (cmd & 0x01) != 0;
      if (e) {
        const std::size_t n = s ? 4 - ((cmd >> 2) & 3) : 4;
        const std::uint32_t a = od_->write(idx, sub, std::span<const std::uint8_t>(req.data.data() + 4, n));
        if (a) { resp = abort_frame(idx, sub, a); return true; }
        state_ = State::Idle;
        resp = frame(0x60, idx, sub);
        return true;
      }
      const OdEntry* ent = od_->find(idx, sub);
      if (!ent) { resp = abort_frame(idx, sub, od_->has_index(idx) ? abort_code::kNoSub : abort_code::kNoObject); return true; }
      if (!writable(ent->access)) { resp = abort_frame(idx, sub, abort_code::kReadOnly); return true; }
      const std::size_t size = s ? static_cast<std::size_t>(get_le(&req.data[4], 4)) : 0;
      if (size > (1u << 16)) { resp = abort_frame(idx, sub, 0x05040005); return true; }  // out of memory
      state_ = State::Down;
      index_ = idx;
      sub_ = sub;
      toggle_ = false;
      buf_.clear();
      resp = frame(0x60, idx, sub);
      return true;
    }
    case 0: {  // download segment
      if (state_ != State::Down) { resp = abort_frame(idx, sub, abort_code::kCommand); return true; }
      const bool t = (cmd & 0x10) != 0;
      if (t != toggle_) { resp = abort_frame(index_, sub_, abort_code::kToggle); return true; }
      const std::size_t n = 7 - ((cmd >> 1) & 7);
      buf_.insert(buf_.end(), req.data.begin() + 1, req.data.begin() + 1 + static_cast<std::ptrdiff_t>(n));
      if (buf_.size() > (1u << 16)) { resp = abort_frame(index_, sub_, 0x05040005); return true; }
      Frame r;
      r.id = kCobSdoTx + node_;
      r.len = 8;
      r.data[0] = static_cast<std::uint8_t>(0x20 | (toggle_ ? 0x10 : 0));
      toggle_ = !toggle_;
      if (cmd & 0x01) {
        const std::uint32_t a = od_->write(index_, sub_, buf_);
        if (a) { resp = abort_frame(index_, sub_, a); return true; }
        state_ = State::Idle;
      }
      resp = r;
      return true;
    }
    case 2: {  // initiate upload
      std::vector<std::uint8_t> v;
      const std::uint32_t a = od_->read(idx, sub, v);
      if (a) { resp = abort_frame(idx, sub, a); return true; }
      if (!v.empty() && v.size() <= 4) {  // expedited: 1..4 bytes (an empty value goes segmented)
        resp = frame(static_cast<std::uint8_t>(0x40 | ((4 - v.size()) << 2) | 0x02 | 0x01), idx, sub);
        std::copy(v.begin(), v.end(), resp.data.begin() + 4);
        state_ = State::Idle;
        return true;
      }
      resp = frame(0x41, idx, sub);
      put_le(&resp.data[4], 4, v.size());
      state_ = State::Up;
      index_ = idx;
      sub_ = sub;
      toggle_ = false;
      buf_ = std::move(v);
      pos_ = 0;
      return true;
    }
    case 3: {  // upload segment
      if (state_ != State::Up) { resp = abort_frame(idx, sub, abort_code::kCommand); return true; }
      const bool t = (cmd & 0x10) != 0;
      if (t != toggle_) { resp = abort_frame(index_, sub_, abort_code::kToggle); return true; }
      const std::size_t take = std::min<std::size_t>(7, buf_.size() - pos_);
      const bool last = pos_ + take == buf_.size();
      Frame r;
      r.id = kCobSdoTx + node_;
      r.len = 8;
      r.data[0] = static_cast<std::uint8_t>((toggle_ ? 0x10 : 0) | ((7 - take) << 1) | (last ? 1 : 0));
      std::copy(buf_.begin() + static_cast<std::ptrdiff_t>(pos_), buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + take), r.data.begin() + 1);
      pos_ += take;
      toggle_ = !toggle_;
      if (last) state_ = State::Idle;
      resp = r;
      return true;
    }
    default:  // block transfers (5, 6) are not supported by plcrt's nodes
      resp = abort_frame(idx, sub, abort_code::kCommand);
      return true;
  }
}

// ---- blocking transfers (off the scan path) ----------------------------------------------------

namespace {
std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
std::string hex(std::uint32_t v, int w) {
  char b[16];
  std::snprintf(b, sizeof b, "%0*Xh", w, v);
  return b;
}
}  // namespace

std::uint32_t sdo_transfer(Bus& bus, SdoClient& c, const Frame& first, std::int64_t timeout_ns, std::string& error, int max_polls) {
  const bool upload = (first.data[0] >> 5) == 2;
  const auto idx = static_cast<std::uint16_t>(get_le(&first.data[1], 2));
  const std::uint8_t sub = first.data[3];
  auto what = [&] {
    return "node " + std::to_string(c.node()) + ": SDO " + (upload ? "upload " : "download ") + hex(idx, 4) + " sub " + std::to_string(sub);
  };
  if (const BusError e = bus.send(first); e != BusError::None) {
    error = what() + ": cannot send on " + bus.name() + " (" + bus_error_name(e) + ")";
    return abort_code::kGeneral;
  }
  const std::int64_t deadline = mono_ns() + timeout_ns;
  int polls = 0;
  std::array<Frame, 32> buf;
  for (;;) {
    const std::size_t n = bus.receive(buf);
    for (std::size_t i = 0; i < n; ++i) {
      Frame next;
      switch (c.on_frame(buf[i], next)) {
        case SdoClient::Step::Ignored: break;
        case SdoClient::Step::Done: return 0;
        case SdoClient::Step::Send:
          if (const BusError e = bus.send(next); e != BusError::None) {
            error = what() + ": cannot send on " + bus.name() + " (" + bus_error_name(e) + ")";
            return abort_code::kGeneral;
          }
          break;
        case SdoClient::Step::Aborted:
          if (!c.abort_by_server() && c.abort() != abort_code::kLength) (void)bus.send(next);
          error = what() + ": " + sdo_abort_text(c.abort()) + " (" + hex(c.abort(), 8) + (c.abort_by_server() ? ", aborted by the node)" : ")");
          return c.abort();
      }
    }
    if (n > 0) continue;
    if (mono_ns() > deadline || ++polls > max_polls * 1000) {
      (void)bus.send(c.timeout());
      error = what() + ": no answer within " + std::to_string(timeout_ns / 1000000) + " ms (SDO protocol timed out)";
      return abort_code::kTimeout;
    }
    bus.wait(std::min<std::int64_t>(timeout_ns, 1000000));
  }
}

std::uint32_t sdo_read(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out,
                       std::int64_t timeout_ns, std::string& error) {
  SdoClient c(node);
  const Frame f = c.start_upload(index, sub);
  const std::uint32_t a = sdo_transfer(bus, c, f, timeout_ns, error);
  if (a == 0) out = c.data();
  return a;
}

std::uint32_t sdo_write(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                        std::int64_t timeout_ns, std::string& error) {
  SdoClient c(node);
  const Frame f = c.start_download(index, sub, data);
  return sdo_transfer(bus, c, f, timeout_ns, error);
}

std::uint32_t sdo_write_u(Bus& bus, std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint64_t v, int bytes,
                          std::int64_t timeout_ns, std::string& error) {
  std::uint8_t b[8];
  put_le(b, bytes, v);
  return sdo_write(bus, node, index, sub, std::span<const std::uint8_t>(b, static_cast<std::size_t>(bytes)), timeout_ns, error);
}

int pdo_bytes(std::span<const PdoEntry> m) {
  int bits = 0;
  for (const auto& e : m) bits += e.bits;
  return (bits + 7) / 8;
}

}  // namespace plcrt::can
