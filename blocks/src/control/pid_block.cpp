// control.pid: the block adapter around plcrt::pidm (blocks/include/plcrt/blocks/math/pid.hpp).
#include <algorithm>
#include <cmath>

#include "control.hpp"
#include "plcrt/blocks/math/pid.hpp"

namespace plcrt::control {
namespace {

class Pid final : public Block {
 public:
  Pid(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    cfg_.dt_s = c.period;
    gains_ = {p.real("kp"), p.real("ki"), p.real("kd")};
    cfg_.tf_s = p.real("tf");
    cfg_.n = p.real("n");
    cfg_.u_min = p.real("u_min");
    cfg_.u_max = p.real("u_max");
    cfg_.tt_s = p.real("tt");
    const std::string& aw = p.text("anti_windup");
    cfg_.anti_windup = aw == "none"       ? pidm::AntiWindup::None
                       : aw == "clamping" ? pidm::AntiWindup::Clamping
                                          : pidm::AntiWindup::BackCalculation;
    if (!(cfg_.u_min < cfg_.u_max))
      d.error(p.mark("u_max"), blk::where(c) + ": 'u_max' (" + p.get("u_max").str() + ") must be above 'u_min' (" +
                                   p.get("u_min").str() + ")");
    if (cfg_.tf_s > 0.0 && cfg_.n > 0.0)
      d.error(p.mark("n"), blk::where(c) + ": both 'tf' and 'n' set the derivative filter; give one of them");
    if (cfg_.n > 0.0 && gains_.kp == 0.0 && !p.boolean("gain_inputs"))
      d.error(p.mark("n"), blk::where(c) + ": 'n' sets Tf = (kd/kp)/n and needs kp != 0; use 'tf' for a PD/ID without P");
    if (!(c.period > 0.0)) d.error(c.mark, blk::where(c) + ": control.pid needs a task period above 0 s");
    add_input("r", 1, "", "setpoint");
    add_input("y", 1, "", "measurement");
    if (p.boolean("gain_inputs")) {
      kp_in_ = add_input("kp", 1, "", "proportional gain (replaces parameter kp)");
      ki_in_ = add_input("ki", 1, "", "integral gain [1/s] (replaces ki)");
      kd_in_ = add_input("kd", 1, "", "derivative gain [s] (replaces kd)");
    }
    if (p.boolean("manual_inputs")) {
      manual_in_ = add_input("manual", 1, "", "1 = manual (u = u_manual), 0 = automatic");
      umanual_in_ = add_input("u_manual", 1, "", "output in manual");
    }
    add_output("u", 1, "", "controller output");
    add_output("saturated", 1, "", "1 when the output is at a limit");
    declare_state({{"integral", 1}, {"z", 1}, {"y_prev", 1}, {"kp_prev", 1}, {"kd_prev", 1}, {"started", 1}});
    static_assert(pidm::PidState::kSize == 6, "the elements above are PidState::load/store, in order");
  }

  void initialize(State s) const override {
    for (auto& v : s.x) v = 0.0;
  }

  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) {
      y[0][0] = safe_value();
      y[1][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    pidm::PidState s;
    s.load(x.x.data());
    const pidm::PidTerms t = pidm::pid_output(cfg_, gains(u), s, input(u));
    y[0][0] = t.u;
    y[1][0] = t.saturated ? 1.0 : 0.0;
    return BlockStatus::Ok;
  }

  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;  // keep the state; the fault is latched by output()
    pidm::PidState s;
    s.load(x.x.data());
    pidm::pid_update(cfg_, gains(u), s, input(u)).store(x.x.data());
  }

 private:
  double safe_value() const { return std::clamp(0.0, cfg_.u_min, cfg_.u_max); }
  pidm::PidGains gains(In u) const {
    if (kp_in_ < 0) return gains_;
    return {u[static_cast<std::size_t>(kp_in_)][0], u[static_cast<std::size_t>(ki_in_)][0],
            u[static_cast<std::size_t>(kd_in_)][0]};
  }
  pidm::PidInput input(In u) const {
    pidm::PidInput in{u[0][0], u[1][0], false, 0.0};
    if (manual_in_ >= 0) {
      in.manual = u[static_cast<std::size_t>(manual_in_)][0] >= 0.5;
      in.u_manual = u[static_cast<std::size_t>(umanual_in_)][0];
    }
    return in;
  }

  pidm::PidConfig cfg_;
  pidm::PidGains gains_;
  int kp_in_ = -1, ki_in_ = -1, kd_in_ = -1, manual_in_ = -1, umanual_in_ = -1;
};

}  // namespace

void register_pid(Registry& r) {
  r.add({.name = "control.pid",
         .summary = "PID, parallel form, derivative on measurement, filter, anti-windup, bumpless.",
         .doc = "u = sat(Kp e + I + Kd z), e = r - y, inputs r (setpoint) and y (measurement). The derivative acts on "
                "-y (no kick on setpoint steps) through a first-order filter: z_k = Tf/(Tf+h) z_{k-1} - (y_k - "
                "y_{k-1})/(Tf+h) (backward difference; Tf = tf, or Tf = (kd/kp)/n when n > 0; Tf = 0 is a plain "
                "difference). The integrator holds Ki*integral(e) in output units, forward Euler I += Ki h e. "
                "Anti-windup: 'clamping' stops integration while the output is limited and e drives it further "
                "out; 'back_calculation' adds (h/tt)(u - v); 'none' integrates always. Bumpless: a change of kp or "
                "kd (parameter tune or gain inputs) shifts I by (kp_old-kp) e + (kd_old-kd) z so v is continuous; "
                "a change of ki never moves u. With manual_inputs, manual >= 0.5 gives u = sat(u_manual) and I "
                "tracks u_manual - Kp e - Kd z so the return to automatic is bumpless. The first scan takes "
                "y_{-1} = y_0 (no derivative kick at start). Output 'saturated' is 1 at a limit. A NaN/Inf input "
                "gives NonFiniteInput, output sat(0), state kept.",
         .reference = "K. J. Astrom, T. Hagglund, Advanced PID Control, ISA 2006, §3.5 (anti-windup), §13.3 "
                      "(discretisation), §13.5 (bumpless parameter changes); seed 000 §4.1 uses it with fuzzy gains",
         .params = {real_param("kp", "1", "proportional gain Kp").def("1").tune(),
                    real_param("ki", "1/s", "integral gain Ki (parallel form)").def("0").tune(),
                    real_param("kd", "s", "derivative gain Kd (parallel form)").def("0").tune(),
                    real_param("tf", "s", "derivative filter time constant Tf (0 = none)").def("0").at_least(0),
                    real_param("n", "1", "derivative filter as Tf = Td/N with Td = kd/kp (0 = use tf)").def("0").at_least(0),
                    real_param("u_min", "1", "lower output limit").def("-1e300"),
                    real_param("u_max", "1", "upper output limit").def("1e300"),
                    enum_param("anti_windup", {"none", "clamping", "back_calculation"}, "integrator anti-windup")
                        .def("clamping"),
                    real_param("tt", "s", "tracking time constant for back_calculation").def("1").above(0).tune(),
                    bool_param("gain_inputs", "take kp, ki, kd from input ports (fuzzy-PID scheduling)").def("false"),
                    bool_param("manual_inputs", "add inputs manual (0/1) and u_manual").def("false")},
         .example = {{"kp", "2"}, {"ki", "1"}, {"kd", "0.05"}, {"tf", "10 ms"}, {"u_min", "-10"}, {"u_max", "10"},
                     {"manual_inputs", "true"}},
         .factory = blk::factory<Pid>()});
}

}  // namespace plcrt::control
