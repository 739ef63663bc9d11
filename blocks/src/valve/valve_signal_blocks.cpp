// valve.deadzone_comp, valve.inverse_deadzone, valve.dither, valve.dac, valve.direction_offset:
// adapters around plcrt::valvem (blocks/include/plcrt/blocks/math/valve_signal.hpp).
#include <algorithm>
#include <cmath>

#include "plcrt/blocks/math/valve_signal.hpp"
#include "valve.hpp"

namespace plcrt::valve {
namespace {

// y = u + DZ(u, v): seed 002 §3.2 dead-zone signals.
class DeadzoneComp final : public Block {
 public:
  DeadzoneComp(const ParamSet& p, const BlockContext&, Diagnostics&)
      : dzl_(p.real("DZl")), dzr_(p.real("DZr")), vth_(p.real("v_th")), tol_(p.real("u_tol")) {
    add_input("u", 1, "", "command without dead-zone signal");
    add_input("v", 1, "m/s", "velocity (right = positive)");
    add_output("y", 1, "", "u + DZ");
    add_output("dz", 1, "", "the dead-zone signal applied");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) {
      y[0][0] = y[1][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const double dz = valvem::deadzone_signal(u[0][0], u[1][0], dzl_, dzr_, vth_, tol_);
    y[0][0] = u[0][0] + dz;
    y[1][0] = dz;
    return BlockStatus::Ok;
  }

 private:
  double dzl_, dzr_, vth_, tol_;
};

class InverseDeadzone final : public Block {
 public:
  InverseDeadzone(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : bl_(p.real("b_l")), br_(p.real("b_r")), ml_(p.real("m_l")), mr_(p.real("m_r")), smooth_(p.real("smooth")) {
    width_ = static_cast<int>(p.integer("width"));
    if (!(bl_ <= br_))
      d.error(p.mark("b_r"), blk::where(c) + ": dead-zone break points need b_l <= b_r, found b_l = " +
                                 p.get("b_l").str() + ", b_r = " + p.get("b_r").str());
    add_input("v", width_, "", "wanted output of the dead zone");
    add_output("u", width_, "", "command that produces it through the dead zone");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    bool ok = true;
    for (std::size_t i = 0; i < static_cast<std::size_t>(width_); ++i) {
      const double vd = u[0][i];
      if (!std::isfinite(vd)) { ok = false; y[0][i] = 0.0; continue; }
      y[0][i] = valvem::inverse_deadzone(vd, bl_, br_, ml_, mr_, smooth_);
    }
    return ok ? BlockStatus::Ok : BlockStatus::NonFiniteInput;
  }

 private:
  double bl_, br_, ml_, mr_, smooth_;
  int width_ = 1;
};

class Dither final : public Block {
 public:
  Dither(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : a_(p.real("amplitude")), f_(p.real("frequency")), phi_(p.real("phase")), h_(c.period) {
    if (c.period > 0.0 && f_ > 0.5 / c.period)
      d.error(p.mark("frequency"), blk::where(c) + ": dither frequency " + p.get("frequency").str() +
                                       " Hz is above the Nyquist frequency " + std::to_string(0.5 / c.period) +
                                       " Hz of the block's task; expected at most 1/(2 period)");
    add_input("u", 1, "", "command");
    add_output("y", 1, "", "u + A sin(2 pi f t + phase)");
  }
  BlockStatus output(const ScanInfo& si, In u, ConstState, Out y, std::span<double>) const override {
    if (!std::isfinite(u[0][0])) {
      y[0][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    // t = k h with k counted in this block's own period (si.t / h); si.t is the base-tick time.
    const auto k = static_cast<std::int64_t>(std::llround(si.t / h_));
    y[0][0] = u[0][0] + valvem::dither(k, h_, a_, f_, phi_);
    return BlockStatus::Ok;
  }

 private:
  double a_, f_, phi_, h_;
};

class Dac final : public Block {
 public:
  Dac(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    cfg_.bits = static_cast<int>(p.integer("bits"));
    cfg_.v_min = p.real("v_min");
    cfg_.v_max = p.real("v_max");
    cfg_.signed_codes = p.boolean("signed_codes");
    cfg_.lsb_mode = p.text("lsb") == "binary" ? valvem::LsbMode::Binary : valvem::LsbMode::FullScale;
    const std::string& r = p.text("rounding");
    cfg_.rounding = r == "nearest"        ? valvem::Rounding::Nearest
                    : r == "nearest_even" ? valvem::Rounding::NearestEven
                    : r == "floor"        ? valvem::Rounding::Floor
                    : r == "ceil"         ? valvem::Rounding::Ceil
                                          : valvem::Rounding::TowardZero;
    to_code_ = p.text("direction") == "volts_to_code";
    if (!(cfg_.v_min < cfg_.v_max))
      d.error(p.mark("v_max"), blk::where(c) + ": 'v_max' (" + p.get("v_max").str() + ") must be above 'v_min' (" +
                                   p.get("v_min").str() + ")");
    add_input(to_code_ ? "v" : "code", 1, to_code_ ? "V" : "", to_code_ ? "voltage" : "DAC code");
    add_output(to_code_ ? "code" : "v", 1, to_code_ ? "" : "V", to_code_ ? "DAC code" : "voltage");
    add_output("v_q", 1, "V", "the voltage the code stands for (quantised)");
    add_output("clipped", 1, "", "1 when the input was outside the range");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    const double x = u[0][0];
    if (!std::isfinite(x)) {
      bool dummy = false;
      // Safe value: the code of 0 V (or v_min when 0 V is outside the range).
      const double code0 = valvem::dac_code(cfg_, std::clamp(0.0, cfg_.v_min, cfg_.v_max), &dummy);
      y[0][0] = to_code_ ? code0 : valvem::dac_volts(cfg_, code0, &dummy);
      y[1][0] = valvem::dac_volts(cfg_, code0, &dummy);
      y[2][0] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    bool clip = false;
    if (to_code_) {
      const double code = valvem::dac_code(cfg_, x, &clip);
      bool dummy = false;
      y[0][0] = code;
      y[1][0] = valvem::dac_volts(cfg_, code, &dummy);
    } else {
      const double v = valvem::dac_volts(cfg_, x, &clip);
      y[0][0] = v;
      y[1][0] = v;
    }
    y[2][0] = clip ? 1.0 : 0.0;
    return BlockStatus::Ok;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    return {{"lsb", std::to_string(valvem::dac_lsb(cfg_)) + " V"}};
  }

 private:
  valvem::DacConfig cfg_;
  bool to_code_ = true;
};

// y = bias + u + (u > band ? off_pos : u < -band ? off_neg : blend).
class DirectionOffset final : public Block {
 public:
  DirectionOffset(const ParamSet& p, const BlockContext&, Diagnostics&)
      : pos_(p.real("offset_pos")), neg_(p.real("offset_neg")), band_(p.real("band")), bias_(p.real("bias")) {
    add_input("u", 1, "", "command (positive = one direction)");
    add_output("y", 1, "", "command with the direction's offset");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    const double x = u[0][0];
    if (!std::isfinite(x)) {
      y[0][0] = bias_;
      return BlockStatus::NonFiniteInput;
    }
    double off = 0.0;
    if (x > band_) off = pos_;
    else if (x < -band_) off = neg_;
    else if (band_ > 0.0) off = x >= 0.0 ? pos_ * (x / band_) : neg_ * (-x / band_);  // linear blend, 0 at u = 0
    else off = x > 0.0 ? pos_ : x < 0.0 ? neg_ : 0.0;
    y[0][0] = bias_ + x + off;
    return BlockStatus::Ok;
  }

 private:
  double pos_, neg_, band_, bias_;
};

}  // namespace

void register_valve_signal_blocks(Registry& r) {
  r.add({.name = "valve.deadzone_comp",
         .summary = "Adds the seed 002 dead-zone signal DZl/DZr chosen by direction and velocity.",
         .doc = "y = u + DZ. While |v| <= v_th (cylinder at rest or slow): DZ = DZr if u > u_tol, DZl if u < -u_tol, "
                "0 otherwise (the direction of the wanted movement is the sign of the command). Above v_th the "
                "static friction is gone and the signal is swapped: DZ = DZl while moving right (v > 0), DZr while "
                "moving left. Output dz is the applied signal.",
         .reference = "seed 002 §3.2 (dead zone signals DZl < u < DZr, swapped when in motion)",
         .params = {real_param("DZl", "1", "signal that starts a left movement (<= 0)").def("0").at_most(0).tune(),
                    real_param("DZr", "1", "signal that starts a right movement (>= 0)").def("0").at_least(0).tune(),
                    real_param("v_th", "m/s", "velocity above which the signal is swapped").def("0.02").at_least(0),
                    real_param("u_tol", "1", "|u| at or below which no signal is added").def("0").at_least(0)},
         .example = {{"DZl", "-0.35"}, {"DZr", "0.3"}, {"v_th", "20 mm/s"}, {"u_tol", "0.01"}},
         .factory = blk::factory<DeadzoneComp>()});
  r.add({.name = "valve.inverse_deadzone",
         .summary = "Inverse of a dead zone with break points b_l, b_r and slopes m_l, m_r.",
         .doc = "For D(u) = m_r (u - b_r) (u >= b_r), 0 (b_l < u < b_r), m_l (u - b_l) (u <= b_l): u = v/m_r + b_r for "
                "v > 0, v/m_l + b_l for v < 0, 0 for v = 0, so D(u) = v. With smooth > 0 the inverse is blended "
                "linearly through 0 for |v| < smooth (removes the jump b_r - b_l at v = 0 that makes a loop chatter; "
                "D(u) = v then holds for |v| >= smooth).",
         .reference = "G. Tao, P. V. Kokotovic, Adaptive control of plants with unknown dead-zones, IEEE TAC 39(1), "
                      "1994, eqs (3), (11)",
         .params = {real_param("b_l", "1", "left break point (<= b_r)").def("0"),
                    real_param("b_r", "1", "right break point").def("0"),
                    real_param("m_l", "1", "slope left of the dead zone").def("1").above(0),
                    real_param("m_r", "1", "slope right of the dead zone").def("1").above(0),
                    real_param("smooth", "1", "half-width of the linear blend around v = 0").def("0").at_least(0),
                    int_param("width", "number of channels").def("1").at_least(1)},
         .example = {{"b_l", "-0.4"}, {"b_r", "0.3"}, {"m_l", "1.1"}, {"m_r", "0.9"}, {"smooth", "0.01"}},
         .factory = blk::factory<InverseDeadzone>()});
  r.add({.name = "valve.dither",
         .summary = "Adds a sinusoidal dither (seed 002: 50 Hz) to a valve command.",
         .doc = "y_k = u_k + A sin(2 pi f k h + phase), k = the block's scan count from t = 0 (k = t/h), h its task "
                "period; the cycle count k h f is reduced to [0, 1) before the sine so long runs keep full "
                "precision. f must not exceed the Nyquist frequency 1/(2h).",
         .reference = "seed 002 §3.1: 'the command current is summed with a 50-Hz sinusoidal current' against "
                      "solenoid hysteresis",
         .params = {real_param("amplitude", "1", "dither amplitude A (command units)").def("0").at_least(0).tune(),
                    real_param("frequency", "Hz", "dither frequency f").def("50 Hz").above(0),
                    real_param("phase", "rad", "phase at t = 0").def("0")},
         .example = {{"amplitude", "0.2"}, {"frequency", "50 Hz"}},
         .factory = blk::factory<Dither>()});
  r.add({.name = "valve.dac",
         .summary = "DAC quantiser: volts <-> code for n bits over [v_min, v_max].",
         .doc = "volts_to_code: code = round((v - v_min)/LSB) - offset, clamped to the code range; v_q = the voltage of "
                "that code; clipped = 1 when v was outside the range. code_to_volts: the reverse (the code is "
                "rounded and clamped first). LSB = (v_max - v_min)/(2^n - 1) for lsb: full_scale (both ends are "
                "codes; the 12-bit DAC of seed 002) or (v_max - v_min)/2^n for lsb: binary (bipolar cards like the "
                "16-bit NI 9263, +-10 V: -32768 -> -10 V, 32767 -> 9.99969 V). signed_codes reports codes offset by "
                "-2^(n-1). rounding: nearest (halves away from 0), nearest_even, floor, ceil, toward_zero. A NaN/Inf "
                "input gives the code of 0 V and NonFiniteInput.",
         .reference = "seed 002 §3.1 (12-bit DAC); NI 9263 16-bit +-10 V (devices-facts.md S52); IEEE 1241 LSB",
         .params = {int_param("bits", "resolution in bits").def("12").range(1, 32),
                    real_param("v_min", "V", "lowest voltage").def("0 V"),
                    real_param("v_max", "V", "highest voltage (binary: one LSB above the top code)").def("10 V"),
                    enum_param("lsb", {"full_scale", "binary"}, "LSB convention").def("full_scale"),
                    enum_param("rounding", {"nearest", "nearest_even", "floor", "ceil", "toward_zero"}, "rounding")
                        .def("nearest"),
                    bool_param("signed_codes", "codes offset by -2^(n-1)").def("false"),
                    enum_param("direction", {"volts_to_code", "code_to_volts"}, "conversion").def("volts_to_code")},
         .example = {{"bits", "16"}, {"v_min", "-10 V"}, {"v_max", "10 V"}, {"lsb", "binary"}, {"signed_codes", "true"}},
         .factory = blk::factory<Dac>()});
  r.add({.name = "valve.direction_offset",
         .summary = "Direction-dependent offset: y = bias + u + offset_pos (u > 0) or offset_neg (u < 0).",
         .doc = "y = bias + u + off(u): off = offset_pos for u > band, offset_neg for u < -band, blended linearly to 0 "
                "at u = 0 inside |u| <= band (band = 0: a jump, off(0) = 0). bias is the valve's centre (e.g. 5 V of "
                "an MPYE); the offsets compensate a direction-dependent start-up signal or valve asymmetry.",
         .reference = "seed 002 §3.2 (direction-dependent dead-zone signals); seed 003 eq (8) (u_u, u_l of the MPYE)",
         .params = {real_param("offset_pos", "1", "offset added for positive commands").def("0").tune(),
                    real_param("offset_neg", "1", "offset added for negative commands").def("0").tune(),
                    real_param("band", "1", "half-width of the blend around 0").def("0").at_least(0),
                    real_param("bias", "1", "constant added always (valve centre)").def("0").tune()},
         .example = {{"offset_pos", "0.25"}, {"offset_neg", "-0.3"}, {"band", "0.05"}, {"bias", "5"}},
         .factory = blk::factory<DirectionOffset>()});
}

}  // namespace plcrt::valve
