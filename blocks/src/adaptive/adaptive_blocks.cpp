// adaptive.cross_coupling, adaptive.rls, adaptive.stribeck_comp, filter.butterworth (seed 003).
#include <algorithm>
#include <cmath>

#include "adaptive.hpp"
#include "plcrt/blocks/math/butterworth.hpp"
#include "plcrt/blocks/math/friction.hpp"
#include "plcrt/blocks/math/rls.hpp"

namespace plcrt::adaptive {
namespace {

std::string num(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// Seed 003 eq (12) did not survive extraction. Text: "With the synchronistic error eps = T e, the
// coupling error was expressed as ... where eta is the coupling factor; T is the coupling matrix of
// which the sum of each line is zero". Re-derived from the cross-coupling literature the seed
// cites (D. Sun, "Position synchronization of multiple motion axes with adaptive coupling
// control", Automatica 39 (2003) 997-1005, eq (5): e* = e + beta * integral of the synchronisation
// errors): E = e + eta * integral(T e) dt ('integral', default; the seed's Lyapunov function has
// "synchronous errors with their integral terms"), or E = e + eta T e ('proportional').
class CrossCoupling final : public Block {
 public:
  CrossCoupling(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : t_(p.mat("T")), eta_(p.real("eta")), integral_(p.text("form") == "integral"), h_(c.period) {
    n_ = t_.rows;
    if (t_.rows != t_.cols) {
      d.error(p.mark("T"), blk::where(c) + ": coupling matrix 'T' is " + std::to_string(t_.rows) + "x" +
                               std::to_string(t_.cols) + "; expected a square matrix, one row per axis");
      return;
    }
    for (int i = 0; i < n_; ++i) {
      double s = 0.0, a = 0.0;
      for (int j = 0; j < n_; ++j) {
        s += t_(i, j);
        a += std::abs(t_(i, j));
      }
      if (std::abs(s) > 1e-9 * std::max(1.0, a))
        d.error(p.mark("T"), blk::where(c) + ": row " + std::to_string(i + 1) + " of coupling matrix 'T' sums to " +
                                 num(s) + "; expected every row to sum to 0 (seed 003 eq 12, needed for stability)");
    }
    add_input("e", n_, "", "tracking errors e = x_d - x, one per axis");
    add_input("de", n_, "", "their derivatives");
    const int E = add_output("E", n_, "", "coupling errors");
    const int dE = add_output("dE", n_, "", "derivatives of the coupling errors");
    const int eps = add_output("eps", n_, "", "synchronisation errors eps = T e");
    (void)E;
    (void)dE;
    (void)eps;
    declare_state({{"eps_integral", n_}});  // integral of the synchronisation error
  }
  void initialize(State s) const override {
    for (auto& v : s.x) v = 0.0;
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) {
      for (auto& o : y)
        for (auto& v : o) v = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    for (int i = 0; i < n_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      double eps = 0.0, deps = 0.0;
      for (int j = 0; j < n_; ++j) {
        eps += t_(i, j) * u[0][static_cast<std::size_t>(j)];
        deps += t_(i, j) * u[1][static_cast<std::size_t>(j)];
      }
      y[2][ii] = eps;
      if (integral_) {
        y[0][ii] = u[0][ii] + eta_ * x.x[ii];
        y[1][ii] = u[1][ii] + eta_ * eps;
      } else {
        y[0][ii] = u[0][ii] + eta_ * eps;
        y[1][ii] = u[1][ii] + eta_ * deps;
      }
    }
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!integral_ || !all_finite(u)) return;
    for (int i = 0; i < n_; ++i) {
      double eps = 0.0;
      for (int j = 0; j < n_; ++j) eps += t_(i, j) * u[0][static_cast<std::size_t>(j)];
      x.x[static_cast<std::size_t>(i)] += h_ * eps;
    }
  }

 private:
  Matrix t_;
  double eta_;
  bool integral_;
  double h_;
  int n_ = 0;
};

class Rls final : public Block {
 public:
  Rls(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : n_(static_cast<int>(p.integer("n"))), p0_(p.real("p0")) {
    const auto n = static_cast<std::size_t>(n_);
    bool ok = blk::check_size(p, "theta0", n, c, d, true);
    ok = blk::check_size(p, "theta_min", n, c, d, true) && ok;
    ok = blk::check_size(p, "theta_max", n, c, d, true) && ok;
    ok = blk::check_size(p, "rate_max", n, c, d, true) && ok;
    if (!ok) return;
    for (std::size_t i = 0; i < n; ++i) {
      theta0_.push_back(blk::elem(p.vec("theta0"), i));
      lo_.push_back(blk::elem(p.vec("theta_min"), i));
      hi_.push_back(blk::elem(p.vec("theta_max"), i));
      rate_.push_back(blk::elem(p.vec("rate_max"), i));
      if (!(lo_[i] <= theta0_[i] && theta0_[i] <= hi_[i]))
        d.error(p.mark("theta0"), blk::where(c) + ": element " + std::to_string(i + 1) + " of 'theta0' (" +
                                      num(theta0_[i]) + ") lies outside [theta_min, theta_max] = [" + num(lo_[i]) +
                                      ", " + num(hi_[i]) + "]");
    }
    cfg_.n = n_;
    cfg_.lambda = p.real("lambda");
    cfg_.rho_max = p.real("rho_max");
    cfg_.h_s = c.period;
    cfg_.theta_min = lo_;
    cfg_.theta_max = hi_;
    cfg_.rate_max = rate_;
    if (p0_ > cfg_.rho_max)
      d.error(p.mark("p0"), blk::where(c) + ": 'p0' (" + num(p0_) + ") exceeds the covariance bound 'rho_max' (" +
                                num(cfg_.rho_max) + ")");
    add_input("phi", n_, "", "regressor");
    add_input("y", 1, "", "measured output y = phi^T theta + noise");
    const int th = add_output("theta", n_, "", "estimate (before this scan's update)");
    add_output("eps", 1, "", "a-priori prediction error y - phi^T theta");
    add_output("flags", 1, "", "bit 0 projection, bit 1 rate limit, bit 2 covariance bound (last update)");
    set_feedthrough(th, {});
    set_feedthrough(2, {});
    declare_state({{"theta", n_}, {"P", n_ * n_}, {"flags", 1}});
  }
  void initialize(State s) const override {
    const auto n = static_cast<std::size_t>(n_);
    for (std::size_t i = 0; i < n; ++i) s.x[i] = theta0_[i];
    for (std::size_t i = 0; i < n * n; ++i) s.x[n + i] = (i % (n + 1) == 0) ? p0_ : 0.0;
    s.x[n + n * n] = 0.0;
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    const auto n = static_cast<std::size_t>(n_);
    for (std::size_t i = 0; i < n; ++i) y[0][i] = x.x[i];
    y[2][0] = x.x[n + n * n];
    if (!all_finite(u)) {
      y[1][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    double pred = 0.0;
    for (std::size_t i = 0; i < n; ++i) pred += u[0][i] * x.x[i];
    y[1][0] = u[1][0] - pred;
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    const auto n = static_cast<std::size_t>(n_);
    std::array<double, 2 * kMaxN> work{};
    const rls::RlsResult r = rls::rls_step(cfg_, u[0], u[1][0], x.x.subspan(0, n), x.x.subspan(n, n * n), work);
    x.x[n + n * n] = (r.projected ? 1.0 : 0.0) + (r.rate_limited ? 2.0 : 0.0) + (r.cov_bounded ? 4.0 : 0.0);
  }

  static constexpr int kMaxN = 32;

 private:
  int n_;
  double p0_;
  std::vector<double> theta0_, lo_, hi_, rate_;
  rls::RlsConfig cfg_;
};

class StribeckComp final : public Block {
 public:
  StribeckComp(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    m_.fs = p.real("Fs");
    m_.fc = p.real("Fc");
    m_.vs = p.real("vs");
    m_.delta = p.real("delta");
    m_.b = p.real("b");
    m_.v_eps = p.real("v_eps");
    m_.smoothing = p.text("smoothing") == "linear" ? friction::Smoothing::Linear : friction::Smoothing::Tanh;
    gain_ = p.real("gain");
    if (m_.fs < m_.fc)
      d.error(p.mark("Fs"), blk::where(c) + ": static friction 'Fs' (" + num(m_.fs) +
                                " N) is below the Coulomb friction 'Fc' (" + num(m_.fc) + " N); expected Fs >= Fc");
    add_input("v", 1, "m/s", "velocity (measured or desired)");
    add_output("f", 1, "N", "friction force compensation gain * F(v), to add to the force command");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!std::isfinite(u[0][0])) {
      y[0][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    y[0][0] = gain_ * friction::stribeck_force(m_, u[0][0]);
    return BlockStatus::Ok;
  }

 private:
  friction::Stribeck m_;
  double gain_ = 1.0;
};

class Butterworth final : public Block {
 public:
  Butterworth(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), first_input_(p.text("init") == "first_input") {
    const double fc = p.real("fc");
    const int order = static_cast<int>(p.integer("order"));
    if (!(c.period > 0.0) || !(fc < 0.5 / c.period)) {
      d.error(p.mark("fc"), blk::where(c) + ": cut-off 'fc' " + num(fc) + " Hz must lie below the Nyquist frequency " +
                                num(c.period > 0 ? 0.5 / c.period : 0.0) + " Hz of the block's task (period " +
                                num(c.period) + " s)");
      return;
    }
    sos_ = butter::design_lowpass(order, fc, c.period);
    per_ch_ = 2 * static_cast<int>(sos_.size());
    add_input("u", width_);
    add_output("y", width_);
    declare_state({{"sections", per_ch_ * width_}, {"primed", 1}});
  }
  void initialize(State s) const override {
    for (auto& v : s.x) v = 0.0;
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) {
      for (auto& v : y[0]) v = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const bool fresh = first_input_ && x.x[x.x.size() - 1] == 0.0;
    for (std::size_t ch = 0; ch < static_cast<std::size_t>(width_); ++ch) {
      // y = b0 u + z1 of the first section, cascaded: recompute on a copy of the state.
      std::array<double, 2 * kMaxSections> st{};
      for (std::size_t i = 0; i < static_cast<std::size_t>(per_ch_); ++i) st[i] = x.x[ch * static_cast<std::size_t>(per_ch_) + i];
      if (fresh) butter::set_steady_state(sos_, std::span<double>(st.data(), static_cast<std::size_t>(per_ch_)), u[0][ch]);
      y[0][ch] = butter::filter_step(sos_, std::span<double>(st.data(), static_cast<std::size_t>(per_ch_)), u[0][ch]);
    }
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    const bool fresh = first_input_ && x.x[x.x.size() - 1] == 0.0;
    for (std::size_t ch = 0; ch < static_cast<std::size_t>(width_); ++ch) {
      auto st = x.x.subspan(ch * static_cast<std::size_t>(per_ch_), static_cast<std::size_t>(per_ch_));
      if (fresh) butter::set_steady_state(sos_, st, u[0][ch]);
      butter::filter_step(sos_, st, u[0][ch]);
    }
    x.x[x.x.size() - 1] = 1.0;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    std::vector<std::pair<std::string, std::string>> r;
    for (std::size_t i = 0; i < sos_.size(); ++i) {
      const auto& s = sos_[i];
      r.emplace_back("section" + std::to_string(i + 1), "[" + num(s.b0) + ", " + num(s.b1) + ", " + num(s.b2) + ", 1, " +
                                                            num(s.a1) + ", " + num(s.a2) + "]");
    }
    return r;
  }
  static constexpr int kMaxSections = 8;

 private:
  int width_;
  bool first_input_;
  std::vector<butter::Biquad> sos_;
  int per_ch_ = 0;
};

}  // namespace

void register_adaptive_core(Registry& r) {
  r.add({.name = "adaptive.cross_coupling",
         .summary = "Cross-coupling error E = e + eta integral(T e) with a zero-row-sum coupling matrix T.",
         .doc = "eps = T e (synchronisation errors). form integral: E = e + eta I, I_{k+1} = I_k + h eps_k, dE = de + "
                "eta eps; form proportional: E = e + eta eps, dE = de + eta T de. Every row of T must sum to 0 "
                "(checked: a row that does not is an error naming the row and its sum), so equal errors on all axes "
                "give no synchronisation error. Seed 003 eq (12) was lost in extraction; the integral form follows "
                "Sun (2003), whose coupled error the seed's Lyapunov function (integral terms) matches.",
         .reference = "seed 003 eq (12) (text only); D. Sun, Automatica 39 (2003) 997-1005, eq (5); Y. Koren, "
                      "ASME JDSMC 1980 (cross-coupled control)",
         .params = {matrix_param("T", "1", "coupling matrix (n x n, rows sum to 0)"),
                    real_param("eta", "1/s", "coupling factor (1/s for the integral form; use plain numbers)").def("1")
                        .at_least(0),
                    enum_param("form", {"integral", "proportional"}, "how eps enters E").def("integral")},
         .example = {{"T", "[[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]"}, {"eta", "5"}},
         .factory = blk::factory<CrossCoupling>()});
  r.add({.name = "adaptive.rls",
         .summary = "Recursive least squares: forgetting, covariance bound, projection, rate limit.",
         .doc = "For y = phi^T theta: eps = y - phi^T theta, g = P phi/(lambda + phi^T P phi), theta += g eps, then "
                "each step limited to |dtheta_i| <= rate_max_i h and clamped to [theta_min, theta_max] (projection onto "
                "the box); P = (P - g phi^T P)/lambda, where the division by lambda is skipped when the Gershgorin "
                "bound max_i (P_ii + sum_j!=i |P_ij|) would exceed rho_max. Output theta is the estimate before this "
                "scan's update (no feedthrough), eps the a-priori error, flags bit 0/1/2 = projection / rate limit / "
                "covariance bound active at the last update. P0 = p0 I, theta(0) = theta0 (inside the bounds).",
         .reference = "seed 003 §4.2 eqs (28)-(41) (text only); Ljung & Soderstrom 1983 §2.6; B. Yao, ACC 2003 (RLS "
                      "with projection and rate limit in ARC)",
         .params = {int_param("n", "number of parameters").def("2").range(1, Rls::kMaxN),
                    real_param("lambda", "1", "forgetting factor").def("1").range(0.5, 1),
                    real_param("p0", "1", "initial covariance P0 = p0 I").def("1000").above(0),
                    real_param("rho_max", "1", "bound on the Gershgorin radius of P").def("1e6").above(0),
                    vector_param("theta0", "1", "initial estimate (one value or n)").def("0"),
                    vector_param("theta_min", "1", "lower bounds (one value or n)").def("-1e300"),
                    vector_param("theta_max", "1", "upper bounds (one value or n)").def("1e300"),
                    vector_param("rate_max", "1/s", "largest |dtheta/dt| (one value or n)").def("1e300").above(0)},
         .example = {{"n", "3"}, {"lambda", "0.995"}, {"theta_min", "-10"}, {"theta_max", "10"}, {"rate_max", "50"}},
         .factory = blk::factory<Rls>()});
  r.add({.name = "adaptive.stribeck_comp",
         .summary = "Stribeck friction model F(v) for feedforward friction compensation.",
         .doc = "f = gain * [(Fc + (Fs - Fc) exp(-|v/vs|^delta)) sgn_s(v) + b v]. sgn_s is a smooth sign of width "
                "v_eps: tanh(v/v_eps) or clamp(v/v_eps, -1, 1) (v_eps = 0: exact sign, 0 at v = 0), so the "
                "compensation does not chatter on noise around v = 0 and f(0) = 0; f is odd in v.",
         .reference = "seed 003 eq (5) (text only: fNS, fNC, fNv, Stribeck velocity, exponent); Armstrong-Helouvry, "
                      "Dupont, Canudas de Wit, Automatica 30(7) 1994",
         .params = {real_param("Fs", "N", "maximum static (breakaway) friction").def("0").at_least(0),
                    real_param("Fc", "N", "Coulomb friction").def("0").at_least(0),
                    real_param("vs", "m/s", "Stribeck velocity").def("10 mm/s").above(0),
                    real_param("delta", "1", "Stribeck exponent").def("2").above(0),
                    real_param("b", "N*s/m", "viscous coefficient").def("0").at_least(0),
                    real_param("v_eps", "m/s", "width of the smooth sign").def("1 mm/s").at_least(0),
                    enum_param("smoothing", {"tanh", "linear"}, "shape of the smooth sign").def("tanh"),
                    real_param("gain", "1", "fraction of the model applied").def("1").range(0, 2).tune()},
         .example = {{"Fs", "60 N"}, {"Fc", "45 N"}, {"vs", "15 mm/s"}, {"b", "80"}, {"v_eps", "1 mm/s"}},
         .factory = blk::factory<StribeckComp>()});
  r.add({.name = "filter.butterworth",
         .summary = "Butterworth low-pass of order n, bilinear transform with prewarping, cascaded biquads.",
         .doc = "Analog poles wc exp(j(pi/2 + (2k+1)pi/(2n))), wc prewarped to (2/h) tan(pi fc h), bilinear "
                "transform per conjugate pair (plus one first-order section for odd n), each section in direct form "
                "II transposed. -3 dB exactly at fc; |H(e^{jwh})| = 1/sqrt(1 + (tan(wh/2)/tan(pi fc h))^(2n)). init "
                "zero starts from zero state; first_input starts in the steady state of the first input (no start "
                "transient). Seed 003 uses order 3 on the signals of its parameter estimator (eq 34).",
         .reference = "seed 003 eq (34) (third-order Butterworth, text only); Oppenheim & Schafer, Discrete-Time Signal "
                      "Processing, 3rd ed., §7.3; checked against scipy.signal.butter",
         .params = {int_param("order", "filter order n").def("3").range(1, 2 * Butterworth::kMaxSections),
                    real_param("fc", "Hz", "cut-off (-3 dB) frequency").above(0),
                    int_param("width", "number of channels").def("1").at_least(1),
                    enum_param("init", {"zero", "first_input"}, "initial state").def("zero")},
         .example = {{"order", "3"}, {"fc", "20 Hz"}, {"width", "2"}},
         .factory = blk::factory<Butterworth>()});
}

}  // namespace plcrt::adaptive
