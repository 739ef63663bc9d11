// emulator.cylinder through the compiler and executor: open-loop valve steps on both presets,
// sensor channels against ground truth (quantization exact, noise bounded), pressures within
// atmosphere..supply, determinism and reset, non-finite commands, parameter errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io_spec.hpp"
#include "plcrt/io/devices/daq.hpp"
#include "plcrt/io/emulator_cylinder.hpp"

using namespace plcrt;
using namespace plcrt::testing;

namespace {
struct CylRig {
  std::unique_ptr<Diagram> d;
  std::unique_ptr<IoHost> host;
  std::unique_ptr<Executor> ex;
  EmulatorCylinder* cyl = nullptr;
};
CylRig rig(const std::string& step_final, std::vector<std::pair<std::string, std::string>> params = {}, double step_time = 0.1,
        const std::string& initial = "5") {
  SpecBuilder b;
  b.block("cmd", "signal.step", {{"time", std::to_string(step_time)}, {"initial", initial}, {"final", step_final}})
      .module("cyl", "emulator.cylinder", params, {{"valve_cmd", "cmd"}});
  Diagnostics d;
  CylRig r;
  r.d = b.compile(d);
  EXPECT_TRUE(r.d) << d.str();
  if (!r.d) return r;
  r.host = std::make_unique<IoHost>();
  EXPECT_TRUE(r.host->bring_up(*r.d, d)) << d.str();
  r.ex = std::make_unique<Executor>(*r.d, *r.host);
  r.cyl = dynamic_cast<EmulatorCylinder*>(r.host->find("cyl"));
  return r;
}
double sig(const CylRig& r, const char* ch, int e = 0) { return signal_value(*r.ex, "cyl", ch, e); }
}  // namespace

TEST(EmulatorCylinder, RestsAtTheCentreEquilibriumWithTheValveCentred) {
  CylRig r = rig("5");
  ASSERT_TRUE(r.ex);
  for (int i = 0; i < 2000; ++i) r.ex->scan();
  EXPECT_EQ(sig(r, "true_velocity"), 0.0);
  EXPECT_DOUBLE_EQ(sig(r, "true_position"), 0.25);
  // Both chambers near the centre equilibrium (seed 000: "both chambers have the same air
  // pressure ... if the proportional servo valve is set to 5 V").
  EXPECT_NEAR(sig(r, "true_p_a"), sig(r, "true_p_b"), 1.0);
  EXPECT_NEAR(sig(r, "true_p_a"), r.cyl->centre_pressure(), 1e3);
  EXPECT_GT(r.cyl->centre_pressure(), 101325.0);
  EXPECT_LT(r.cyl->centre_pressure(), 701325.0);
  EXPECT_EQ(sig(r, "health", 0), 0.0);
}

TEST(EmulatorCylinder, ValveStepMovesTheSliderAndSensorsTrackTheTruth) {
  CylRig r = rig("7.5", {{"seed", "3"}});
  ASSERT_TRUE(r.ex);
  const double ps = 701325.0, pa0 = 101325.0;
  double vmax = 0, pmin = 1e9, pmax = 0;
  const double lsb_p = 20.8 / 65536.0 / 10.0 * 10e5;  // 31.7 Pa per NI 9215 code
  for (int i = 0; i < 1500; ++i) {
    r.ex->scan();
    const double x = sig(r, "true_position"), pos = sig(r, "position");
    // Encoder: exactly a multiple of 1 um, error in [0, 1 um).
    ASSERT_NEAR(pos / 1e-6, std::round(pos / 1e-6), 1e-6);
    ASSERT_GE(x - pos, -1e-12);
    ASSERT_LT(x - pos, 1e-6 + 1e-12);
    // Pressure channels: within noise (sigma 1 kPa, 3 ms lag) of the truth, on the ADC grid.
    const double pa = sig(r, "p_a");
    ASSERT_NEAR((pa - pa0) / lsb_p, std::round((pa - pa0) / lsb_p), 1e-6);
    vmax = std::max(vmax, std::abs(sig(r, "true_velocity")));
    pmin = std::min({pmin, sig(r, "true_p_a"), sig(r, "true_p_b")});
    pmax = std::max({pmax, sig(r, "true_p_a"), sig(r, "true_p_b")});
  }
  EXPECT_NEAR(sig(r, "true_position"), 0.5, 1e-3);  // at the +x end cap
  EXPECT_GT(vmax, 0.3);
  EXPECT_LT(vmax, 2.0);  // a comparable 25 mm band cylinder: 2 m/s max [S48]
  EXPECT_GE(pmin, pa0 * 0.98);
  EXPECT_LE(pmax, ps * 1.02);
  EXPECT_NEAR(sig(r, "p_a"), sig(r, "true_p_a"), 5e3);
  EXPECT_NEAR(sig(r, "true_valve_cmd"), dev::ni9263_dac().quantize(7.5), 0.0);
  RecordProperty("dgc25_max_speed_7v5", std::to_string(vmax));
  std::printf("DGC-25 step 5 -> 7.5 V: max speed %.3f m/s, p in [%.0f, %.0f] Pa\n", vmax, pmin, pmax);
}

TEST(EmulatorCylinder, OppositeCommandsMoveOppositeWays) {
  CylRig up = rig("6.5"), down = rig("3.5");
  ASSERT_TRUE(up.ex && down.ex);
  for (int i = 0; i < 300; ++i) {
    up.ex->scan();
    down.ex->scan();
  }
  EXPECT_GT(sig(up, "true_position"), 0.26);
  EXPECT_LT(sig(down, "true_position"), 0.24);
}

