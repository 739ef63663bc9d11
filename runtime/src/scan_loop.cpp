#include "plcrt/runtime/scan_loop.hpp"

namespace plcrt {

const char* overrun_policy_name(OverrunPolicy p) {
  switch (p) {
    case OverrunPolicy::Log: return "log";
    case OverrunPolicy::Skip: return "skip";
    case OverrunPolicy::Fault: return "fault";
  }
  return "?";
}

LoopResult run_scan_loop(Executor& ex, Clock& clock, const LoopOptions& opt, ScanStats* stats, ScanHooks* hooks,
                         const std::atomic<bool>& stop, std::atomic<std::int64_t>* heartbeat) {
  LoopResult res;
  const std::int64_t period = opt.period_ns;
  const std::int64_t start = clock.now_ns();
  std::int64_t deadline = opt.start_now ? start : start + period;
  const std::int64_t end_time = opt.max_time_ns >= 0 ? start + opt.max_time_ns : INT64_MAX;
  std::uint64_t consecutive = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    if (opt.max_scans >= 0 && static_cast<std::int64_t>(res.scans) >= opt.max_scans) break;
    if (deadline > end_time) break;
    if (!clock.sleep_until(deadline)) continue;  // interrupted: look at the stop flag, sleep again
    const std::int64_t woke = clock.now_ns();
    if (hooks) hooks->before_scan(ex);
    const ScanResult r = ex.scan(deadline);
    const std::int64_t done = clock.now_ns();
    ++res.scans;
    if (r != ScanResult::Ok || ex.fault().active) res.diagram_faulted = true;
    if (hooks) hooks->after_scan(ex, deadline, r);
    if (heartbeat) heartbeat->store(done, std::memory_order_release);
    if (stats) {
      stats->add_scan();
      stats->latency_ns.record(woke - deadline);
      stats->scan_ns.record(done - woke);
      stats->add_profile(ex.block_ns(), ex.module_ns());
    }
    if (opt.stop_on_fault && r != ScanResult::Ok) break;
    deadline += period;
    if (done > deadline) {
      // Overrun: the next deadline has passed already. If the scan itself outlasted the period,
      // charge it to the block that ran longest; if it fit, the wake-up was late and no block
      // is to blame.
      ++consecutive;
      OverrunRecord rec;
      rec.tick = ex.tick() - 1;
      rec.scan_ns = done - woke;
      rec.late_ns = done - deadline;
      rec.wake_ns = woke - (deadline - period);
      const auto bn = rec.scan_ns > period ? ex.block_ns() : std::span<const std::int64_t>{};
      for (std::size_t b = 0; b < bn.size(); ++b) {
        if (bn[b] > rec.block_ns) {
          rec.block_ns = bn[b];
          rec.block = static_cast<int>(b);
        }
      }
      const std::int64_t behind = (done - deadline) / period + 1 + (opt.policy == OverrunPolicy::Skip ? 1 : 0);
      deadline += behind * period;
      ex.skip(behind);
      if (stats) {
        stats->add_overrun(rec, consecutive);
        stats->add_skipped(static_cast<std::uint64_t>(behind));
      }
      if (opt.policy == OverrunPolicy::Fault && consecutive >= static_cast<std::uint64_t>(opt.fault_after)) {
        res.overrun_fault = true;
        res.last_overrun = rec;
        break;
      }
    } else {
      consecutive = 0;
    }
  }
  res.stopped = stop.load(std::memory_order_relaxed);
  return res;
}

}  // namespace plcrt
