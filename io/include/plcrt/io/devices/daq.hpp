#pragma once
// Converters of the DAQ cards, pure math. Each maps a value to the integer code the hardware
// would hold and back, with saturation at the code range (the datasheet numbers and their
// sources are in docs/devices.md):
// - NI 9215 (analog input): 16 bit, +/-10.4 V nominal range, typical span 20.8 V [S19], [S22]
//   -> LSB = 20.8 V / 2^16 = 317.4 uV (two's complement codes -32768 ... 32767).
// - NI 9263 (analog output): 16 bit, +/-10.7 V nominal range, span 21.4 V [S20], [S22]
//   -> LSB = 326.5 uV.
// - The 12-bit DAC of seed 002 (current command of the valve): codes 0 ... 4095 over
//   [0, full_scale]; full_scale = 1 A is an assumption (the seed gives only "12-bit").
// Rounding is to nearest (ties away from zero, std::lround), as a converter's transfer function
// is centred on its code; saturation reports through `clipped`.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace plcrt::dev {

struct Converter {
  double lsb = 1.0;          // value of one code [V] or [A]
  double offset = 0.0;       // value of code 0
  std::int64_t code_min = 0, code_max = 0;

  std::int64_t code(double v, bool* clipped = nullptr) const {
    const double c = std::round((v - offset) / lsb);
    const bool lo = !(c >= static_cast<double>(code_min)), hi = c > static_cast<double>(code_max);
    if (clipped) *clipped = lo || hi;
    if (lo) return code_min;  // also NaN (callers guard non-finite values before)
    if (hi) return code_max;
    return static_cast<std::int64_t>(c);
  }
  double value(std::int64_t c) const { return offset + static_cast<double>(c) * lsb; }
  double quantize(double v, bool* clipped = nullptr) const { return value(code(v, clipped)); }
  double min_value() const { return value(code_min); }
  double max_value() const { return value(code_max); }
};

inline Converter ni9215_adc() { return {20.8 / 65536.0, 0.0, -32768, 32767}; }
inline Converter ni9263_dac() { return {21.4 / 65536.0, 0.0, -32768, 32767}; }
inline Converter dac12(double full_scale) { return {full_scale / 4095.0, 0.0, 0, 4095}; }

// NI 9411 single-ended input thresholds [S17]: high >= 2 V, low <= 0.8 V; in between the level
// is undefined (we hold the previous level and report it).
struct DigitalThreshold {
  double low_max = 0.8, high_min = 2.0;
};

// Quadrature counter with X4 decoding: one count per edge; `resolution` [m] = edge spacing
// (1 um for the seed 000 encoders). The count is floor(x / resolution): a real counter changes
// exactly when the scale passes an edge.
struct QuadratureEncoder {
  double resolution = 1e-6;
  std::int64_t count(double x) const { return static_cast<std::int64_t>(std::floor(x / resolution)); }
  double position(std::int64_t c) const { return static_cast<double>(c) * resolution; }
};

}  // namespace plcrt::dev
