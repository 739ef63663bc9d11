// adaptive.arc_axis: integrated direct/indirect adaptive robust control of one axis, the per-axis
// law of the CCIARC of seed 003 §3-§4. Most of the seed's equations (13)-(41) did not survive
// extraction; the law is re-derived from B. Yao's ARC (B. Yao, M. Tomizuka, Automatica 33(5) 1997;
// L. Xu, B. Yao, IEEE/ASME TMech 6(4) 2001; B. Yao, "Integrated direct/indirect ARC", ACC 2003) for
// the second-order axis model
//     M a + B v + Fc S(v) - d_n = u + d_r(t),      S(v) = tanh(v / v_smooth)
// (M equivalent mass, B viscous, Fc Coulomb, d_n constant load, d_r slow residual disturbance).
//
//   e = x_d - x, de = v_d - v (or the coupling errors E, dE of adaptive.cross_coupling)
//   r = de + lambda e                                   compound error (seed 003 eq 13 context)
//   phi_c = [a_d + lambda de, v, S(v), -1],  theta = [M, B, Fc, d_n]
//   u_a  = phi_c^T theta_hat - f_d                      model compensation (RLS estimate) and
//                                                       direct slow-disturbance compensation
//   u_s1 = k_s r + k_i integral(r)                      stabilising + integral feedback (the "I" of
//                                                       CCIARC: integral robust feedback)
//   u_s2 = h tanh(h r / eps)                            robust term; with |model error| <= h it gives
//                                                       r (Delta - u_s2) <= kappa eps, kappa = 0.2785
//                                                       (seed 003 eq 18; Polycarpou & Ioannou 1996)
//   u = sat(u_a + u_s1 + u_s2)
// Direct adaptation (seed 003 eqs 25-27, sigma = r): df_d/dt = -gamma r... with the sign that
// reduces r: f_d enters u with a minus sign, so f_d' = -gamma r, rate-limited to |f_d'| <=
// fd_rate and projected onto [fd_min, fd_max].
// Indirect adaptation (seed 003 eqs 28-38): RLS (math/rls.hpp, forgetting, covariance bound,
// projection, rate limit) on the filtered plant equation: both sides of
//     u_{k-1} = M (v_k - v_{k-1})/h + B vbar + Fc S(vbar) - d_n,  vbar = (v_k + v_{k-1})/2
// pass through the same Butterworth low-pass (seed 003 eqs 34-35, order 3 by default), so no
// differentiated noise enters the regression. All filters start from zero state, which is
// consistent with the regression (all signals taken as 0 before the first scan).
// compensation: desired (seed 003 eq 16 text: "similar as the DCARC control method [29], fc2
// depending on reference trajectory was used in practice"; B. Yao, M. Al-Majed, M. Tomizuka,
// IEEE/ASME TMech 2(2) 1997): the model compensation uses phi_c = [a_d + lambda de, v_d, S(v_d),
// -1], so measured-velocity noise and an over-estimated B do not feed back through phi_c^T theta
// (with measured v, B_hat v is positive velocity feedback: B_hat above the plant's damping at the
// loop's crossover destabilises it). The estimator's phi_id always uses the measured v. With
// coupled_error the desired velocity comes on an extra input v_d.
#include <algorithm>
#include <array>
#include <cmath>

#include "adaptive.hpp"
#include "plcrt/blocks/math/butterworth.hpp"
#include "plcrt/blocks/math/rls.hpp"

