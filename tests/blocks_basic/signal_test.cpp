// Sources, routing and logic blocks; the noise generator against an independent Python
// reimplementation of the reference algorithms (gen_reference.py) and statistical bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "../../blocks/src/basic/basic_math.hpp"
#include "harness.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using plcrt::testing::build_errors;
namespace bm = plcrt::basic::math;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kPi = 3.14159265358979323846;
}  // namespace

TEST(SignalRamp, SlopeAfterStart) {
  BlockHarness b("signal.ramp", {{"slope", "2"}, {"start", "0.1"}, {"initial", "-1"}}, 0.01);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 100; ++k) {
    b.step();
    const double t = k * 0.01;
    ASSERT_NEAR(b.y(), t < 0.1 ? -1.0 : -1.0 + 2 * (t - 0.1), 1e-12) << k;
  }
}

TEST(SignalSine, FormulaAndLongRunPhase) {
  BlockHarness b("signal.sine", {{"amplitude", "2"}, {"frequency", "5 Hz"}, {"phase", "0.3"}, {"bias", "1"}}, 0.001);
  ASSERT_TRUE(b.ok()) << b.errors();
  for (int k = 0; k < 1000; ++k) {
    b.step();
    ASSERT_NEAR(b.y(), 2 * std::sin(2 * kPi * 5 * k * 0.001 + 0.3) + 1, 1e-12) << k;
  }
  // After 10^9 scans (11.6 days at 1 ms) the phase is still exact: t = 1e6 s is a whole number
  // of 5 Hz cycles, so y = 2 sin(0.3) + 1 there.
  BlockHarness late("signal.sine", {{"amplitude", "2"}, {"frequency", "5 Hz"}, {"phase", "0.3"}, {"bias", "1"}}, 1000.0);
  late.step();
  late.step();  // k = 1, t = 1000 s
  EXPECT_NEAR(late.y(), 2 * std::sin(0.3) + 1, 1e-9);
  EXPECT_NE(build_errors("signal.sine", {{"frequency", "600 Hz"}}).find("above the Nyquist frequency 500"), std::string::npos);
}

TEST(SignalSquare, DutyCycle) {
  // 10 Hz at 1 ms: 100 scans per period, 25 high (duty 0.25).
  BlockHarness b("signal.square", {{"amplitude", "3"}, {"frequency", "10 Hz"}, {"duty", "0.25"}, {"bias", "1"}}, 0.001);
  ASSERT_TRUE(b.ok()) << b.errors();
  int high = 0;
  for (int k = 0; k < 1000; ++k) {
    b.step();
    const bool expect_high = (k % 100) < 25;
    ASSERT_DOUBLE_EQ(b.y(), expect_high ? 4.0 : -2.0) << k;
    high += b.y() > 1;
  }
  EXPECT_EQ(high, 250);
  EXPECT_EQ(build_errors("signal.square", {{"frequency", "10 Hz"}, {"duty", "1.5"}}),
            "<test>:2:1: error: parameter 'duty': 1.5 is out of range; expected <= 1\n");
}

TEST(SignalChirp, PhaseFormulaAndScipy) {
  // scipy.signal.chirp(t, f0=1, t1=2, f1=20, method='linear', phi=-90) from gen_reference.py.
  const double ts[] = {0.0, 0.123, 0.5, 1.0, 1.777, 2.0};
  const double scipy[] = {6.123233995736766e-17, 0.9405883026684889, -0.9238795325112864, -1.0, -0.986467657868683,
                          7.352213659340237e-15};
  // dt = 1 ms, so t = 0.123 is tick 123 etc.
  BlockHarness b("signal.chirp", {{"f0", "1 Hz"}, {"f1", "20 Hz"}, {"duration", "2 s"}}, 0.001);
  ASSERT_TRUE(b.ok()) << b.errors();
  std::size_t next = 0;
  for (int k = 0; k <= 3000; ++k) {
    b.step();
    const double t = k * 0.001;
    if (next < 6 && std::abs(t - ts[next]) < 1e-12) {
      EXPECT_NEAR(b.y(), scipy[next], 1e-10) << t;
      ++next;
    }
    // Independent evaluation of the phase formula, and after T the held frequency f1.
    const double ph = t <= 2.0 ? 2 * kPi * (1.0 * t + 19.0 * t * t / 4.0) : 2 * kPi * (21.0 + 20.0 * (t - 2.0));
    ASSERT_NEAR(b.y(), std::sin(ph), 1e-9) << t;
  }
  EXPECT_EQ(next, 6u);
  BlockHarness rep("signal.chirp", {{"f0", "1 Hz"}, {"f1", "20 Hz"}, {"duration", "2 s"}, {"after", "repeat"}}, 0.001);
  for (int k = 0; k < 2500; ++k) rep.step();  // last step at t = 2.499: the sweep at 0.499
  EXPECT_NEAR(rep.y(), std::sin(2 * kPi * (0.499 + 19.0 * 0.499 * 0.499 / 4.0)), 1e-9);
}

