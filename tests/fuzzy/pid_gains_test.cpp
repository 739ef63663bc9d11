// fuzzy.pid_gains: the decided table cells (seed 000 Tables 2-4, defects), the scheduler's values
// at points where a single rule fires (hand-computed centroids of the output triangles), the
// incremental update of eq (28) with its bound, and the fault on non-finite input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "harness.hpp"
#include "plcrt/blocks/fuzzy/pid_gains.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using namespace plcrt::fuzzy;

TEST(FuzzyPidTables, DecidedCellsArePinned) {
  // Table 2 NB row: the classic row (the extraction lost its first cell and shifted the rest).
  const PidTable& kp = dkp_table();
  const std::array<std::string, 7> nb = {"PB", "PB", "PM", "PM", "PS", "ZO", "ZO"};
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(kp[0][j], nb[j]) << j;
  // Table 3 PS row, de = ZO: PS (extraction: NS).
  EXPECT_STREQ(dki_table()[4][3], "PS");
  // Table 4: classic table; NB row restored, rows ZO..PB as extracted.
  const std::array<std::string, 7> kd_nb = {"PS", "NS", "NB", "NB", "NB", "NM", "PS"};
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(dkd_table()[0][j], kd_nb[j]) << j;
  const std::array<std::string, 7> kd_pm = {"PB", "NS", "PS", "PS", "PS", "PS", "PB"};  // paper row PM verbatim
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(dkd_table()[5][j], kd_pm[j]) << j;
  // Every cell names a term.
  for (const PidTable* t : {&dkp_table(), &dki_table(), &dkd_table()})
    for (const auto& row : *t)
      for (const char* c : row) EXPECT_NE(std::find_if(kPidTerms.begin(), kPidTerms.end(),
                                                       [&](const char* k) { return std::string(k) == c; }),
                                          kPidTerms.end()) << c;
  EXPECT_EQ(pid_gain_fis().rules.size(), 49u);
}

// At e_n = -3, de_n = -3 only rule (NB, NB) fires, fully: dKp = PB, dKi = NB, dKd = PS. The
// centroid of PB = trimf[2/3 1 1] is (2/3 + 1 + 1)/3 = 8/9, of NB -8/9, of PS = trimf[0 1/3 2/3]
// 1/3. Mode absolute: K = K0 + dmax * centroid.
TEST(FuzzyPidGains, SingleRuleCentroidsByHand) {
  BlockHarness h("fuzzy.pid_gains", {{"kp0", "2"}, {"ki0", "0.5"}, {"kd0", "0.1"}, {"dkp_max", "0.9"},
                                     {"dki_max", "0.09"}, {"dkd_max", "0.3"}, {"mode", "absolute"}, {"ge", "10"},
                                     {"gde", "10"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  h.set_input(0, -0.3);  // ge e = -3
  h.set_input(1, -5.0);  // saturates at -3
  ASSERT_EQ(h.step(), BlockStatus::Ok);
  EXPECT_NEAR(h.y(0), 2.0 + 0.9 * 8.0 / 9.0, 1e-14);
  EXPECT_NEAR(h.y(1), 0.5 - 0.09 * 8.0 / 9.0, 1e-14);
  EXPECT_NEAR(h.y(2), 0.1 + 0.3 / 3.0, 1e-14);
  // e_n = 1 (PS), de_n = 0 (ZO): rule (PS, ZO): dKp NS -> -1/3, dKi PS (the decided cell) -> +1/3,
  // dKd ZO -> 0.
  h.set_input(0, 0.1);
  h.set_input(1, 0.0);
  h.step();
  EXPECT_NEAR(h.y(0), 2.0 - 0.9 / 3.0, 1e-14);
  EXPECT_NEAR(h.y(1), 0.5 + 0.09 / 3.0, 1e-14);
  EXPECT_NEAR(h.y(2), 0.1, 1e-14);
}

// Eq (28): K(t) = dK(t) + K(t-1). With a constant single-rule input, kp grows by dkp_max * 8/9
// per scan until it hits the bound; ki falls to its lower bound.
TEST(FuzzyPidGains, IncrementalUpdateOfEq28WithBounds) {
  BlockHarness h("fuzzy.pid_gains", {{"kp0", "1"}, {"ki0", "0.2"}, {"kd0", "0"}, {"dkp_max", "0.09"},
                                     {"dki_max", "0.09"}, {"kp_range", "[0, 1.5]"}, {"ki_range", "[0, 10]"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  h.set_input(0, -3.0);
  h.set_input(1, -3.0);
  for (int k = 0; k < 10; ++k) {
    ASSERT_EQ(h.step(), BlockStatus::Ok);
    EXPECT_NEAR(h.y(0), std::min(1.5, 1.0 + (k + 1) * 0.08), 1e-12) << k;
    EXPECT_NEAR(h.y(1), std::max(0.0, 0.2 - (k + 1) * 0.08), 1e-12) << k;
  }
  // Zero error and rate: rule (ZO, ZO) only, all increments ZO (centroid 0): gains hold.
  h.set_input(0, 0.0);
  h.set_input(1, 0.0);
  h.step();
  EXPECT_NEAR(h.y(0), 1.5, 1e-12);
  EXPECT_NEAR(h.y(1), 0.0, 1e-12);
}

// dKi along de = 0 is odd in e (the ZO column with the decided PS cell is antisymmetric).
TEST(FuzzyPidGains, KiColumnAntisymmetric) {
  Engine e(pid_gain_fis());
  for (double x = 0.05; x <= 3.0; x += 0.1) {
    const auto p = e({x, 0.0}), m = e({-x, 0.0});
    EXPECT_NEAR(p[1], -m[1], 1e-12) << x;
    EXPECT_GT(p[1], 0.0) << x;  // no dip for small positive errors
  }
}

TEST(FuzzyPidGains, NonFiniteInputFaultsAndHolds) {
  BlockHarness h("fuzzy.pid_gains", {{"kp0", "1"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  h.set_input(0, -3.0);
  h.set_input(1, -3.0);
  h.step();
  const double kp = h.y(0);
  h.set_input(0, std::nan(""));
  EXPECT_EQ(h.step(), BlockStatus::NonFiniteInput);
  EXPECT_EQ(h.y(0), kp);
  h.set_input(0, 0.0);
  h.set_input(1, 0.0);
  EXPECT_EQ(h.step(), BlockStatus::Ok);
  EXPECT_NEAR(h.y(0), kp, 1e-12);  // state was not corrupted by the NaN scan
}

TEST(FuzzyPidGains, BadRangesReported) {
  const std::string e = plcrt::testing::build_errors("fuzzy.pid_gains", {{"kp0", "20"}, {"ki_range", "[3, 1]"}});
  EXPECT_NE(e.find("'kp0' = 20.000000 lies outside 'kp_range'"), std::string::npos) << e;
  EXPECT_NE(e.find("'ki_range' must be [min, max] with min <= max"), std::string::npos) << e;
}
