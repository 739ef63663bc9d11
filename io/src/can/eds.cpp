// CiA 306 EDS/DCF reader. A hand-written two-pass reader: the text is first cut into sections
// and keys (every key with its line and column), then the sections are interpreted. Two passes
// because CiA 306 lets sections come in any order: [DeviceComissioning] (its NodeID resolves
// $NODEID) may follow the objects, and [6401sub3] may precede [6401].
//
// What the reader accepts, and why (CiA 306 v1.3, "Electronic data sheet specification"):
// - Section and key names are case-insensitive; "[1018SUB1]" is [1018sub1]. Sub-indices
//   in section names are hexadecimal like the index ("[1600sub8]", "[1003sub1A]").
// - Comments are lines whose first non-blank character is ';'. A ';' after a value is part
//   of the value, so "DefaultValue=5 ; five" is an error, not a silent 5.
// - Numbers (§4.6): decimal, hexadecimal with 0x, octal with a leading 0 ("010" is 8), a sign
//   only for signed types. A hexadecimal or octal value of a signed type may also be the
//   two's-complement bit pattern of its width (INTEGER16 0xFFFF is -1): tools write signed
//   limits so, and python-canopen reads them so. "$NODEID", "$NODEID+n", "$NODEID + n" and
//   "n+$NODEID" are the node-relative forms; they are resolved with the DCF's NodeID,
//   else the caller's node id, else kept as written (and checked for every node id 1..127).
// - Every value is checked against its data type's range: DefaultValue, ParameterValue,
//   LowLimit, HighLimit; the value against the limits. Strings and domains are kept as written.
// - CompactSubObj (sub-indices described by their ARRAY's one section) is refused with an error
//   that says how to write the sub-indices out: the devices plcrt talks to are described with
//   one section per sub-index, and a half-supported compact form would guess names and limits.
// - Keys CiA 306 defines but plcrt does not use (ObjFlags, Denotation, UploadFile, OrderCode,
//   CreatedBy, ...) are accepted silently; any other key is warned about once per key name
//   (vendor tools add their own, e.g. CANopenNode's StorageLocation in every section) and
//   ignored. Sections CiA 306 defines for things plcrt does not interpret (modular devices,
//   [Comments], [Tools], compact [XXXXName]/[XXXXValue]) are accepted silently; unknown sections
//   are warned about. [DeviceCommissioning] (the dictionary spelling) is an error: CiA 306 spells
//   it [DeviceComissioning], and ignoring it would lose the node id without a word.
// - Duplicate sections (also [1018sub1] against [1018sub01]) and duplicate keys are errors; the
//   first one wins and the error names its line.
// - A UTF-8 byte order mark at the start and CRLF line ends are accepted; NUL and other control
//   bytes are errors (a binary file fed by mistake); bytes >= 0x80 pass (old EDS files carry
//   Latin-1 vendor names).
// - Object lists ([MandatoryObjects], [OptionalObjects], [ManufacturerObjects]): every object a
//   list names must have a section (error), every object section should be listed (warning).
// - ARRAY/RECORD objects (ObjectType 0x8/0x9) need SubNumber = the number of [XXXXsubY] sections
//   present (sub-indices may have gaps: 0x1800 often has no sub 4), a sub 0 of type UNSIGNED8
//   (CiA 301), and an ARRAY's entries share one data type. DOMAIN objects (0x2) are read
//   as variables; DEFTYPE/DEFSTRUCT/NULL objects (0x5, 0x6, 0x0) are ignored with a warning.
#include "plcrt/io/can/eds.hpp"

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string_view>

namespace plcrt::can {

namespace {

struct TypeInfo {
  DataType type;
  const char* name;
  int bits;
  bool is_signed;
  bool integer;  // integer-valued (BOOLEAN included)
};

constexpr TypeInfo kTypes[] = {
    {DataType::Boolean, "BOOLEAN", 1, false, true},
    {DataType::Integer8, "INTEGER8", 8, true, true},
    {DataType::Integer16, "INTEGER16", 16, true, true},
    {DataType::Integer32, "INTEGER32", 32, true, true},
    {DataType::Unsigned8, "UNSIGNED8", 8, false, true},
    {DataType::Unsigned16, "UNSIGNED16", 16, false, true},
    {DataType::Unsigned32, "UNSIGNED32", 32, false, true},
    {DataType::Real32, "REAL32", 32, true, false},
    {DataType::VisibleString, "VISIBLE_STRING", 0, false, false},
    {DataType::OctetString, "OCTET_STRING", 0, false, false},
    {DataType::UnicodeString, "UNICODE_STRING", 0, false, false},
    {DataType::Domain, "DOMAIN", 0, false, false},
    {DataType::Real64, "REAL64", 64, true, false},
    {DataType::Integer64, "INTEGER64", 64, true, true},
    {DataType::Unsigned64, "UNSIGNED64", 64, false, true},
};

const TypeInfo* type_info(DataType t) {
  for (const auto& i : kTypes)
    if (i.type == t) return &i;
  return nullptr;
}

// CiA 301 table 44 names of the codes plcrt does not support, for a precise error.
const char* unsupported_type_name(std::uint16_t code) {
  switch (code) {
    case 0x000C: return "TIME_OF_DAY";
    case 0x000D: return "TIME_DIFFERENCE";
    case 0x0010: return "INTEGER24";
    case 0x0012: return "INTEGER40";
    case 0x0013: return "INTEGER48";
    case 0x0014: return "INTEGER56";
    case 0x0016: return "UNSIGNED24";
    case 0x0018: return "UNSIGNED40";
    case 0x0019: return "UNSIGNED48";
    case 0x001A: return "UNSIGNED56";
    default: return nullptr;
  }
}

}  // namespace

int data_type_bits(DataType t) {
  const TypeInfo* i = type_info(t);
  return i ? i->bits : 0;
}

const char* data_type_name(DataType t) {
  const TypeInfo* i = type_info(t);
  return i ? i->name : "unknown data type";
}

bool data_type_known(std::uint16_t code) { return type_info(static_cast<DataType>(code)) != nullptr; }

const char* access_name(Access a) {
  switch (a) {
    case Access::RO: return "ro";
    case Access::WO: return "wo";
    case Access::RW: return "rw";
    case Access::RWR: return "rwr";
    case Access::RWW: return "rww";
    case Access::Const: return "const";
  }
  return "?";
}

namespace {

using FilePtr = std::shared_ptr<const std::string>;

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return r;
}

// `l` (lower case already) against `s` in any case, without a copy.
bool iequals_lower(std::string_view l, std::string_view s) {
  if (l.size() != s.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != l[i]) return false;
  }
  return true;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_blank(s[b])) ++b;
  while (e > b && is_blank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool is_hex(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }
int hex_val(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return c - 'A' + 10;
}

std::string hex(std::uint64_t v, int width = 0) {
  char b[32];
  std::snprintf(b, sizeof b, "0x%0*llX", width, static_cast<unsigned long long>(v));
  return b;
}
std::string hex4(std::uint16_t v) { return hex(v, 4); }

// ------------------------------------------------------------------------------------------------
// Numbers (CiA 306 §4.6)

struct Literal {
  std::uint64_t mag = 0;
  bool non_decimal = false;  // hexadecimal or octal: may be a two's-complement pattern
};

// An unsigned literal: 0x hex, leading-0 octal, or decimal; `why` says what is wrong.
bool parse_literal(std::string_view s, Literal& lit, std::string& why) {
  lit = Literal{};
  if (s.empty()) {
    why = "no digits";
    return false;
  }
  int base = 10;
  std::size_t i = 0;
  if (s.size() >= 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    i = 2;
    if (i == s.size()) {
      why = "no hexadecimal digits after '0x'";
      return false;
    }
  } else if (s.size() >= 2 && s[0] == '0') {
    base = 8;
    i = 1;
  }
  lit.non_decimal = base != 10;
  std::uint64_t v = 0;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    int d = -1;
    if (base == 16 && is_hex(c))
      d = hex_val(c);
    else if (c >= '0' && c <= '9')
      d = c - '0';
    if (d < 0 || d >= base) {
      if (base == 8 && d >= 8)
        why = "'" + std::string(s) + "' is not an octal number (a leading 0 means octal, CiA 306 §4.6)";
      else
        why = "unexpected character '" + std::string(1, c) + "'";
      return false;
    }
    const std::uint64_t ub = static_cast<std::uint64_t>(base);
    if (v > (UINT64_MAX - static_cast<std::uint64_t>(d)) / ub) {
      why = "does not fit in 64 bits";
      return false;
    }
    v = v * ub + static_cast<std::uint64_t>(d);
  }
  lit.mag = v;
  return true;
}

