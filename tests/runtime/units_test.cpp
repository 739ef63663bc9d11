#include <gtest/gtest.h>

#include <cmath>

#include "plcrt/runtime/units.hpp"

using plcrt::parse_quantity;

static double q(const std::string& text, const std::string& unit) {
  double v = std::nan("");
  std::string err;
  EXPECT_TRUE(parse_quantity(text, unit, v, err)) << text << ": " << err;
  return v;
}

TEST(Units, ConvertsToSi) {
  EXPECT_DOUBLE_EQ(q("1 ms", "s"), 1e-3);
  EXPECT_DOUBLE_EQ(q("20us", "s"), 20e-6);
  EXPECT_DOUBLE_EQ(q("670 mm", "m"), 0.670);
  EXPECT_DOUBLE_EQ(q("6 bar", "Pa"), 6e5);
  EXPECT_DOUBLE_EQ(q("600 kPa", "Pa"), 6e5);
  EXPECT_DOUBLE_EQ(q("24 degC", "K"), 297.15);
  EXPECT_DOUBLE_EQ(q("180 deg", "rad"), M_PI);
  EXPECT_DOUBLE_EQ(q("3.5 kgf", "N"), 3.5 * 9.80665);
  EXPECT_DOUBLE_EQ(q("50 mm/s", "m/s"), 0.05);
  EXPECT_DOUBLE_EQ(q("2 m/s^2", "m/s^2"), 2.0);
  EXPECT_DOUBLE_EQ(q("11.6 N*s/m", "N*s/m"), 11.6);
  EXPECT_DOUBLE_EQ(q("300 mA", "A"), 0.3);
  EXPECT_DOUBLE_EQ(q("1.5", "s"), 1.5);  // plain numbers are SI
  EXPECT_DOUBLE_EQ(q("-2.5e-3", "m"), -2.5e-3);
  EXPECT_DOUBLE_EQ(q("50 Hz", "Hz"), 50.0);
  EXPECT_DOUBLE_EQ(q("60 rad/s", "rad/s"), 60.0);
}

TEST(Units, RejectsWrongDimensionAndUnknownUnits) {
  double v;
  std::string err;
  EXPECT_FALSE(parse_quantity("5 mm", "s", v, err));
  EXPECT_EQ(err, "unit 'mm' (m) does not fit; expected s (s), e.g. '1 ms', '20 us', '2 s'");
  EXPECT_FALSE(parse_quantity("5 furlong", "m", v, err));
  EXPECT_EQ(err, "unknown unit 'furlong' in '5 furlong'; expected a quantity in m (e.g. '670 mm', '0.06 m')");
  EXPECT_FALSE(parse_quantity("fast", "s", v, err));
  EXPECT_EQ(err, "expected a number with unit s, found 'fast'");
  EXPECT_FALSE(parse_quantity("nan", "1", v, err));
  EXPECT_FALSE(parse_quantity("inf s", "s", v, err));
}
