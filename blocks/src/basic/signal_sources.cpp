// Sources: signal.ramp, signal.sine, signal.square, signal.chirp, signal.noise. Time is
// t = k * base period from the executor (never a clock). Periodic sources reduce the phase to
// the fractional number of cycles before multiplying by 2 pi, so they keep full precision after
// hours of scanning.
#include <cmath>

#include "basic.hpp"
#include "basic_math.hpp"

namespace plcrt::basic {
namespace {

using std::size_t;
constexpr double kTwoPi = 6.283185307179586476925;
inline double frac(double c) { return c - std::floor(c); }

// y = initial + slope * max(0, t - start).
class Ramp final : public Block {
 public:
  Ramp(const ParamSet& p, const BlockContext&, Diagnostics&)
      : slope_(p.real("slope")), start_(p.real("start")), init_(p.real("initial")) {
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    y[0][0] = init_ + (si.t > start_ ? slope_ * (si.t - start_) : 0.0);
    return BlockStatus::Ok;
  }

 private:
  double slope_, start_, init_;
};

// y = amplitude sin(2 pi f t + phase) + bias.
class Sine final : public Block {
 public:
  Sine(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : a_(p.real("amplitude")), f_(p.real("frequency")), ph_(p.real("phase")), bias_(p.real("bias")) {
    if (f_ > 0.5 / c.base_period)
      d.warning(p.mark("frequency"), blk::where(c) + ": frequency " + std::to_string(f_) +
                                         " Hz is above the Nyquist frequency " + std::to_string(0.5 / c.base_period) +
                                         " Hz of the base period; the samples alias");
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    y[0][0] = a_ * std::sin(kTwoPi * frac(f_ * si.t) + ph_) + bias_;
    return BlockStatus::Ok;
  }

 private:
  double a_, f_, ph_, bias_;
};

// y = bias + amplitude for the first `duty` fraction of each period, bias - amplitude for the
// rest. A sample within 1e-9 cycles of a switching instant counts as after it, so that
// t = k dt landing on an edge up to rounding switches on that scan.
class Square final : public Block {
 public:
  Square(const ParamSet& p, const BlockContext&, Diagnostics&)
      : a_(p.real("amplitude")), f_(p.real("frequency")), duty_(p.real("duty")), bias_(p.real("bias")) {
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    const double c = f_ * si.t + 1e-9;
    const double ph = c - std::floor(c);
    y[0][0] = bias_ + (ph < duty_ ? a_ : -a_);
    return BlockStatus::Ok;
  }

 private:
  double a_, f_, duty_, bias_;
};

// Linear chirp: f(t) = f0 + (f1 - f0) t / T on [0, T]; phase = 2 pi (f0 t + (f1 - f0) t^2 / (2T)).
// after = hold: for t > T the frequency stays f1 with a continuous phase,
//   phase = 2 pi ((f0 + f1) T / 2 + f1 (t - T)); after = repeat: the sweep restarts at every
// multiple of T (t taken modulo T, a phase jump at each restart).
class Chirp final : public Block {
 public:
  Chirp(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : a_(p.real("amplitude")), f0_(p.real("f0")), f1_(p.real("f1")), T_(p.real("duration")), bias_(p.real("bias")),
        repeat_(p.text("after") == "repeat") {
    const double fmax = std::max(f0_, f1_);
    if (fmax > 0.5 / c.base_period)
      d.warning(p.mark(f1_ >= f0_ ? "f1" : "f0"), blk::where(c) + ": the sweep reaches " + std::to_string(fmax) +
                                                      " Hz, above the Nyquist frequency " +
                                                      std::to_string(0.5 / c.base_period) + " Hz of the base period");
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    y[0][0] = a_ * std::sin(kTwoPi * frac(cycles(si.t))) + bias_;
    return BlockStatus::Ok;
  }

 private:
  double cycles(double t) const {
    if (repeat_) t = std::fmod(t, T_);
    else if (t > T_) return 0.5 * (f0_ + f1_) * T_ + f1_ * (t - T_);
    return f0_ * t + (f1_ - f0_) * t * t / (2.0 * T_);
  }
  double a_, f0_, f1_, T_, bias_;
  bool repeat_;
};

// Seeded Gaussian noise, y = mean + stddev z, z ~ N(0, 1) from math::normal_polar over
// xoshiro256** (see basic_math.hpp): bitwise the same sequence for the same seed on every run and
// platform. The generator state (4 words + spare flag) and the current z values plus the spare
// are the block state, so a diagram rebuilt with carried-over state continues the sequence.
// A new sample per element is drawn in each update of the block's task; y has no inputs.
class Noise final : public Block {
 public:
  Noise(const ParamSet& p, const BlockContext&, Diagnostics&)
      : width_(static_cast<int>(p.integer("width"))), mean_(p.real("mean")), sd_(p.real("stddev")),
        seed_(static_cast<std::uint64_t>(p.integer("seed"))) {
    add_output("y", width_);
    declare_state({{"y", width_}, {"spare", 1}}, {{"rng", 4}, {"has_spare", 1}});
  }
  void initialize(State s) const override {
    math::Xoshiro256ss g;
    g.seed(seed_);
    double spare = 0;
    bool has = false;
    for (int e = 0; e < width_; ++e) s.x[static_cast<size_t>(e)] = math::normal_polar(g, spare, has);
    save(s, g, spare, has);
  }
  BlockStatus output(const ScanInfo&, In, ConstState x, Out y, std::span<double>) const override {
    for (int e = 0; e < width_; ++e) y[0][static_cast<size_t>(e)] = mean_ + sd_ * x.x[static_cast<size_t>(e)];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In, State x) const override {
    math::Xoshiro256ss g;
    for (size_t i = 0; i < 4; ++i) g.s[i] = x.w[i];
    double spare = x.x[static_cast<size_t>(width_)];
    bool has = x.w[4] != 0;
    for (int e = 0; e < width_; ++e) x.x[static_cast<size_t>(e)] = math::normal_polar(g, spare, has);
    save(x, g, spare, has);
  }

