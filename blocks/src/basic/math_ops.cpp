// Element-wise math blocks: math.product, math.saturation, math.dead_band, math.rate_limiter,
// the unary functions math.abs / sqrt / exp / sin / cos, math.atan2, math.min, math.max.
#include <algorithm>
#include <cmath>

#include "basic.hpp"

namespace plcrt::basic {
namespace {

using std::size_t;
inline size_t us(int i) { return static_cast<size_t>(i); }

// y = op_1(u1) op_2(u2) ...: y starts at 1 and each '*' multiplies by, each '/' divides by, its
// input, element by element. A division by an exact zero is a DomainError (never an Inf).
class Product final : public Block {
 public:
  Product(const ParamSet& p, const BlockContext& c, Diagnostics& d) : width_(static_cast<int>(p.integer("width"))) {
    const std::string& s = p.text("ops");
    if (s.empty())
      d.error(p.mark("ops"), blk::where(c) + ": 'ops' is empty; expected one '*' or '/' per input, like \"**/\"");
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '*' && s[i] != '/') {
        d.error(p.mark("ops"), blk::where(c) + ": 'ops' may hold only '*' and '/', found '" + std::string(1, s[i]) +
                                   "' at position " + std::to_string(i));
        return;
      }
      divide_.push_back(s[i] == '/' ? 1 : 0);
    }
    for (size_t i = 0; i < divide_.size(); ++i) add_input("u" + std::to_string(i + 1), width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    double* out = y[0].data();
    const unsigned char* dv = divide_.data();
    const size_t n = divide_.size();
    for (size_t e = 0, w = us(width_); e < w; ++e) {
      double acc = 1.0;
      for (size_t i = 0; i < n; ++i) {
        const double v = u[i].data()[e];
        if (dv[i]) {
          if (v == 0.0) return BlockStatus::DomainError;
          acc /= v;
        } else {
          acc *= v;
        }
      }
      out[e] = acc;
    }
    return BlockStatus::Ok;
  }

 private:
  int width_;
  std::vector<unsigned char> divide_;  // per input: 1 to divide by it (bytes, not vector<bool>'s bits)
};

// Shared checks of a lower/upper pair; reports at the lower mark.
bool check_order(const ParamSet& p, const char* lo, const char* hi, const BlockContext& c, Diagnostics& d, bool strict) {
  const double a = p.real(lo), b = p.real(hi);
  if (strict ? a < b : a <= b) return true;
  d.error(p.mark(lo), blk::where(c) + ": '" + lo + "' (" + std::to_string(a) + ") must be " + (strict ? "below" : "at most") +
                          " '" + hi + "' (" + std::to_string(b) + ")");
  return false;
}

// y = min(max(u, lower), upper).
class Saturation final : public Block {
 public:
  Saturation(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), lo_(p.real("lower")), hi_(p.real("upper")) {
    check_order(p, "lower", "upper", c, d, false);
    add_input("u", width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = std::min(std::max(u[0][us(e)], lo_), hi_);
    return BlockStatus::Ok;
  }

 private:
  int width_;
  double lo_, hi_;
};

// Simulink Dead Zone: y = 0 for start <= u <= end, u - end above, u - start below.
class DeadBand final : public Block {
 public:
  DeadBand(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), lo_(p.real("start")), hi_(p.real("end")) {
    check_order(p, "start", "end", c, d, false);
    add_input("u", width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) {
      const double v = u[0][us(e)];
      y[0][us(e)] = v > hi_ ? v - hi_ : (v < lo_ ? v - lo_ : 0.0);
    }
    return BlockStatus::Ok;
  }

 private:
  int width_;
  double lo_, hi_;
};

// y_k = y_{k-1} + clamp(u_k - y_{k-1}, -falling dt, rising dt); x = y_{k-1}, x_0 = initial.
class RateLimiter final : public Block {
 public:
  RateLimiter(const ParamSet& p, const BlockContext& c, Diagnostics&)
      : width_(static_cast<int>(p.integer("width"))), rise_(p.real("rising")), fall_(p.real("falling")),
        init_(p.real("initial")), dt_(c.period) {
    add_input("u", width_);
    add_output("y", width_);
    declare_state({{"y_prev", width_}});
  }
  void initialize(State s) const override { std::fill(s.x.begin(), s.x.end(), init_); }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = limit(u[0][us(e)], x.x[us(e)]);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) x.x[us(e)] = limit(u[0][us(e)], x.x[us(e)]);
  }

 private:
  double limit(double u, double prev) const {
    return prev + std::min(std::max(u - prev, -fall_ * dt_), rise_ * dt_);
  }
  int width_;
  double rise_, fall_, init_, dt_;
};

enum class Fn { Abs, Sqrt, Exp, Sin, Cos };

