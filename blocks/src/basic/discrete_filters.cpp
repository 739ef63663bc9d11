// discrete.integrator, discrete.filter1, discrete.filter2.
#include <algorithm>
#include <cmath>

#include "basic.hpp"
#include "basic_math.hpp"

namespace plcrt::basic {
namespace {

using std::size_t;
inline size_t us(int i) { return static_cast<size_t>(i); }

// Discrete-time integrator y ~ initial + K int_{t_0}^{t_k} u dt, by one of three rules:
//   forward Euler:  y_k = v_k,                      v_{k+1} = sat(v_k + K dt u_k)   (no feedthrough)
//   backward Euler: y_k = sat(v_k + K dt u_k),      v_{k+1} = y_k
//   trapezoidal:    y_k = sat(v_k + K dt/2 (u_k + u_{k-1})), v_{k+1} = y_k
// with v_0 = initial, and on the first scan after start or reset the increment of the backward
// and trapezoidal rules is zero (no u_{-1} exists), so all three give y_0 = initial and the
// trapezoidal rule is exact for inputs linear in t. Clamping the state itself at the limits is
// the anti-windup: the integral never runs past a limit, so it leaves it as soon as u reverses.
// State: x = [v (width), u_prev (width), reset_prev]; w = [first-sample flag].
class Integrator final : public Block {
 public:
  enum class Method { Forward, Backward, Trapezoidal };
  Integrator(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), k_(p.real("gain")), init_(p.real("initial")),
        limited_(p.boolean("limited")), lo_(p.real("lower")), hi_(p.real("upper")), dt_(c.period) {
    const std::string& m = p.text("method");
    method_ = m == "forward_euler" ? Method::Forward : m == "backward_euler" ? Method::Backward : Method::Trapezoidal;
    if (limited_) {
      if (!(lo_ < hi_))
        d.error(p.mark("lower"), blk::where(c) + ": 'lower' (" + std::to_string(lo_) + ") must be below 'upper' (" +
                                     std::to_string(hi_) + ")");
      else if (init_ < lo_ || init_ > hi_)
        d.error(p.mark("initial"), blk::where(c) + ": 'initial' (" + std::to_string(init_) +
                                       ") lies outside the limits [" + std::to_string(lo_) + ", " + std::to_string(hi_) + "]");
    }
    const int u = add_input("u", width_);
    if (p.boolean("reset_port")) reset_ = add_input("reset", 1, "", "rising above 0.5 resets the output to `initial`");
    add_output("y", width_);
    if (method_ == Method::Forward) set_feedthrough(0, reset_ >= 0 ? std::vector<int>{reset_} : std::vector<int>{});
    else set_feedthrough(0, reset_ >= 0 ? std::vector<int>{u, reset_} : std::vector<int>{u});
    declare_state({{"y", width_}, {"u_prev", width_}, {"reset_prev", 1}}, {{"first", 1}});
  }
  void initialize(State s) const override {
    for (int e = 0; e < width_; ++e) {
      s.x[us(e)] = init_;
      s.x[us(width_ + e)] = 0.0;
    }
    s.x[us(2 * width_)] = 0.0;
    s.w[0] = 1;
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    const bool reset = reset_edge(u, x.x);
    for (int e = 0; e < width_; ++e) y[0][us(e)] = reset ? init_ : value(u, x, e);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    const bool reset = reset_edge(u, x.x);
    for (int e = 0; e < width_; ++e) {
      double next;
      if (reset) next = method_ == Method::Forward ? sat(init_ + k_ * dt_ * u[0][us(e)]) : init_;
      else if (method_ == Method::Forward) next = sat(x.x[us(e)] + k_ * dt_ * u[0][us(e)]);
      else next = value(u, ConstState{x.x, x.w}, e);
      x.x[us(e)] = next;
      x.x[us(width_ + e)] = u[0][us(e)];
    }
    if (reset_ >= 0) x.x[us(2 * width_)] = u[us(reset_)][0];
    // The scan after start-up or a reset restarts the rule: y = initial in it (no u_{-1}), and
    // from the next scan on the increments use that scan's u as the previous sample.
    x.w[0] = 0;
  }