TEST(NoiseGenerator, MatchesIndependentReimplementation) {
  // gen_reference.py: Python-integer implementations of the published reference code.
  std::uint64_t x = 42;
  EXPECT_EQ(bm::splitmix64_next(x), 13679457532755275413ULL);
  EXPECT_EQ(bm::splitmix64_next(x), 2949826092126892291ULL);
  EXPECT_EQ(bm::splitmix64_next(x), 5139283748462763858ULL);
  bm::Xoshiro256ss g;
  g.seed(42);
  const std::uint64_t ref[] = {1546998764402558742ULL, 6990951692964543102ULL, 12544586762248559009ULL,
                               17057574109182124193ULL, 18295552978065317476ULL};
  for (auto r : ref) EXPECT_EQ(g.next(), r);
  // Normals: Python uses its libm log, so agreement to a few ulp (det_log is not libm).
  const double normals[] = {-0.7262191382447857, -0.21119691823195985, 0.2216227015035933, 0.5227716877560146,
                            0.46417731016247366, 0.7409788916865562,   1.476249461018415,  0.47075911993601033};
  BlockHarness b("signal.noise", {{"seed", "42"}});
  ASSERT_TRUE(b.ok()) << b.errors();
  for (double n : normals) {
    b.step();
    EXPECT_NEAR(b.y(), n, 1e-15 * 8) << n;
  }
}

TEST(NoiseGenerator, DetLogAgainstLibm) {
  bm::Xoshiro256ss g;
  g.seed(7);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    double v = g.uniform();
    if (v == 0) continue;
    if (i % 3 == 0) v = std::ldexp(v, -static_cast<int>(g.next() % 900));
    const double a = bm::det_log(v), r = std::log(v);
    worst = std::max(worst, std::abs(a - r) / std::max(std::abs(r), 1e-300));
  }
  EXPECT_LT(worst, 1e-15);  // a few ulp relative (the atanh argument carries 1-2 ulp)
  EXPECT_EQ(bm::det_log(1.0), 0.0);
  EXPECT_NEAR(bm::det_log(0x1p-1000), -1000 * std::log(2.0), 1e-12);
}

TEST(SignalNoise, SameSeedBitwiseDifferentSeedDiffers) {
  auto run = [](const char* seed) {
    BlockHarness b("signal.noise", {{"mean", "1"}, {"stddev", "0.5"}, {"seed", seed}, {"width", "3"}});
    std::vector<double> out;
    for (int k = 0; k < 1000; ++k) {
      b.step();
      out.insert(out.end(), b.out().begin(), b.out().end());
    }
    return out;
  };
  const auto a = run("7"), a2 = run("7"), c = run("8");
  ASSERT_EQ(a.size(), 3000u);
  EXPECT_EQ(std::memcmp(a.data(), a2.data(), a.size() * sizeof(double)), 0);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == c[i];
  EXPECT_EQ(same, 0);
  // Reset restarts the identical sequence.
  BlockHarness b("signal.noise", {{"seed", "7"}});
  b.step();
  const double first = b.y();
  b.step();
  b.reset();
  b.step();
  EXPECT_EQ(b.y(), first);
}

TEST(SignalNoise, MeanAndVarianceWithinFourSigma) {
  // n = 100000 draws of N(mu, s^2): the sample mean has sd s/sqrt(n); the sample variance has
  // sd s^2 sqrt(2/(n-1)) (normal theory).
  const double mu = 2.0, s = 0.5;
  const int n = 100000;
  BlockHarness b("signal.noise", {{"mean", "2"}, {"stddev", "0.5"}, {"seed", "12345"}});
  double sum = 0, sum2 = 0;
  std::vector<double> v(n);
  for (int k = 0; k < n; ++k) {
    b.step();
    v[static_cast<std::size_t>(k)] = b.y();
    sum += b.y();
  }
  const double mean = sum / n;
  for (double x : v) sum2 += (x - mean) * (x - mean);
  const double var = sum2 / (n - 1);
  EXPECT_LT(std::abs(mean - mu), 4 * s / std::sqrt(n)) << mean;
  EXPECT_LT(std::abs(var - s * s), 4 * s * s * std::sqrt(2.0 / (n - 1))) << var;
  // Tail fraction beyond 2 sigma: 0.0455 (binomial sd 6.6e-4).
  int tail = 0;
  for (double x : v) tail += std::abs(x - mu) > 2 * s;
  EXPECT_NEAR(tail / static_cast<double>(n), 0.0455003, 4 * 6.6e-4);
}

