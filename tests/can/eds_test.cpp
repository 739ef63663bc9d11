// CiA 306 EDS/DCF reader: the two shipped device descriptions (checked against CiA 301/401/406
// values written out here by hand, not taken from the reader), $NODEID and DCF values, every
// class of error with its position and wording, and a mutation loop over the shipped files.
#include "plcrt/io/can/eds.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace plcrt;
using namespace plcrt::can;

const std::string kIo401 = PLCRT_SOURCE_DIR "/io/eds/plcrt_io401.eds";
const std::string kEnc406 = PLCRT_SOURCE_DIR "/io/eds/plcrt_enc406.eds";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Parsed {
  bool ok = false;
  Eds eds;
  Diagnostics diag{1000};
  std::string str() const { return diag.str(); }
  // One exact diagnostic line ("t.eds:20:1: error: ...") among those reported.
  bool has(const std::string& line) const { return ("\n" + diag.str()).find("\n" + line + "\n") != std::string::npos; }
  std::size_t count(Severity s) const {
    std::size_t n = 0;
    for (const auto& d : diag.items()) n += d.severity == s ? 1 : 0;
    return n;
  }
};

Parsed parse(const std::string& text, std::optional<int> node = std::nullopt, const EdsLimits& lim = {}) {
  Parsed r;
  r.ok = parse_eds(text, "t.eds", r.eds, r.diag, node, lim);
  return r;
}

Parsed load(const std::string& path, std::optional<int> node = std::nullopt, const EdsLimits& lim = {}) {
  Parsed r;
  r.ok = load_eds(path, r.eds, r.diag, node, lim);
  return r;
}

// A small valid description; the cases append to it, so their lines start at 20.
const std::string kBase =
    "[FileInfo]\n"                    // 1
    "FileName=t.eds\n"                // 2
    "[DeviceInfo]\n"                  // 3
    "VendorName=plcrt\n"              // 4
    "VendorNumber=0\n"                // 5
    "ProductName=t\n"                 // 6
    "[MandatoryObjects]\n"            // 7
    "SupportedObjects=2\n"            // 8
    "1=0x1000\n"                      // 9
    "2=0x1001\n"                      // 10
    "[1000]\n"                        // 11
    "ParameterName=Device type\n"     // 12
    "DataType=0x0007\n"               // 13
    "AccessType=ro\n"                 // 14
    "DefaultValue=0x000F0191\n"       // 15
    "[1001]\n"                        // 16
    "ParameterName=Error register\n"  // 17
    "DataType=0x0005\n"               // 18
    "AccessType=ro\n";                // 19

// [2000] as a VAR of `type` with the given extra lines (the first extra line is line 24).
std::string var2000(const std::string& type, const std::string& extra) {
  return kBase + "[2000]\nParameterName=x\nDataType=" + type + "\nAccessType=rw\n" + extra;
}

// ------------------------------------------------------------------------------------------------
// Data type and access tables (CiA 301 table 44)

TEST(EdsTables, DataTypes) {
  EXPECT_EQ(data_type_bits(DataType::Boolean), 1);
  EXPECT_EQ(data_type_bits(DataType::Integer8), 8);
  EXPECT_EQ(data_type_bits(DataType::Integer16), 16);
  EXPECT_EQ(data_type_bits(DataType::Integer32), 32);
  EXPECT_EQ(data_type_bits(DataType::Integer64), 64);
  EXPECT_EQ(data_type_bits(DataType::Unsigned8), 8);
  EXPECT_EQ(data_type_bits(DataType::Unsigned16), 16);
  EXPECT_EQ(data_type_bits(DataType::Unsigned32), 32);
  EXPECT_EQ(data_type_bits(DataType::Unsigned64), 64);
  EXPECT_EQ(data_type_bits(DataType::Real32), 32);
  EXPECT_EQ(data_type_bits(DataType::Real64), 64);
  EXPECT_EQ(data_type_bits(DataType::VisibleString), 0);
  EXPECT_EQ(data_type_bits(DataType::Domain), 0);
  EXPECT_STREQ(data_type_name(DataType::Unsigned32), "UNSIGNED32");
  EXPECT_STREQ(data_type_name(DataType::Integer16), "INTEGER16");
  EXPECT_STREQ(data_type_name(DataType::VisibleString), "VISIBLE_STRING");
  EXPECT_STREQ(data_type_name(DataType::Real64), "REAL64");
  for (std::uint16_t c : {0x0001, 0x0002, 0x0003, 0x0004, 0x0005, 0x0006, 0x0007, 0x0008, 0x0009, 0x000A, 0x000B,
                          0x000F, 0x0011, 0x0015, 0x001B})
    EXPECT_TRUE(data_type_known(c)) << c;
  for (std::uint16_t c : {0x0000, 0x000C, 0x0010, 0x0016, 0x0020, 0xFFFF}) EXPECT_FALSE(data_type_known(c)) << c;
  EXPECT_STREQ(access_name(Access::RO), "ro");
  EXPECT_STREQ(access_name(Access::WO), "wo");
  EXPECT_STREQ(access_name(Access::RW), "rw");
  EXPECT_STREQ(access_name(Access::RWR), "rwr");
  EXPECT_STREQ(access_name(Access::RWW), "rww");
  EXPECT_STREQ(access_name(Access::Const), "const");
}

// ------------------------------------------------------------------------------------------------
// The shipped CiA 401 I/O module

class Io401 : public ::testing::Test {
 protected:
  // Read once for the suite: without a node id, and as node 5.
  static void SetUpTestSuite() {
    run_ = std::make_unique<Parsed>(load(kIo401));
    run5_ = std::make_unique<Parsed>(load(kIo401, 5));
  }
  static void TearDownTestSuite() {
    run_.reset();
    run5_.reset();
  }
  static const Eds& eds() { return run_->eds; }
  static std::int64_t value(std::uint16_t index, std::uint8_t sub) {
    auto v = run5_->eds.integer_default(index, sub);
    EXPECT_TRUE(v.has_value()) << std::hex << index << " sub " << int{sub};
    return v.value_or(-1);
  }
  static void expect(std::uint16_t index, std::uint8_t sub, DataType t, Access a, bool pdo) {
    const EdsObject* o = eds().find(index, sub);
    ASSERT_NE(o, nullptr) << std::hex << index << " sub " << int{sub};
    EXPECT_EQ(o->type, t) << std::hex << index << " sub " << int{sub};
    EXPECT_EQ(o->access, a) << std::hex << index << " sub " << int{sub};
    EXPECT_EQ(o->pdo_mapping, pdo) << std::hex << index << " sub " << int{sub};
  }
  static inline std::unique_ptr<Parsed> run_, run5_;
};

TEST_F(Io401, ParsesWithoutAnyDiagnostic) {
  EXPECT_TRUE(run_->ok) << run_->str();
  EXPECT_TRUE(run_->diag.items().empty()) << run_->str();
  EXPECT_TRUE(run5_->diag.items().empty()) << run5_->str();
  EXPECT_FALSE(eds().dcf);
  EXPECT_FALSE(eds().node_id.has_value());
  // 5 VARs (0x1000 0x1001 0x1005 0x1014 0x1017) + 0x1016 (2) + 0x1018 (5) + 4 RPDO comm (3) +
  // 4 RPDO maps (9) + 4 TPDO comm (5) + 4 TPDO maps (9) + 0x6000, 0x6200 (2) + 4 arrays of 8 (9).
  EXPECT_EQ(eds().objects.size(), 5u + 2 + 5 + 12 + 36 + 20 + 36 + 4 + 36);
}

