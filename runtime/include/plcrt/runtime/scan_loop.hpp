#pragma once
// One scan loop for every clock: `plcrt sim` and `plcrt test` run it on the VirtualClock, `plcrt
// run` on the MonotonicClock, the loop's own tests on a FakeClock.
//
// Each iteration: sleep to the absolute deadline, read the clock (wake-up latency = now -
// deadline), scan, read the clock (scan time), then the next deadline. A scan that ends after
// the next deadline is an overrun. The schedule never catches up a backlog in a burst: the
// deadlines already passed are skipped, counted, and the executor's tick advances by them, so
// blocks see the true elapsed time (ScanInfo::dt of each task covers what it did not run; t is
// the deadline's time, not a count of scans). Policies:
//   log    resume at the first deadline in the future (the service thread reports overruns,
//          rate-limited);
//   skip   as log, and leave one more period free so the next scan is not squeezed;
//   fault  as log, and after `fault_after` overruns in a row stop with outputs safe and a fault
//          that names the block that ran longest.
// On the virtual clock no scan takes time, so there are no overruns and k counts scans.
#include <atomic>
#include <cstdint>
#include <span>

#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/stats.hpp"

namespace plcrt {

enum class OverrunPolicy { Log, Skip, Fault };
const char* overrun_policy_name(OverrunPolicy p);

struct LoopOptions {
  std::int64_t period_ns = 1000000;
  OverrunPolicy policy = OverrunPolicy::Log;
  int fault_after = 10;            // with Fault: consecutive overruns that fault the diagram
  std::int64_t max_scans = -1;     // -1 = no limit
  std::int64_t max_time_ns = -1;   // stop once the clock passed start + this (-1 = no limit)
  bool stop_on_fault = false;      // stop at the first diagram fault (sim, test)
  // First deadline: now + period (real clocks), or now (the virtual clock: scan k at k * T).
  bool start_now = false;
};

// Called on the scan thread around each scan; must not allocate, lock or block.
class ScanHooks {
 public:
  virtual ~ScanHooks() = default;
  virtual void before_scan(Executor& ex) { (void)ex; }
  virtual void after_scan(Executor& ex, std::int64_t t_ns, ScanResult r) { (void)ex; (void)t_ns; (void)r; }
};

struct Changeover;

struct LoopResult {
  Executor* current = nullptr;     // the executor that ran last (another after an online change)
  std::uint64_t scans = 0;
  bool overrun_fault = false;      // policy fault tripped
  OverrunRecord last_overrun;      // the overrun that tripped it
  bool diagram_faulted = false;    // the executor latched a fault at some point
  bool stopped = false;            // the stop flag ended the loop
};

// Runs until `stop` is set, a limit is reached, or (stop_on_fault) the diagram faults.
// `stats` may be null (no statistics); `heartbeat`, when given, is set to the clock time at the
// end of every scan (the watchdog reads it). `changes`, when given, is the online-change slot: a
// Changeover stored there is taken at the next scan boundary (changeover.hpp).
LoopResult run_scan_loop(Executor& ex, Clock& clock, const LoopOptions& opt, ScanStats* stats, ScanHooks* hooks,
                         const std::atomic<bool>& stop, std::atomic<std::int64_t>* heartbeat = nullptr,
                         std::atomic<Changeover*>* changes = nullptr);

}  // namespace plcrt
