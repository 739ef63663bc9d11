#include "plcrt/runtime/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace plcrt {
namespace {

constexpr long long kNs = 1000000000LL;

long long now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * kNs + ts.tv_nsec;
}

timespec to_ts(long long ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNs);
  ts.tv_nsec = static_cast<long>(ns % kNs);
  return ts;
}

}  // namespace

RealtimeStats run_realtime(Executor& ex, const RealtimeOptions& opt, const std::atomic<bool>& stop) {
  RealtimeStats st;
  if (opt.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    st.setup_warnings += std::string("mlockall refused: ") + std::strerror(errno) + "; ";
  if (opt.priority > 0) {
    sched_param sp{};
    sp.sched_priority = opt.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      st.setup_warnings += std::string("SCHED_FIFO refused: ") + std::strerror(errno) + "; ";
  }
  const long long period = static_cast<long long>(opt.period * 1e9 + 0.5);
  long long deadline = now_ns() + period;  // first scan starts one period from now
  std::uint64_t consecutive = 0;
  double total_scan = 0;
  while (!stop.load(std::memory_order_relaxed) && (opt.max_scans < 0 || static_cast<std::int64_t>(st.scans) < opt.max_scans)) {
    timespec ts = to_ts(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      if (stop.load(std::memory_order_relaxed)) break;
    }
    if (stop.load(std::memory_order_relaxed)) break;
    const long long start = now_ns();
    const double late = static_cast<double>(start - deadline) * 1e-9;
    if (late > st.worst_lateness) st.worst_lateness = late;
    ex.scan();
    const long long end = now_ns();
    const double took = static_cast<double>(end - start) * 1e-9;
    total_scan += took;
    if (took > st.worst_scan_time) st.worst_scan_time = took;
    ++st.scans;
    deadline += period;
    if (end > deadline) {
      // Overrun: the next deadline has already passed. Never run the backlog in a burst: move
      // the schedule to the first deadline in the future and count what was skipped.
      ++st.overruns;
      ++consecutive;
      st.max_consecutive_overruns = std::max(st.max_consecutive_overruns, consecutive);
      // Log: resume at the first deadline in the future. Skip: leave one more period free, so a
      // scan that ran long does not immediately eat into the next one.
      const long long behind = (end - deadline) / period + 1 + (opt.policy == OverrunPolicy::Skip ? 1 : 0);
      st.skipped_deadlines += static_cast<std::uint64_t>(behind);
      deadline += behind * period;
      if (opt.policy == OverrunPolicy::Fault && consecutive >= static_cast<std::uint64_t>(opt.fault_after)) {
        st.overrun_fault = true;
        break;
      }
    } else {
      consecutive = 0;
    }
  }
  st.mean_scan_time = st.scans ? total_scan / static_cast<double>(st.scans) : 0;
  return st;
}

}  // namespace plcrt