TEST_F(Io401, DeviceInfo) {
  const DeviceInfo& d = eds().device;
  EXPECT_EQ(d.vendor_name, "plcrt");
  EXPECT_EQ(d.vendor_number, 0u);
  EXPECT_EQ(d.product_name, "plcrt emulated I/O (CiA 401)");
  EXPECT_EQ(d.product_number, 401u);
  EXPECT_EQ(d.revision_number, 0x00010000u);
  EXPECT_EQ(d.baud_rates_kbit, (std::vector<std::uint32_t>{10, 20, 50, 125, 250, 500, 800, 1000}));
  EXPECT_EQ(d.nr_rx_pdo, 4);
  EXPECT_EQ(d.nr_tx_pdo, 4);
  EXPECT_TRUE(eds().dummy_usage.empty());
}

TEST_F(Io401, CommunicationObjects) {
  // Device type: CiA 401 (0x191) with digital in, digital out, analogue in, analogue out.
  expect(0x1000, 0, DataType::Unsigned32, Access::RO, false);
  EXPECT_EQ(value(0x1000, 0), 0x000F0191);
  EXPECT_EQ(eds().find(0x1000, 0)->name, "Device type");
  EXPECT_EQ(eds().find(0x1000, 0)->object_type, 7);
  expect(0x1001, 0, DataType::Unsigned8, Access::RO, true);
  EXPECT_EQ(value(0x1001, 0), 0);
  expect(0x1005, 0, DataType::Unsigned32, Access::RW, false);
  EXPECT_EQ(value(0x1005, 0), 0x80);
  expect(0x1014, 0, DataType::Unsigned32, Access::RO, false);
  EXPECT_EQ(value(0x1014, 0), 0x80 + 5);
  expect(0x1016, 0, DataType::Unsigned8, Access::RO, false);
  EXPECT_EQ(value(0x1016, 0), 1);
  expect(0x1016, 1, DataType::Unsigned32, Access::RW, false);
  EXPECT_EQ(value(0x1016, 1), 0);
  EXPECT_EQ(eds().find(0x1016, 1)->object_type, 8);
  EXPECT_EQ(eds().find(0x1016, 2), nullptr);
  expect(0x1017, 0, DataType::Unsigned16, Access::RW, false);
  EXPECT_EQ(value(0x1017, 0), 100);
  // Identity: the [DeviceInfo] numbers again.
  EXPECT_EQ(value(0x1018, 0), 4);
  EXPECT_EQ(value(0x1018, 1), 0);
  EXPECT_EQ(value(0x1018, 2), 401);
  EXPECT_EQ(value(0x1018, 3), 0x00010000);
  EXPECT_EQ(value(0x1018, 4), 0);
  EXPECT_EQ(eds().find(0x1018, 2)->name, "Product code");
  EXPECT_EQ(eds().find(0x1018, 2)->object_type, 9);
  EXPECT_EQ(eds().find(0x1018, 2)->object_name, "Identity object");
  // The object's mark is its section header's line.
  const std::string text = slurp(kIo401);
  const auto at = text.find("\n[1018sub2]\n");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(eds().find(0x1018, 2)->mark.line,
            2 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n')));
  EXPECT_EQ(eds().find(0x1018, 2)->mark.str(), kIo401 + ":" + std::to_string(eds().find(0x1018, 2)->mark.line) + ":1");
}

TEST_F(Io401, PdoCommunicationParameters) {
  // Pre-defined connection set (CiA 301): RPDO1..3 at 0x200/0x300/0x400 + node, RPDO4 disabled.
  const std::int64_t rpdo[] = {0x205, 0x305, 0x405, 0x80000505};
  const std::int64_t tpdo[] = {0x185, 0x285, 0x385, 0x80000485};
  for (int n = 0; n < 4; ++n) {
    const auto r = static_cast<std::uint16_t>(0x1400 + n), t = static_cast<std::uint16_t>(0x1800 + n);
    EXPECT_EQ(value(r, 0), 2);
    EXPECT_EQ(value(r, 1), rpdo[n]);
    EXPECT_EQ(value(r, 2), 1);  // synchronous
    expect(r, 1, DataType::Unsigned32, Access::RW, false);
    expect(r, 2, DataType::Unsigned8, Access::RW, false);
    EXPECT_EQ(value(t, 0), 5);
    EXPECT_EQ(value(t, 1), tpdo[n]);
    EXPECT_EQ(value(t, 2), 1);  // every SYNC
    EXPECT_EQ(value(t, 3), 0);
    EXPECT_EQ(eds().find(t, 4), nullptr);  // CiA 301's reserved entry is left out
    EXPECT_EQ(value(t, 5), 0);
    expect(t, 3, DataType::Unsigned16, Access::RW, false);
    expect(t, 5, DataType::Unsigned16, Access::RW, false);
  }
}

TEST_F(Io401, NodeRelativeCobIds) {
  const EdsObject* o = eds().find(0x1800, 1);
  ASSERT_NE(o, nullptr);
  EXPECT_TRUE(o->node_relative);
  EXPECT_EQ(o->written_value, "$NODEID+0x180");
  EXPECT_EQ(o->default_value, "$NODEID+0x180");  // no node id: kept as written
  EXPECT_FALSE(eds().integer_default(0x1800, 1).has_value());
  EXPECT_EQ(eds().integer_default(0x1800, 1, 0x7F), 0x1FF);
  EXPECT_EQ(eds().integer_default(0x1800, 1, 1), 0x181);
  EXPECT_FALSE(eds().integer_default(0x1800, 1, 0).has_value());
  EXPECT_FALSE(eds().integer_default(0x1800, 1, 128).has_value());
  const EdsObject* o5 = run5_->eds.find(0x1800, 1);
  EXPECT_EQ(o5->default_value, "0x185");
  EXPECT_EQ(o5->written_value, "$NODEID+0x180");
  EXPECT_FALSE(eds().find(0x1000, 0)->node_relative);
  EXPECT_EQ(eds().find(0x1000, 0)->default_value, "0x000F0191");
}

TEST_F(Io401, DefaultMappings) {
  // index << 16 | sub << 8 | bits: CiA 301's mapping entry.
  const std::vector<std::vector<std::int64_t>> rx = {{0x64110110, 0x64110210, 0x64110310, 0x64110410},
                                                     {0x64110510, 0x64110610, 0x64110710, 0x64110810},
                                                     {0x62000108},
                                                     {}};
  const std::vector<std::vector<std::int64_t>> tx = {{0x64010110, 0x64010210, 0x64010310, 0x64010410},
                                                     {0x64010510, 0x64010610, 0x64010710, 0x64010810},
                                                     {0x60000108},
                                                     {}};
  for (int n = 0; n < 4; ++n) {
    for (const auto& [base, want] :
         {std::pair{0x1600, rx[static_cast<std::size_t>(n)]}, std::pair{0x1A00, tx[static_cast<std::size_t>(n)]}}) {
      const auto idx = static_cast<std::uint16_t>(base + n);
      expect(idx, 0, DataType::Unsigned8, Access::RW, false);
      EXPECT_EQ(value(idx, 0), static_cast<std::int64_t>(want.size())) << std::hex << idx;
      for (std::uint8_t k = 1; k <= 8; ++k) {
        expect(idx, k, DataType::Unsigned32, Access::RW, false);
        EXPECT_EQ(value(idx, k), k <= want.size() ? want[k - 1u] : 0) << std::hex << idx << " sub " << int{k};
      }
    }
  }
}

// CiA 301's rules for a mapping, checked on every default mapping: the mapped object exists, is
// mappable, its length is its type's, TPDOs map readable and RPDOs writable objects, <= 64 bits.
TEST_F(Io401, DefaultMappingsAreConsistent) {
  for (const auto& [base, tpdo] : {std::pair{0x1600, false}, std::pair{0x1A00, true}}) {
    for (int n = 0; n < 4; ++n) {
      const auto idx = static_cast<std::uint16_t>(base + n);
      int bits = 0;
      for (std::uint8_t k = 1; k <= value(idx, 0); ++k) {
        const auto e = static_cast<std::uint32_t>(value(idx, k));
        const EdsObject* o = eds().find(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8));
        ASSERT_NE(o, nullptr) << std::hex << e;
        EXPECT_TRUE(o->pdo_mapping) << std::hex << e;
        EXPECT_EQ(static_cast<int>(e & 0xFF), data_type_bits(o->type)) << std::hex << e;
        EXPECT_TRUE(tpdo ? readable(o->access) : writable(o->access)) << std::hex << e;
        bits += static_cast<int>(e & 0xFF);
      }
      EXPECT_LE(bits, 64) << std::hex << idx;
    }
  }
}