// A plain unsigned number of a key that is not an object value (SubNumber, NodeID, BaudRate_...).
bool parse_plain(std::string_view s, std::uint64_t& v, std::string& why) {
  Literal l;
  if (!parse_literal(trim(s), l, why)) return false;
  v = l.mag;
  return true;
}

struct IntValue {
  bool is_signed = false;
  std::int64_t s = 0;
  std::uint64_t u = 0;
};

// -1, 0, 1 as a < b, a == b, a > b (both of one type's signedness).
int cmp(const IntValue& a, const IntValue& b) {
  if (a.is_signed) return a.s < b.s ? -1 : a.s > b.s ? 1 : 0;
  return a.u < b.u ? -1 : a.u > b.u ? 1 : 0;
}

std::uint64_t umax_of(int bits) { return bits >= 64 ? UINT64_MAX : (std::uint64_t{1} << bits) - 1; }
std::int64_t smax_of(int bits) {
  return bits >= 64 ? INT64_MAX : static_cast<std::int64_t>((std::uint64_t{1} << (bits - 1)) - 1);
}
std::int64_t smin_of(int bits) { return bits >= 64 ? INT64_MIN : -smax_of(bits) - 1; }

std::string range_text(const TypeInfo& t) {
  if (t.is_signed) {
    std::string r = std::to_string(smin_of(t.bits)) + ".." + std::to_string(smax_of(t.bits));
    return r + ", or " + hex(0, t.bits / 4) + ".." + hex(umax_of(t.bits)) + " as a two's-complement pattern";
  }
  return std::to_string(0) + ".." + std::to_string(umax_of(t.bits)) + " (" + hex(umax_of(t.bits)) + ")";
}

// A non-negative magnitude as a value of type t, when it fits as an ordinary number.
bool fits_positive(std::uint64_t mag, const TypeInfo& t, IntValue& v) {
  v.is_signed = t.is_signed;
  if (t.is_signed) {
    if (mag > static_cast<std::uint64_t>(smax_of(t.bits))) return false;
    v.s = static_cast<std::int64_t>(mag);
    return true;
  }
  if (mag > umax_of(t.bits)) return false;
  v.u = mag;
  return true;
}

constexpr std::string_view kNodeId = "$nodeid";

struct ParsedInt {
  bool node_relative = false;
  bool resolved = true;  // false: $NODEID without a node id
  IntValue value;        // valid when resolved
  std::uint64_t offset = 0;
};

// An integer value of type t; `why` is the whole explanation when false.
bool parse_int_value(std::string_view text, const TypeInfo& t, std::optional<int> node_id, ParsedInt& out,
                     std::string& why) {
  out = ParsedInt{};
  out.value.is_signed = t.is_signed;
  const std::string low = lower(text);
  const std::size_t at = low.find(kNodeId);
  if (at != std::string::npos) {
    // "$NODEID", "$NODEID+n", "n+$NODEID", blanks allowed around '+'.
    std::string_view before = trim(text.substr(0, at));
    std::string_view after = trim(text.substr(at + kNodeId.size()));
    std::string_view num;
    bool ok = true;
    if (before.empty() && after.empty()) {
      num = "0";
    } else if (before.empty() && after.size() > 1 && after.front() == '+') {
      num = trim(after.substr(1));
    } else if (after.empty() && before.size() > 1 && before.back() == '+') {
      num = trim(before.substr(0, before.size() - 1));
    } else {
      ok = false;
    }
    Literal lit;
    std::string lwhy;
    if (!ok || num.empty() || !parse_literal(num, lit, lwhy)) {
      why = "found '" + std::string(text) + "'; expected $NODEID, $NODEID+<number> or <number>+$NODEID" +
            (lwhy.empty() ? std::string() : " (" + lwhy + ")");
      return false;
    }
    out.node_relative = true;
    out.offset = lit.mag;
    auto check = [&](std::uint64_t id, IntValue& v) {
      if (lit.mag > UINT64_MAX - id || !fits_positive(lit.mag + id, t, v)) {
        why = "'" + std::string(text) + "' is " + hex(lit.mag + id) + " for node id " + std::to_string(id) +
              ", out of range for " + t.name + "; expected " + range_text(t);
        return false;
      }
      return true;
    };
    if (node_id) return check(static_cast<std::uint64_t>(*node_id), out.value);
    // No node id yet: the value must fit for every node id a CANopen network can give (1..127).
    IntValue scratch;
    out.resolved = false;
    return check(127, scratch);
  }
  std::string_view s = text;
  bool neg = false, sign = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    neg = s.front() == '-';
    sign = true;
    s = s.substr(1);
    if (!t.is_signed) {
      why = "found '" + std::string(text) + "', but " + t.name + " takes no sign; expected " + range_text(t);
      return false;
    }
  }
  Literal lit;
  std::string lwhy;
  if (!parse_literal(s, lit, lwhy)) {
    why = "found '" + std::string(text) + "'; expected a number (decimal, 0x hexadecimal or 0 octal) of " + t.name +
          " (" + lwhy + ")";
    if (text.find(';') != std::string_view::npos) why += "; CiA 306 comments are lines of their own starting with ';'";
    return false;
  }
  IntValue& v = out.value;
  bool fits = false;
  if (!t.is_signed) {
    fits = fits_positive(lit.mag, t, v);
  } else if (neg) {
    const std::uint64_t lim = static_cast<std::uint64_t>(smax_of(t.bits)) + 1;
    if (lit.mag <= lim) {
      fits = true;
      v.s = lit.mag == lim ? smin_of(t.bits) : -static_cast<std::int64_t>(lit.mag);
    }
  } else if (fits_positive(lit.mag, t, v)) {
    fits = true;
  } else if (lit.non_decimal && !sign && lit.mag <= umax_of(t.bits)) {
    // A two's-complement bit pattern of the type's width.
    fits = true;
    v.s = t.bits >= 64 ? static_cast<std::int64_t>(lit.mag)
                       : static_cast<std::int64_t>(lit.mag) - static_cast<std::int64_t>(std::uint64_t{1} << t.bits);
  }
  if (!fits) {
    why = "'" + std::string(text) + "' is out of range for " + t.name + "; expected " + range_text(t);
    return false;
  }
  return true;
}

