#pragma once
// The real-time clock: scans on absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep with
// TIMER_ABSTIME), so jitter does not accumulate. A missed deadline is counted and the schedule
// moves on to the next deadline in the future: a backlog is never caught up in a burst.
#include <atomic>
#include <cstdint>
#include <string>

#include "plcrt/runtime/executor.hpp"

namespace plcrt {

// What an overrun does besides being counted: Log resumes at the next deadline in the future,
// Skip leaves one more period out, Fault stops the loop after `fault_after` in a row.
enum class OverrunPolicy { Log, Skip, Fault };

struct RealtimeOptions {
  double period = 0.001;            // [s], normally the diagram's base period
  OverrunPolicy policy = OverrunPolicy::Log;
  int fault_after = 10;             // with Fault: consecutive overruns that fault the diagram
  int priority = 0;                 // SCHED_FIFO priority, 0 = leave the scheduler alone
  bool lock_memory = false;         // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::int64_t max_scans = -1;      // -1 = until stop is set
};

struct RealtimeStats {
  std::uint64_t scans = 0;
  std::uint64_t overruns = 0;          // scans that ended after the next deadline
  std::uint64_t skipped_deadlines = 0; // deadlines passed over to resynchronise
  std::uint64_t max_consecutive_overruns = 0;
  double worst_lateness = 0;           // [s] wake-up later than the deadline, worst
  double worst_scan_time = 0;          // [s]
  double mean_scan_time = 0;           // [s]
  bool overrun_fault = false;          // policy Fault: stopped after fault_after overruns in a row
  std::string setup_warnings;          // SCHED_FIFO / mlockall refused, and why
};

// Runs until `stop` becomes true (set it from a signal handler) or max_scans is reached.
RealtimeStats run_realtime(Executor& ex, const RealtimeOptions& opt, const std::atomic<bool>& stop);

}  // namespace plcrt