TEST_F(Io401, ProfileObjects) {
  // CiA 401: 0x6000 read input 8-bit, 0x6200 write output 8-bit.
  EXPECT_EQ(value(0x6000, 0), 1);
  expect(0x6000, 1, DataType::Unsigned8, Access::RO, true);
  EXPECT_EQ(value(0x6200, 0), 1);
  expect(0x6200, 1, DataType::Unsigned8, Access::RW, true);
  EXPECT_EQ(eds().find(0x6000, 1)->object_name, "Read input 8-bit");
  EXPECT_EQ(eds().find(0x6200, 1)->object_name, "Write output 8-bit");
  for (std::uint16_t idx : {0x6401, 0x6411, 0x6443, 0x6444}) {
    EXPECT_EQ(value(idx, 0), 8) << std::hex << idx;
    expect(idx, 0, DataType::Unsigned8, Access::RO, false);
    EXPECT_EQ(eds().find(idx, 9), nullptr);
  }
  for (std::uint8_t k = 1; k <= 8; ++k) {
    expect(0x6401, k, DataType::Integer16, Access::RO, true);   // read analogue input 16-bit
    expect(0x6411, k, DataType::Integer16, Access::RW, true);   // write analogue output 16-bit
    expect(0x6443, k, DataType::Unsigned8, Access::RW, false);  // analogue output error mode
    EXPECT_EQ(value(0x6443, k), 1);
    expect(0x6444, k, DataType::Integer32, Access::RW, false);  // analogue output error value
    EXPECT_EQ(value(0x6444, k), 0);
    EXPECT_EQ(eds().find(0x6401, k)->object_type, 8);
  }
  EXPECT_EQ(eds().find(0x6401, 3)->name, "Read analogue input 3h");
}

// ------------------------------------------------------------------------------------------------
// The shipped CiA 406 encoder

TEST(Enc406, ObjectsAndMapping) {
  Parsed r = load(kEnc406, 0x21);
  ASSERT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(r.diag.items().empty()) << r.str();
  const Eds& e = r.eds;
  EXPECT_EQ(e.objects.size(), 30u);
  EXPECT_EQ(e.device.product_name, "plcrt emulated linear encoder (CiA 406)");
  EXPECT_EQ(e.device.product_number, 406u);
  EXPECT_EQ(e.device.nr_rx_pdo, 0);
  EXPECT_EQ(e.device.nr_tx_pdo, 1);
  // Device type: profile 406 (0x196), encoder type 8 (absolute linear).
  EXPECT_EQ(e.integer_default(0x1000, 0), 0x00080196);
  EXPECT_EQ(e.integer_default(0x1014, 0), 0x80 + 0x21);
  EXPECT_EQ(e.integer_default(0x1017, 0), 100);
  EXPECT_EQ(e.integer_default(0x1018, 2), 406);
  EXPECT_EQ(e.integer_default(0x1800, 1), 0x180 + 0x21);
  EXPECT_EQ(e.integer_default(0x1800, 2), 1);
  EXPECT_EQ(e.integer_default(0x1A00, 0), 2);
  EXPECT_EQ(e.integer_default(0x1A00, 1), 0x60040020);  // position value, 32 bits
  EXPECT_EQ(e.integer_default(0x1A00, 2), 0x60300110);  // speed value sub 1, 16 bits
  EXPECT_EQ(e.integer_default(0x1A00, 3), 0);
  const EdsObject* pos = e.find(0x6004, 0);
  ASSERT_NE(pos, nullptr);
  EXPECT_EQ(pos->name, "Position value");
  EXPECT_EQ(pos->type, DataType::Integer32);
  EXPECT_EQ(pos->access, Access::RO);
  EXPECT_TRUE(pos->pdo_mapping);
  const EdsObject* speed = e.find(0x6030, 1);
  ASSERT_NE(speed, nullptr);
  EXPECT_EQ(speed->type, DataType::Integer16);
  EXPECT_TRUE(speed->pdo_mapping);
  EXPECT_EQ(speed->object_type, 8);
  EXPECT_EQ(e.integer_default(0x6030, 0), 1);
  // Measuring steps: 1000 nm per position count, 0.01 mm/s x 10 per speed count.
  EXPECT_EQ(e.find(0x6005, 1)->type, DataType::Unsigned32);
  EXPECT_EQ(e.integer_default(0x6005, 1), 1000);
  EXPECT_EQ(e.integer_default(0x6005, 2), 10);
  EXPECT_EQ(e.find(0x1400, 0), nullptr);
  EXPECT_EQ(e.find(0x6000, 0), nullptr);
}

// ------------------------------------------------------------------------------------------------
// Values: number forms, $NODEID, DCF

