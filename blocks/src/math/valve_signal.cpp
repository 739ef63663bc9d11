#include "plcrt/blocks/math/valve_signal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace plcrt::valvem {

double deadzone_signal(double demand, double v, double dz_l, double dz_r, double v_threshold, double demand_tol) {
  if (std::abs(v) > v_threshold) return v > 0.0 ? dz_l : dz_r;  // moving: swapped (brakes)
  if (demand > demand_tol) return dz_r;
  if (demand < -demand_tol) return dz_l;
  return 0.0;
}

double deadzone(double u, double b_l, double b_r, double m_l, double m_r) {
  if (u >= b_r) return m_r * (u - b_r);
  if (u <= b_l) return m_l * (u - b_l);
  return 0.0;
}

double inverse_deadzone(double vd, double b_l, double b_r, double m_l, double m_r, double smooth) {
  if (smooth > 0.0 && std::abs(vd) < smooth) {
    // Linear blend between the inverse values at -smooth and +smooth, through 0 at vd = 0.
    const double at = vd >= 0.0 ? smooth / m_r + b_r : -smooth / m_l + b_l;
    return at * (std::abs(vd) / smooth);
  }
  if (vd > 0.0) return vd / m_r + b_r;
  if (vd < 0.0) return vd / m_l + b_l;
  return 0.0;
}

double dither(std::int64_t k, double h, double amplitude, double freq_hz, double phase_rad) {
  const double cycles = static_cast<double>(k) * h * freq_hz;
  const double frac = cycles - std::floor(cycles);
  return amplitude * std::sin(2.0 * std::numbers::pi * frac + phase_rad);
}

double dac_lsb(const DacConfig& c) {
  const double levels = std::ldexp(1.0, c.bits);
  return (c.v_max - c.v_min) / (c.lsb_mode == LsbMode::FullScale ? levels - 1.0 : levels);
}

static double round_by(Rounding r, double x) {
  switch (r) {
    case Rounding::Nearest: return std::round(x);          // halves away from zero
    case Rounding::NearestEven: return std::nearbyint(x);  // default FE_TONEAREST: halves to even
    case Rounding::Floor: return std::floor(x);
    case Rounding::Ceil: return std::ceil(x);
    case Rounding::TowardZero: return std::trunc(x);
  }
  return x;
}

double dac_code(const DacConfig& c, double volts, bool* clipped) {
  const double top = std::ldexp(1.0, c.bits) - 1.0;
  const double off = c.signed_codes ? std::ldexp(1.0, c.bits - 1) : 0.0;
  // Rounding acts on the signed code, so TowardZero/Floor mean what they say for bipolar codes.
  // (v - v_min) * steps / span rather than / LSB: exact for the hand-checkable cases (5 V of a
  // 0..10 V 12-bit DAC is 2047.5 LSB exactly, so the rounding mode decides, not a last-bit error).
  const double steps = c.lsb_mode == LsbMode::FullScale ? top : top + 1.0;
  double code = round_by(c.rounding, (volts - c.v_min) * steps / (c.v_max - c.v_min) - off);
  const double lo = -off, hi = top - off;
  const bool clip = code < lo || code > hi;
  if (clipped) *clipped = clip;
  return std::clamp(code, lo, hi);
}

double dac_volts(const DacConfig& c, double code, bool* clipped) {
  const double top = std::ldexp(1.0, c.bits) - 1.0;
  const double off = c.signed_codes ? std::ldexp(1.0, c.bits - 1) : 0.0;
  double q = round_by(c.rounding, code);
  const bool clip = q < -off || q > top - off;
  if (clipped) *clipped = clip;
  q = std::clamp(q, -off, top - off);
  return c.v_min + (q + off) * dac_lsb(c);
}

}  // namespace plcrt::valvem
