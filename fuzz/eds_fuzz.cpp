// The EDS/DCF reader (CiA 306) on arbitrary text. Besides "no crash, no UB, bounded time": a
// file the reader accepts gives objects whose values fit their types (every integer default an
// integer of its type's width is read back by integer_default), and reading the same text again
// gives the same objects (the reader keeps no state between files).
#include <string>

#include "plcrt/io/can/eds.hpp"

using namespace plcrt;
using namespace plcrt::can;

namespace {
void require(bool ok) {
  if (!ok) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte picks the caller's node id (0: none), as a master loading one EDS per node does.
  if (size == 0) return 0;
  const std::optional<int> node = data[0] % 128 ? std::optional<int>(data[0] % 128) : std::nullopt;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  Eds a, b;
  Diagnostics da, db;
  const bool ok = parse_eds(text, "fuzz.eds", a, da, node);
  const bool ok2 = parse_eds(text, "fuzz.eds", b, db, node);
  require(ok == ok2 && a.objects.size() == b.objects.size() && da.error_count() == db.error_count());
  if (!ok) {
    require(da.error_count() > 0);  // a refusal always says why
    return 0;
  }
  for (const auto& [key, o] : a.objects) {
    require(key.first == o.index && key.second == o.sub);
    const int bits = data_type_bits(o.type);
    if (bits > 0 && bits <= 32 && o.type != DataType::Real32 && !o.default_value.empty() && !o.node_relative)
      require(a.integer_default(o.index, o.sub).has_value());
  }
  return 0;
}