TEST(EdsValues, NumberForms) {
  const std::string text =
      kBase +
      "[2000]\nParameterName=a\nDataType=0x0005\nAccessType=rw\nDefaultValue=010\n"  // octal 8
      "[2001]\nParameterName=b\nDataType=0x0002\nAccessType=rw\nDefaultValue=-5\n"
      "[2002]\nParameterName=c\nDataType=0x0002\nAccessType=rw\nDefaultValue=0xFF\n"  // -1
      "[2003]\nParameterName=d\nDataType=0x0003\nAccessType=rw\nDefaultValue=0x8000\n"
      "[2004]\nParameterName=e\nDataType=0x0002\nAccessType=rw\nDefaultValue=-0x80\n"
      "[2005]\nParameterName=f\nDataType=0x0007\nAccessType=rw\nDefaultValue=$NODEID + 0x180\n"
      "[2006]\nParameterName=g\nDataType=0x0007\nAccessType=rw\nDefaultValue=0x180+$NODEID\n"
      "[2007]\nParameterName=h\nDataType=0x0005\nAccessType=rw\nDefaultValue=$nodeid\n"
      "[2008]\nParameterName=i\nDataType=0x001B\nAccessType=rw\nDefaultValue=0xFFFFFFFFFFFFFFFF\n"
      "[2009]\nParameterName=j\nDataType=0x0015\nAccessType=rw\nDefaultValue=-9223372036854775808\n"
      "[200A]\nParameterName=k\nDataType=0x0001\nAccessType=rw\nDefaultValue=1\n"
      "[200B]\nParameterName=l\nDataType=0x0008\nAccessType=rw\nDefaultValue=-1.5e3\n"
      "[200C]\nParameterName=m\nDataType=0x0009\nAccessType=rw\nDefaultValue=hello; world = 1\n"
      "[200D]\nParameterName=n\nDataType=0x0006\nAccessType=rw\nDefaultValue=65535\n"
      "[200E]\nParameterName=o\nDataType=0x0004\nAccessType=rw\nDefaultValue=0\n"
      "[200F]\nParameterName=p\nDataType=0x0007\nAccessType=rw\nDefaultValue=\n";
  Parsed r = parse(text, 3);
  ASSERT_TRUE(r.ok) << r.str();
  const Eds& e = r.eds;
  EXPECT_EQ(e.integer_default(0x2000, 0), 8);
  EXPECT_EQ(e.integer_default(0x2001, 0), -5);
  EXPECT_EQ(e.integer_default(0x2002, 0), -1);
  EXPECT_EQ(e.integer_default(0x2003, 0), -32768);
  EXPECT_EQ(e.integer_default(0x2004, 0), -128);
  EXPECT_EQ(e.integer_default(0x2005, 0), 0x183);
  EXPECT_EQ(e.find(0x2005, 0)->default_value, "0x183");
  EXPECT_EQ(e.integer_default(0x2006, 0), 0x183);
  EXPECT_EQ(e.integer_default(0x2007, 0), 3);
  EXPECT_FALSE(e.integer_default(0x2008, 0).has_value());  // above INT64_MAX
  EXPECT_EQ(e.find(0x2008, 0)->default_value, "0xFFFFFFFFFFFFFFFF");
  EXPECT_EQ(e.integer_default(0x2009, 0), INT64_MIN);
  EXPECT_EQ(e.integer_default(0x200A, 0), 1);
  EXPECT_FALSE(e.integer_default(0x200B, 0).has_value());  // a REAL32 is not an integer
  EXPECT_EQ(e.find(0x200B, 0)->default_value, "-1.5e3");
  EXPECT_EQ(e.find(0x200C, 0)->default_value, "hello; world = 1");  // strings as written
  EXPECT_EQ(e.integer_default(0x200D, 0), 65535);
  EXPECT_EQ(e.integer_default(0x200E, 0), 0);
  EXPECT_EQ(e.find(0x200F, 0)->default_value, "");
  EXPECT_FALSE(e.integer_default(0x200F, 0).has_value());
  EXPECT_FALSE(e.integer_default(0x3000, 0).has_value());
  EXPECT_EQ(e.find(0x3000, 0), nullptr);
}

TEST(EdsValues, DcfParameterValueAndNodeId) {
  const std::string text = kBase +
                           "[DeviceComissioning]\n"  // 20
                           "NodeID=0x10\n"           // 21
                           "Baudrate=500\n"          // 22
                           "NodeName=axis1\n"        // 23
                           "[2000]\n"                // 24
                           "ParameterName=Producer heartbeat\n"
                           "DataType=0x0006\n"
                           "AccessType=rw\n"
                           "DefaultValue=100\n"
                           "ParameterValue=250\n"
                           "Denotation=x axis\n"
                           "[2001]\n"
                           "ParameterName=COB-ID\n"
                           "DataType=0x0007\n"
                           "AccessType=rw\n"
                           "DefaultValue=$NODEID+0x180\n";
  Parsed r = parse(text, 5);  // the file's NodeID wins over the caller's
  ASSERT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(r.eds.dcf);
  EXPECT_EQ(r.eds.node_id, 16);
  const EdsObject* hb = r.eds.find(0x2000, 0);
  EXPECT_EQ(hb->default_value, "250");
  EXPECT_EQ(hb->written_value, "250");
  EXPECT_TRUE(hb->from_parameter_value);
  EXPECT_EQ(r.eds.integer_default(0x2000, 0), 250);
  EXPECT_EQ(r.eds.integer_default(0x2001, 0), 0x190);
  EXPECT_FALSE(r.eds.find(0x2001, 0)->from_parameter_value);
  EXPECT_TRUE(r.diag.items().size() == 2) << r.str();  // [2000], [2001] not listed: two warnings
}

// The shipped EDS made into a DCF: node 3, a different heartbeat.
TEST(EdsValues, ShippedEdsAsDcf) {
  std::string text = slurp(kIo401);
  const auto sec = text.find("[1017]");
  ASSERT_NE(sec, std::string::npos);
  const auto def = text.find("DefaultValue=100\n", sec);
  ASSERT_NE(def, std::string::npos);
  text.insert(def + std::string("DefaultValue=100\n").size(), "ParameterValue=0x01F4\n");
  text += "[DeviceComissioning]\nNodeID=3\n";
  Parsed r = parse(text);
  ASSERT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(r.diag.items().empty()) << r.str();
  EXPECT_EQ(r.eds.node_id, 3);
  EXPECT_EQ(r.eds.integer_default(0x1017, 0), 500);
  EXPECT_EQ(r.eds.integer_default(0x1800, 1), 0x183);
  EXPECT_EQ(r.eds.integer_default(0x1401, 1), 0x303);
  EXPECT_EQ(r.eds.integer_default(0x1014, 0), 0x83);
}

TEST(EdsValues, UnconfiguredNodeIdLeavesNodeIdOpen) {
  Parsed r = parse(kBase + "[DeviceComissioning]\nNodeID=0xFF\n");
  ASSERT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(r.eds.dcf);
  EXPECT_FALSE(r.eds.node_id.has_value());
}

// ------------------------------------------------------------------------------------------------
// Line ends and byte order mark

TEST(EdsText, CrlfAndBomAccepted) {
  const std::string lf = slurp(kIo401);
  std::string crlf;
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const std::string bom = "\xEF\xBB\xBF" + crlf;
  Parsed a = parse(lf, 9), b = parse(crlf, 9), c = parse(bom, 9);
  ASSERT_TRUE(b.ok) << b.str();
  ASSERT_TRUE(c.ok) << c.str();
  EXPECT_TRUE(b.diag.items().empty()) << b.str();
  EXPECT_TRUE(c.diag.items().empty()) << c.str();
  ASSERT_EQ(a.eds.objects.size(), c.eds.objects.size());
  for (const auto& [key, o] : a.eds.objects) {
    const EdsObject* other = c.eds.find(key.first, key.second);
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(other->name, o.name);
    EXPECT_EQ(other->default_value, o.default_value);
    EXPECT_EQ(other->mark.line, o.mark.line);
  }
  EXPECT_EQ(c.eds.device.product_name, "plcrt emulated I/O (CiA 401)");  // no '\r' left on values
}

