// control.two_phase, control.three_phase: the nonlinear position controllers of seed 002 §3.2
// for a long rodless pneumatic stage.
//
// Readings of the seed text (002_992acb93d2e6b918.txt, §3.2 "Experimental optimization"):
// - e(k) = r(k) - x(k) ("the difference between the desired position and the actual position").
// - The laws use e(k-1), the error of the previous scan (the seed writes u(k) = K e(k-1) + ...):
//   the blocks keep e(k-1) as state, so u does not depend directly on r or x (one-scan
//   computation delay, as on the paper's DAQ loop). Before the first update e(k-1) = 0.
// - Bands: |e| > e1 (50 mm) phase 1, e2 <= |e| <= e1 (10..50 mm) phase 2, |e| < e2 phase 3.
// - br(k): "The braking signal is proportional to the velocity": br(k) = -K_br v(k), opposing the
//   motion. The seed adds that "the velocity gains depend on the velocity error" without saying
//   how; one constant gain K_br is used (schedule it from outside by tuning if needed).
// - DZ: chosen as in valve_signal.hpp deadzone_signal(): by the sign of e(k-1) while |v| <= v_th,
//   swapped by the direction of motion above v_th (also inside e_tol: brakes a creep through the goal).
//   |e(k-1)| <= e_tol with |v| <= v_th gives DZ = 0 (at rest at the goal).
// - Two-phase (seed 002 §3.2 first paragraph): high-gain P until the end-effector has covered 80 %
//   (lambda) of the move, then PI with a small proportional gain. A "move" starts when r changes
//   by more than r_tol; its start position is x at that scan. The phase latches until the next
//   move. The seed gives no dead zone term for it: chain valve.deadzone_comp if needed.
#include <algorithm>
#include <cmath>

#include "control.hpp"
#include "plcrt/blocks/math/valve_signal.hpp"

