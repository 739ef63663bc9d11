#pragma once
// CANopen device descriptions (CiA 306): EDS files, and DCF files (an EDS with the values of one
// configured device). An INI-like text: sections [1000], [1018sub1], [6401sub2] hold objects and
// their sub-indices; [DeviceInfo], [FileInfo], [MandatoryObjects], [OptionalObjects],
// [ManufacturerObjects], [DeviceComissioning] describe the file. Every problem is reported with
// file:line:col into Diagnostics, the way the diagram loader reports (a missing '=' on line 12,
// a DataType that is not a number, a sub-index listed in SubNumber but absent, ...).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"

namespace plcrt::can {

// CiA 301 table 44 (static data types), the ones device profiles use.
enum class DataType : std::uint16_t {
  Boolean = 0x0001, Integer8 = 0x0002, Integer16 = 0x0003, Integer32 = 0x0004,
  Unsigned8 = 0x0005, Unsigned16 = 0x0006, Unsigned32 = 0x0007, Real32 = 0x0008,
  VisibleString = 0x0009, OctetString = 0x000A, UnicodeString = 0x000B, Domain = 0x000F,
  Real64 = 0x0011, Integer64 = 0x0015, Unsigned64 = 0x001B,
};
// Size in bits of a fixed-size type (0 for strings and domains).
int data_type_bits(DataType t);
const char* data_type_name(DataType t);
bool data_type_known(std::uint16_t code);

enum class Access : std::uint8_t { RO, WO, RW, RWR, RWW, Const };
const char* access_name(Access a);
inline bool readable(Access a) { return a != Access::WO; }
inline bool writable(Access a) { return a == Access::WO || a == Access::RW || a == Access::RWR || a == Access::RWW; }

struct EdsObject {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  // The ObjectType of the index: 7 VAR (sub 0), or 8 ARRAY / 9 RECORD for every sub-index of an
  // array or record (its own [XXXXsubY] section is a VAR; the index's type is what a user needs).
  std::uint8_t object_type = 7;
  std::string name;              // ParameterName
  std::string object_name;       // ParameterName of the index ([XXXX]); equals name for a VAR
  DataType type = DataType::Unsigned8;
  Access access = Access::RO;
  bool pdo_mapping = false;
  // DefaultValue (or ParameterValue in a DCF) as written, "$NODEID" resolved against node_id
  // when the file or the caller gives one; empty when absent. A resolved value is written as
  // "0x" and upper-case hex digits ("$NODEID+0x180" with node 5: "0x185").
  std::string default_value;
  // The same value exactly as the file writes it (before $NODEID is resolved), and whether it
  // uses $NODEID: a master that loads one EDS for several nodes resolves it per node with
  // integer_default(index, sub, node_id).
  std::string written_value;
  bool node_relative = false;
  bool from_parameter_value = false;  // a DCF's ParameterValue, not the EDS's DefaultValue
  std::optional<std::string> low_limit, high_limit;
  SourceMark mark;               // the section header's line
};

struct DeviceInfo {
  std::string vendor_name, product_name;
  std::uint32_t vendor_number = 0, product_number = 0, revision_number = 0;
  std::vector<std::uint32_t> baud_rates_kbit;  // BaudRate_10=1 ... BaudRate_1000=1
  int nr_rx_pdo = 0, nr_tx_pdo = 0;
};

struct Eds {
  std::string file;
  DeviceInfo device;
  std::optional<int> node_id;    // [DeviceComissioning] NodeID (DCF)
  bool dcf = false;              // the file has a [DeviceComissioning] section
  // [DummyUsage]: the data types (0x0001..0x001F) whose dummy entries the device accepts in a
  // PDO mapping (DummyXXXX=1).
  std::vector<std::uint16_t> dummy_usage;
  // Variables by (index, sub): VAR objects at sub 0, and the sub-indices of ARRAY/RECORD
  // objects (their sub 0, "highest sub-index supported", is an ordinary entry). The ARRAY/RECORD
  // header section itself is not a variable and is not kept here.
  std::map<std::pair<std::uint16_t, std::uint8_t>, EdsObject> objects;

  const EdsObject* find(std::uint16_t index, std::uint8_t sub) const;
  // Integer value of an object's DefaultValue (decimal, 0x hex, leading-0 octal, $NODEID+n),
  // nullopt when absent or not an integer.
  // A value written with $NODEID that was not resolved (no node id known) is nullopt here; an
  // UNSIGNED64 above INT64_MAX too. Signed types give their signed value (INTEGER16 0xFFFF: -1).
  std::optional<std::int64_t> integer_default(std::uint16_t index, std::uint8_t sub) const;
  // The same from the value as written, with $NODEID taken as node_id (1..127).
  std::optional<std::int64_t> integer_default(std::uint16_t index, std::uint8_t sub, int node_id) const;
};

// Caps on what a description may make the parser do (bad input never wins).
struct EdsLimits {
  std::size_t max_bytes = 4u << 20;      // 4 MiB
  std::size_t max_line = 4096;           // characters
  std::size_t max_objects = 65536;       // entries of Eds::objects
};

// Parses `text` (the contents of `file`); errors and warnings go to diag with file:line:col.
// Returns false when there was an error (then `out` holds what could be read, objects with an
// error left out). node_id resolves $NODEID when the file has none; Eds::node_id stays the
// file's. What is accepted, refused and warned about is listed at the top of eds.cpp; in short:
// CiA 306 spellings and number forms, every value checked against its type, duplicates and
// CompactSubObj refused, keys and sections CiA 306 does not define warned about and ignored.
bool parse_eds(const std::string& text, const std::string& file, Eds& out, Diagnostics& diag,
               std::optional<int> node_id = std::nullopt, const EdsLimits& lim = {});
// Reads and parses a file ("cannot read FILE: reason" as an error when it cannot).
bool load_eds(const std::string& path, Eds& out, Diagnostics& diag, std::optional<int> node_id = std::nullopt,
              const EdsLimits& lim = {});

}  // namespace plcrt::can
