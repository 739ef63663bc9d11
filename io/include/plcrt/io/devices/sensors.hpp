#pragma once
// Sensor models, pure math with their own state. Sources and assumptions in docs/devices.md.
#include <algorithm>
#include <cmath>

#include "plcrt/io/devices/noise.hpp"

namespace plcrt::dev {

// Festo SDE1 pressure sensor (0-10 bar relative, "D10" in the seed-000 rig's part number
// [S50]; every other SDE1 number was not found). Defaults from the related Festo SPAU-P10R
// [S26]: 3 ms rise time (first-order lag, tau = t_rise / 2.2), repeatability +/-0.3 %FS taken as
// 3 sigma of white noise (assumed). Output 0-10 V over the range (assumed analogue variant),
// clipped at the ends, read by an NI 9215 channel.
struct PressureSensorParams {
  double range = 10e5;          // [Pa] relative full scale
  double atmosphere = 101325.0; // [Pa] reference of the relative reading
  double v_full = 10.0;         // [V] output at full scale
  double rise_time = 3e-3;      // [s] 10-90 %
  double noise_sigma = 0.001;   // fraction of full scale [1]
};

class PressureSensor {
 public:
  PressureSensor() = default;
  PressureSensor(const PressureSensorParams& p, double h) : p_(p) {
    const double tau = p.rise_time / 2.2;  // 10-90 % rise of a first-order lag = 2.2 tau
    a_ = tau > 0.0 ? 1.0 - std::exp(-h / tau) : 1.0;
  }
  void reset(double p_abs) { filt_ = p_abs; }
  // One substep of the sensing element's lag.
  void step(double p_abs) { filt_ += a_ * (p_abs - filt_); }
  // Output voltage now, with noise; `out_of_range` when the element is beyond its range.
  double voltage(Noise& n, bool& out_of_range) const {
    const double rel = (filt_ - p_.atmosphere) / p_.range;
    const double v = (rel + p_.noise_sigma * n.normal()) * p_.v_full;
    out_of_range = v < 0.0 || v > p_.v_full;
    return std::clamp(v, 0.0, p_.v_full);
  }
  // Engineering value [Pa] absolute of a voltage.
  double pressure(double v) const { return v / p_.v_full * p_.range + p_.atmosphere; }
  const PressureSensorParams& params() const { return p_; }

 private:
  PressureSensorParams p_;
  double a_ = 1.0;
  double filt_ = 101325.0;
};

// Ambient temperature: Pt100 class A (IEC 60751, tolerance +/-(0.15 + 0.002 |t|) degC [S27a/b]).
// The tolerance is a calibration error; we draw one offset per seed within it (uniform), add
// white noise (sigma 0.02 K, assumed) and quantize to 0.01 K (assumed transmitter resolution).
struct TemperatureSensorParams {
  double noise_sigma = 0.02;  // [K]
  double resolution = 0.01;   // [K]
  bool calibration_offset = true;
};

inline double pt100_class_a_tolerance(double T_kelvin) { return 0.15 + 0.002 * std::abs(T_kelvin - 273.15); }

class TemperatureSensor {
 public:
  TemperatureSensor() = default;
  explicit TemperatureSensor(const TemperatureSensorParams& p) : p_(p) {}
  void reset(Noise& n, double T) {
    offset_ = p_.calibration_offset ? (2.0 * n.uniform() - 1.0) * pt100_class_a_tolerance(T) : 0.0;
  }
  double read(double T, Noise& n) const {
    const double v = T + offset_ + p_.noise_sigma * n.normal();
    return p_.resolution > 0.0 ? std::round(v / p_.resolution) * p_.resolution : v;
  }
  double offset() const { return offset_; }

 private:
  TemperatureSensorParams p_;
  double offset_ = 0.0;
};

}  // namespace plcrt::dev
