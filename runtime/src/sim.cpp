#include "plcrt/runtime/sim.hpp"

#include <atomic>
#include <cmath>

#include "plcrt/runtime/scan_loop.hpp"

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

namespace {
// run_virtual as hooks of the one scan loop: stimuli forced before each scan, the observer
// called after it with the scan's time.
class SimHooks final : public ScanHooks {
 public:
  SimHooks(const std::vector<Stimulus>& stimuli, const std::function<void(double)>& observe, SimResult& r)
      : stimuli_(stimuli), observe_(observe), r_(r) {}
  void before_scan(Executor& ex) override {
    t_ = static_cast<double>(ex.tick()) * ex.diagram().base_period();
    for (const auto& s : stimuli_) ex.force(s.signal, s.element, s.value_at(t_));
  }
  void after_scan(Executor& ex, std::int64_t, ScanResult sr) override {
    ++r_.scans;
    r_.t_end = t_;
    if (observe_) observe_(t_);
    if (sr != ScanResult::Ok) {
      r_.faulted = true;
      r_.fault = ex.fault_message();
    }
  }

 private:
  const std::vector<Stimulus>& stimuli_;
  const std::function<void(double)>& observe_;
  SimResult& r_;
  double t_ = 0;
};
}  // namespace

SimResult run_virtual(Executor& ex, std::int64_t scans, const std::vector<Stimulus>& stimuli,
                      const std::function<void(double)>& observe, bool stop_on_fault) {
  SimResult r;
  SimHooks hooks(stimuli, observe, r);
  const std::int64_t period = std::llround(ex.diagram().base_period() * 1e9);
  VirtualClock clock(ex.tick() * period);
  LoopOptions opt;
  opt.period_ns = period;
  opt.max_scans = scans;
  opt.stop_on_fault = stop_on_fault;
  opt.start_now = true;
  const std::atomic<bool> never{false};
  run_scan_loop(ex, clock, opt, nullptr, &hooks, never);
  return r;
}

}  // namespace plcrt
