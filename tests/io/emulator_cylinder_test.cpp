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

TEST(EmulatorCylinder, FrictionAndValveAreSettableAndChecked) {
  auto breakaway = [](const CylRig& r) {
    for (const auto& [k, v] : r.cyl->derived())
      if (k == "breakaway force fwd/bwd") return v;
    return std::string();
  };
  // The preset's (45 / 54 N at 20 degC), a rig's own values, and the envelope's factor on them.
  CylRig preset = rig("5"), own = rig("5", {{"static_friction", "[40 N, 60 N]"}, {"coulomb_friction", "[30 N, 40 N]"}}),
         scaled = rig("5", {{"friction_scale", "1.3"}});
  ASSERT_TRUE(preset.ex && own.ex && scaled.ex);
  EXPECT_EQ(breakaway(preset), "45 / 54 N");
  EXPECT_EQ(breakaway(own), "40 / 60 N");
  EXPECT_EQ(breakaway(scaled), "58.5 / 70.2 N");
  auto fails = [](std::vector<std::pair<std::string, std::string>> params, const std::string& want) {
    SpecBuilder b;
    b.block("cmd", "math.constant", {{"value", "[5]"}}).module("cyl", "emulator.cylinder", params, {{"valve_cmd", "cmd"}});
    Diagnostics d;
    EXPECT_FALSE(b.compile(d));
    EXPECT_NE(d.str().find(want), std::string::npos) << d.str();
  };
  fails({{"static_friction", "[1, 2, 3]"}}, "static_friction has 3 elements; expected [] (the preset's), one value or [forward, backward]");
  fails({{"coulomb_friction", "60 N"}}, "exceeds static_friction [45, 54] N in a direction");
  // A bigger valve moves the slider faster: the HF valve's catalogue conductance against the
  // default [S6] fit, the same 8 V step.
  CylRig fit = rig("8"), hf = rig("8", {{"valve_conductance", "2.75e-8"}});
  ASSERT_TRUE(fit.ex && hf.ex);
  double v_fit = 0.0, v_hf = 0.0;
  for (int i = 0; i < 250; ++i) {
    fit.ex->scan();
    hf.ex->scan();
    v_fit = std::max(v_fit, sig(fit, "true_velocity"));
    v_hf = std::max(v_hf, sig(hf, "true_velocity"));
  }
  EXPECT_GT(v_hf, 1.5 * v_fit);
}

TEST(EmulatorCylinder, EnergyChambersRestAtTheCentreEquilibriumAndMove) {
  CylRig r = rig("7", {{"polytropic", "energy"}});
  ASSERT_TRUE(r.ex);
  // At rest with the valve centred (before the step at 0.1 s) both chambers hold the mass
  // balance's equilibrium.
  for (int i = 0; i < 50; ++i) r.ex->scan();
  EXPECT_NEAR(sig(r, "true_p_a"), r.cyl->centre_pressure(), 1.0);
  for (int i = 0; i < 400; ++i) r.ex->scan();
  EXPECT_GT(sig(r, "true_position"), 0.3);  // and it moves on the step
}
