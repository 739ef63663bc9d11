#include "plcrt/io/can/bus.hpp"

#include <time.h>

#include <algorithm>
#include <map>
#include <mutex>

namespace plcrt::can {

const char* bus_state_name(BusState s) {
  switch (s) {
    case BusState::Active: return "error-active";
    case BusState::Warning: return "error-warning";
    case BusState::Passive: return "error-passive";
    case BusState::Off: return "bus-off";
    case BusState::Down: return "down";
  }
  return "?";
}

const char* bus_error_name(BusError e) {
  switch (e) {
    case BusError::None: return "none";
    case BusError::WouldBlock: return "transmit queue full";
    case BusError::BusOff: return "bus-off";
    case BusError::Down: return "interface down";
    case BusError::TooLong: return "more than 8 data bytes";
    case BusError::Io: return "I/O error";
  }
  return "?";
}

int frame_bits(int n, bool ext) {
  // Bosch CAN 2.0 B, the data frame: SOF 1, identifier 11 (+ SRR, IDE, 18 more for 29-bit), RTR
  // 1, IDE/r0 2 (11-bit), DLC 4, data 8n, CRC 15, CRC delimiter 1, ACK 2, EOF 7, intermission 3:
  // 47 + 8n bits (67 + 8n extended). Stuffing (a bit after five equal ones) applies from SOF to
  // the CRC, 34 + 8n (54 + 8n) bits; the worst case adds one bit per four after the first:
  // floor((34 + 8n - 1) / 4). Classic result: 135 bits for an 8-byte 11-bit frame.
  const int stuffed = (ext ? 54 : 34) + 8 * n;
  return (ext ? 67 : 47) + 8 * n + (stuffed - 1) / 4;
}

void Bus::wait(std::int64_t timeout_ns) {
  if (timeout_ns <= 0) return;
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
  nanosleep(&ts, nullptr);
}

MemBus::MemBus(MemHub* hub, std::string name, std::size_t depth) : hub_(hub), name_(std::move(name)), ring_(depth) {}

std::uint32_t MemBus::bitrate() const { return hub_->bitrate(); }

void MemBus::set_state(BusState s) {
  if (s == BusState::Off && state_ != BusState::Off) ++stats_.bus_off;
  state_ = s;
}

BusError MemBus::send(const Frame& f) {
  if (f.len > 8) { ++stats_.tx_dropped; return BusError::TooLong; }
  if (state_ == BusState::Off) { ++stats_.tx_dropped; return BusError::BusOff; }
  if (state_ == BusState::Down) { ++stats_.tx_dropped; return BusError::Down; }
  ++stats_.tx;
  Frame g = f;
  g.ts_ns = hub_->now_ns_;
  if (hub_->record_) hub_->log_.push_back(g);
  for (auto& e : hub_->ends_)
    if (e.get() != this) e->deliver(g);
  return BusError::None;
}

void MemBus::deliver(const Frame& f) {
  if (state_ == BusState::Down) return;
  if (count_ == ring_.size()) { ++stats_.rx_overflow; return; }
  ring_[(head_ + count_) % ring_.size()] = f;
  ++count_;
}

std::size_t MemBus::receive(std::span<Frame> out) {
  std::size_t n = 0;
  while (n < out.size() && count_ > 0) {
    out[n++] = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
  stats_.rx += n;
  return n;
}

void MemBus::wait(std::int64_t) { hub_->run_responders(); }

MemBus& MemHub::endpoint(std::size_t depth) {
  ends_.push_back(std::unique_ptr<MemBus>(new MemBus(this, "mem:" + name_, depth > 0 ? depth : 1)));
  return *ends_.back();
}

int MemHub::add_responder(std::function<void()> f) {
  responders_.emplace_back(next_responder_, std::move(f));
  return next_responder_++;
}

void MemHub::remove_responder(int handle) {
  std::erase_if(responders_, [&](const auto& r) { return r.first == handle; });
}

void MemHub::run_responders() {
  // A responder that itself waits (an emulated node never does) must not recurse.
  if (in_responders_) return;
  in_responders_ = true;
  for (auto& r : responders_) r.second();
  in_responders_ = false;
}

std::shared_ptr<MemHub> mem_hub(const std::string& name, std::uint32_t bitrate) {
  static std::mutex mu;
  static std::map<std::string, std::weak_ptr<MemHub>> hubs;
  std::lock_guard<std::mutex> lk(mu);
  auto& w = hubs[name];
  auto h = w.lock();
  if (!h) {
    h = std::make_shared<MemHub>(name, bitrate);
    w = h;
  }
  return h;
}

}  // namespace plcrt::can