namespace plcrt::adaptive {
namespace {

constexpr std::size_t kN = 4;           // M, B, Fc, d_n
constexpr std::size_t kChannels = 5;    // filtered u, a, vbar, S(vbar), -1
constexpr std::size_t kMaxFilterState = 16;

class ArcAxis final : public Block {
 public:
  ArcAxis(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : lambda_(p.real("lambda")), ks_(p.real("ks")), ki_(p.real("ki")), hb_(p.real("h")), eps_(p.real("eps")),
        gamma_(p.real("gamma")), fd_min_(p.real("fd_min")), fd_max_(p.real("fd_max")), fd_rate_(p.real("fd_rate")),
        vsm_(p.real("v_smooth")), umin_(p.real("u_min")), umax_(p.real("u_max")), p0_(p.real("p0")),
        h_(c.period), coupled_(p.boolean("coupled_error")), desired_(p.text("compensation") == "desired") {
    bool ok = blk::check_size(p, "theta0", kN, c, d);
    ok = blk::check_size(p, "theta_min", kN, c, d) && ok;
    ok = blk::check_size(p, "theta_max", kN, c, d) && ok;
    ok = blk::check_size(p, "rate_max", kN, c, d, true) && ok;
    if (!ok) return;
    for (std::size_t i = 0; i < kN; ++i) {
      theta0_[i] = p.vec("theta0")[i];
      lo_[i] = p.vec("theta_min")[i];
      hi_[i] = p.vec("theta_max")[i];
      rate_[i] = blk::elem(p.vec("rate_max"), i);
      if (!(lo_[i] <= theta0_[i] && theta0_[i] <= hi_[i]))
        d.error(p.mark("theta0"), blk::where(c) + ": element " + std::to_string(i + 1) +
                                      " of 'theta0' lies outside [theta_min, theta_max]; expected theta_min <= "
                                      "theta0 <= theta_max element by element ([M, B, Fc, d_n])");
    }
    if (!(lo_[0] > 0.0)) d.error(p.mark("theta_min"), blk::where(c) + ": the mass bound theta_min[1] must be above 0");
    if (!(fd_min_ <= 0.0 && 0.0 <= fd_max_))
      d.error(p.mark("fd_min"), blk::where(c) + ": [fd_min, fd_max] must contain 0 (f_d starts at 0)");
    if (!(umin_ < umax_)) d.error(p.mark("u_max"), blk::where(c) + ": 'u_max' must be above 'u_min'");
    const int order = static_cast<int>(p.integer("filter_order"));
    if (!(c.period > 0.0) || !(p.real("filter_fc") < 0.5 / c.period)) {
      d.error(p.mark("filter_fc"), blk::where(c) + ": 'filter_fc' must lie below the Nyquist frequency of the task");
      return;
    }
    sos_ = butter::design_lowpass(order, p.real("filter_fc"), c.period);
    fs_ = 2 * sos_.size();
    cfg_.n = static_cast<int>(kN);
    cfg_.lambda = p.real("forgetting");
    cfg_.rho_max = p.real("rho_max");
    cfg_.h_s = c.period;
    cfg_.theta_min = lo_;
    cfg_.theta_max = hi_;
    cfg_.rate_max = rate_;
    if (coupled_) {
      add_input("E", 1, "m", "coupling error (adaptive.cross_coupling E), replaces x_d - x");
      add_input("dE", 1, "m/s", "its derivative, replaces v_d - v");
    } else {
      add_input("x_d", 1, "m", "desired position");
      add_input("v_d", 1, "m/s", "desired velocity");
    }
    add_input("a_d", 1, "m/s^2", "desired acceleration");
    add_input("x", 1, "m", "measured position");
    add_input("v", 1, "m/s", "measured velocity");
    if (coupled_ && desired_) add_input("v_d", 1, "m/s", "desired velocity for the DCARC regressor");
    add_output("u", 1, "N", "force command");
    const int th = add_output("theta", static_cast<int>(kN), "", "RLS estimate [M, B, Fc, d_n]");
    const int fd = add_output("f_d", 1, "N", "direct slow-disturbance estimate");
    add_output("r", 1, "m/s", "compound error r = de + lambda e");
    set_feedthrough(th, {});
    set_feedthrough(fd, {});
    declare_state({{"theta", static_cast<int>(kN)},
                   {"P", static_cast<int>(kN * kN)},
                   {"fd", 1},
                   {"r_integral", 1},
                   {"u_prev", 1},
                   {"v_prev", 1},
                   {"started", 1},
                   {"filters", static_cast<int>(kChannels * fs_)}});
  }

  void initialize(State s) const override {
    for (auto& v : s.x) v = 0.0;
    for (std::size_t i = 0; i < kN; ++i) s.x[kTheta + i] = theta0_[i];
    for (std::size_t i = 0; i < kN; ++i) s.x[kP + i * kN + i] = p0_;
  }

  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    for (std::size_t i = 0; i < kN; ++i) y[1][i] = x.x[kTheta + i];
    y[2][0] = x.x[kFd];
    if (!all_finite(u)) {
      y[0][0] = std::clamp(0.0, umin_, umax_);
      y[3][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const Law l = law(u, x.x);
    y[0][0] = l.u;
    y[3][0] = l.r;
    return BlockStatus::Ok;
  }

  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    const Law l = law(u, x.x);
    const double v = u[4][0];
    // Integral of r for the integral feedback (forward Euler); frozen while u is saturated in the
    // direction r pushes (conditional integration, no windup).
    if (!((l.sat > 0 && l.r > 0) || (l.sat < 0 && l.r < 0))) x.x[kIr] += h_ * l.r;
    // Direct adaptation, seed 003 eqs (25)-(27): rate limit, then projection.
    const double dfd = std::clamp(-gamma_ * l.r, -fd_rate_, fd_rate_) * h_;
    x.x[kFd] = std::clamp(x.x[kFd] + dfd, fd_min_, fd_max_);
    if (x.x[kStarted] != 0.0) {
      // Indirect adaptation on the filtered plant equation, with u_{k-1}, v_{k-1}, v_k.
      const double vprev = x.x[kVPrev];
      const double vbar = 0.5 * (v + vprev);
      const std::array<double, kChannels> raw = {x.x[kUPrev], (v - vprev) / h_, vbar, std::tanh(vbar / vsm_), -1.0};
      std::array<double, kChannels> f{};
      for (std::size_t ch = 0; ch < kChannels; ++ch)
        f[ch] = butter::filter_step(sos_, x.x.subspan(kSize + ch * fs_, fs_), raw[ch]);
      std::array<double, 2 * kN> work{};
      rls::rls_step(cfg_, std::span<const double>(f.data() + 1, kN), f[0], x.x.subspan(kTheta, kN),
                    x.x.subspan(kP, kN * kN), work);
    }
    x.x[kUPrev] = l.u;
    x.x[kVPrev] = v;
    x.x[kStarted] = 1.0;
  }

  std::vector<std::pair<std::string, std::string>> derived() const override {
    return {{"kappa_eps", std::to_string(0.2785 * eps_)}, {"filter_sections", std::to_string(sos_.size())}};
  }

 private:
  struct Law {
    double u = 0.0, r = 0.0;
    int sat = 0;
  };
  Law law(In u, std::span<const double> x) const {
    double e, de;
    if (coupled_) {
      e = u[0][0];
      de = u[1][0];
    } else {
      e = u[0][0] - u[3][0];
      de = u[1][0] - u[4][0];
    }
    const double ad = u[2][0];
    // Regressor velocity: measured v, or the desired velocity (DCARC).
    const double vc = !desired_ ? u[4][0] : coupled_ ? u[5][0] : u[1][0];
    Law l;
    l.r = de + lambda_ * e;
    const std::array<double, kN> phi = {ad + lambda_ * de, vc, std::tanh(vc / vsm_), -1.0};
    double ua = -x[kFd];
    for (std::size_t i = 0; i < kN; ++i) ua += phi[i] * x[kTheta + i];
    const double us1 = ks_ * l.r + ki_ * x[kIr];
    const double us2 = hb_ * std::tanh(hb_ * l.r / eps_);
    const double cmd = ua + us1 + us2;
    l.u = std::clamp(cmd, umin_, umax_);
    l.sat = cmd > umax_ ? 1 : cmd < umin_ ? -1 : 0;
    return l;
  }

  enum : std::size_t {
    kTheta = 0,
    kP = kTheta + kN,
    kFd = kP + kN * kN,
    kIr,
    kUPrev,
    kVPrev,
    kStarted,
    kSize
  };
  double lambda_, ks_, ki_, hb_, eps_, gamma_, fd_min_, fd_max_, fd_rate_, vsm_, umin_, umax_, p0_, h_;
  bool coupled_, desired_;
  std::array<double, kN> theta0_{}, lo_{}, hi_{}, rate_{};
  std::vector<butter::Biquad> sos_;
  std::size_t fs_ = 0;
  rls::RlsConfig cfg_;
};

}  // namespace

void register_arc_axis(Registry& r) {
  r.add({.name = "adaptive.arc_axis",
         .summary = "Integrated direct/indirect adaptive robust control of one axis (seed 003 CCIARC, per axis).",
         .doc = "Model M a + B v + Fc S(v) - d_n = u + d_r, S(v) = tanh(v/v_smooth). r = de + lambda e, e = x_d - x, "
                "de = v_d - v (coupled_error: e = E, de = dE from adaptive.cross_coupling). u = sat(phi^T theta_hat - "
                "f_d + ks r + ki integral(r) + h tanh(h r/eps)), phi = [a_d + lambda de, v, S(v), -1], theta = [M, B, "
                "Fc, d_n] (compensation desired: v_d for v in phi, DCARC). theta_hat: RLS with forgetting, covariance "
                "bound rho_max, projection onto [theta_min, theta_max] and rate limit, on u_{k-1} = phi_id^T theta "
                "with phi_id = [(v_k - v_{k-1})/h, vbar, S(vbar), -1], both sides through a Butterworth low-pass of "
                "filter_order at filter_fc. f_d: direct adaptation f_d' = -gamma r, |f_d'| <= fd_rate, f_d in "
                "[fd_min, fd_max]. With |model error| <= h the robust term bounds r's growth by kappa eps, kappa = "
                "0.2785. The integral of r stops while u is limited in r's direction. Outputs theta and f_d are the "
                "estimates before this scan's update.",
         .reference = "seed 003 §3-§4 (eqs 12-41, mostly lost in extraction; re-derived): B. Yao, M. Tomizuka, "
                      "Automatica 33(5) 1997; L. Xu, B. Yao, IEEE/ASME TMech 6(4) 2001; B. Yao, ACC 2003 (DIARC)",
         .params = {real_param("lambda", "1/s", "error bandwidth in r = de + lambda e").def("30").above(0),
                    real_param("ks", "N*s/m", "feedback gain on r").def("200").at_least(0),
                    real_param("ki", "N/m", "integral feedback gain on integral(r)").def("0").at_least(0),
                    real_param("h", "N", "bound on the model error for the robust term").def("5").at_least(0),
                    real_param("eps", "N*m/s", "robust term accuracy (larger = smoother)").def("1").above(0),
                    real_param("gamma", "N*s/m^2", "direct adaptation rate of f_d (per m/s of r)").def("0").at_least(0),
                    real_param("fd_min", "N", "lower bound of f_d").def("-100"),
                    real_param("fd_max", "N", "upper bound of f_d").def("100"),
                    real_param("fd_rate", "N/s", "largest |df_d/dt|").def("1000").above(0),
                    vector_param("theta0", "1", "initial [M kg, B N*s/m, Fc N, d_n N]"),
                    vector_param("theta_min", "1", "lower bounds of [M, B, Fc, d_n]"),
                    vector_param("theta_max", "1", "upper bounds of [M, B, Fc, d_n]"),
                    vector_param("rate_max", "1/s", "largest parameter rate (one value or four)").def("1e300").above(0),
                    real_param("p0", "1", "initial RLS covariance p0 I").def("100").above(0),
                    real_param("forgetting", "1", "RLS forgetting factor").def("0.999").range(0.5, 1),
                    real_param("rho_max", "1", "RLS covariance bound").def("1e4").above(0),
                    int_param("filter_order", "Butterworth order of the estimator filters").def("3").range(1, 16),
                    real_param("filter_fc", "Hz", "their cut-off").def("20 Hz").above(0),
                    real_param("v_smooth", "m/s", "width of S(v) = tanh(v/v_smooth)").def("5 mm/s").above(0),
                    real_param("u_min", "N", "lower force limit").def("-1e300"),
                    real_param("u_max", "N", "upper force limit").def("1e300"),
                    bool_param("coupled_error", "take E, dE inputs instead of x_d, v_d").def("false"),
                    enum_param("compensation", {"measured", "desired"},
                               "velocity in the model compensation phi_c: measured v (ARC) or desired v_d "
                               "(DCARC, seed 003 eq 16; with coupled_error an extra input v_d)")
                        .def("measured")},
         .example = {{"theta0", "[5, 30, 10, 0]"}, {"theta_min", "[1, 0, 0, -200]"}, {"theta_max", "[20, 200, 100, 200]"},
                     {"ki", "100"}, {"gamma", "500"}, {"u_min", "-2000 N"}, {"u_max", "2000 N"}},
         .factory = blk::factory<ArcAxis>()});
}

}  // namespace plcrt::adaptive
