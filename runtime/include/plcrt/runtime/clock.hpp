#pragma once
// The clocks one scan loop runs on (scan_loop.hpp):
//   VirtualClock   sim and tests: time is what the loop says it is; sleeping jumps ahead.
//   MonotonicClock the industrial PC: CLOCK_MONOTONIC, absolute sleeps (clock_nanosleep with
//                  TIMER_ABSTIME), so jitter does not accumulate.
//   FakeClock      tests of the loop's timing logic: time moves only when the test (or a test
//                  module standing in for a slow scan) advances it.
// Times are nanoseconds on the clock's own epoch.
#include <atomic>
#include <cstdint>

namespace plcrt {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  // Sleeps until the clock reads at least t_ns. Returns early (false) when interrupted, so the
  // loop can look at its stop flag.
  virtual bool sleep_until(std::int64_t t_ns) = 0;
};

class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::int64_t start_ns = 0) : now_(start_ns) {}
  std::int64_t now_ns() override { return now_; }
  bool sleep_until(std::int64_t t_ns) override {
    if (t_ns > now_) now_ = t_ns;
    return true;
  }
 private:
  std::int64_t now_ = 0;
};

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() override;
  bool sleep_until(std::int64_t t_ns) override;
};

class FakeClock final : public Clock {
 public:
  std::int64_t now_ns() override { return now_.load(std::memory_order_relaxed); }
  bool sleep_until(std::int64_t t_ns) override {
    if (t_ns > now_ns()) now_.store(t_ns, std::memory_order_relaxed);
    return true;
  }
  void advance(std::int64_t ns) { now_.fetch_add(ns, std::memory_order_relaxed); }
  void set(std::int64_t ns) { now_.store(ns, std::memory_order_relaxed); }
 private:
  std::atomic<std::int64_t> now_{0};
};

}  // namespace plcrt