 private:
  bool reset_edge(In u, std::span<const double> x) const {
    return reset_ >= 0 && u[us(reset_)][0] > 0.5 && !(x[us(2 * width_)] > 0.5);
  }
  double sat(double v) const { return limited_ ? std::min(std::max(v, lo_), hi_) : v; }
  // Output of element e without reset.
  double value(In u, ConstState x, int e) const {
    const double v = x.x[us(e)];
    if (method_ == Method::Forward || x.w[0] != 0) return v;
    if (method_ == Method::Backward) return sat(v + k_ * dt_ * u[0][us(e)]);
    return sat(v + k_ * dt_ * 0.5 * (u[0][us(e)] + x.x[us(width_ + e)]));
  }
  int width_;
  double k_, init_;
  bool limited_;
  double lo_, hi_, dt_;
  Method method_ = Method::Trapezoidal;
  int reset_ = -1;
};

// First-order low-pass K/(tau s + 1), exact for a zero-order-held input:
//   x_{k+1} = a x_k + (1 - a) K u_k,  a = exp(-dt/tau),  y_k = x_k.
// Chosen over Tustin because the executor latches inputs once per scan (they are piecewise
// constant, exactly what ZOH assumes), the pole maps exactly (a = e^{-dt/tau}, stable for every
// dt), the step response matches the continuous one at every sample, and there is no direct
// feedthrough, so the filter can sit inside a feedback loop.
class Filter1 final : public Block {
 public:
  Filter1(const ParamSet& p, const BlockContext& c, Diagnostics&)
      : width_(static_cast<int>(p.integer("width"))), k_(p.real("gain")), tau_(p.real("tau")), init_(p.real("initial")),
        dt_(c.period) {
    a_ = std::exp(-dt_ / tau_);
    add_input("u", width_);
    add_output("y", width_);
    set_no_feedthrough();
    declare_state({{"y", width_}});
  }
  void initialize(State s) const override { std::fill(s.x.begin(), s.x.end(), init_); }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = x.x[us(e)];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) x.x[us(e)] = a_ * x.x[us(e)] + (1.0 - a_) * k_ * u[0][us(e)];
  }
  std::vector<std::pair<std::string, std::string>> derived() const override { return {{"a", std::to_string(a_)}}; }

 private:
  int width_;
  double k_, tau_, init_, dt_, a_ = 0;
};

// Filtered backward difference, the discrete form of s / (tau s + 1):
//   y_k = a y_{k-1} + (1 - a) (u_k - u_{k-1}) / h,  a = exp(-h/tau)  (a = 0 when tau = 0),
// i.e. the rate (u_k - u_{k-1})/h through the ZOH first-order low-pass of discrete.filter1. The
// first scan (no u_{-1}) gives y_0 = 0, so a loop starting away from zero sees no derivative kick.
// Direct feedthrough from u (the difference uses u_k). State x = [y_prev, u_prev] per element,
// w = [first-scan flag].
class Derivative final : public Block {
 public:
  Derivative(const ParamSet& p, const BlockContext& c, Diagnostics&)
      : width_(static_cast<int>(p.integer("width"))), tau_(p.real("tau")), dt_(c.period) {
    a_ = tau_ > 0 ? std::exp(-dt_ / tau_) : 0.0;
    add_input("u", width_);
    add_output("y", width_);
    declare_state({{"y", width_}, {"u_prev", width_}}, {{"first", 1}});
  }
  void initialize(State s) const override {
    std::fill(s.x.begin(), s.x.end(), 0.0);
    s.w[0] = 1;
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = value(u, x, e);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) {
      x.x[us(e)] = value(u, ConstState{x.x, x.w}, e);
      x.x[us(width_ + e)] = u[0][us(e)];
    }
    x.w[0] = 0;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override { return {{"a", std::to_string(a_)}}; }