bool parse_real(std::string_view text, const TypeInfo& t, double& v, std::string& why) {
  const char* b = text.data();
  const char* e = b + text.size();
  auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (text.empty() || r.ec == std::errc::invalid_argument || r.ptr != e) {
    why = "found '" + std::string(text) + "'; expected a decimal number like 1.5 or -2e-3 for " + t.name;
    return false;
  }
  const double big = t.bits == 32 ? static_cast<double>(FLT_MAX) : DBL_MAX;
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(v) || std::fabs(v) > big) {
    why = "'" + std::string(text) + "' is not a finite " + t.name + " value (expected at most " +
          (t.bits == 32 ? std::string("3.4e38") : std::string("1.8e308")) + " in magnitude)";
    return false;
  }
  return true;
}

// ------------------------------------------------------------------------------------------------
// Pass 1: sections and keys

struct Entry {
  std::string key;   // as written
  std::string lkey;  // lower case
  std::string value;
  int line = 0, key_col = 0, value_col = 0;
};

enum class Kind {
  FileInfo,
  DeviceInfo,
  DummyUsage,
  MandatoryObjects,
  OptionalObjects,
  ManufacturerObjects,
  DeviceComissioning,
  Object,
  SubObject,
  Defined,  // CiA 306 defines it; plcrt does not interpret it
  Unknown,  // warned about
  Bad,      // the header was an error; keys swallowed
};

struct Section {
  std::string name;  // between the brackets, as written
  Kind kind = Kind::Unknown;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  int line = 0, col = 0;
  std::vector<Entry> entries;
  std::map<std::string, std::size_t> keys;  // lkey -> entries index

  const Entry* get(const char* lkey) const {
    auto it = keys.find(lkey);
    return it == keys.end() ? nullptr : &entries[it->second];
  }
};

const char* const kNamedSections[] = {
    "FileInfo",         "DeviceInfo",          "DummyUsage",         "Comments", "MandatoryObjects",
    "OptionalObjects",  "ManufacturerObjects", "DeviceComissioning", "Tools",    "DynamicChannels",
    "SupportedModules", "ConnectedModules"};

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}
bool all_hex(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!is_hex(c)) return false;
  return true;
}

// Modular-device sections (CiA 306): M<n>ModuleInfo, M<n>FixedObjects, M<n>SubExtends,
// M<n>SubExt<XXXX>, M<n>Comments; and Tool<n>.
bool defined_other(const std::string& l) {
  if (l.size() > 4 && l.compare(0, 4, "tool") == 0 && all_digits(std::string_view(l).substr(4))) return true;
  if (l.size() < 3 || l[0] != 'm') return false;
  std::size_t i = 1;
  while (i < l.size() && l[i] >= '0' && l[i] <= '9') ++i;
  if (i == 1) return false;
  const std::string_view rest = std::string_view(l).substr(i);
  if (rest == "moduleinfo" || rest == "fixedobjects" || rest == "subextends" || rest == "comments") return true;
  return rest.size() == 10 && rest.substr(0, 6) == "subext" && all_hex(rest.substr(6));
}

// Keys of an object or sub-index section (CiA 306; ParameterValue and Denotation are a DCF's).
const std::vector<std::string> kObjectKeys = {"ParameterName", "ObjectType", "DataType",      "AccessType",
                                              "DefaultValue",  "PDOMapping", "LowLimit",      "HighLimit",
                                              "ObjFlags",      "SubNumber",  "CompactSubObj", "ParameterValue",
                                              "Denotation",    "UploadFile", "DownloadFile"};

struct Reader {
  Reader(FilePtr f, Diagnostics& diag, const EdsLimits& l, Eds& o, std::optional<int> caller)
      : file(std::move(f)), d(diag), lim(l), out(o), caller_node_id(caller) {}

  FilePtr file;
  Diagnostics& d;
  const EdsLimits& lim;
  Eds& out;
  std::optional<int> caller_node_id;
  std::optional<int> node_id;  // what resolves $NODEID
  std::vector<Section> sections;
  std::set<std::string> warned_keys;
  bool warned_parameter_value = false;
  std::size_t variables = 0;
  bool objects_capped = false;

  SourceMark at(int line, int col) const { return SourceMark{file, line, col}; }
  SourceMark at(const Entry& e) const { return at(e.line, e.value_col); }
  SourceMark at_key(const Entry& e) const { return at(e.line, e.key_col); }
  SourceMark at(const Section& s) const { return at(s.line, s.col); }

  // ---------------------------------------------------------------------------------------------
  // Pass 1

  void classify(Section& s, const std::string& header_text) {
    const std::string& n = s.name;
    const std::string l = lower(n);
    auto bad_index = [&] {
      d.error(at(s), "expected a hexadecimal object index like [6401] or [6401sub2], found " + header_text);
      s.kind = Kind::Bad;
    };
    if (n.size() >= 4 && all_hex(std::string_view(n).substr(0, 4))) {
      unsigned idx = 0;
      for (int k = 0; k < 4; ++k) idx = idx * 16 + static_cast<unsigned>(hex_val(n[static_cast<std::size_t>(k)]));
      const std::string rest = l.substr(4);
      if (rest.empty() || rest.compare(0, 3, "sub") == 0) {
        if (idx == 0) {
          d.error(at(s), "object index 0x0000 in " + header_text + " is not valid; expected 0x0001..0xFFFF");
          s.kind = Kind::Bad;
          return;
        }
        s.index = static_cast<std::uint16_t>(idx);
        if (rest.empty()) {
          s.kind = Kind::Object;
          return;
        }
        const std::string digits = rest.substr(3);
        if (!all_hex(digits)) {
          d.error(at(s), "expected a hexadecimal sub-index like [" + n.substr(0, 4) + "sub2], found " + header_text);
          s.kind = Kind::Bad;
          return;
        }
        unsigned sub = 0;
        bool big = false;
        for (char c : digits) {
          sub = sub * 16 + static_cast<unsigned>(hex_val(c));
          if (sub > 0xFF) big = true;
        }
        if (big) {
          d.error(at(s), "sub-index 0x" + digits + " in " + header_text + " is out of range; expected 0x00..0xFF");
          s.kind = Kind::Bad;
          return;
        }
        s.sub = static_cast<std::uint8_t>(sub);
        s.kind = Kind::SubObject;
        return;
      }
      if (rest == "name" || rest == "value" || rest == "denotation") {
        s.kind = Kind::Defined;  // compact storage (CiA 306); CompactSubObj is refused
        return;
      }
      bad_index();
      return;
    }
    if (!n.empty() && n[0] >= '0' && n[0] <= '9') {
      bad_index();
      return;
    }
    static const std::pair<const char*, Kind> kinds[] = {
        {"fileinfo", Kind::FileInfo},
        {"deviceinfo", Kind::DeviceInfo},
        {"dummyusage", Kind::DummyUsage},
        {"mandatoryobjects", Kind::MandatoryObjects},
        {"optionalobjects", Kind::OptionalObjects},
        {"manufacturerobjects", Kind::ManufacturerObjects},
        {"devicecomissioning", Kind::DeviceComissioning},
        {"comments", Kind::Defined},
        {"tools", Kind::Defined},
        {"dynamicchannels", Kind::Defined},
        {"supportedmodules", Kind::Defined},
        {"connectedmodules", Kind::Defined},
    };
    for (const auto& [name, kind] : kinds) {
      if (l == name) {
        s.kind = kind;
        return;
      }
    }
    if (defined_other(l)) {
      s.kind = Kind::Defined;
      return;
    }
    if (l == "devicecommissioning") {
      d.error(at(s), "unknown section " + header_text +
                         "; CiA 306 spells it [DeviceComissioning] (one 'm'), and its NodeID would be lost");
      s.kind = Kind::Bad;
      return;
    }
    std::vector<std::string> names(std::begin(kNamedSections), std::end(kNamedSections));
    std::string msg = "unknown section " + header_text + "; CiA 306 does not define it, its keys are ignored";
    const std::string near = closest_match(n, names);
    if (!near.empty()) msg += " (did you mean [" + near + "]?)";
    d.warning(at(s), msg);
    s.kind = Kind::Unknown;
  }