 private:
  void save(State s, const math::Xoshiro256ss& g, double spare, bool has) const {
    for (size_t i = 0; i < 4; ++i) s.w[i] = g.s[i];
    s.w[4] = has ? 1 : 0;
    s.x[static_cast<size_t>(width_)] = spare;
  }
  int width_;
  double mean_, sd_;
  std::uint64_t seed_;
};

}  // namespace

void register_signal_sources(Registry& r) {
  r.add({.name = "signal.ramp",
         .summary = "Ramp: initial until `start`, then rising with `slope` per second.",
         .doc = "y = initial + slope * max(0, t - start), t = k * base period.",
         .reference = "Simulink Ramp block",
         .params = {real_param("slope", "s^-1", "rate of rise, units/s").def("1"),
                    real_param("start", "s", "time the ramp starts").def("0").at_least(0),
                    real_param("initial", "any", "output before the start").def("0")},
         .example = {{"slope", "2"}, {"start", "10 ms"}},
         .factory = blk::factory<Ramp>()});
  r.add({.name = "signal.sine",
         .summary = "Sine wave: amplitude sin(2 pi f t + phase) + bias.",
         .doc = "y = amplitude * sin(2 pi frequency t + phase) + bias, t = k * base period; the cycle count f t is "
                "reduced to its fraction before use, so the phase stays exact over long runs. amplitude and bias are "
                "tunable. A warning is given above the Nyquist frequency.",
         .reference = "Simulink Sine Wave block (time-based)",
         .params = {real_param("amplitude", "any", "peak amplitude").def("1").tune(),
                    real_param("frequency", "Hz", "frequency").at_least(0),
                    real_param("phase", "rad", "phase at t = 0").def("0"),
                    real_param("bias", "any", "offset added").def("0").tune()},
         .example = {{"amplitude", "2"}, {"frequency", "5 Hz"}},
         .factory = blk::factory<Sine>()});
  r.add({.name = "signal.square",
         .summary = "Square wave between bias + amplitude and bias - amplitude with a duty cycle.",
         .doc = "With phase fraction p = frac(frequency t): y = bias + amplitude for p < duty, bias - amplitude "
                "otherwise (the high part starts each period at t = n / frequency). Samples within 1e-9 cycles of an "
                "edge count as after it.",
         .reference = "function-generator square wave; Simulink Pulse Generator with a +-amplitude swing",
         .params = {real_param("amplitude", "any", "half the peak-to-peak swing").def("1"),
                    real_param("frequency", "Hz", "frequency").above(0),
                    real_param("duty", "1", "fraction of the period at the high value").def("0.5").range(0, 1),
                    real_param("bias", "any", "mid value").def("0")},
         .example = {{"frequency", "10 Hz"}, {"duty", "0.25"}},
         .factory = blk::factory<Square>()});
  r.add({.name = "signal.chirp",
         .summary = "Linear frequency sweep f0 -> f1 over `duration`, then hold f1 or repeat.",
         .doc = "For 0 <= t <= T: y = amplitude sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))) + bias, the instantaneous "
                "frequency rising linearly from f0 to f1. after = hold: beyond T the frequency stays f1, phase "
                "continuous (2 pi ((f0 + f1) T / 2 + f1 (t - T))). after = repeat: the sweep restarts at every "
                "multiple of T (t mod T).",
         .reference = "linear chirp, e.g. scipy.signal.chirp(method='linear') with phi = -90 deg",
         .params = {real_param("f0", "Hz", "start frequency").at_least(0), real_param("f1", "Hz", "end frequency").at_least(0),
                    real_param("duration", "s", "sweep time T").above(0),
                    real_param("amplitude", "any", "peak amplitude").def("1"),
                    real_param("bias", "any", "offset").def("0"),
                    enum_param("after", {"hold", "repeat"}, "what follows the sweep").def("hold")},
         .example = {{"f0", "1 Hz"}, {"f1", "20 Hz"}, {"duration", "2 s"}},
         .factory = blk::factory<Chirp>()});
  r.add({.name = "signal.noise",
         .summary = "Seeded Gaussian noise, bitwise reproducible across runs and platforms.",
         .doc = "y = mean + stddev z, z ~ N(0, 1): Marsaglia polar method over xoshiro256** seeded by SplitMix64 "
                "(generator written here, not std::normal_distribution, whose output is implementation-defined; the "
                "logarithm is computed from exact IEEE operations). One new sample per element per scan of the "
                "block's task; the generator state is block state. mean and stddev are tunable.",
         .reference = "Blackman & Vigna, ACM TOMS 47(4) 2021 (xoshiro256**); Marsaglia & Bray, SIAM Rev. 6(3) 1964",
         .params = {real_param("mean", "1", "mean").def("0").tune(),
                    real_param("stddev", "1", "standard deviation").def("1").at_least(0).tune(),
                    int_param("seed", "generator seed").def("1").at_least(0),
                    int_param("width", "number of elements (independent draws)").def("1").at_least(1)},
         .example = {{"stddev", "0.1"}, {"seed", "42"}},
         .factory = blk::factory<Noise>()});
}

}  // namespace plcrt::basic