namespace plcrt::control {
namespace {

class ThreePhase final : public Block {
 public:
  ThreePhase(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : k1_(p.real("K1")), k2_(p.real("K2")), k3_(p.real("K3")), kbr_(p.real("K_br")), e1_(p.real("e1")),
        e2_(p.real("e2")), dzl_(p.real("DZl")), dzr_(p.real("DZr")), vth_(p.real("v_th")), etol_(p.real("e_tol")),
        umin_(p.real("u_min")), umax_(p.real("u_max")) {
    if (!(e2_ < e1_))
      d.error(p.mark("e2"), blk::where(c) + ": band limit 'e2' (" + p.get("e2").str() +
                                ") must be below 'e1' (" + p.get("e1").str() + "); the seed uses 10 mm and 50 mm");
    if (!(umin_ < umax_)) d.error(p.mark("u_max"), blk::where(c) + ": 'u_max' must be above 'u_min'");
    add_input("r", 1, "m", "desired position");
    add_input("x", 1, "m", "measured position");
    const int v = add_input("v", 1, "m/s", "measured velocity (braking signal, dead-zone choice)");
    const int u = add_output("u", 1, "", "valve command (DAC units or volts relative to the valve's centre)");
    const int ph = add_output("phase", 1, "", "1: |e| > e1, 2: braking band, 3: approach band");
    set_feedthrough(u, {v});
    set_feedthrough(ph, {});
    declare_state({{"e_prev", 1}});  // e(k-1)
  }
  void initialize(State s) const override { s.x[0] = 0.0; }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    const double v = u[2][0];
    if (!std::isfinite(v)) {
      y[0][0] = 0.0;
      y[1][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const double e = x.x[0];
    const double ae = std::abs(e);
    const double dz = valvem::deadzone_signal(e, v, dzl_, dzr_, vth_, etol_);
    double cmd, phase;
    if (ae > e1_) {
      cmd = k1_ * e + dz;  // seed 002 §3.2: u(k) = K1 e(k-1) + DZ
      phase = 1;
    } else if (ae >= e2_) {
      cmd = k2_ * e - kbr_ * v + dz;  // u(k) = K2 e(k-1) + br(k) + DZ, br(k) = -K_br v(k)
      phase = 2;
    } else {
      cmd = k3_ * e + dz;  // u(k) = K3 e(k-1) + DZ
      phase = 3;
    }
    y[0][0] = std::clamp(cmd, umin_, umax_);
    y[1][0] = phase;
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    const double e = u[0][0] - u[1][0];
    if (std::isfinite(e)) x.x[0] = e;
  }

 private:
  double k1_, k2_, k3_, kbr_, e1_, e2_, dzl_, dzr_, vth_, etol_, umin_, umax_;
};

class TwoPhase final : public Block {
 public:
  TwoPhase(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : k1_(p.real("K1")), kp2_(p.real("Kp2")), ki2_(p.real("Ki2")), lambda_(p.real("lambda")),
        rtol_(p.real("r_tol")), umin_(p.real("u_min")), umax_(p.real("u_max")), h_(c.period) {
    if (!(umin_ < umax_)) d.error(p.mark("u_max"), blk::where(c) + ": 'u_max' must be above 'u_min'");
    add_input("r", 1, "m", "desired position (point-to-point setpoint)");
    add_input("x", 1, "m", "measured position");
    add_output("u", 1, "", "valve command");
    add_output("phase", 1, "", "1: fast high-gain P phase, 2: PI approach phase");
    set_no_feedthrough();
    declare_state({{"e", 1}, {"start", 1}, {"r_prev", 1}, {"integral", 1}, {"phase2", 1}, {"started", 1}});
    static_assert(kSize == 6, "the elements above follow the k* indices, in order");
  }
  void initialize(State s) const override {
    for (auto& v : s.x) v = 0.0;
  }
  BlockStatus output(const ScanInfo&, In, ConstState x, Out y, std::span<double>) const override {
    const double e = x.x[kE];
    const bool second = x.x[kPhase2] != 0.0;
    const double cmd = second ? kp2_ * e + x.x[kI] : k1_ * e;
    y[0][0] = std::clamp(cmd, umin_, umax_);
    y[1][0] = second ? 2.0 : 1.0;
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    const double r = u[0][0], pos = u[1][0];
    if (!std::isfinite(r) || !std::isfinite(pos)) return;
    if (x.x[kStarted] == 0.0 || std::abs(r - x.x[kRPrev]) > rtol_) {  // a new move
      x.x[kStart] = pos;
      x.x[kPhase2] = 0.0;
      x.x[kI] = 0.0;
      x.x[kStarted] = 1.0;
    }
    x.x[kRPrev] = r;
    const double e = r - pos;
    // Phase 2 from the scan at which lambda (80 %) of the move r - x_start is covered.
    if (x.x[kPhase2] == 0.0 && std::abs(pos - x.x[kStart]) >= lambda_ * std::abs(r - x.x[kStart]))
      x.x[kPhase2] = 1.0;
    if (x.x[kPhase2] != 0.0) {
      // PI integrator with conditional integration (no windup against the output limits).
      const double di = ki2_ * h_ * e;
      const double v = kp2_ * e + x.x[kI];
      if (!((v >= umax_ && di > 0.0) || (v <= umin_ && di < 0.0))) x.x[kI] += di;
    }
    x.x[kE] = e;
  }

 private:
  enum : std::size_t { kE, kStart, kRPrev, kI, kPhase2, kStarted, kSize };
  double k1_, kp2_, ki2_, lambda_, rtol_, umin_, umax_, h_;
};

}  // namespace

void register_position_controllers(Registry& r) {
  const std::string readings =
      " Readings of the garbled seed text: e = r - x; the laws use e(k-1) (state), so u depends directly only "
      "on v; br(k) = -K_br v(k) (one constant velocity gain; the seed's 'velocity gains depend on the velocity "
      "error' is not specified further); bands |e| > e1, e2 <= |e| <= e1, |e| < e2.";
  r.add({.name = "control.three_phase",
         .summary = "Seed 002 three-phase position controller: gain per error band, braking, dead-zone signal.",
         .doc = "u(k) = K1 e(k-1) + DZ for |e| > e1 (50 mm); u(k) = K2 e(k-1) + br(k) + DZ for e2 <= |e| <= e1 "
                "(10..50 mm), br(k) = -K_br v(k); u(k) = K3 e(k-1) + DZ for |e| < e2. DZ = DZr when e(k-1) > "
                "e_tol and DZl when e(k-1) < -e_tol while |v| <= v_th (start from rest); above v_th DZ = DZl when "
                "moving right (v > 0) and DZr when moving left (friction-cancel swapped, seed 002 §3.2), also inside "
                "e_tol (a creep through the goal is braked); DZ = 0 when |e(k-1)| <= e_tol and |v| <= v_th. u is "
                "clamped to [u_min, u_max]. Output 'phase' = 1, 2, 3." + readings,
         .reference = "seed 002 §3.2 (u(k) = K_i e(k-1) + br(k) + DZ, 50/10 mm bands, DZl/DZr)",
         .params = {real_param("K1", "1/m", "gain of the far band (|e| > e1)").def("2000").tune(),
                    real_param("K2", "1/m", "gain of the braking band").def("1000").tune(),
                    real_param("K3", "1/m", "gain of the approach band (|e| < e2)").def("500").tune(),
                    real_param("K_br", "s/m", "braking gain: br = -K_br v").def("100").tune(),
                    real_param("e1", "m", "outer band limit").def("50 mm").above(0),
                    real_param("e2", "m", "inner band limit").def("10 mm").above(0),
                    real_param("DZl", "1", "dead-zone signal for left movement (<= 0)").def("0").at_most(0).tune(),
                    real_param("DZr", "1", "dead-zone signal for right movement (>= 0)").def("0").at_least(0).tune(),
                    real_param("v_th", "m/s", "velocity above which DZ is swapped").def("0.02").at_least(0),
                    real_param("e_tol", "m", "|e| at or below which DZ = 0").def("0").at_least(0),
                    real_param("u_min", "1", "lower command limit").def("-1e300"),
                    real_param("u_max", "1", "upper command limit").def("1e300")},
         .example = {{"K1", "2000"}, {"K2", "800"}, {"K3", "400"}, {"K_br", "50"}, {"DZl", "-150"}, {"DZr", "120"},
                     {"e_tol", "0.2 mm"}, {"u_min", "-2048"}, {"u_max", "2047"}},
         .factory = blk::factory<ThreePhase>()});
  r.add({.name = "control.two_phase",
         .summary = "Seed 002 two-phase position controller: high-gain P to 80 % of the move, then PI.",
         .doc = "Phase 1: u(k) = K1 e(k-1) until |x - x_start| >= lambda |r - x_start| (lambda = 0.8: 80 % of the "
                "move); then phase 2: u(k) = Kp2 e(k-1) + I(k), I(k+1) = I(k) + Ki2 h e(k) (conditional "
                "integration at the limits). A move starts on the first scan and whenever r changes by more than "
                "r_tol (x_start = x then; I reset); the phase latches until the next move, so the block is meant "
                "for point-to-point setpoints like the seed's 125 mm step. No direct feedthrough (e(k-1) is state).",
         .reference = "seed 002 §3.2 first paragraph and Fig. 5/6 (two-phase movement, refs [8], [9] there)",
         .params = {real_param("K1", "1/m", "high proportional gain of phase 1").def("2000").tune(),
                    real_param("Kp2", "1/m", "small proportional gain of phase 2").def("300").tune(),
                    real_param("Ki2", "m^-1*s^-1", "integral gain of phase 2").def("100").tune(),
                    real_param("lambda", "1", "fraction of the move that ends phase 1").def("0.8").range(0, 1),
                    real_param("r_tol", "m", "setpoint change that starts a new move").def("0").at_least(0),
                    real_param("u_min", "1", "lower command limit").def("-1e300"),
                    real_param("u_max", "1", "upper command limit").def("1e300")},
         .example = {{"K1", "2000"}, {"Kp2", "300"}, {"Ki2", "100"}, {"u_min", "-2048"}, {"u_max", "2047"}},
         .factory = blk::factory<TwoPhase>()});
}

}  // namespace plcrt::control