TEST(SignalMuxDemux, Roundtrip) {
  BlockHarness m("signal.mux", {{"sizes", "[2, 1, 3]"}});
  ASSERT_TRUE(m.ok()) << m.errors();
  EXPECT_EQ(m.block().outputs()[0].size, 6);
  m.set_input(0, {1, 2});
  m.set_input(1, {3});
  m.set_input(2, {4, 5, 6});
  m.step();
  EXPECT_EQ(m.out(), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  BlockHarness d("signal.demux", {{"sizes", "[2, 1, 3]"}});
  ASSERT_TRUE(d.ok()) << d.errors();
  d.set_input(0, m.out());
  d.step();
  EXPECT_EQ(d.out(0), (std::vector<double>{1, 2}));
  EXPECT_EQ(d.out(1), (std::vector<double>{3}));
  EXPECT_EQ(d.out(2), (std::vector<double>{4, 5, 6}));
  EXPECT_EQ(build_errors("signal.mux", {{"sizes", "[2, 0, 1.5]"}}),
            "<test>:1:1: error: block 'b': 'sizes' element 1 is 0.000000; expected a whole number >= 1\n"
            "<test>:1:1: error: block 'b': 'sizes' element 2 is 1.500000; expected a whole number >= 1\n");
  m.set_input(1, {kNaN});
  EXPECT_EQ(m.step(), BlockStatus::NonFiniteInput);
}

TEST(SignalSelector, ZeroBasedIndices) {
  BlockHarness s("signal.selector", {{"width", "4"}, {"indices", "[3, 0, 0]"}});
  ASSERT_TRUE(s.ok()) << s.errors();
  s.set_input(0, {10, 11, 12, 13});
  s.step();
  EXPECT_EQ(s.out(), (std::vector<double>{13, 10, 10}));
  EXPECT_EQ(build_errors("signal.selector", {{"width", "4"}, {"indices", "[1, 4]"}}),
            "<test>:2:1: error: block 'b': 'indices' element 1 is 4; expected 0 .. 3 (0-based, input width 4)\n");
}

TEST(LogicSwitch, SimulinkOrderAndCriteria) {
  BlockHarness s("logic.switch", {{"threshold", "0.5"}, {"width", "2"}});
  ASSERT_TRUE(s.ok()) << s.errors();
  EXPECT_EQ(s.block().inputs()[0].name, "on_true");
  EXPECT_EQ(s.block().inputs()[1].name, "control");
  EXPECT_EQ(s.block().inputs()[2].name, "on_false");
  s.set_input(0, {1, 2});
  s.set_input(2, {3, 4});
  s.set_input(1, 0.6);
  s.step();
  EXPECT_EQ(s.out(), (std::vector<double>{1, 2}));
  s.set_input(1, 0.5);  // not greater
  s.step();
  EXPECT_EQ(s.out(), (std::vector<double>{3, 4}));
  BlockHarness ge("logic.switch", {{"threshold", "0.5"}, {"criterion", "greater_equal"}});
  ge.set_input(0, 1.0);
  ge.set_input(1, 0.5);
  ge.set_input(2, 3.0);
  ge.step();
  EXPECT_EQ(ge.y(), 1.0);
  ge.set_input(2, kNaN);  // even the unselected input faults
  EXPECT_EQ(ge.step(), BlockStatus::NonFiniteInput);
}

TEST(LogicHysteresis, Sequence) {
  BlockHarness h("logic.compare_hysteresis", {{"high", "1"}, {"low", "-1"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  const double u[] = {0, 0.9, 1.0, 1.01, 0.5, -0.99, -1.0, -1.01, 0, 0.99, 2, -3};
  const double y[] = {0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1, 0};
  for (std::size_t k = 0; k < std::size(u); ++k) {
    h.set_input(0, u[k]);
    h.step();
    EXPECT_EQ(h.y(), y[k]) << k;
  }
  BlockHarness on("logic.compare_hysteresis", {{"high", "1"}, {"low", "-1"}, {"initial", "true"}});
  on.step();
  EXPECT_EQ(on.y(), 1.0);
  EXPECT_EQ(build_errors("logic.compare_hysteresis", {{"high", "1"}, {"low", "1"}}),
            "<test>:2:1: error: block 'b': 'low' (1.000000) must be below 'high' (1.000000); the band between them "
            "is the hysteresis\n");
}