TEST(EdsText, BomDoesNotShiftColumns) {
  Parsed r = parse("\xEF\xBB\xBF[64G1]\r\n" + kBase);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:1:1: error: expected a hexadecimal object index like [6401] or [6401sub2], found [64G1]"))
      << r.str();
}

TEST(EdsText, NulAndControlBytes) {
  Parsed r = parse(kBase + "[2000]\nParameterName=a" + std::string(1, '\0') + "b\n" + "DataType=\x01\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:21:16: error: NUL byte; expected text (is this a binary file?)")) << r.str();
  EXPECT_TRUE(r.has("t.eds:22:10: error: control character 0x01; expected text")) << r.str();
}

// ------------------------------------------------------------------------------------------------
// Errors: each class with its position and wording

TEST(EdsErrors, MissingEquals) {
  Parsed r = parse(kBase + "[2000]\nParameterName=x\n  DataType 0x0005\nAccessType=rw\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:22:3: error: found 'DataType 0x0005'; expected key=value (no '=' on this line)")) << r.str();
  EXPECT_TRUE(r.has("t.eds:20:1: error: [2000] has no DataType; expected DataType=<code> like 0x0007 (UNSIGNED32)"))
      << r.str();
  EXPECT_EQ(r.diag.error_count(), 2u) << r.str();
}

TEST(EdsErrors, KeyBeforeFirstSectionAndEmptyKey) {
  Parsed r = parse("Foo=1\n" + kBase + "=5\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:1:1: error: key 'Foo' before the first section; expected a [section] header first"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:21:1: error: found '=5'; expected a key before '='")) << r.str();
}

TEST(EdsErrors, BadIndex) {
  Parsed r = parse(kBase + "[64G1]\nParameterName=x\n  [64011]\n[]\n[1000\n[0000]\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:20:1: error: expected a hexadecimal object index like [6401] or [6401sub2], found [64G1]"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:22:3: error: expected a hexadecimal object index like [6401] or [6401sub2], found [64011]"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:23:1: error: empty section name []; expected a name like [DeviceInfo] or an index like [1000]"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:24:1: error: found '[1000'; expected a section header like [DeviceInfo] or [1000]"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:25:1: error: object index 0x0000 in [0000] is not valid; expected 0x0001..0xFFFF"))
      << r.str();
  // The keys of a bad section are not reported again.
  EXPECT_EQ(r.diag.error_count(), 5u) << r.str();
}

TEST(EdsErrors, BadSubIndex) {
  Parsed r = parse(kBase + "[6401subG]\n[6401sub100]\n[6401sub]\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:20:1: error: expected a hexadecimal sub-index like [6401sub2], found [6401subG]"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:21:1: error: sub-index 0x100 in [6401sub100] is out of range; expected 0x00..0xFF"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:22:1: error: expected a hexadecimal sub-index like [6401sub2], found [6401sub]")) << r.str();
}

TEST(EdsErrors, MissingSubSection) {
  const std::string arr =
      "[6401]\n"  // 20
      "ParameterName=Read analogue input 16-bit\n"
      "ObjectType=0x8\n"
      "SubNumber=3\n"  // 23
      "[6401sub0]\n"   // 24
      "ParameterName=Highest sub-index supported\n"
      "DataType=0x0005\n"
      "AccessType=ro\n"
      "DefaultValue=2\n"
      "[6401sub1]\n"  // 29
      "ParameterName=Read analogue input 1h\n"
      "DataType=0x0003\n"
      "AccessType=ro\n";
  Parsed r = parse(kBase + arr);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:23:11: error: SubNumber=3 in [6401] but 2 sub-index sections found (sub-indices 0, 1); "
            "expected 3 sections [6401subY]"))
      << r.str();
  EXPECT_EQ(r.diag.error_count(), 1u) << r.str();
  // The sections that are there are read.
  EXPECT_NE(r.eds.find(0x6401, 1), nullptr);

  // No sub-index 0.
  std::string no0 = arr;
  no0.replace(no0.find("[6401sub0]"), 10, "[6401sub2]");
  no0.replace(no0.find("SubNumber=3"), 11, "SubNumber=2");
  Parsed r0 = parse(kBase + no0);
  EXPECT_FALSE(r0.ok);
  EXPECT_TRUE(
      r0.has("t.eds:20:1: error: ARRAY object [6401] has no [6401sub0]; CiA 301 gives every ARRAY and RECORD a "
             "sub-index 0 (highest sub-index supported)"))
      << r0.str();

  // No SubNumber at all.
  std::string nosub = arr;
  nosub.replace(nosub.find("SubNumber=3\n"), 12, "");
  Parsed rn = parse(kBase + nosub);
  EXPECT_TRUE(
      rn.has("t.eds:20:1: error: ARRAY object [6401] has no SubNumber; expected SubNumber=N with N sections "
             "[6401sub0] ..."))
      << rn.str();
}

TEST(EdsErrors, SubIndexStructure) {
  Parsed r = parse(kBase +
                   "[1000sub1]\nParameterName=x\nDataType=0x0005\nAccessType=ro\n"   // 20: a VAR has no subs
                   "[2000sub1]\nParameterName=x\nDataType=0x0005\nAccessType=ro\n"   // 24: no [2000]
                   "[2001]\nParameterName=a\nObjectType=0x8\nSubNumber=3\n"          // 28
                   "[2001sub0]\nParameterName=n\nDataType=0x0006\nAccessType=ro\n"   // 32: sub 0 not UNSIGNED8
                   "[2001sub1]\nParameterName=e1\nDataType=0x0003\nAccessType=ro\n"  // 36
                   "[2001sub2]\nParameterName=e2\nDataType=0x0005\nAccessType=ro\n"  // 40: mixed ARRAY
                   "[2002]\nParameterName=v\nDataType=0x0005\nAccessType=ro\nSubNumber=2\n");  // 44
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:20:1: error: [1000sub1]: object 0x1000 is a VAR (ObjectType 0x7); only ARRAY (0x8) and "
            "RECORD (0x9) objects have sub-index sections"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:24:1: error: [2000sub1] has no object section [2000]; expected one with ObjectType=0x8 "
            "(ARRAY) or 0x9 (RECORD) and SubNumber"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:32:1: error: [2001sub0] is UNSIGNED16; expected UNSIGNED8 (0x0005): sub-index 0 of an ARRAY "
            "or RECORD holds a count (CiA 301)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:40:1: error: [2001sub2] is UNSIGNED8 but [2001sub1] is INTEGER16; the entries of an ARRAY "
            "share one data type (CiA 301)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:48:1: error: SubNumber in [2002]: a VAR (ObjectType 0x7) has no sub-indices; expected "
            "ObjectType=0x8 (ARRAY) or 0x9 (RECORD) with SubNumber"))
      << r.str();
}

