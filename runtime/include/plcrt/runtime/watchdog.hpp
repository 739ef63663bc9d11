#pragma once
// The watchdog, apart from the scan thread: when no scan has completed for `timeout_ns` (M scan
// periods) it calls `trip` once, which drives every output module to its safe values from the
// watchdog's path (IoHost::emergency_safe_all) and records the fault. check() is one evaluation,
// so a test drives it on a FakeClock; start() runs it on its own thread every timeout/4.
#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>

#include "plcrt/runtime/clock.hpp"

namespace plcrt {

class Watchdog {
 public:
  Watchdog(Clock& clock, const std::atomic<std::int64_t>& heartbeat, std::int64_t timeout_ns,
           std::function<void(std::int64_t silent_ns)> trip);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  // Arms the watchdog from now (the first scan has this long to complete).
  void arm();
  // True when it tripped now (once; latched until arm()).
  bool check();
  bool tripped() const { return tripped_.load(std::memory_order_acquire); }

  void start();  // on a thread of its own, checking every timeout / 4 on the monotonic clock
  void stop();

 private:
  Clock& clock_;
  const std::atomic<std::int64_t>& heartbeat_;
  std::int64_t timeout_ns_;
  std::function<void(std::int64_t)> trip_;
  std::atomic<std::int64_t> armed_at_{0};
  std::atomic<bool> tripped_{false}, run_{false};
  std::thread thread_;
};

}  // namespace plcrt
