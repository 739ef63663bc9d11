// Reads a fuzzer's bytes as a stream of small values; past the end every read gives 0, so a
// target never reads outside the input whatever its length.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "plcrt/io/can/bus.hpp"

namespace plcrt::fuzz {

class Input {
 public:
  Input(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  bool done() const { return i_ >= n_; }
  std::uint8_t u8() { return i_ < n_ ? d_[i_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  // One classic frame: 11-bit id, 0..8 data bytes (the bus layer guarantees len <= 8; a longer
  // DLC is refused by SocketCanBus and MemBus before any decoder sees it).
  can::Frame frame() {
    can::Frame f;
    f.id = u16() & 0x7FFu;
    const std::uint8_t flags = u8();
    f.len = static_cast<std::uint8_t>(flags % 9);
    f.rtr = (flags & 0x80) != 0;
    for (int k = 0; k < 8; ++k) f.data[static_cast<std::size_t>(k)] = u8();
    return f;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_ = 0;
};

// A property that fails is a finding: abort so that libFuzzer keeps the input.
inline void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace plcrt::fuzz
