#pragma once
// Metrics over a run, computed on the fly from the signal arena between scans (never inside a
// scan): max, min, max_abs, mean, mean_abs, rms, final, settling_time and value_at of one
// signal element or of the difference of two. Used by `plcrt sim --metrics-json` and by
// diagram tests.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/diagram.hpp"

namespace plcrt {

enum class MetricKind { Max, Min, MaxAbs, Mean, MeanAbs, Rms, Final, SettlingTime, ValueAt };
const char* metric_kind_name(MetricKind k);
// Parses a kind name; nullopt when unknown.
std::optional<MetricKind> metric_kind_from(const std::string& s);
std::vector<std::string> metric_kind_names();

struct MetricSpec {
  std::string name;
  MetricKind kind = MetricKind::Max;
  std::string signal;  // "block.port" or "block.port[i]"
  std::string minus;   // optional: the metric is over signal - minus
  double from = 0;     // window start [s]
  double to = std::numeric_limits<double>::infinity();  // window end [s]
  double target = 0;   // SettlingTime: value to settle at
  double band = 0;     // SettlingTime: |x - target| <= band
  double hold = 0;     // SettlingTime: the final in-band run must last this long [s]
  double at = 0;       // ValueAt: time [s]
  SourceMark mark;
};

// Accumulates one metric. Settling time is measured from `from`: the time of the first sample
// of the last in-band run (the signal stays inside the band from there to the end of the
// window), minus `from`; 0 when it never leaves the band; +inf when it is outside at the end,
// or when the final in-band run is shorter than `hold` (a limit cycle that happens to be inside
// the band when the window closes has not settled).
class MetricProbe {
 public:
  MetricProbe() = default;
  bool bind(const Diagram& d, const MetricSpec& s, Diagnostics& diag);
  void sample(double t, std::span<const double> arena);
  // Call once after the run; `t_end` = time of the last sample.
  double value() const;
  const MetricSpec& spec() const { return spec_; }
  bool sampled() const { return n_ > 0; }

 private:
  MetricSpec spec_;
  int a_ = -1, b_ = -1;  // arena offsets; b_ < 0 when no `minus`
  double acc_ = 0, acc2_ = 0, last_ = 0, last_t_ = 0;
  double last_out_ = -1;  // SettlingTime: start of the current in-band run, -1 when outside
  double at_value_ = std::numeric_limits<double>::quiet_NaN();
  long long n_ = 0;
  bool any_out_ = false;
};

// Arena offset of a signal element; the reference must name one element (a scalar signal, or
// block.port[i]). False with a diagnostic otherwise.
bool resolve_scalar(const Diagram& d, const std::string& ref, const SourceMark& m, int& offset, Diagnostics& diag);

}  // namespace plcrt