 private:
  double value(In u, ConstState x, int e) const {
    if (x.w[0]) return 0.0;
    const double rate = (u[0][us(e)] - x.x[us(width_ + e)]) / dt_;
    return a_ * x.x[us(e)] + (1.0 - a_) * rate;
  }
  int width_;
  double tau_, dt_, a_ = 0;
};

// Second-order low-pass wn^2/(s^2 + 2 zeta wn s + wn^2), exact ZOH discretisation (see
// math::zoh_second_order): x = [y, dy/dt], x_{k+1} = Phi x_k + Gamma u_k, y_k = x_k[0].
// ZOH rather than Tustin for the reasons given at Filter1; besides, Tustin warps the resonance
// unless prewarped at one frequency, while ZOH maps both poles exactly (z = e^{p dt}).
class Filter2 final : public Block {
 public:
  Filter2(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), init_(p.real("initial")), dt_(c.period) {
    const double wn = p.real("wn");
    if (wn * dt_ > 3.141592653589793)
      d.warning(p.mark("wn"), blk::where(c) + ": wn = " + std::to_string(wn) + " rad/s is above the Nyquist frequency " +
                                  std::to_string(3.141592653589793 / dt_) + " rad/s of the task; the filter will alias");
    z_ = math::zoh_second_order(wn, p.real("zeta"), dt_);
    add_input("u", width_);
    add_output("y", width_);
    set_no_feedthrough();
    declare_state({{"pos_vel", 2 * width_}});  // per element: position, velocity
  }
  void initialize(State s) const override {
    for (int e = 0; e < width_; ++e) {
      s.x[us(2 * e)] = init_;  // at rest at `initial` (the equilibrium for u = initial)
      s.x[us(2 * e + 1)] = 0.0;
    }
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = x.x[us(2 * e)];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) {
      const double p0 = x.x[us(2 * e)], v0 = x.x[us(2 * e + 1)], in = u[0][us(e)];
      x.x[us(2 * e)] = z_.phi[0] * p0 + z_.phi[1] * v0 + z_.gamma[0] * in;
      x.x[us(2 * e + 1)] = z_.phi[2] * p0 + z_.phi[3] * v0 + z_.gamma[1] * in;
    }
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    return {{"phi", "[[" + std::to_string(z_.phi[0]) + ", " + std::to_string(z_.phi[1]) + "], [" +
                        std::to_string(z_.phi[2]) + ", " + std::to_string(z_.phi[3]) + "]]"},
            {"gamma", "[" + std::to_string(z_.gamma[0]) + ", " + std::to_string(z_.gamma[1]) + "]"}};
  }

 private:
  int width_;
  double init_, dt_;
  math::Zoh2 z_;
};

ParamSpec width_param() { return int_param("width", "number of elements of u and y").def("1").at_least(1); }

}  // namespace

