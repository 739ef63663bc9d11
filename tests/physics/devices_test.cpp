// Device models: converter quantization exact to the code (numbers worked out by hand from the
// datasheet spans), encoder counting, the five valve zones of seed 002, hysteresis and dither,
// spool dynamics against the closed-form second-order step response, sensor lag and noise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "plcrt/io/devices/current_valve.hpp"
#include "plcrt/io/devices/daq.hpp"
#include "plcrt/io/devices/mpye.hpp"
#include "plcrt/io/devices/noise.hpp"
#include "plcrt/io/devices/sensors.hpp"
#include "plcrt/io/devices/spool.hpp"

using namespace plcrt::dev;

TEST(Converters, Ni9215CodesAreExact) {
  const Converter a = ni9215_adc();
  EXPECT_NEAR(a.lsb, 317.4e-6, 0.05e-6);  // [S19]: 20.8 V / 2^16
  // 1 V / 317.38 uV = 3150.77 -> code 3151.
  EXPECT_EQ(a.code(1.0), 3151);
  EXPECT_DOUBLE_EQ(a.quantize(1.0), 3151 * 20.8 / 65536.0);
  EXPECT_EQ(a.code(-1.0), -3151);
  bool clipped = false;
  EXPECT_EQ(a.code(10.39, &clipped), 32736);  // 10.39 * 65536 / 20.8 = 32736.49
  EXPECT_FALSE(clipped);
  EXPECT_EQ(a.code(11.0, &clipped), 32767);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(a.code(-11.0, &clipped), -32768);
  EXPECT_TRUE(clipped);
  // Idempotent: a quantized value is its own quantization.
  for (double v = -10.0; v <= 10.0; v += 0.0137) EXPECT_EQ(a.quantize(a.quantize(v)), a.quantize(v));
}

TEST(Converters, Ni9263AndTwelveBitDac) {
  const Converter d = ni9263_dac();
  EXPECT_NEAR(d.lsb, 326.5e-6, 0.05e-6);  // [S20]: 21.4 V / 2^16
  EXPECT_EQ(d.code(5.0), 15312);          // 5 * 65536 / 21.4 = 15312.15
  EXPECT_NEAR(d.max_value(), 10.6997, 1e-4);
  const Converter c = dac12(1.0);
  EXPECT_EQ(c.code(0.55), 2252);  // 0.55 * 4095 = 2252.25
  EXPECT_DOUBLE_EQ(c.quantize(0.55), 2252.0 / 4095.0);
  EXPECT_EQ(c.code(-0.1), 0);
  EXPECT_EQ(c.code(2.0), 4095);
}

TEST(Encoder, CountsEdgesOfOneMicrometre) {
  QuadratureEncoder e;  // 1 um
  EXPECT_EQ(e.count(1.2345678e-3), 1234);
  EXPECT_EQ(e.count(-0.5e-6), -1);
  EXPECT_EQ(e.count(0.0), 0);
  EXPECT_DOUBLE_EQ(e.position(1234), 1234e-6);
  // The error is always in [0, resolution).
  for (double x = 0.0; x < 0.5; x += 0.0123457) {
    const double err = x - e.position(e.count(x));
    EXPECT_GE(err, 0.0);
    EXPECT_LT(err, 1e-6);
  }
}

TEST(CurrentValve, FiveZonesOfSeed002) {
  const CurrentValveParams p;
  EXPECT_EQ(current_zone_target(p, 0.0), 1.0);
  EXPECT_EQ(current_zone_target(p, 0.3), 1.0);
  EXPECT_NEAR(current_zone_target(p, 0.4), 0.5, 1e-12);
  EXPECT_EQ(current_zone_target(p, 0.5), 0.0);
  EXPECT_EQ(current_zone_target(p, 0.55), 0.0);
  EXPECT_EQ(current_zone_target(p, 0.6), 0.0);
  EXPECT_NEAR(current_zone_target(p, 0.7), -0.5, 1e-12);
  EXPECT_EQ(current_zone_target(p, 0.8), -1.0);
  EXPECT_EQ(current_zone_target(p, 1.0), -1.0);
}

namespace {
// Quasi-static sweep 0.30 -> 0.50 -> 0.30 A over 20 s; returns the largest difference of the
// spool position between the up and the down branch at equal command current.
double loop_width(double dither) {
  CurrentValveParams p;
  p.dither_amplitude = dither;
  const double h = 1e-4;
  CurrentValve v(p, h);
  v.reset();
  const int n = 100000;  // 10 s per branch
  std::vector<double> up(101), down(101);
  double t = 0;
  auto run = [&](double i0, double i1, std::vector<double>& rec) {
    for (int k = 0; k <= n; ++k) {
      const double i = i0 + (i1 - i0) * k / n;
      v.step(i, t);
      t += h;
      // Instantaneous samples every 2 mA of command.
      if (k % (n / 100) == 0) rec[static_cast<std::size_t>(std::lround((i - 0.3) / 0.002))] = v.spool();
    }
  };
  run(0.3, 0.5, up);
  run(0.5, 0.3, down);
  double w = 0;
  for (int j = 10; j <= 90; ++j) w = std::max(w, std::abs(up[static_cast<std::size_t>(j)] - down[static_cast<std::size_t>(j)]));
  return w;
}
}  // namespace

