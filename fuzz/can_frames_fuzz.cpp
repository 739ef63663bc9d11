// Frames as a master or node receives them: EMCY, NMT states and commands, PDO values of every
// CiA 301 data type, PDO mapping words. Properties checked besides "no crash, no UB":
// - decode_emcy accepts exactly the 8-byte frames, and emcy_frame(decode) gives the frame back;
// - integer values of at most 32 bits survive decode_value -> encode_value unchanged, and every
//   REAL32 that is not a NaN too (a NaN's payload need not survive a double);
// - mapping_entry and mapping_word are inverse; frame_bits grows with the data length.
#include <cmath>
#include <cstring>

#include "fuzz_input.hpp"
#include "plcrt/io/can/canopen.hpp"

using namespace plcrt;
using namespace plcrt::can;
using plcrt::fuzz::require;

namespace {

constexpr DataType kTypes[] = {DataType::Boolean,   DataType::Integer8,  DataType::Integer16, DataType::Integer32,
                               DataType::Unsigned8, DataType::Unsigned16, DataType::Unsigned32, DataType::Real32,
                               DataType::Real64,    DataType::Integer64, DataType::Unsigned64};

void values(const Frame& f) {
  for (DataType t : kTypes) {
    const int bytes = data_type_bits(t) / 8;
    if (bytes == 0 || bytes > f.len) continue;
    const std::uint64_t raw = get_le(f.data.data(), bytes);
    const double v = decode_value(t, raw);
    bool clipped = false;
    const std::uint64_t back = encode_value(t, v, &clipped);
    if (t == DataType::Boolean) continue;  // any non-zero byte is true; true encodes as 1
    if (t == DataType::Real32) {
      if (!std::isnan(v)) require(back == raw && !clipped);
      continue;
    }
    if (bytes <= 4) require(back == raw && !clipped);
    std::uint8_t buf[8] = {};
    put_le(buf, bytes, raw);
    require(get_le(buf, bytes) == raw);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  while (!in.done()) {
    const Frame f = in.frame();
    Emcy e;
    const bool is_emcy = decode_emcy(f, e);
    require(is_emcy == (f.len == 8 && !f.rtr));
    if (is_emcy) {
      (void)emcy_class(e.code);
      const Frame g = emcy_frame(static_cast<std::uint8_t>(f.id & 0x7F), e);
      require(g.len == 8 && std::memcmp(g.data.data(), f.data.data(), 8) == 0);
    }
    (void)nmt_state_name(static_cast<NmtState>(f.data[0]));
    (void)nmt_command_name(static_cast<NmtCommand>(f.data[0]));
    values(f);
    const std::uint32_t w = static_cast<std::uint32_t>(get_le(f.data.data(), 4));
    require(mapping_word(mapping_entry(w)) == w);
    require(frame_bits(f.len) >= frame_bits(0) && frame_bits(f.len) <= frame_bits(8));
  }
  return 0;
}
