#include "plcrt/runtime/sim.hpp"

#include <cmath>

namespace plcrt {

double Stimulus::value_at(double t) const {
  if (points.empty()) return 0.0;
  const double eps = 1e-12;
  if (t + eps < points.front().first) return points.front().second;
  for (std::size_t i = points.size(); i-- > 0;) {
    if (t + eps >= points[i].first) {
      if (!linear || i + 1 == points.size()) return points[i].second;
      const auto& a = points[i];
      const auto& b = points[i + 1];
      const double s = (t - a.first) / (b.first - a.first);
      return a.second + s * (b.second - a.second);
    }
  }
  return points.front().second;
}

std::int64_t scans_for(double duration, double period) {
  auto n = static_cast<std::int64_t>(std::llround(duration / period));
  return n < 1 ? 1 : n;
}

SimResult run_virtual(Executor& ex, std::int64_t scans, const std::vector<Stimulus>& stimuli,
                      const std::function<void(double)>& observe, bool stop_on_fault) {
  SimResult r;
  const double dt = ex.diagram().base_period();
  for (std::int64_t i = 0; i < scans; ++i) {
    const double t = static_cast<double>(ex.tick()) * dt;
    for (const auto& s : stimuli) ex.force(s.signal, s.element, s.value_at(t));
    ScanResult sr = ex.scan();
    ++r.scans;
    r.t_end = t;
    if (observe) observe(t);
    if (sr != ScanResult::Ok) {
      r.faulted = true;
      r.fault = ex.fault_message();
      if (stop_on_fault) break;
    }
  }
  return r;
}

}  // namespace plcrt