  // Identity of a section for the duplicate check: [1018sub1] and [1018SUB01] are one section.
  static std::string canonical(const Section& s) {
    if (s.kind == Kind::Object) return "o" + hex4(s.index);
    if (s.kind == Kind::SubObject) return "s" + hex4(s.index) + hex(s.sub, 2);
    return "n" + lower(s.name);
  }

  void lex(const std::string& text) {
    std::size_t pos = 0;
    if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
        static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
      pos = 3;  // UTF-8 byte order mark (Windows editors write one)
    int line = 0;
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::size_t cur = kNone;  // index into sections
    bool swallow = false;     // keys of a bad header: its error already said it
    std::map<std::string, std::size_t> seen;
    while (pos < text.size()) {
      ++line;
      const std::size_t nl = text.find('\n', pos);
      const std::size_t end = nl == std::string::npos ? text.size() : nl;
      std::string_view raw(text.data() + pos, end - pos);
      pos = nl == std::string::npos ? text.size() : nl + 1;
      if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);  // CRLF
      if (raw.size() > lim.max_line) {
        d.error(at(line, 1), "line is " + std::to_string(raw.size()) +
                                 " characters long; expected at most max_line = " + std::to_string(lim.max_line) +
                                 " (EdsLimits)");
        continue;
      }
      bool binary = false;
      for (std::size_t i = 0; i < raw.size(); ++i) {
        const auto c = static_cast<unsigned char>(raw[i]);
        if (c == 0) {
          d.error(at(line, static_cast<int>(i) + 1), "NUL byte; expected text (is this a binary file?)");
          binary = true;
          break;
        }
        if ((c < 0x20 && c != '\t') || c == 0x7F) {
          d.error(at(line, static_cast<int>(i) + 1), "control character " + hex(c, 2) + "; expected text");
          binary = true;
          break;
        }
      }
      if (binary) continue;
      std::size_t b = 0;
      while (b < raw.size() && is_blank(raw[b])) ++b;
      if (b == raw.size() || raw[b] == ';') continue;  // blank line or comment (CiA 306)
      const int col = static_cast<int>(b) + 1;
      if (raw[b] == '[') {
        std::string_view body = trim(raw.substr(b));
        cur = kNone;
        swallow = true;
        if (body.size() < 2 || body.back() != ']' || body.find(']') != body.size() - 1) {
          d.error(at(line, col),
                  "found '" + std::string(body) + "'; expected a section header like [DeviceInfo] or [1000]");
          continue;
        }
        Section s;
        s.name = std::string(trim(body.substr(1, body.size() - 2)));
        s.line = line;
        s.col = col;
        if (s.name.empty()) {
          d.error(at(line, col), "empty section name []; expected a name like [DeviceInfo] or an index like [1000]");
          continue;
        }
        classify(s, "[" + s.name + "]");
        if (s.kind == Kind::Bad) continue;
        const std::string key = canonical(s);
        auto it = seen.find(key);
        if (it != seen.end()) {
          d.error(at(line, col),
                  "duplicate section [" + s.name + "]; first at line " + std::to_string(sections[it->second].line));
          continue;
        }
        seen.emplace(key, sections.size());
        cur = sections.size();
        swallow = false;
        sections.push_back(std::move(s));
        continue;
      }
      const std::size_t eq = raw.find('=', b);
      if (eq == std::string_view::npos) {
        d.error(at(line, col), "found '" + std::string(trim(raw)) + "'; expected key=value (no '=' on this line)");
        continue;
      }
      Entry e;
      e.key = std::string(trim(raw.substr(b, eq - b)));
      e.lkey = lower(e.key);
      std::size_t vb = eq + 1;
      while (vb < raw.size() && is_blank(raw[vb])) ++vb;
      e.value = std::string(trim(raw.substr(eq + 1)));
      e.line = line;
      e.key_col = col;
      e.value_col = static_cast<int>(vb) + 1;
      if (e.key.empty()) {
        d.error(at(line, col), "found '" + std::string(trim(raw)) + "'; expected a key before '='");
        continue;
      }
      if (cur == kNone) {
        if (!swallow)
          d.error(at(line, col), "key '" + e.key + "' before the first section; expected a [section] header first");
        continue;
      }
      Section& s = sections[cur];
      auto k = s.keys.find(e.lkey);
      if (k != s.keys.end()) {
        d.error(at(line, col), "duplicate key '" + e.key + "' in [" + s.name + "]; first at line " +
                                   std::to_string(s.entries[k->second].line));
        continue;
      }
      s.keys.emplace(e.lkey, s.entries.size());
      s.entries.push_back(std::move(e));
    }
  }

  // ---------------------------------------------------------------------------------------------
  // Pass 2: checks shared by the sections

  // Warns once per unknown key name (CANopenNode writes StorageLocation into every section).
  // `allowed` in CiA 306's spelling, for the suggestion ("DefualtValue": did you mean 'DefaultValue'?).
  void check_keys(const Section& s, const std::vector<std::string>& allowed) {
    for (const auto& e : s.entries) {
      bool ok = false;
      for (const auto& a : allowed)
        if (iequals_lower(e.lkey, a)) {
          ok = true;
          break;
        }
      if (ok || !warned_keys.insert(e.lkey).second) continue;
      std::string msg =
          "unknown key '" + e.key + "' in [" + s.name + "]; CiA 306 does not define it for this section, it is ignored";
      const std::string near = closest_match(e.key, allowed);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      d.warning(at_key(e), msg + " (reported once)");
    }
  }

  // An unsigned number of a descriptive key, in lo..hi.
  std::optional<std::uint64_t> number(const Section& s, const Entry& e, std::uint64_t lo, std::uint64_t hi,
                                      const char* what) {
    std::uint64_t v = 0;
    std::string why;
    if (!parse_plain(e.value, v, why)) {
      d.error(at(e), e.key + " in [" + s.name + "]: found '" + e.value + "'; expected " + what + " (" + why + ")");
      return std::nullopt;
    }
    if (v < lo || v > hi) {
      d.error(at(e), e.key + " in [" + s.name + "]: found '" + e.value + "'; expected " + what + " (" +
                         std::to_string(lo) + ".." + std::to_string(hi) + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<bool> flag(const Section& s, const Entry& e) {
    auto v = number(s, e, 0, 1, "0 or 1");
    if (!v) return std::nullopt;
    return *v == 1;
  }

  // ---------------------------------------------------------------------------------------------
  // Descriptive sections

  void file_info(const Section& s) {
    check_keys(s, {"FileName", "FileVersion", "FileRevision", "LastEDS", "EDSVersion", "Description", "CreationTime",
                   "CreationDate", "CreatedBy", "ModificationTime", "ModificationDate", "ModifiedBy"});
  }

  void device_info(const Section& s) {
    check_keys(s, {"VendorName",        "VendorNumber",         "ProductName",
                   "ProductNumber",     "RevisionNumber",       "OrderCode",
                   "BaudRate_10",       "BaudRate_20",          "BaudRate_50",
                   "BaudRate_125",      "BaudRate_250",         "BaudRate_500",
                   "BaudRate_800",      "BaudRate_1000",        "SimpleBootUpMaster",
                   "SimpleBootUpSlave", "Granularity",          "DynamicChannelsSupported",
                   "CompactPDO",        "GroupMessaging",       "NrOfRXPDO",
                   "NrOfTXPDO",         "LSS_Supported",        "NG_Slave",
                   "NG_Master",         "NrOfNG_MonitoredNodes"});
    DeviceInfo& di = out.device;
    if (const Entry* e = s.get("vendorname")) di.vendor_name = e->value;
    if (const Entry* e = s.get("productname")) di.product_name = e->value;
    auto u32 = [&](const char* k, std::uint32_t& dst) {
      if (const Entry* e = s.get(k))
        if (auto v = number(s, *e, 0, UINT32_MAX, "an UNSIGNED32 number")) dst = static_cast<std::uint32_t>(*v);
    };
    u32("vendornumber", di.vendor_number);
    u32("productnumber", di.product_number);
    u32("revisionnumber", di.revision_number);
    static const std::pair<const char*, std::uint32_t> rates[] = {
        {"baudrate_10", 10},   {"baudrate_20", 20},   {"baudrate_50", 50},   {"baudrate_125", 125},
        {"baudrate_250", 250}, {"baudrate_500", 500}, {"baudrate_800", 800}, {"baudrate_1000", 1000}};
    for (const auto& [k, kbit] : rates)
      if (const Entry* e = s.get(k))
        if (auto f = flag(s, *e); f && *f) di.baud_rates_kbit.push_back(kbit);
    for (const char* k :
         {"simplebootupmaster", "simplebootupslave", "groupmessaging", "lss_supported", "ng_slave", "ng_master"})
      if (const Entry* e = s.get(k)) flag(s, *e);
    // Granularity: 0 (no mapping) .. 64 bits.
    if (const Entry* e = s.get("granularity")) number(s, *e, 0, 64, "a mapping granularity in bits");
    for (const char* k : {"dynamicchannelssupported", "compactpdo", "nrofng_monitorednodes"})
      if (const Entry* e = s.get(k)) number(s, *e, 0, 255, "an UNSIGNED8 number");
    // CiA 301: at most 512 RPDOs (0x1400..0x15FF) and 512 TPDOs (0x1800..0x19FF).
    if (const Entry* e = s.get("nrofrxpdo"))
      if (auto v = number(s, *e, 0, 512, "a number of RPDOs")) di.nr_rx_pdo = static_cast<int>(*v);
    if (const Entry* e = s.get("nroftxpdo"))
      if (auto v = number(s, *e, 0, 512, "a number of TPDOs")) di.nr_tx_pdo = static_cast<int>(*v);
  }

  void dummy_usage(const Section& s) {
    for (const auto& e : s.entries) {
      const std::string_view k = e.lkey;
      if (k.size() != 9 || k.substr(0, 5) != "dummy" || !all_hex(k.substr(5))) {
        d.error(at_key(e), "found key '" + e.key + "' in [" + s.name + "]; expected a key like Dummy0005=1");
        continue;
      }
      unsigned code = 0;
      for (char c : k.substr(5)) code = code * 16 + static_cast<unsigned>(hex_val(c));
      if (code < 1 || code > 0x1F) {
        d.error(at_key(e), "key '" + e.key + "' in [" + s.name +
                               "] names no static data type; expected Dummy0001 .. Dummy001F (CiA 301 table 44)");
        continue;
      }
      if (auto f = flag(s, e); f && *f) out.dummy_usage.push_back(static_cast<std::uint16_t>(code));
    }
  }

  void commissioning(const Section& s) {
    check_keys(s, {"NodeID", "NodeName", "Baudrate", "NetNumber", "NetworkName", "CANopenManager", "LSS_SerialNumber"});
    if (const Entry* e = s.get("nodeid")) {
      // 1..127 (CiA 301); 0xFF is "not configured" (CiA 305 LSS), as lely's dcfgen writes it.
      std::uint64_t v = 0;
      std::string why;
      if (!parse_plain(e->value, v, why) || !((v >= 1 && v <= 127) || v == 0xFF))
        d.error(at(*e), "NodeID in [" + s.name + "]: found '" + e->value +
                            "'; expected a node id 1..127 (or 0xFF: not configured)");
      else if (v != 0xFF)
        out.node_id = static_cast<int>(v);
    }
    if (const Entry* e = s.get("baudrate")) {
      std::uint64_t v = 0;
      std::string why;
      static const std::uint64_t ok[] = {10, 20, 50, 125, 250, 500, 800, 1000};
      if (!parse_plain(e->value, v, why) || std::find(std::begin(ok), std::end(ok), v) == std::end(ok))
        d.error(at(*e), "Baudrate in [" + s.name + "]: found '" + e->value +
                            "'; expected a CiA 301 bit rate in kbit/s: 10, 20, 50, 125, 250, 500, 800 or 1000");
    }
    if (const Entry* e = s.get("netnumber")) number(s, *e, 0, UINT32_MAX, "an UNSIGNED32 number");
    if (const Entry* e = s.get("canopenmanager")) flag(s, *e);
    if (const Entry* e = s.get("lss_serialnumber")) number(s, *e, 0, UINT32_MAX, "an UNSIGNED32 number");
  }

  struct Listed {
    const Section* list;
    const Entry* entry;
  };
  std::map<std::uint16_t, Listed> listed;

  void object_list(const Section& s) {
    const Entry* count = s.get("supportedobjects");
    std::optional<std::uint64_t> n;
    if (!count)
      d.error(at(s), "[" + s.name + "] has no SupportedObjects; expected SupportedObjects=N and entries 1=0x1000 .. N");
    else
      n = number(s, *count, 0, 0xFFFF, "the number of objects listed");
    std::set<std::uint64_t> keys;
    for (const auto& e : s.entries) {
      if (&e == count) continue;
      if (!all_digits(e.lkey) || e.lkey.size() > 5) {
        d.error(at_key(e), "found key '" + e.key + "' in [" + s.name +
                               "]; expected SupportedObjects=N or a numbered entry like 1=0x1000");
        continue;
      }
      const std::uint64_t k = std::stoull(e.lkey);
      if (k == 0 || (n && k > *n)) {
        d.error(at_key(e), "entry " + e.key + " in [" + s.name + "] is outside 1..SupportedObjects" +
                               (n ? " = " + std::to_string(*n) : std::string()));
        continue;
      }
      if (!keys.insert(k).second) {
        d.error(at_key(e), "entry " + std::to_string(k) + " appears twice in [" + s.name + "] (as '" + e.key + "')");
        continue;
      }
      auto idx = number(s, e, 1, 0xFFFF, "an object index like 0x1000");
      if (!idx) continue;
      const auto index = static_cast<std::uint16_t>(*idx);
      auto [it, fresh] = listed.emplace(index, Listed{&s, &e});
      if (!fresh) {
        d.error(at(e), "object " + hex4(index) + " is listed twice: here and in [" + it->second.list->name +
                           "] at line " + std::to_string(it->second.entry->line));
        continue;
      }
      // CiA 306: manufacturer objects are 0x2000..0x5FFF; the other two lists hold the rest.
      const bool manufacturer = index >= 0x2000 && index <= 0x5FFF;
      if (s.kind == Kind::ManufacturerObjects && !manufacturer)
        d.warning(at(e),
                  "object " + hex4(index) + " is not in the manufacturer range 0x2000..0x5FFF of [" + s.name + "]");
      else if (s.kind != Kind::ManufacturerObjects && manufacturer)
        d.warning(at(e), "object " + hex4(index) +
                             " is in the manufacturer range 0x2000..0x5FFF; CiA 306 lists it in [ManufacturerObjects]");
    }
    if (n)
      for (std::uint64_t k = 1; k <= *n && k <= 0xFFFF; ++k)
        if (!keys.count(k)) {
          d.error(at(*count), "SupportedObjects=" + count->value + " in [" + s.name + "] but entry " +
                                  std::to_string(k) + " is missing; expected entries 1.." + std::to_string(*n));
          break;
        }
  }

  // ---------------------------------------------------------------------------------------------
  // Objects

  struct Value {
    bool present = false;
    bool integer = false;
    bool real = false;
    ParsedInt pi;
    double r = 0;
  };

  // Checks one value key against the variable's type; reports at the value's column.
  Value value_of(const Section& s, const Entry* e, const TypeInfo& t) {
    Value v;
    if (!e || e->value.empty()) return v;
    std::string why;
    if (t.integer) {
      if (!parse_int_value(e->value, t, node_id, v.pi, why)) {
        d.error(at(*e), e->key + " in [" + s.name + "]: " + why);
        return v;
      }
      v.integer = true;
    } else if (t.type == DataType::Real32 || t.type == DataType::Real64) {
      if (lower(e->value).find(kNodeId) != std::string::npos) {
        d.error(at(*e), e->key + " in [" + s.name + "]: $NODEID is only meaningful for integer types, not " + t.name);
        return v;
      }
      if (!parse_real(e->value, t, v.r, why)) {
        d.error(at(*e), e->key + " in [" + s.name + "]: " + why);
        return v;
      }
      v.real = true;
    }
    v.present = true;
    return v;
  }

  // -1/0/1, or nullopt when either side is not a resolved number.
  static std::optional<int> compare(const Value& a, const Value& b) {
    if (a.integer && b.integer && a.pi.resolved && b.pi.resolved) return cmp(a.pi.value, b.pi.value);
    if (a.real && b.real) return a.r < b.r ? -1 : a.r > b.r ? 1 : 0;
    return std::nullopt;
  }

  std::optional<std::uint64_t> object_type_code(const Section& s) {
    const Entry* e = s.get("objecttype");
    if (!e) return 7;  // CiA 306 §4.6.3.2: no ObjectType means VAR
    return number(s, *e, 0, 0xFF, "an object code: 0x7 (VAR), 0x8 (ARRAY) or 0x9 (RECORD)");
  }

  // Reads the variable of one section (a VAR's [XXXX] or an [XXXXsubY]) into out.objects.
  std::optional<DataType> variable(const Section& s, std::uint16_t index, std::uint8_t sub, std::uint8_t object_type,
                                   const std::string& object_name, bool is_sub) {
    check_keys(s, kObjectKeys);
    const std::size_t errors = d.error_count();
    EdsObject o;
    o.index = index;
    o.sub = sub;
    o.object_type = object_type;
    o.mark = at(s);
    if (is_sub) {
      if (const Entry* e = s.get("objecttype"))
        if (auto v = number(s, *e, 0, 0xFF, "0x7 (VAR) for a sub-index"); v && *v != 7)
          d.error(at(*e),
                  "ObjectType in [" + s.name + "]: found '" + e->value + "'; a sub-index is a VAR, expected 0x7");
      for (const char* k : {"subnumber", "compactsubobj"})
        if (const Entry* e = s.get(k))
          d.error(at_key(*e), e->key + " in [" + s.name + "]: a sub-index cannot have sub-indices of its own");
    }
    const Entry* name = s.get("parametername");
    if (!name || name->value.empty())
      d.error(name ? at(*name) : at(s), "[" + s.name + "] has no ParameterName; expected ParameterName=<text>");
    else
      o.name = name->value;
    o.object_name = is_sub ? object_name : o.name;

    const TypeInfo* t = nullptr;
    const Entry* dt = s.get("datatype");
    if (!dt) {
      d.error(at(s), "[" + s.name + "] has no DataType; expected DataType=<code> like 0x0007 (UNSIGNED32)");
    } else if (auto code = number(s, *dt, 0, 0xFFFF, "a CiA 301 data type code like 0x0007 (UNSIGNED32)")) {
      t = type_info(static_cast<DataType>(*code));
      if (!t) {
        const char* known = unsupported_type_name(static_cast<std::uint16_t>(*code));
        d.error(at(*dt),
                std::string("DataType in [") + s.name + "]: " + hex(*code, 4) +
                    (known ? std::string(" (") + known + ") is not supported"
                           : std::string(" is not a static CiA 301 data type")) +
                    "; expected BOOLEAN 0x0001, INTEGER8/16/32/64 0x0002/0x0003/0x0004/0x0015, UNSIGNED8/16/32/64 "
                    "0x0005/0x0006/0x0007/0x001B, REAL32/64 0x0008/0x0011, VISIBLE_STRING 0x0009, "
                    "OCTET_STRING 0x000A, UNICODE_STRING 0x000B or DOMAIN 0x000F");
      }
    }
    const Entry* acc = s.get("accesstype");
    if (!acc) {
      d.error(at(s), "[" + s.name + "] has no AccessType; expected AccessType=ro, wo, rw, rwr, rww or const");
    } else {
      static const std::pair<const char*, Access> kAccess[] = {{"ro", Access::RO},   {"wo", Access::WO},
                                                               {"rw", Access::RW},   {"rwr", Access::RWR},
                                                               {"rww", Access::RWW}, {"const", Access::Const}};
      const std::string a = lower(acc->value);
      bool found = false;
      for (const auto& [n, v] : kAccess)
        if (a == n) {
          o.access = v;
          found = true;
        }
      if (!found)
        d.error(at(*acc), "AccessType in [" + s.name + "]: found '" + acc->value +
                              "'; expected ro, wo, rw, rwr, rww or const (CiA 306 §4.6.3.2)");
    }
    if (const Entry* e = s.get("pdomapping"))
      if (auto f = flag(s, *e)) o.pdo_mapping = *f;
    if (const Entry* e = s.get("compactsubobj"); e && !is_sub) {
      std::uint64_t v = 0;
      std::string why;
      if (parse_plain(e->value, v, why) && v == 0) {
        // CompactSubObj=0 says "not compact".
      } else {
        d.error(at_key(*e), "CompactSubObj in [" + s.name + "] describes sub-indices; a VAR has none");
      }
    }
    if (const Entry* e = s.get("subnumber"); e && !is_sub)
      d.error(at_key(*e), "SubNumber in [" + s.name +
                              "]: a VAR (ObjectType 0x7) has no sub-indices; expected "
                              "ObjectType=0x8 (ARRAY) or 0x9 (RECORD) with SubNumber");
    if (!t) return std::nullopt;
    o.type = t->type;

    const Entry* def = s.get("defaultvalue");
    const Entry* par = s.get("parametervalue");
    const Value vdef = value_of(s, def, *t);
    const Value vpar = value_of(s, par, *t);
    const Value vlo = value_of(s, s.get("lowlimit"), *t);
    const Value vhi = value_of(s, s.get("highlimit"), *t);
    const Entry* lo = s.get("lowlimit");
    const Entry* hi = s.get("highlimit");
    if (!t->integer && t->type != DataType::Real32 && t->type != DataType::Real64) {
      for (const Entry* e : {lo, hi})
        if (e && !e->value.empty())
          d.warning(at_key(*e), e->key + " in [" + s.name + "] is ignored: " + t->name + " has no numeric range");
    } else {
      if (lo && !lo->value.empty()) o.low_limit = lo->value;
      if (hi && !hi->value.empty()) o.high_limit = hi->value;
      if (auto c = compare(vlo, vhi); c && *c > 0)
        d.error(at(*lo), "LowLimit '" + lo->value + "' in [" + s.name + "] is above HighLimit '" + hi->value +
                             "' (line " + std::to_string(hi->line) + ")");
      for (const auto& [e, v] : {std::pair{def, &vdef}, std::pair{par, &vpar}}) {
        if (!v->present) continue;
        if (auto c = compare(*v, vlo); c && *c < 0)
          d.error(at(*e), e->key + " '" + e->value + "' in [" + s.name + "] is below LowLimit '" + lo->value +
                              "' (line " + std::to_string(lo->line) + ")");
        if (auto c = compare(*v, vhi); c && *c > 0)
          d.error(at(*e), e->key + " '" + e->value + "' in [" + s.name + "] is above HighLimit '" + hi->value +
                              "' (line " + std::to_string(hi->line) + ")");
      }
    }
    if (par && !out.dcf && !warned_parameter_value) {
      warned_parameter_value = true;
      d.warning(at_key(*par), "ParameterValue in [" + s.name +
                                  "] of a file without [DeviceComissioning]; CiA 306 defines it for DCF files, it "
                                  "overrides DefaultValue here too (reported once)");
    }
    const bool use_par = par && !par->value.empty();
    const Entry* src = use_par ? par : def;
    const Value& v = use_par ? vpar : vdef;
    o.from_parameter_value = use_par;
    if (src && !src->value.empty()) {
      o.written_value = src->value;
      o.default_value = src->value;
      if (v.integer && v.pi.node_relative) {
        o.node_relative = true;
        if (v.pi.resolved)
          o.default_value = hex(v.pi.value.is_signed ? static_cast<std::uint64_t>(v.pi.value.s) : v.pi.value.u);
      }
    }
    if (d.error_count() != errors) return t->type;  // reported; keep the object out
    if (variables >= lim.max_objects) {
      if (!objects_capped)
        d.error(at(s), "more than max_objects = " + std::to_string(lim.max_objects) +
                           " objects (EdsLimits); this one and the rest are not read");
      objects_capped = true;
      return t->type;
    }
    ++variables;
    out.objects[{index, sub}] = std::move(o);
    return t->type;
  }

  void object(const Section& s, const std::map<std::uint8_t, const Section*>* subs) {
    auto code = object_type_code(s);
    if (!code) return;
    if (*code == 0x0 || *code == 0x5 || *code == 0x6) {
      d.warning(at(s), "[" + s.name + "] has ObjectType " + hex(*code) +
                           (*code == 0   ? " (NULL)"
                            : *code == 5 ? " (DEFTYPE)"
                                         : " (DEFSTRUCT)") +
                           ", which plcrt does not interpret; the object is ignored");
      return;
    }
    if (*code == 0x2 || *code == 0x7) {
      variable(s, s.index, 0, 7, std::string(), false);
      if (subs && !subs->empty()) {
        const Section* first = subs->begin()->second;
        d.error(at(*first),
                "[" + first->name + "]: object " + hex4(s.index) +
                    " is a VAR (ObjectType 0x7); only ARRAY (0x8) and RECORD (0x9) objects have sub-index sections");
      }
      return;
    }
    if (*code != 0x8 && *code != 0x9) {
      const Entry* e = s.get("objecttype");
      d.error(at(*e), "ObjectType in [" + s.name + "]: found '" + e->value +
                          "'; expected 0x7 (VAR), 0x8 (ARRAY) or 0x9 (RECORD)");
      return;
    }
    const char* kind = *code == 8 ? "ARRAY" : "RECORD";
    check_keys(s, kObjectKeys);
    const Entry* name = s.get("parametername");
    if (!name || name->value.empty())
      d.error(name ? at(*name) : at(s), "[" + s.name + "] has no ParameterName; expected ParameterName=<text>");
    if (const Entry* e = s.get("compactsubobj")) {
      std::uint64_t v = 0;
      std::string why;
      if (!(parse_plain(e->value, v, why) && v == 0)) {
        d.error(at_key(*e), "CompactSubObj in [" + s.name + "] is not supported; write its sub-indices out as [" +
                                s.name + "sub0] .. [" + s.name + "subN] sections with SubNumber=N+1");
        return;
      }
    }
    const Entry* sn = s.get("subnumber");
    std::optional<std::uint64_t> n;
    if (!sn)
      d.error(at(s), std::string(kind) + " object [" + s.name +
                         "] has no SubNumber; expected SubNumber=N with N sections [" + s.name + "sub0] ...");
    else
      n = number(s, *sn, 1, 255, "the number of sub-index sections");
    const std::size_t have = subs ? subs->size() : 0;
    if (n && have != *n) {
      std::string list;
      if (subs)
        for (const auto& [k, sec] : *subs) list += (list.empty() ? "" : ", ") + std::to_string(k);
      d.error(at(*sn), "SubNumber=" + sn->value + " in [" + s.name + "] but " + std::to_string(have) +
                           " sub-index section" + (have == 1 ? "" : "s") + " found" +
                           (list.empty() ? std::string() : " (sub-indices " + list + ")") + "; expected " +
                           std::to_string(*n) + " sections [" + s.name + "subY]");
    }
    if (!subs || subs->find(0) == subs->end()) {
      d.error(at(s), std::string(kind) + " object [" + s.name + "] has no [" + s.name +
                         "sub0]; CiA 301 gives every ARRAY and RECORD a sub-index 0 (highest sub-index supported)");
    }
    if (!subs) return;
    const std::string oname = name ? name->value : std::string();
    std::optional<DataType> element;
    const Section* element_sec = nullptr;
    for (const auto& [k, sec] : *subs) {
      auto t = variable(*sec, s.index, k, static_cast<std::uint8_t>(*code), oname, true);
      if (!t) continue;
      if (k == 0 && *t != DataType::Unsigned8) {
        d.error(at(*sec),
                "[" + sec->name + "] is " + data_type_name(*t) +
                    "; expected UNSIGNED8 (0x0005): sub-index 0 of an ARRAY or RECORD holds a count (CiA 301)");
        continue;
      }
      if (*code == 8 && k > 0) {
        if (!element) {
          element = *t;
          element_sec = sec;
        } else if (*element != *t) {
          d.error(at(*sec), "[" + sec->name + "] is " + data_type_name(*t) + " but [" + element_sec->name + "] is " +
                                data_type_name(*element) + "; the entries of an ARRAY share one data type (CiA 301)");
        }
      }
    }
  }

  // ---------------------------------------------------------------------------------------------

  void run(const std::string& text) {
    lex(text);
    const Section* di_section = nullptr;
    bool lists = false, file_info_seen = false;
    // Descriptive sections first: NodeID decides how $NODEID resolves everywhere.
    for (const auto& s : sections) {
      if (s.kind == Kind::DeviceComissioning) {
        out.dcf = true;
        commissioning(s);
      }
    }
    node_id = out.node_id ? out.node_id : caller_node_id;
    if (caller_node_id && (*caller_node_id < 1 || *caller_node_id > 127)) {
      d.error(SourceMark{file, 0, 0},
              "node id " + std::to_string(*caller_node_id) + " given for this file; expected 1..127");
      node_id = out.node_id;
    }
    std::map<std::uint16_t, const Section*> objects;
    std::map<std::uint16_t, std::map<std::uint8_t, const Section*>> subs;
    for (const auto& s : sections) {
      switch (s.kind) {
        case Kind::FileInfo:
          file_info_seen = true;
          file_info(s);
          break;
        case Kind::DeviceInfo:
          di_section = &s;
          device_info(s);
          break;
        case Kind::DummyUsage: dummy_usage(s); break;
        case Kind::MandatoryObjects:
        case Kind::OptionalObjects:
        case Kind::ManufacturerObjects:
          lists = true;
          object_list(s);
          break;
        case Kind::Object: objects[s.index] = &s; break;
        case Kind::SubObject: subs[s.index][s.sub] = &s; break;
        default: break;
      }
    }
    for (const auto& [index, m] : subs)
      if (!objects.count(index)) {
        const Section* first = m.begin()->second;
        d.error(at(*first), "[" + first->name + "] has no object section [" + first->name.substr(0, 4) +
                                "]; expected one with ObjectType=0x8 (ARRAY) or 0x9 (RECORD) and SubNumber");
      }
    // In file order, so that diagnostics come out roughly by line.
    for (const auto& s : sections) {
      if (s.kind != Kind::Object) continue;
      auto it = subs.find(s.index);
      object(s, it == subs.end() ? nullptr : &it->second);
    }
    const SourceMark top = at(1, 1);
    if (!di_section) d.error(top, "no [DeviceInfo] section; CiA 306 requires one (VendorName, ProductName, ...)");
    if (!file_info_seen) d.warning(top, "no [FileInfo] section; CiA 306 requires one (FileName, EDSVersion, ...)");
    if (!lists) {
      d.warning(top,
                "no [MandatoryObjects], [OptionalObjects] or [ManufacturerObjects]; CiA 306 lists every object "
                "there (objects are taken from their sections)");
    } else {
      for (const auto& [index, l] : listed)
        if (!objects.count(index))
          d.error(at(*l.entry), "[" + l.list->name + "] lists " + hex4(index) + " (entry " + l.entry->key +
                                    ") but the file has no section [" + hex4(index).substr(2) + "]");
      for (const auto& [index, sec] : objects)
        if (!listed.count(index))
          d.warning(at(*sec), "[" + sec->name +
                                  "] is not listed in [MandatoryObjects], [OptionalObjects] or "
                                  "[ManufacturerObjects]");
    }
    for (std::uint16_t index : {std::uint16_t{0x1000}, std::uint16_t{0x1001}})
      if (!objects.count(index))
        d.warning(top, "no object " + hex4(index) + (index == 0x1000 ? " (device type)" : " (error register)") +
                           ", which CiA 301 makes mandatory");
    if (di_section) cross_check(*di_section);
  }

  // [DeviceInfo] against the identity object and the PDO sections: a mismatch is a file written
  // by hand or half-edited, worth a warning, not a refusal.
  void cross_check(const Section& di) {
    static const std::pair<const char*, std::uint8_t> ident[] = {
        {"vendornumber", 1}, {"productnumber", 2}, {"revisionnumber", 3}};
    for (const auto& [key, sub] : ident) {
      const Entry* e = di.get(key);
      const EdsObject* o = out.find(0x1018, sub);
      if (!e || !o) continue;
      std::uint64_t v = 0;
      std::string why;
      auto id = out.integer_default(0x1018, sub);
      if (parse_plain(e->value, v, why) && id && static_cast<std::uint64_t>(*id) != v)
        d.warning(at(*e), e->key + " " + e->value + " differs from 0x1018 sub " + std::to_string(sub) + " (" + o->name +
                              ") = " + o->default_value + " at line " + std::to_string(o->mark.line));
    }
    auto count = [&](std::uint16_t from, std::uint16_t to) {
      int n = 0;
      for (const auto& s : sections)
        if (s.kind == Kind::Object && s.index >= from && s.index <= to) ++n;
      return n;
    };
    const int rx = count(0x1400, 0x15FF), tx = count(0x1800, 0x19FF);
    if (const Entry* e = di.get("nrofrxpdo"); e && out.device.nr_rx_pdo != rx)
      d.warning(at(*e), "NrOfRXPDO=" + e->value + " but the file describes " + std::to_string(rx) +
                            " RPDO communication objects (0x1400..0x15FF)");
    if (const Entry* e = di.get("nroftxpdo"); e && out.device.nr_tx_pdo != tx)
      d.warning(at(*e), "NrOfTXPDO=" + e->value + " but the file describes " + std::to_string(tx) +
                            " TPDO communication objects (0x1800..0x19FF)");
  }
};

std::optional<std::int64_t> integer_of(const EdsObject& o, const std::string& text, std::optional<int> node_id) {
  const TypeInfo* t = type_info(o.type);
  if (!t || !t->integer || text.empty()) return std::nullopt;
  ParsedInt p;
  std::string why;
  if (!parse_int_value(text, *t, node_id, p, why) || !p.resolved) return std::nullopt;
  if (p.value.is_signed) return p.value.s;
  if (p.value.u > static_cast<std::uint64_t>(INT64_MAX)) return std::nullopt;
  return static_cast<std::int64_t>(p.value.u);
}

}  // namespace

const EdsObject* Eds::find(std::uint16_t index, std::uint8_t sub) const {
  auto it = objects.find({index, sub});
  return it == objects.end() ? nullptr : &it->second;
}

std::optional<std::int64_t> Eds::integer_default(std::uint16_t index, std::uint8_t sub) const {
  const EdsObject* o = find(index, sub);
  if (!o) return std::nullopt;
  // default_value is either as written or (when $NODEID was resolved) plain hex.
  return integer_of(*o, o->default_value, std::nullopt);
}

std::optional<std::int64_t> Eds::integer_default(std::uint16_t index, std::uint8_t sub, int id) const {
  const EdsObject* o = find(index, sub);
  if (!o || id < 1 || id > 127) return std::nullopt;
  return integer_of(*o, o->written_value, id);
}

bool parse_eds(const std::string& text, const std::string& file, Eds& out, Diagnostics& diag,
               std::optional<int> node_id, const EdsLimits& lim) {
  out = Eds{};
  out.file = file;
  const std::size_t before = diag.error_count();
  auto f = std::make_shared<const std::string>(file);
  if (text.size() > lim.max_bytes) {
    diag.error(SourceMark{f, 0, 0}, "the text is " + std::to_string(text.size()) +
                                        " bytes; expected at most max_bytes = " + std::to_string(lim.max_bytes) +
                                        " (EdsLimits)");
    return false;
  }
  Reader r(f, diag, lim, out, node_id);
  r.run(text);
  return diag.error_count() == before;
}

bool load_eds(const std::string& path, Eds& out, Diagnostics& diag, std::optional<int> node_id, const EdsLimits& lim) {
  namespace fs = std::filesystem;
  out = Eds{};
  out.file = path;
  const SourceMark at{std::make_shared<const std::string>(path), 0, 0};
  auto fail = [&](const std::string& why) {
    diag.error(at, "cannot read '" + path + "': " + why);
    return false;
  };
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fail(ec ? ec.message() : "no such file");
  if (fs::is_directory(st)) return fail("it is a directory; expected an EDS or DCF file");
  if (!fs::is_regular_file(st))
    return fail("not a regular file (a device, FIFO or socket); expected an EDS or DCF file");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > lim.max_bytes)
    return fail("it is " + std::to_string(size) +
                " bytes; expected at most max_bytes = " + std::to_string(lim.max_bytes) + " (EdsLimits)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::strerror(errno));
  // Read in chunks and stop past max_bytes: a file that grows while it is read is still refused,
  // not swallowed.
  std::string text;
  char chunk[65536];
  while (in) {
    in.read(chunk, sizeof chunk);
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > lim.max_bytes)
      return fail("it is larger than max_bytes = " + std::to_string(lim.max_bytes) + " bytes (EdsLimits)");
  }
  if (in.bad()) return fail(std::strerror(errno));
  return parse_eds(text, path, out, diag, node_id, lim);
}

}  // namespace plcrt::can