TEST(CurrentValve, DitherRemovesTheSolenoidHysteresis) {
  // Play width 40 mA on a 200 mA ramp zone: the branches differ by 40/200 = 0.2 in spool.
  const double without = loop_width(0.0);
  EXPECT_NEAR(without, 0.2, 0.01);
  // 30 mA of 50 Hz dither sweeps the 20 mA half-play every period: the armature follows the mean;
  // what is left is the filtered 50 Hz ripple (|H| ~ 0.1 of 30 mA / 200 mA ~ 0.015).
  const double with = loop_width(0.030);
  EXPECT_LT(with, 0.05);
}

TEST(Spool, StepResponseIsTheSecondOrderClosedForm) {
  const SpoolDynamics d{100.0, 0.7};
  const double h = 1e-4;
  Spool s(d, h);
  s.reset();
  const double wd = d.omega * std::sqrt(1 - d.zeta * d.zeta);
  for (int k = 1; k <= 1000; ++k) {
    s.step(0.5);
    const double t = k * h;
    const double y = 0.5 * (1 - std::exp(-d.zeta * d.omega * t) *
                                    (std::cos(wd * t) + d.zeta / std::sqrt(1 - d.zeta * d.zeta) * std::sin(wd * t)));
    ASSERT_NEAR(s.position(), y, 1e-9) << "t = " << t;
  }
}

TEST(Mpye, CentreLeaksOnlyAndTenVoltsOpensPtoA) {
  const MpyeParams p;
  MpyeValve v(p, 1e-4);
  v.reset();
  auto ports = v.ports();
  EXPECT_DOUBLE_EQ(ports.pa.C, p.flow.leak_supply * p.flow.C_max);
  EXPECT_DOUBLE_EQ(ports.ar.C, p.flow.leak_exhaust * p.flow.C_max);
  for (int i = 0; i < 2000; ++i) v.step(10.0);
  ports = v.ports();
  EXPECT_DOUBLE_EQ(v.spool(), 1.0);
  EXPECT_DOUBLE_EQ(ports.pa.C, p.flow.C_max);
  EXPECT_DOUBLE_EQ(ports.br.C, p.flow.C_max);
  EXPECT_EQ(ports.pb.C, 0.0);  // covered land sealed at full travel
  // Half way through the leak band the covered lands leak half.
  const auto half = valve_ports(p.flow, 0.5 * p.flow.leak_band);
  EXPECT_NEAR(half.pb.C, 0.5 * p.flow.leak_supply * p.flow.C_max, 1e-20);
  // Command saturates at 0 / 10 V.
  EXPECT_EQ(MpyeValve::target(p, 12.0), 1.0);
  EXPECT_EQ(MpyeValve::target(p, -1.0), -1.0);
  // Overlap: 5.05 V (s = 0.01 < overlap 0.02) still closed.
  EXPECT_EQ(valve_opening(p.flow, MpyeValve::target(p, 5.05)), 0.0);
  EXPECT_GT(valve_opening(p.flow, MpyeValve::target(p, 5.2)), 0.0);
}

TEST(PressureSensor, RiseTimeAndScaling) {
  PressureSensorParams sp;
  sp.noise_sigma = 0.0;
  const double h = 1e-5;
  PressureSensor s(sp, h);
  s.reset(101325.0);
  Noise n(1);
  bool oor = false;
  double t10 = -1, t90 = -1;
  for (int k = 1; k <= 2000; ++k) {
    s.step(101325.0 + 5e5);
    const double rel = (s.pressure(s.voltage(n, oor)) - 101325.0) / 5e5;
    if (t10 < 0 && rel >= 0.1) t10 = k * h;
    if (t90 < 0 && rel >= 0.9) t90 = k * h;
  }
  EXPECT_NEAR(t90 - t10, 3e-3, 2e-5);  // SPAU rise time [S26]
  EXPECT_NEAR(s.voltage(n, oor), 5.0, 1e-5);  // 5 bar relative on 0-10 bar -> 5 V
  EXPECT_FALSE(oor);
  s.reset(101325.0 + 12e5);
  EXPECT_EQ(s.voltage(n, oor), 10.0);
  EXPECT_TRUE(oor);
}

TEST(Noise, SeededRepeatableAndNormal) {
  Noise a(7), b(7);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.normal();
    ASSERT_EQ(x, b.normal());
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
  const double first = [] { Noise c(7); return c.normal(); }();
  a.reset();
  EXPECT_EQ(a.normal(), first);
}

TEST(TemperatureSensor, OffsetWithinClassAAndQuantized) {
  TemperatureSensorParams tp;
  for (std::uint64_t seed = 1; seed < 50; ++seed) {
    Noise n(seed);
    TemperatureSensor t(tp);
    t.reset(n, 298.15);
    EXPECT_LE(std::abs(t.offset()), 0.15 + 0.002 * 25.0 + 1e-12);  // IEC 60751 class A at 25 degC
    const double r = t.read(298.15, n);
    EXPECT_NEAR(std::round(r / 0.01) * 0.01, r, 1e-9);
  }
}