TEST(EdsErrors, BadDataType) {
  Parsed r = parse(var2000("0x0099", "") + "[2001]\nParameterName=y\nDataType=0x0010\nAccessType=rw\n" +
                   "[2002]\nParameterName=z\nDataType=UNSIGNED8\nAccessType=rw\n");
  EXPECT_FALSE(r.ok);
  const std::string expected =
      "; expected BOOLEAN 0x0001, INTEGER8/16/32/64 0x0002/0x0003/0x0004/0x0015, UNSIGNED8/16/32/64 "
      "0x0005/0x0006/0x0007/0x001B, REAL32/64 0x0008/0x0011, VISIBLE_STRING 0x0009, OCTET_STRING 0x000A, "
      "UNICODE_STRING 0x000B or DOMAIN 0x000F";
  EXPECT_TRUE(r.has("t.eds:22:10: error: DataType in [2000]: 0x0099 is not a static CiA 301 data type" + expected))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:26:10: error: DataType in [2001]: 0x0010 (INTEGER24) is not supported" + expected))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:30:10: error: DataType in [2002]: found 'UNSIGNED8'; expected a CiA 301 data type code like "
            "0x0007 (UNSIGNED32) (unexpected character 'U')"))
      << r.str();
}

TEST(EdsErrors, BadAccessAndObjectType) {
  Parsed r = parse(var2000("0x0005", "") + "[2001]\nParameterName=y\nObjectType=0x3\n" +
                   "[2002]\nParameterName=z\nDataType=0x0005\nAccessType=r\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:26:12: error: ObjectType in [2001]: found '0x3'; expected 0x7 (VAR), 0x8 (ARRAY) or 0x9 "
            "(RECORD)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:30:12: error: AccessType in [2002]: found 'r'; expected ro, wo, rw, rwr, rww or const (CiA 306 "
            "§4.6.3.2)"))
      << r.str();
}

TEST(EdsErrors, OutOfRangeForType) {
  Parsed r = parse(var2000("0x0005", "DefaultValue=300\n"));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:24:14: error: DefaultValue in [2000]: '300' is out of range for UNSIGNED8; expected 0..255 "
            "(0xFF)"))
      << r.str();
  EXPECT_EQ(r.eds.find(0x2000, 0), nullptr);  // a bad object is kept out

  Parsed s = parse(var2000("0x0002", "DefaultValue=128\nLowLimit=-129\nHighLimit=0x100\n"));
  EXPECT_TRUE(
      s.has("t.eds:24:14: error: DefaultValue in [2000]: '128' is out of range for INTEGER8; expected -128..127, "
            "or 0x00..0xFF as a two's-complement pattern"))
      << s.str();
  EXPECT_TRUE(
      s.has("t.eds:25:10: error: LowLimit in [2000]: '-129' is out of range for INTEGER8; expected -128..127, "
            "or 0x00..0xFF as a two's-complement pattern"))
      << s.str();
  EXPECT_TRUE(
      s.has("t.eds:26:11: error: HighLimit in [2000]: '0x100' is out of range for INTEGER8; expected -128..127, "
            "or 0x00..0xFF as a two's-complement pattern"))
      << s.str();

  Parsed u = parse(var2000("0x0006", "DefaultValue=-1\n"));
  EXPECT_TRUE(
      u.has("t.eds:24:14: error: DefaultValue in [2000]: found '-1', but UNSIGNED16 takes no sign; expected "
            "0..65535 (0xFFFF)"))
      << u.str();

  Parsed b = parse(var2000("0x0001", "DefaultValue=2\n"));
  EXPECT_TRUE(b.has("t.eds:24:14: error: DefaultValue in [2000]: '2' is out of range for BOOLEAN; expected 0..1 (0x1)"))
      << b.str();

  Parsed f = parse(var2000("0x0008", "DefaultValue=1e39\n"));
  EXPECT_TRUE(
      f.has("t.eds:24:14: error: DefaultValue in [2000]: '1e39' is not a finite REAL32 value (expected at most "
            "3.4e38 in magnitude)"))
      << f.str();
}

TEST(EdsErrors, NodeRelativeOutOfRange) {
  // Without a node id the value must fit for every node id up to 127.
  Parsed r = parse(var2000("0x0005", "DefaultValue=$NODEID+0xF0\n"));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:24:14: error: DefaultValue in [2000]: '$NODEID+0xF0' is 0x16F for node id 127, out of range "
            "for UNSIGNED8; expected 0..255 (0xFF)"))
      << r.str();
  // With node id 5 it does fit.
  Parsed ok = parse(var2000("0x0005", "DefaultValue=$NODEID+0xF0\n"), 5);
  EXPECT_TRUE(ok.ok) << ok.str();
  EXPECT_EQ(ok.eds.integer_default(0x2000, 0), 0xF5);

  Parsed bad = parse(var2000("0x0007", "DefaultValue=$NODEID-1\n"));
  EXPECT_TRUE(
      bad.has("t.eds:24:14: error: DefaultValue in [2000]: found '$NODEID-1'; expected $NODEID, "
              "$NODEID+<number> or <number>+$NODEID"))
      << bad.str();
  Parsed real = parse(var2000("0x0008", "DefaultValue=$NODEID\n"));
  EXPECT_TRUE(
      real.has("t.eds:24:14: error: DefaultValue in [2000]: $NODEID is only meaningful for integer types, not "
               "REAL32"))
      << real.str();
}

TEST(EdsErrors, BadNumbers) {
  Parsed r = parse(var2000("0x0005", "DefaultValue=08\n"));
  EXPECT_TRUE(
      r.has("t.eds:24:14: error: DefaultValue in [2000]: found '08'; expected a number (decimal, 0x hexadecimal "
            "or 0 octal) of UNSIGNED8 ('08' is not an octal number (a leading 0 means octal, CiA 306 §4.6))"))
      << r.str();
  // A ';' after a value is not a comment (CiA 306: comments are lines of their own).
  Parsed c = parse(var2000("0x0005", "DefaultValue=5 ; five\n"));
  EXPECT_TRUE(
      c.has("t.eds:24:14: error: DefaultValue in [2000]: found '5 ; five'; expected a number (decimal, 0x "
            "hexadecimal or 0 octal) of UNSIGNED8 (unexpected character ' '); CiA 306 comments are lines of "
            "their own starting with ';'"))
      << c.str();
  Parsed x = parse(var2000("0x0007", "DefaultValue=0x\n"));
  EXPECT_TRUE(
      x.has("t.eds:24:14: error: DefaultValue in [2000]: found '0x'; expected a number (decimal, 0x hexadecimal "
            "or 0 octal) of UNSIGNED32 (no hexadecimal digits after '0x')"))
      << x.str();
  Parsed p = parse(var2000("0x0005", "PDOMapping=2\n"));
  EXPECT_TRUE(p.has("t.eds:24:12: error: PDOMapping in [2000]: found '2'; expected 0 or 1 (0..1)")) << p.str();
  Parsed big = parse(var2000("0x001B", "DefaultValue=0x1FFFFFFFFFFFFFFFF\n"));
  EXPECT_TRUE(
      big.has("t.eds:24:14: error: DefaultValue in [2000]: found '0x1FFFFFFFFFFFFFFFF'; expected a number "
              "(decimal, 0x hexadecimal or 0 octal) of UNSIGNED64 (does not fit in 64 bits)"))
      << big.str();
}