// y = f(u) element-wise. sqrt of a negative input is a DomainError; exp overflowing to Inf is
// caught by the executor's output check (NonFiniteOutput).
class Unary final : public Block {
 public:
  Unary(Fn f, const ParamSet& p) : fn_(f), width_(static_cast<int>(p.integer("width"))) {
    add_input("u", width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) {
      const double v = u[0][us(e)];
      double r = 0;
      switch (fn_) {
        case Fn::Abs: r = std::abs(v); break;
        case Fn::Sqrt:
          if (v < 0) return BlockStatus::DomainError;
          r = std::sqrt(v);
          break;
        case Fn::Exp: r = std::exp(v); break;
        case Fn::Sin: r = std::sin(v); break;
        case Fn::Cos: r = std::cos(v); break;
      }
      y[0][us(e)] = r;
    }
    return BlockStatus::Ok;
  }

 private:
  Fn fn_;
  int width_;
};

template <Fn F>
BlockFactory unary_factory() {
  return [](const ParamSet& p, const BlockContext&, Diagnostics&) -> std::unique_ptr<Block> {
    return std::make_unique<Unary>(F, p);
  };
}

// y = atan2(y_in, x_in) in (-pi, pi]; atan2(0, 0) = 0 (C library convention).
class Atan2 final : public Block {
 public:
  Atan2(const ParamSet& p, const BlockContext&, Diagnostics&) : width_(static_cast<int>(p.integer("width"))) {
    add_input("y", width_);
    add_input("x", width_);
    add_output("angle", width_, "rad");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = std::atan2(u[0][us(e)], u[1][us(e)]);
    return BlockStatus::Ok;
  }

 private:
  int width_;
};

// y = ||u||_2 over the elements of u, as the overall error e_3D = sqrt(ex^2 + ey^2 + ez^2) of
// seed 000 eq (34). std::hypot is not used for more than 3 elements; the plain sum of squares is
// exact enough for the positions and errors this is meant for (no overflow below 1e150).
class Norm final : public Block {
 public:
  Norm(const ParamSet& p, const BlockContext&, Diagnostics&) : width_(static_cast<int>(p.integer("width"))) {
    add_input("u", width_);
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    double s = 0.0;
    for (int e = 0; e < width_; ++e) s += u[0][us(e)] * u[0][us(e)];
    y[0][0] = std::sqrt(s);
    return BlockStatus::Ok;
  }

 private:
  int width_;
};

// n >= 2 inputs: element-wise min/max across them. n = 1: the min/max over the elements of the
// one input (a scalar output), as Simulink's MinMax with one input.
class MinMax final : public Block {
 public:
  MinMax(bool is_max, const ParamSet& p) : max_(is_max) {
    n_ = static_cast<int>(p.integer("inputs"));
    width_ = static_cast<int>(p.integer("width"));
    for (int i = 0; i < n_; ++i) add_input("u" + std::to_string(i + 1), width_);
    add_output("y", n_ == 1 ? 1 : width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    if (n_ == 1) {
      double r = u[0][0];
      for (int e = 1; e < width_; ++e) r = pick(r, u[0][us(e)]);
      y[0][0] = r;
      return BlockStatus::Ok;
    }
    for (int e = 0; e < width_; ++e) {
      double r = u[0][us(e)];
      for (int i = 1; i < n_; ++i) r = pick(r, u[us(i)][us(e)]);
      y[0][us(e)] = r;
    }
    return BlockStatus::Ok;
  }

 private:
  double pick(double a, double b) const { return max_ ? std::max(a, b) : std::min(a, b); }
  bool max_;
  int n_ = 2, width_ = 1;
};

template <bool IsMax>
BlockFactory minmax_factory() {
  return [](const ParamSet& p, const BlockContext&, Diagnostics&) -> std::unique_ptr<Block> {
    return std::make_unique<MinMax>(IsMax, p);
  };
}

ParamSpec width_param() { return int_param("width", "number of elements of every input and of y").def("1").at_least(1); }

}  // namespace

