// valve.* signal blocks against the formulas of seed 002 §3.2 written out here, the dead zone's
// definition (D(inverse(v)) = v) and hand-computed DAC codes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "harness.hpp"
#include "plcrt/blocks/math/valve_signal.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;

namespace {

TEST(DeadzoneComp, ChoosesDzByDirectionAndSwapsAboveThreshold) {
  BlockHarness b("valve.deadzone_comp", {{"DZl", "-0.35"}, {"DZr", "0.3"}, {"v_th", "0.02"}, {"u_tol", "0.01"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  struct Case { double u, v, y; };
  const Case cases[] = {
      {0.5, 0.0, 0.5 + 0.3},     // at rest, wants right: DZr
      {-0.5, 0.0, -0.5 - 0.35},  // at rest, wants left: DZl
      {0.5, 0.019, 0.8},         // below the threshold: still by direction
      {0.5, 0.05, 0.5 - 0.35},   // moving right fast: DZl
      {-0.5, -0.05, -0.5 + 0.3}, // moving left fast: DZr
      {0.005, 0.0, 0.005},       // inside u_tol: nothing added
  };
  for (const auto& c : cases) {
    b.set_input(0, c.u);
    b.set_input(1, c.v);
    ASSERT_EQ(b.step(), BlockStatus::Ok);
    EXPECT_DOUBLE_EQ(b.y(), c.y) << "u=" << c.u << " v=" << c.v;
    EXPECT_DOUBLE_EQ(b.y(1), c.y - c.u);
  }
}

TEST(InverseDeadzone, DeadzoneOfInverseIsIdentity) {
  const double bl = -0.4, br = 0.3, ml = 1.1, mr = 0.9;
  BlockHarness b("valve.inverse_deadzone", {{"b_l", "-0.4"}, {"b_r", "0.3"}, {"m_l", "1.1"}, {"m_r", "0.9"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-5.0, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const double v = dist(rng);
    b.set_input(0, v);
    b.step();
    EXPECT_NEAR(plcrt::valvem::deadzone(b.y(), bl, br, ml, mr), v, 1e-12);
  }
  b.set_input(0, 0.0);
  b.step();
  EXPECT_EQ(b.y(), 0.0);
  // Hand values: v = 0.9 -> 0.9/0.9 + 0.3 = 1.3; v = -1.1 -> -1 - 0.4 = -1.4.
  b.set_input(0, 0.9);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), 1.3);
  b.set_input(0, -1.1);
  b.step();
  EXPECT_DOUBLE_EQ(b.y(), -1.4);
}

TEST(InverseDeadzone, SmoothingIsContinuousAndExactOutside) {
  BlockHarness b("valve.inverse_deadzone", {{"b_l", "-0.4"}, {"b_r", "0.3"}, {"smooth", "0.1"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  double prev = -1e9;
  for (int i = -300; i <= 300; ++i) {
    const double v = i * 1e-3;
    b.set_input(0, v);
    b.step();
    if (prev > -1e9) { EXPECT_LT(std::abs(b.y() - prev), 0.01); }  // no jump of b_r - b_l = 0.7
    if (std::abs(v) >= 0.1) { EXPECT_NEAR(plcrt::valvem::deadzone(b.y(), -0.4, 0.3, 1, 1), v, 1e-12); }
    prev = b.y();
  }
}

TEST(InverseDeadzone, RejectsCrossedBreakPoints) {
  const std::string e = plcrt::testing::build_errors("valve.inverse_deadzone", {{"b_l", "0.5"}, {"b_r", "0.1"}});
  EXPECT_NE(e.find("need b_l <= b_r"), std::string::npos) << e;
}

TEST(Dither, ExactSamplesOfFiftyHertzAtOneKilohertz) {
  // y_k = u + A sin(2 pi 50 k 0.001) = u + A sin(pi k / 10): period 20 samples.
  BlockHarness b("valve.dither", {{"amplitude", "0.2"}, {"frequency", "50 Hz"}}, 0.001);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 200; ++k) {
    b.set_input(0, 1.5);
    b.step();
    EXPECT_NEAR(b.y(), 1.5 + 0.2 * std::sin(std::numbers::pi * k / 10.0), 1e-14) << k;
  }
  // Known values: k = 5 -> +A, k = 15 -> -A, k = 10 -> 0.
  EXPECT_NEAR(1.5 + plcrt::valvem::dither(5, 0.001, 0.2, 50, 0), 1.7, 1e-15);
  EXPECT_NEAR(plcrt::valvem::dither(15, 0.001, 0.2, 50, 0), -0.2, 1e-15);
  // Long runs: k = 1e9 + 5 is still a crest (the cycle count is reduced before the sine).
  EXPECT_NEAR(plcrt::valvem::dither(1000000005, 0.001, 0.2, 50, 0), 0.2, 1e-9);
}

TEST(Dither, RejectsFrequencyAboveNyquist) {
  const std::string e = plcrt::testing::build_errors("valve.dither", {{"frequency", "600 Hz"}}, 0.001);
  EXPECT_NE(e.find("above the Nyquist frequency"), std::string::npos) << e;
}

TEST(Dac, TwelveBitFullScaleCodes) {
  // 0..10 V, 12 bits, LSB = 10/4095 V.
  BlockHarness b("valve.dac", {{"bits", "12"}, {"v_min", "0 V"}, {"v_max", "10 V"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  struct Case { double v, code, clipped; };
  const Case cases[] = {{0.0, 0, 0}, {10.0, 4095, 0}, {5.0, 2048, 0} /* 2047.5 rounds away from 0 */,
                        {1.0, 410, 0} /* 409.5 */, {2.5, 1024, 0} /* 1023.75 */, {-1.0, 0, 1}, {12.0, 4095, 1}};
  for (const auto& c : cases) {
    b.set_input(0, c.v);
    b.step();
    EXPECT_EQ(b.y(0), c.code) << c.v;
    EXPECT_NEAR(b.y(1), c.code * 10.0 / 4095.0, 1e-12);
    EXPECT_EQ(b.y(2), c.clipped);
  }
}

TEST(Dac, RoundingModes) {
  plcrt::valvem::DacConfig c;  // 12 bit 0..10 V; 1.0 V = 409.5 LSB
  using R = plcrt::valvem::Rounding;
  const std::pair<R, double> want[] = {{R::Nearest, 410}, {R::NearestEven, 410}, {R::Floor, 409}, {R::Ceil, 410},
                                       {R::TowardZero, 409}};
  for (auto [r, code] : want) {
    c.rounding = r;
    EXPECT_EQ(plcrt::valvem::dac_code(c, 1.0, nullptr), code);
  }
  c.rounding = R::NearestEven;  // 3.0 V = 1228.5 LSB -> 1228 (even)
  EXPECT_EQ(plcrt::valvem::dac_code(c, 3.0, nullptr), 1228);
  c.rounding = R::Nearest;
  EXPECT_EQ(plcrt::valvem::dac_code(c, 3.0, nullptr), 1229);
}

TEST(Dac, Ni9263SixteenBitBipolar) {
  // +-10 V, binary LSB = 20/65536 = 305.17578125 uV, signed codes -32768..32767.
  BlockHarness b("valve.dac", {{"bits", "16"}, {"v_min", "-10 V"}, {"v_max", "10 V"}, {"lsb", "binary"},
                               {"signed_codes", "true"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  struct Case { double v, code, clipped; };
  const Case cases[] = {{0.0, 0, 0}, {-10.0, -32768, 0}, {10.0, 32767, 1}, {1.0, 3277, 0} /* 3276.8 */,
                        {-1.0, -3277, 0}, {20.0 / 65536.0, 1, 0}};
  for (const auto& c : cases) {
    b.set_input(0, c.v);
    b.step();
    EXPECT_EQ(b.y(0), c.code) << c.v;
    EXPECT_DOUBLE_EQ(b.y(1), -10.0 + (c.code + 32768) * (20.0 / 65536.0));
    EXPECT_EQ(b.y(2), c.clipped) << c.v;
  }
  EXPECT_DOUBLE_EQ(-10.0 + 65535 * 20.0 / 65536.0, 9.999694824218750);
}

TEST(Dac, CodeToVoltsRoundTrip) {
  BlockHarness to("valve.dac", {{"bits", "8"}, {"v_min", "-5 V"}, {"v_max", "5 V"}});
  BlockHarness back("valve.dac", {{"bits", "8"}, {"v_min", "-5 V"}, {"v_max", "5 V"}, {"direction", "code_to_volts"}});
  ASSERT_TRUE(to.ok() && back.ok()) << to.errors() << back.errors();
  for (int code = 0; code < 256; ++code) {
    back.set_input(0, code);
    back.step();
    EXPECT_NEAR(back.y(0), -5.0 + code * 10.0 / 255.0, 1e-12);
    to.set_input(0, back.y(0));
    to.step();
    EXPECT_EQ(to.y(0), code);
  }
}

TEST(Dac, NonFiniteInputGivesCodeOfZeroVolts) {
  BlockHarness b("valve.dac", {{"bits", "16"}, {"v_min", "-10 V"}, {"v_max", "10 V"}, {"lsb", "binary"}});
  b.set_input(0, std::nan(""));
  EXPECT_EQ(b.step(), BlockStatus::NonFiniteInput);
  EXPECT_EQ(b.y(0), 32768);
}

TEST(DirectionOffset, OffsetsByDirectionWithBlend) {
  BlockHarness b("valve.direction_offset", {{"offset_pos", "0.25"}, {"offset_neg", "-0.3"}, {"band", "0.05"},
                                            {"bias", "5"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  const std::pair<double, double> cases[] = {{1.0, 6.25}, {-1.0, 3.7}, {0.0, 5.0}, {0.025, 5.025 + 0.125},
                                             {-0.025, 4.975 - 0.15}};
  for (auto [u, y] : cases) {
    b.set_input(0, u);
    b.step();
    EXPECT_NEAR(b.y(), y, 1e-12) << u;
  }
}

}  // namespace