TEST(EmulatorCylinder, OrigaWithTheCurrentValve) {
  // 200 mA: fully open in direction A (+x) per seed 002's zones; 46 kg + 1 kg moving mass.
  CylRig r = rig("0.2", {{"preset", "origa_p210_1200"}, {"valve", "current5"}}, 0.1, "0.55");
  ASSERT_TRUE(r.ex);
  r.ex->scan();
  EXPECT_DOUBLE_EQ(sig(r, "true_position"), 0.6);
  for (int i = 0; i < 100; ++i) r.ex->scan();
  EXPECT_DOUBLE_EQ(sig(r, "true_position"), 0.6);  // closed zone (550 mA) + stiction: at rest
  double vmax = 0;
  for (int i = 0; i < 3000; ++i) {
    r.ex->scan();
    vmax = std::max(vmax, sig(r, "true_velocity"));
  }
  EXPECT_GT(sig(r, "true_position"), 0.9);
  EXPECT_GT(vmax, 0.1);
  EXPECT_DOUBLE_EQ(sig(r, "true_valve_cmd"), dev::dac12(1.0).quantize(0.2));
  std::printf("Origa P210 current valve 200 mA: max speed %.3f m/s\n", vmax);
}

TEST(EmulatorCylinder, BitwiseRerunAfterReset) {
  CylRig r = rig("8", {{"seed", "11"}});
  ASSERT_TRUE(r.ex);
  auto run = [&] {
    r.ex->reset();
    std::vector<double> trace;
    for (int i = 0; i < 800; ++i) {
      r.ex->scan();
      trace.push_back(sig(r, "p_a"));
      trace.push_back(sig(r, "position"));
      trace.push_back(sig(r, "temperature"));
    }
    return trace;
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a, b);
  // A different seed changes the noise, not the physics.
  CylRig o = rig("8", {{"seed", "12"}});
  for (int i = 0; i < 800; ++i) {
    r.ex->scan();
    o.ex->scan();
  }
  r.ex->reset();
  o.ex->reset();
  for (int i = 0; i < 500; ++i) {
    r.ex->scan();
    o.ex->scan();
  }
  EXPECT_EQ(sig(r, "true_position"), sig(o, "true_position"));
  EXPECT_NE(sig(r, "p_a"), sig(o, "p_a"));
}

TEST(EmulatorCylinder, NonFiniteCommandDrivesTheClosedCentre) {
  CylRig r = rig("9", {}, 0.0);
  ASSERT_TRUE(r.ex);
  int s = -1;
  for (std::size_t i = 0; i < r.d->signals().size(); ++i)
    if (r.d->signals()[i].name == "cmd.y") s = static_cast<int>(i);
  ASSERT_GE(s, 0);
  for (int i = 0; i < 50; ++i) r.ex->scan();
  r.ex->force(s, 0, std::numeric_limits<double>::infinity());
  r.ex->scan();
  r.ex->scan();
  EXPECT_DOUBLE_EQ(sig(r, "true_valve_cmd"), dev::ni9263_dac().quantize(5.0));
  EXPECT_EQ(sig(r, "health", 1), 2.0);  // valve_cmd out of range
  EXPECT_EQ(sig(r, "health", 0), 2.0);
}

TEST(EmulatorCylinder, TemperatureChangesFrictionAndFlow) {
  // Warmer: less friction (assumed -0.5 %/K) and less mass flow (sqrt(T0/T)); the breakaway
  // force reported by `plcrt inspect` follows.
  CylRig cold = rig("5", {{"temperature", "10 degC"}}), hot = rig("5", {{"temperature", "40 degC"}});
  ASSERT_TRUE(cold.ex && hot.ex);
  std::string fc, fh;
  for (const auto& [k, v] : cold.cyl->derived()) if (k == "breakaway force fwd/bwd") fc = v;
  for (const auto& [k, v] : hot.cyl->derived()) if (k == "breakaway force fwd/bwd") fh = v;
  EXPECT_EQ(fc, "47.25 / 56.7 N");
  EXPECT_EQ(fh, "40.5 / 48.6 N");
  cold.ex->scan();
  hot.ex->scan();
  EXPECT_NEAR(sig(cold, "temperature"), 283.15, 0.25);
  EXPECT_NEAR(sig(hot, "temperature"), 313.15, 0.3);
}

TEST(EmulatorCylinder, TooFewSubstepsIsReportedWithTheFix) {
  SpecBuilder b(0.002);
  b.block("cmd", "math.constant", {{"value", "[5]"}}).module("cyl", "emulator.cylinder", {{"substeps", "2"}}, {{"valve_cmd", "cmd"}});
  Diagnostics d;
  auto dia = b.compile(d);
  EXPECT_FALSE(dia);
  EXPECT_NE(d.str().find("test.yaml:"), std::string::npos) << d.str();
  EXPECT_NE(d.str().find("raise substeps to 4 or more"), std::string::npos) << d.str();
}

TEST(EmulatorCylinder, BadPresetIsReported) {
  SpecBuilder b;
  b.block("cmd", "math.constant", {{"value", "[5]"}}).module("cyl", "emulator.cylinder", {{"preset", "dgc32"}}, {{"valve_cmd", "cmd"}});
  Diagnostics d;
  EXPECT_FALSE(b.compile(d));
  EXPECT_NE(d.str().find("dgc25_500"), std::string::npos) << d.str();
}
