#include "plcrt/runtime/observer.hpp"

#include <algorithm>
#include <bit>
#include <limits>

namespace plcrt {

SnapshotRing::SnapshotRing(std::vector<int> offsets, std::size_t capacity, int decimate)
    : offsets_(std::move(offsets)), decimate_(decimate < 1 ? 1 : decimate), record_(offsets_.size() + 2),
      q_(record_ * (capacity < 2 ? 2 : capacity) + 1), staging_(record_), out_(record_) {}

void SnapshotRing::push(const Executor& ex, std::span<const int> offsets) {
  if (++phase_ < decimate_) return;
  phase_ = 0;
  // Whole records only: with one producer the space seen here can only grow until we push.
  if (q_.write_available() < record_) {
    dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    return;
  }
  const auto arena = ex.arena();
  const std::int64_t k = ex.tick() - 1;  // the scan that just ran
  staging_[0] = std::bit_cast<double>(k);
  staging_[1] = static_cast<double>(k) * ex.diagram().base_period();
  const std::size_t n = std::min(offsets.size(), offsets_.size());
  for (std::size_t i = 0; i < n; ++i)
    staging_[i + 2] = offsets[i] >= 0 ? arena[static_cast<std::size_t>(offsets[i])] : std::numeric_limits<double>::quiet_NaN();
  q_.push(staging_.data(), record_);
  pushed_.store(pushed_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

std::size_t SnapshotRing::drain(std::span<Observer* const> obs) {
  std::size_t n = 0;
  while (q_.read_available() >= record_) {
    q_.pop(out_.data(), record_);
    Snapshot s;
    s.tick = std::bit_cast<std::int64_t>(out_[0]);
    s.t = out_[1];
    s.values = std::span<const double>(out_.data() + 2, offsets_.size());
    for (auto* o : obs) o->on_snapshot(s);
    ++n;
  }
  return n;
}

}  // namespace plcrt
