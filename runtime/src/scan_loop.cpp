#include "plcrt/runtime/scan_loop.hpp"

#include "plcrt/runtime/changeover.hpp"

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
                         const std::atomic<bool>& stop, std::atomic<std::int64_t>* heartbeat,
                         std::atomic<Changeover*>* changes) {
  LoopResult res;
  Executor* cur = &ex;
  // An online change being watched: the executor and hooks to go back to if the new one faults.
  Changeover* watching = nullptr;
  ScanHooks* prev_hooks = nullptr;
  int watch_left = 0;
  bool rollback_due = false;
  // The old executor resumes from the state it had at the swap, at the current tick (its tasks
  // see the time they did not run as dt); the new one keeps its fault for the service to report.
  auto roll_back = [&] {
    Executor* back = watching->previous;
    back->skip(cur->tick() - back->tick());
    watching->end_tick = cur->tick();
    cur = back;
    hooks = prev_hooks;
    if (stats) stats->swap_profile(watching->profile);
    watching->status.store(Changeover::RolledBack, std::memory_order_release);
    watching = nullptr;
    rollback_due = false;
  };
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
    if (rollback_due) roll_back();
    if (changes && !watching) {
      Changeover* c = changes->exchange(nullptr, std::memory_order_acq_rel);
      // With threaded tasks the swap waits for a scan boundary where every job in flight is done
      // and due to be published (executor.hpp): the hand-over then changes no number.
      if (c && !cur->fault().active && !cur->at_hand_over_point()) {
        changes->store(c, std::memory_order_release);
        c = nullptr;
      }
      if (c) {
        cur->hand_over();
        if (cur->fault().active) {
          c->status.store(Changeover::Refused, std::memory_order_release);
        } else {
          c->next->adopt(*cur, *c->diff);
          c->previous = cur;
          c->swap_tick = cur->tick();
          prev_hooks = hooks;
          cur = c->next;
          hooks = c->hooks;
          if (stats) stats->swap_profile(c->profile);
          watch_left = c->watch_scans;
          if (watch_left > 0) {
            watching = c;
            c->status.store(Changeover::Watching, std::memory_order_release);
          } else {
            c->end_tick = cur->tick();
            c->status.store(Changeover::Committed, std::memory_order_release);
          }
        }
      }
    }
    Executor& ex_now = *cur;
    if (hooks) hooks->before_scan(ex_now);
    const ScanResult r = ex_now.scan(deadline);
    const std::int64_t done = clock.now_ns();
    ++res.scans;
    // The new diagram faulted inside its window: rolled back at the next boundary (below, or
    // at the loop's end), after this scan's hooks, statistics and overrun record, which belong
    // to the executor that ran it.
    const bool rolled_back = watching && (r != ScanResult::Ok || ex_now.fault().active);
    if (watching && !rolled_back && --watch_left <= 0) {
      watching->end_tick = ex_now.tick();
      watching->status.store(Changeover::Committed, std::memory_order_release);
      watching = nullptr;
    }
    if (rolled_back) rollback_due = true;
    else if (r != ScanResult::Ok || ex_now.fault().active) res.diagram_faulted = true;
    if (hooks) hooks->after_scan(ex_now, deadline, r);
    if (heartbeat) heartbeat->store(done, std::memory_order_release);
    if (stats) {
      stats->add_scan();
      stats->latency_ns.record(woke - deadline);
      stats->scan_ns.record(done - woke);
      stats->add_profile(ex_now.block_ns(), ex_now.module_ns());
    }
    if (opt.stop_on_fault && r != ScanResult::Ok && !rolled_back) break;
    deadline += period;
    if (done > deadline) {
      // Overrun: the next deadline has passed already. If the scan itself outlasted the period,
      // charge it to the block that ran longest; if it fit, the wake-up was late and no block
      // is to blame.
      ++consecutive;
      OverrunRecord rec;
      rec.tick = ex_now.tick() - 1;
      rec.scan_ns = done - woke;
      rec.late_ns = done - deadline;
      rec.wake_ns = woke - (deadline - period);
      const auto bn = rec.scan_ns > period ? ex_now.block_ns() : std::span<const std::int64_t>{};
      const auto& blocks = ex_now.diagram().blocks();
      const auto& tasks = ex_now.diagram().tasks();
      for (std::size_t b = 0; b < bn.size(); ++b) {
        // A threaded task's block ran on its own thread, not in this scan.
        if (ex_now.task_threads_running() && tasks[static_cast<std::size_t>(blocks[b].task)].threaded) continue;
        if (bn[b] > rec.block_ns) {
          rec.block_ns = bn[b];
          rec.block = static_cast<int>(b);
        }
      }
      const std::int64_t behind = (done - deadline) / period + 1 + (opt.policy == OverrunPolicy::Skip ? 1 : 0);
      deadline += behind * period;
      cur->skip(behind);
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
  if (rollback_due) roll_back();
  if (watching) {  // stopped inside the window: the new diagram ran without a fault, it stays
    watching->end_tick = cur->tick();
    watching->status.store(Changeover::Committed, std::memory_order_release);
  }
  res.current = cur;
  res.stopped = stop.load(std::memory_order_relaxed);
  return res;
}

}  // namespace plcrt