TEST(EdsErrors, Limits) {
  Parsed lo = parse(var2000("0x0006", "LowLimit=10\nHighLimit=5\nDefaultValue=20\n"));
  EXPECT_FALSE(lo.ok);
  EXPECT_TRUE(lo.has("t.eds:24:10: error: LowLimit '10' in [2000] is above HighLimit '5' (line 25)")) << lo.str();
  EXPECT_TRUE(lo.has("t.eds:26:14: error: DefaultValue '20' in [2000] is above HighLimit '5' (line 25)")) << lo.str();
  Parsed below = parse(var2000("0x0003", "LowLimit=-10\nHighLimit=10\nDefaultValue=-11\n"));
  EXPECT_TRUE(below.has("t.eds:26:14: error: DefaultValue '-11' in [2000] is below LowLimit '-10' (line 24)"))
      << below.str();
  Parsed ok = parse(var2000("0x0003", "LowLimit=0x8000\nHighLimit=0x7FFF\nDefaultValue=-1\n"));
  EXPECT_TRUE(ok.ok) << ok.str();
  EXPECT_EQ(ok.eds.find(0x2000, 0)->low_limit, "0x8000");
}

TEST(EdsErrors, DuplicateSectionAndKey) {
  Parsed r = parse(kBase + "[1000]\n" + "[1018]\nParameterName=Identity\nObjectType=0x9\nSubNumber=2\n" +
                   "[1018sub0]\nParameterName=n\nDataType=0x0005\nAccessType=ro\nDefaultValue=1\n" +
                   "[1018sub1]\nParameterName=Vendor\nDataType=0x0007\nAccessType=ro\nparametername=again\n" +
                   "[1018SUB01]\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:20:1: error: duplicate section [1000]; first at line 11")) << r.str();
  EXPECT_TRUE(r.has("t.eds:34:1: error: duplicate key 'parametername' in [1018sub1]; first at line 31")) << r.str();
  EXPECT_TRUE(r.has("t.eds:35:1: error: duplicate section [1018SUB01]; first at line 30")) << r.str();
  EXPECT_EQ(r.diag.error_count(), 3u) << r.str();
  EXPECT_EQ(r.eds.find(0x1018, 1)->name, "Vendor");  // the first one wins
}

TEST(EdsErrors, ListedObjectWithoutSection) {
  Parsed r = parse(kBase + "[OptionalObjects]\nSupportedObjects=3\n  1=0x1017\n2=0x1001\n4=0x1005\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:22:5: error: [OptionalObjects] lists 0x1017 (entry 1) but the file has no section [1017]"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:23:3: error: object 0x1001 is listed twice: here and in [MandatoryObjects] at line 10"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:24:1: error: entry 4 in [OptionalObjects] is outside 1..SupportedObjects = 3")) << r.str();
  EXPECT_TRUE(
      r.has("t.eds:21:18: error: SupportedObjects=3 in [OptionalObjects] but entry 3 is missing; expected "
            "entries 1..3"))
      << r.str();
  Parsed n = parse(kBase + "[OptionalObjects]\n1=0x1017\nFoo=1\n");
  EXPECT_TRUE(
      n.has("t.eds:20:1: error: [OptionalObjects] has no SupportedObjects; expected SupportedObjects=N and "
            "entries 1=0x1000 .. N"))
      << n.str();
  EXPECT_TRUE(
      n.has("t.eds:22:1: error: found key 'Foo' in [OptionalObjects]; expected SupportedObjects=N or a numbered "
            "entry like 1=0x1000"))
      << n.str();
}

TEST(EdsErrors, CompactSubObjIsRefused) {
  Parsed r =
      parse(kBase + "[2000]\nParameterName=a\nObjectType=0x8\nDataType=0x0005\nAccessType=ro\nCompactSubObj=4\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:25:1: error: CompactSubObj in [2000] is not supported; write its sub-indices out as "
            "[2000sub0] .. [2000subN] sections with SubNumber=N+1"))
      << r.str();
}

TEST(EdsErrors, Commissioning) {
  Parsed r = parse(kBase + "[DeviceComissioning]\nNodeID=128\nBaudrate=300\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:21:8: error: NodeID in [DeviceComissioning]: found '128'; expected a node id 1..127 (or "
            "0xFF: not configured)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:22:10: error: Baudrate in [DeviceComissioning]: found '300'; expected a CiA 301 bit rate in "
            "kbit/s: 10, 20, 50, 125, 250, 500, 800 or 1000"))
      << r.str();
  Parsed m = parse(kBase + "[DeviceCommissioning]\nNodeID=3\n");
  EXPECT_FALSE(m.ok);
  EXPECT_TRUE(
      m.has("t.eds:20:1: error: unknown section [DeviceCommissioning]; CiA 306 spells it [DeviceComissioning] "
            "(one 'm'), and its NodeID would be lost"))
      << m.str();
  Parsed caller = parse(kBase, 0);
  EXPECT_FALSE(caller.ok);
  EXPECT_TRUE(caller.has("t.eds: error: node id 0 given for this file; expected 1..127")) << caller.str();
}