void register_math_ops(Registry& r) {
  r.add({.name = "math.product",
         .summary = "Element-wise products and quotients: y = u1 * u2 / u3 ... per an ops string.",
         .doc = "One input per character of `ops` (u1, u2, ...): y = 1 op1 u1 op2 u2 ..., where '*' multiplies and "
                "'/' divides, element by element (so ops \"/\" gives 1/u1). A divisor equal to 0 raises DomainError "
                "instead of producing Inf; a non-finite input raises NonFiniteInput.",
         .reference = "Simulink Product block (element-wise mode)",
         .params = {string_param("ops", "one '*' or '/' per input").def("**"), width_param()},
         .example = {{"ops", "**"}, {"width", "2"}},
         .factory = blk::factory<Product>()});
  r.add({.name = "math.saturation",
         .summary = "Clamp to [lower, upper].",
         .doc = "y = min(max(u, lower), upper), element-wise; lower <= upper. Both limits are tunable (the pair must "
                "stay ordered).",
         .reference = "Simulink Saturation block",
         .params = {real_param("lower", "any", "lower limit").def("-1").tune(),
                    real_param("upper", "any", "upper limit").def("1").tune(), width_param()},
         .example = {{"lower", "-2"}, {"upper", "3"}},
         .factory = blk::factory<Saturation>()});
  r.add({.name = "math.dead_band",
         .summary = "Dead zone: 0 inside [start, end], shifted by the edge outside.",
         .doc = "y = 0 for start <= u <= end; y = u - end for u > end; y = u - start for u < start (continuous, "
                "slope 1 outside). start <= end; both tunable.",
         .reference = "Simulink Dead Zone block",
         .params = {real_param("start", "any", "lower edge of the dead zone").def("-0.5").tune(),
                    real_param("end", "any", "upper edge of the dead zone").def("0.5").tune(), width_param()},
         .example = {{"start", "-0.1"}, {"end", "0.2"}},
         .factory = blk::factory<DeadBand>()});
  r.add({.name = "math.rate_limiter",
         .summary = "Limits how fast the output may rise and fall (units per second).",
         .doc = "y_k = y_{k-1} + min(max(u_k - y_{k-1}, -falling dt), rising dt), with y_{-1} = initial and dt the "
                "period of the block's task. `rising` and `falling` are magnitudes (both >= 0; falling = 2 allows a "
                "decrease of 2 units/s). Direct feedthrough from u; the previous output is the state.",
         .reference = "Simulink Rate Limiter block (discrete, sample-time based)",
         .params = {real_param("rising", "s^-1", "largest rate of increase, units/s").at_least(0).tune(),
                    real_param("falling", "s^-1", "largest rate of decrease (magnitude), units/s").at_least(0).tune(),
                    real_param("initial", "1", "y_{-1}, the output before the first scan").def("0"), width_param()},
         .example = {{"rising", "10"}, {"falling", "5"}},
         .factory = blk::factory<RateLimiter>()});
  struct U {
    const char* name;
    const char* summary;
    const char* doc;
    BlockFactory f;
  };
  const U unary[] = {
      {"math.abs", "Absolute value |u|.", "y = |u|, element-wise.", unary_factory<Fn::Abs>()},
      {"math.sqrt", "Square root.", "y = sqrt(u), element-wise; u < 0 raises DomainError (sqrt(-0) = -0 is allowed).",
       unary_factory<Fn::Sqrt>()},
      {"math.exp", "Exponential e^u.",
       "y = exp(u), element-wise; an overflow to Inf (u > 709.78) is caught as a non-finite output.",
       unary_factory<Fn::Exp>()},
      {"math.sin", "Sine of an angle in rad.", "y = sin(u), u in rad, element-wise.", unary_factory<Fn::Sin>()},
      {"math.cos", "Cosine of an angle in rad.", "y = cos(u), u in rad, element-wise.", unary_factory<Fn::Cos>()},
  };
  for (const auto& f : unary) {
    r.add({.name = f.name,
           .summary = f.summary,
           .doc = std::string(f.doc) + " A non-finite input raises NonFiniteInput.",
           .reference = "C++ <cmath> (IEEE 754 libm)",
           .params = {width_param()},
           .example = {{"width", "2"}},
           .factory = f.f});
  }
  r.add({.name = "math.atan2",
         .summary = "Four-quadrant arctangent atan2(y, x) in rad.",
         .doc = "angle = atan2(y, x) in (-pi, pi], element-wise; atan2(0, 0) = 0. Inputs `y` and `x`, output `angle`.",
         .reference = "C++ std::atan2 (ISO C 7.12.4.4)",
         .params = {width_param()},
         .example = {{"width", "1"}},
         .factory = blk::factory<Atan2>()});
  r.add({.name = "math.norm",
         .summary = "Euclidean norm of a vector: y = sqrt(u_1^2 + ... + u_n^2).",
         .doc = "One input u of `width` elements, one scalar output y = ||u||_2 (e.g. the overall tracking error "
                "e_3D of seed 000 eq (34) from the three Cartesian errors). A non-finite input raises "
                "NonFiniteInput.",
         .reference = "seed 000 eq (34)",
         .params = {int_param("width", "number of elements of u").def("3").at_least(1)},
         .example = {{"width", "3"}},
         .factory = blk::factory<Norm>()});
  for (bool is_max : {false, true}) {
    r.add({.name = is_max ? "math.max" : "math.min",
           .summary = is_max ? "Largest of n inputs (element-wise)." : "Smallest of n inputs (element-wise).",
           .doc = std::string("With inputs >= 2: y_e = ") + (is_max ? "max" : "min") +
                  "(u1_e, u2_e, ...), element-wise over `width` elements. With inputs = 1: y (one element) = the " +
                  (is_max ? "largest" : "smallest") + " element of u1. A non-finite input raises NonFiniteInput.",
           .reference = "Simulink MinMax block",
           .params = {int_param("inputs", "number of inputs u1..un").def("2").at_least(1), width_param()},
           .example = {{"inputs", "3"}, {"width", "2"}},
           .factory = is_max ? minmax_factory<true>() : minmax_factory<false>()});
  }
}

}  // namespace plcrt::basic
