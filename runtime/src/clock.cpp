#include "plcrt/runtime/clock.hpp"

#include <time.h>

#include <cerrno>

namespace plcrt {

namespace {
constexpr std::int64_t kNs = 1000000000LL;
}

std::int64_t MonotonicClock::now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNs + ts.tv_nsec;
}

bool MonotonicClock::sleep_until(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNs);
  ts.tv_nsec = static_cast<long>(t_ns % kNs);
  // clock_nanosleep returns the error number (EINTR when a signal arrived) instead of setting errno.
  return clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == 0;
}

}  // namespace plcrt