TEST(EdsErrors, MissingDeviceInfo) {
  Parsed r = parse("[1000]\nParameterName=Device type\nDataType=0x0007\nAccessType=ro\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.has("t.eds:1:1: error: no [DeviceInfo] section; CiA 306 requires one (VendorName, ProductName, ...)"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:1:1: warning: no [FileInfo] section; CiA 306 requires one (FileName, EDSVersion, ...)"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:1:1: warning: no object 0x1001 (error register), which CiA 301 makes mandatory")) << r.str();
  Parsed empty = parse("");
  EXPECT_FALSE(empty.ok);
}

TEST(EdsErrors, DeviceInfoValues) {
  Parsed r = parse("[DeviceInfo]\nVendorNumber=0x100000000\nBaudRate_500=yes\nNrOfTXPDO=513\nGranularity=65\n");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(
      r.has("t.eds:2:14: error: VendorNumber in [DeviceInfo]: found '0x100000000'; expected an UNSIGNED32 number "
            "(0..4294967295)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:3:14: error: BaudRate_500 in [DeviceInfo]: found 'yes'; expected 0 or 1 (unexpected "
            "character 'y')"))
      << r.str();
  EXPECT_TRUE(r.has("t.eds:4:11: error: NrOfTXPDO in [DeviceInfo]: found '513'; expected a number of TPDOs (0..512)"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:5:13: error: Granularity in [DeviceInfo]: found '65'; expected a mapping granularity in bits "
            "(0..64)"))
      << r.str();
}

TEST(EdsErrors, LimitsOfTheReader) {
  EdsLimits lim;
  lim.max_line = 40;
  Parsed l = parse(kBase + "[2000]\nParameterName=" + std::string(40, 'x') + "\n", std::nullopt, lim);
  EXPECT_FALSE(l.ok);
  EXPECT_TRUE(l.has("t.eds:21:1: error: line is 54 characters long; expected at most max_line = 40 (EdsLimits)"))
      << l.str();

  EdsLimits one;
  one.max_objects = 1;
  Parsed o = parse(kBase, std::nullopt, one);
  EXPECT_FALSE(o.ok);
  EXPECT_TRUE(
      o.has("t.eds:16:1: error: more than max_objects = 1 objects (EdsLimits); this one and the rest are not "
            "read"))
      << o.str();
  EXPECT_EQ(o.eds.objects.size(), 1u);

  EdsLimits small;
  small.max_bytes = 100;
  Parsed b = parse(kBase, std::nullopt, small);
  EXPECT_FALSE(b.ok);
  EXPECT_TRUE(b.has("t.eds: error: the text is " + std::to_string(kBase.size()) +
                    " bytes; expected at most max_bytes = 100 (EdsLimits)"))
      << b.str();
}

TEST(EdsErrors, Files) {
  const std::string dir = ::testing::TempDir() + "plcrt_eds_test_dir";
  std::filesystem::create_directories(dir);
  Parsed d = load(dir);
  EXPECT_FALSE(d.ok);
  EXPECT_TRUE(d.has(dir + ": error: cannot read '" + dir + "': it is a directory; expected an EDS or DCF file"))
      << d.str();

  const std::string missing = dir + "/missing.eds";
  Parsed m = load(missing);
  EXPECT_FALSE(m.ok);
  EXPECT_TRUE(m.has(missing + ": error: cannot read '" + missing + "': No such file or directory")) << m.str();

  EdsLimits small;
  small.max_bytes = 1000;
  Parsed big = load(kIo401, std::nullopt, small);
  EXPECT_FALSE(big.ok);
  EXPECT_TRUE(big.has(kIo401 + ": error: cannot read '" + kIo401 + "': it is " +
                      std::to_string(std::filesystem::file_size(kIo401)) +
                      " bytes; expected at most max_bytes = 1000 (EdsLimits)"))
      << big.str();

  Parsed dev = load("/dev/null");
  EXPECT_FALSE(dev.ok);
  EXPECT_TRUE(
      dev.has("/dev/null: error: cannot read '/dev/null': not a regular file (a device, FIFO or socket); expected "
              "an EDS or DCF file"))
      << dev.str();
}

// ------------------------------------------------------------------------------------------------
// Warnings: tolerated, but said

TEST(EdsWarnings, UnknownKeysOnceKnownKeysSilently) {
  Parsed r = parse(kBase + "[2000]\nParameterName=a\nDataType=0x0005\nAccessType=rw\nStorageLocation=RAM\n" +
                   "ObjFlags=0\nDenotation=x\nUploadFile=a.bin\n" +
                   "[2001]\nParameterName=b\nDataType=0x0005\nAccessType=rw\nStorageLocation=ROM\n" +
                   "[ManufacturerObjects]\nSupportedObjects=2\n1=0x2000\n2=0x2001\n");
  EXPECT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(
      r.has("t.eds:24:1: warning: unknown key 'StorageLocation' in [2000]; CiA 306 does not define it for this "
            "section, it is ignored (reported once)"))
      << r.str();
  EXPECT_EQ(r.count(Severity::Warning), 1u) << r.str();
}

TEST(EdsWarnings, MisspeltKeyGetsASuggestion) {
  Parsed r = parse(var2000("0x0005", "DefualtValue=3\n"));
  EXPECT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(
      r.has("t.eds:24:1: warning: unknown key 'DefualtValue' in [2000]; CiA 306 does not define it for this "
            "section, it is ignored (did you mean 'DefaultValue'?) (reported once)"))
      << r.str();
  EXPECT_EQ(r.eds.find(0x2000, 0)->default_value, "");
}

TEST(EdsWarnings, UnlistedObjectsAndUnknownSections) {
  Parsed r = parse(kBase + "[2000]\nParameterName=a\nDataType=0x0005\nAccessType=rw\n[DeviceInfos]\nx=1\n" +
                   "[Comments]\nLines=1\nLine1=free text\n[M1ModuleInfo]\nProductName=m\n");
  EXPECT_TRUE(r.ok) << r.str();
  EXPECT_TRUE(
      r.has("t.eds:20:1: warning: [2000] is not listed in [MandatoryObjects], [OptionalObjects] or "
            "[ManufacturerObjects]"))
      << r.str();
  EXPECT_TRUE(
      r.has("t.eds:24:1: warning: unknown section [DeviceInfos]; CiA 306 does not define it, its keys are "
            "ignored (did you mean [DeviceInfo]?)"))
      << r.str();
  EXPECT_EQ(r.count(Severity::Warning), 2u) << r.str();
}

TEST(EdsWarnings, DeviceInfoDisagreesWithIdentity) {
  std::string text = slurp(kIo401);
  const auto at = text.find("ProductNumber=0x00000191");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 24, "ProductNumber=0x00000192");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  Parsed r = parse(text);
  EXPECT_TRUE(r.ok) << r.str();
  EXPECT_EQ(r.count(Severity::Warning), 1u) << r.str();
  EXPECT_NE(r.str().find("t.eds:" + std::to_string(line) +
                         ":15: warning: ProductNumber 0x00000192 differs from 0x1018 "
                         "sub 2 (Product code) = 0x00000191"),
            std::string::npos)
      << r.str();
}

// ------------------------------------------------------------------------------------------------
// Property: mutated descriptions never crash the reader; it parses or says where it failed.

TEST(EdsProperty, MutatedShippedFilesParseOrReportWithLines) {
  const std::vector<std::string> files = {slurp(kIo401), slurp(kEnc406)};
  ASSERT_FALSE(files[0].empty());
  ASSERT_FALSE(files[1].empty());
  std::mt19937_64 rng(0x306);  // fixed seed: reruns mutate alike
  const int iterations = 3000;
  int failed = 0, passed = 0;
  for (int it = 0; it < iterations; ++it) {
    std::string t = files[static_cast<std::size_t>(it) % files.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !t.empty(); ++e) {
      const std::size_t pos = rng() % t.size();
      switch (rng() % 6) {
        case 0: t[pos] = static_cast<char>(rng() & 0xFF); break;                    // any byte
        case 1: t[pos] = "=[];\r\n\0$x0 "[rng() % 12]; break;                       // a meaningful byte
        case 2: t.erase(pos, 1 + rng() % 64); break;                                // a hole
        case 3: t.resize(pos); break;                                               // truncated
        case 4: t.insert(pos, t.substr(rng() % t.size(), 1 + rng() % 200)); break;  // a copied piece
        case 5: t[pos] = static_cast<char>(t[pos] ^ (1 << (rng() % 8))); break;     // a bit flip
      }
    }
    const int lines = 1 + static_cast<int>(std::count(t.begin(), t.end(), '\n'));
    Eds out;
    Diagnostics diag;
    const bool ok = parse_eds(t, "m.eds", out, diag, it % 3 == 0 ? std::optional<int>(7) : std::nullopt);
    EXPECT_EQ(ok, !diag.has_errors()) << "iteration " << it;
    for (const auto& d : diag.items()) {
      EXPECT_TRUE(d.mark.file && *d.mark.file == "m.eds") << "iteration " << it << ": " << d.str();
      EXPECT_GE(d.mark.line, 1) << "iteration " << it << ": " << d.str();
      EXPECT_LE(d.mark.line, lines) << "iteration " << it << ": " << d.str();
      EXPECT_GE(d.mark.col, 1) << "iteration " << it << ": " << d.str();
      EXPECT_FALSE(d.message.empty());
    }
    for (const auto& [key, o] : out.objects) EXPECT_GE(o.mark.line, 1) << "iteration " << it;
    if (::testing::Test::HasFailure()) break;  // one iteration's report is enough
    ok ? ++passed : ++failed;
  }
  // The loop exercised both outcomes.
  EXPECT_GT(failed, iterations / 4);
  EXPECT_GT(passed, 10);
}

}  // namespace