void register_discrete_filters(Registry& r) {
  r.add({.name = "discrete.integrator",
         .summary = "Discrete integrator (forward/backward Euler or trapezoidal) with limits and reset.",
         .doc = "y_k ~ initial + gain * integral of u from the first scan. forward_euler: y_k = v_k, "
                "v_{k+1} = sat(v_k + K dt u_k) (no direct feedthrough from u). backward_euler: y_k = sat(v_k + K dt u_k). "
                "trapezoidal: y_k = sat(v_k + K dt (u_k + u_{k-1})/2). v_{k+1} = y_k for the last two; v_0 = initial and "
                "y_0 = initial for every method (no increment on the first scan after start or reset), so the "
                "trapezoidal rule is exact for ramps. With `limited`, the state itself is clamped to [lower, upper] "
                "(anti-windup: it leaves the limit as soon as u reverses). With `reset_port`, an input `reset` whose "
                "value rises above 0.5 (edge: previous <= 0.5) sets y to `initial` in that scan and restarts from it.",
         .reference = "Simulink Discrete-Time Integrator (integration methods, saturation, rising reset)",
         .params = {enum_param("method", {"forward_euler", "backward_euler", "trapezoidal"}, "integration rule")
                        .def("trapezoidal"),
                    real_param("gain", "1", "gain K").def("1").tune(),
                    real_param("initial", "1", "initial output and reset value").def("0"),
                    bool_param("limited", "clamp the state to [lower, upper]").def("false"),
                    real_param("lower", "1", "lower limit (with limited)").def("-1").tune(),
                    real_param("upper", "1", "upper limit (with limited)").def("1").tune(),
                    bool_param("reset_port", "add the input `reset` (rising above 0.5 resets)").def("false"),
                    width_param()},
         .example = {{"method", "trapezoidal"}, {"limited", "true"}, {"lower", "-5"}, {"upper", "5"},
                     {"reset_port", "true"}},
         .factory = blk::factory<Integrator>()});
  r.add({.name = "discrete.filter1",
         .summary = "First-order low-pass K/(tau s + 1), exact zero-order-hold discretisation.",
         .doc = "x_{k+1} = a x_k + (1 - a) K u_k, a = exp(-dt/tau), y_k = x_k, x_0 = initial. Exact at the samples "
                "for inputs held constant over a scan (the executor latches inputs per scan), stable for any dt, no "
                "direct feedthrough (usable inside loops). tau and gain are tunable.",
         .reference = "Franklin, Powell, Workman, Digital Control of Dynamic Systems, 3rd ed., sec. 4.3.3 (ZOH equivalent)",
         .params = {real_param("tau", "s", "time constant").above(0).tune(),
                    real_param("gain", "1", "static gain K").def("1").tune(),
                    real_param("initial", "1", "initial output").def("0"), width_param()},
         .example = {{"tau", "20 ms"}},
         .factory = blk::factory<Filter1>()});
  r.add({.name = "discrete.derivative",
         .summary = "Filtered derivative s/(tau s + 1): backward difference through a first-order low-pass.",
         .doc = "y_k = a y_{k-1} + (1 - a) (u_k - u_{k-1})/dt, a = exp(-dt/tau) (tau = 0: the plain backward "
                "difference). y_0 = 0 on the first scan (no previous sample, no kick). Direct feedthrough; tau is "
                "tunable. Use it for the error rate de/dt of a fuzzy gain scheduler (seed 000 §4.1).",
         .reference = "Franklin, Powell, Workman, Digital Control of Dynamic Systems, 3rd ed., sec. 4.3 (backward "
                      "difference), the low-pass as discrete.filter1",
         .params = {real_param("tau", "s", "filter time constant (0 = none)").def("0").at_least(0).tune(),
                    width_param()},
         .example = {{"tau", "5 ms"}},
         .factory = blk::factory<Derivative>()});
  r.add({.name = "discrete.filter2",
         .summary = "Second-order low-pass wn^2/(s^2 + 2 zeta wn s + wn^2), exact zero-order-hold discretisation.",
         .doc = "State x = [y, dy/dt]: x_{k+1} = Phi x_k + Gamma u_k, y_k = x_k[0], Phi = e^{A dt}, "
                "Gamma = int_0^dt e^{As} ds B with A = [[0, 1], [-wn^2, -2 zeta wn]], B = [0, wn^2] (computed once "
                "from the augmented matrix exponential). Starts at rest at `initial`. Poles map exactly "
                "(z = e^{p dt}); no direct feedthrough. A warning is given when wn exceeds the Nyquist frequency pi/dt.",
         .reference = "Franklin, Powell, Workman, Digital Control of Dynamic Systems, sec. 4.3.3; Van Loan, IEEE TAC "
                      "23(3), 1978 (integrals of the matrix exponential)",
         .params = {real_param("wn", "rad/s", "natural frequency").above(0),
                    real_param("zeta", "1", "damping ratio").at_least(0),
                    real_param("initial", "1", "initial output (at rest)").def("0"), width_param()},
         .example = {{"wn", "50 rad/s"}, {"zeta", "0.7"}},
         .factory = blk::factory<Filter2>()});
}

}  // namespace plcrt::basic
