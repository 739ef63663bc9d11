#pragma once
// Valve command signal shaping of seed 002 §3.2 (dead-zone signals DZl/DZr, 50 Hz dither) and
// the classic inverse dead zone and DAC quantisation. Pure functions, no allocation.
#include <cstdint>

namespace plcrt::valvem {

// Seed 002 §3.2: "if the movement is to the right, DZr must be applied, otherwise DZl is applied.
// When the cylinder is in motion ... when the velocity is more than a certain value, the dead
// zone signal is applied to the opposite direction of the movement, i.e., if the cylinder moves to
// the right, DZl is applied, otherwise, DZr is applied."
// `demand` is the sign source of the wanted movement (the command or the position error),
// `v` the velocity (right = positive). Below the threshold (|v| <= v_threshold) the sign of the
// demand chooses; |demand| <= demand_tol gives 0 (no movement wanted). Above it the sign of v
// chooses, swapped. dz_l <= 0 <= dz_r.
double deadzone_signal(double demand, double v, double dz_l, double dz_r, double v_threshold,
                       double demand_tol);

// Inverse of the dead zone D(u) = m_r (u - b_r) for u >= b_r, 0 for b_l < u < b_r,
// m_l (u - b_l) for u <= b_l (Tao & Kokotovic, "Adaptive control of plants with unknown
// dead-zones", IEEE TAC 39(1) 1994, eq (3) and its inverse (11)). Within |vd| < smooth the
// inverse is blended linearly through 0 (no jump of b_r - b_l at vd = 0; smooth = 0: exact).
double inverse_deadzone(double vd, double b_l, double b_r, double m_l, double m_r, double smooth);
// The dead zone itself (used by the tests and the plant side).
double deadzone(double u, double b_l, double b_r, double m_l, double m_r);

// Dither: A sin(2 pi f t + phi) at t = k h. The phase is reduced to one period in integer
// arithmetic on k when f h is rational enough; here simply via fmod of the cycle count so that
// long runs (k ~ 1e9) keep full precision.
double dither(std::int64_t k, double h, double amplitude, double freq_hz, double phase_rad);

enum class Rounding : std::uint8_t { Nearest, NearestEven, Floor, Ceil, TowardZero };
enum class LsbMode : std::uint8_t {
  FullScale,  // code 0 -> v_min, code 2^n - 1 -> v_max: LSB = span / (2^n - 1)
  Binary,     // LSB = span / 2^n; code 0 -> v_min, top code -> v_max - LSB (bipolar cards
              // such as the NI 9263: -32768 -> -10 V, 32767 -> +9.99969 V)
};
struct DacConfig {
  int bits = 12;
  double v_min = 0.0, v_max = 10.0;
  LsbMode lsb_mode = LsbMode::FullScale;
  Rounding rounding = Rounding::Nearest;
  bool signed_codes = false;  // report codes offset by -2^(n-1) (two's complement view)
};
double dac_lsb(const DacConfig& c);
// Volts -> code (clamped to the code range); `clipped` tells whether the value was outside.
double dac_code(const DacConfig& c, double volts, bool* clipped);
// Code -> volts (the code is rounded by the rounding mode and clamped first).
double dac_volts(const DacConfig& c, double code, bool* clipped);

}  // namespace plcrt::valvem
