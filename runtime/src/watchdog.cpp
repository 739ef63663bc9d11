#include "plcrt/runtime/watchdog.hpp"

#include <time.h>

#include <algorithm>

namespace plcrt {

Watchdog::Watchdog(Clock& clock, const std::atomic<std::int64_t>& heartbeat, std::int64_t timeout_ns,
                   std::function<void(std::int64_t)> trip)
    : clock_(clock), heartbeat_(heartbeat), timeout_ns_(timeout_ns), trip_(std::move(trip)) {}

Watchdog::~Watchdog() { stop(); }

void Watchdog::arm() {
  armed_at_.store(clock_.now_ns(), std::memory_order_release);
  tripped_.store(false, std::memory_order_release);
}

bool Watchdog::check() {
  if (tripped_.load(std::memory_order_acquire)) return false;
  const std::int64_t last = std::max(heartbeat_.load(std::memory_order_acquire), armed_at_.load(std::memory_order_acquire));
  const std::int64_t silent = clock_.now_ns() - last;
  if (silent <= timeout_ns_) return false;
  tripped_.store(true, std::memory_order_release);
  if (trip_) trip_(silent);
  return true;
}

void Watchdog::start() {
  if (run_.exchange(true)) return;
  arm();
  thread_ = std::thread([this] {
    const std::int64_t step = std::max<std::int64_t>(timeout_ns_ / 4, 100000);
    while (run_.load(std::memory_order_acquire)) {
      timespec ts{static_cast<time_t>(step / 1000000000), static_cast<long>(step % 1000000000)};
      nanosleep(&ts, nullptr);
      if (run_.load(std::memory_order_acquire)) check();
    }
  });
}

void Watchdog::stop() {
  if (!run_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

}  // namespace plcrt
