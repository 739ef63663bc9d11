#pragma once
// Observers see what the scan thread did without running on it: after each scan (or every
// `decimate` scans) the scan thread copies a fixed set of arena values into a preallocated
// snapshot ring (Boost.Lockfree's single-producer/single-consumer queue: wait-free, no
// allocation after construction); the service thread drains it and hands each snapshot to its
// observers (a CSV trace, telemetry). A full ring drops the snapshot and counts it: the scan
// never waits for an observer.
#include <boost/lockfree/spsc_queue.hpp>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/scan_loop.hpp"

namespace plcrt {

struct Snapshot {
  std::int64_t tick = 0;
  double t = 0;                     // k * base period [s]
  std::span<const double> values;   // the selected arena values, in selection order
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_snapshot(const Snapshot& s) = 0;
  virtual void flush() {}
};

class SnapshotRing {
 public:
  // `offsets`: the arena offsets to copy; `capacity`: snapshots the ring holds.
  SnapshotRing(std::vector<int> offsets, std::size_t capacity, int decimate = 1);
  // Scan thread: copies the selected values after a scan (every `decimate`-th call).
  void push(const Executor& ex) { push(ex, offsets_); }
  // The same with other offsets, one per column (after an online change the same columns sit
  // elsewhere in the new diagram's arena); an offset of -1 reads NaN (a signal it lacks).
  void push(const Executor& ex, std::span<const int> offsets);
  // Service thread: hands every waiting snapshot to `obs`; returns how many.
  std::size_t drain(std::span<Observer* const> obs);
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }
  std::size_t width() const { return offsets_.size(); }

 private:
  std::vector<int> offsets_;
  int decimate_;
  int phase_ = 0;
  std::size_t record_;  // doubles per snapshot: tick, t, values
  boost::lockfree::spsc_queue<double> q_;
  std::vector<double> staging_, out_;  // scan side / service side, preallocated
  std::atomic<std::uint64_t> dropped_{0}, pushed_{0};
};

// ScanHooks that feed a SnapshotRing after each scan.
class RingHooks final : public ScanHooks {
 public:
  explicit RingHooks(SnapshotRing& r) : ring_(r) {}
  void after_scan(Executor& ex, std::int64_t, ScanResult) override { ring_.push(ex); }
 private:
  SnapshotRing& ring_;
};

}  // namespace plcrt
