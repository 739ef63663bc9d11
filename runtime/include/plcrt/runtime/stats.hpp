#pragma once
// Scan statistics, kept by the scan thread without allocation or locks and read by the service
// thread at any time: wake-up latency and scan time as log-linear histograms (HdrHistogram's
// bucketing: 64 sub-buckets per power of two, so a percentile is within 1.6 % of the true
// value), overruns, skipped deadlines, per-block and per-module execution time, and for each
// overrun the block that ran longest in it.
//
// One writer (the scan thread), any number of readers: every counter is a std::atomic written
// with relaxed stores by its only writer, so readers see each value whole (no torn reads, no
// data race under ThreadSanitizer) and the writer never waits.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace plcrt {

class Histogram {
 public:
  static constexpr int kSubBits = 6;                  // 64 sub-buckets per octave
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kBuckets = (64 - kSubBits + 1) * kSub;

  Histogram();
  void record(std::int64_t v);   // v < 0 counts as 0
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  std::int64_t min() const;      // 0 when empty
  std::int64_t max() const;
  double mean() const;
  // The value below which a fraction q of the samples lie (upper edge of its bucket, capped at
  // max()); 0 when empty.
  std::int64_t percentile(double q) const;
  void reset();

  static int bucket_of(std::int64_t v);
  static std::int64_t bucket_upper(int b);  // largest value in bucket b

 private:
  std::unique_ptr<std::atomic<std::uint64_t>[]> buckets_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> min_{INT64_MAX}, max_{0};
  std::atomic<double> sum_{0.0};
};

struct OverrunRecord {
  std::int64_t tick = 0;
  std::int64_t scan_ns = 0;
  std::int64_t late_ns = 0;   // how far past the next deadline the scan ended
  std::int64_t wake_ns = 0;   // how far past its own deadline the scan woke
  // The block that ran longest in that scan, or -1: not profiled, or the scan itself fit in the
  // period (the overrun came from a late wake-up, which is the scheduler's and not a block's).
  int block = -1;
  std::int64_t block_ns = 0;
  std::uint32_t epoch = 0;  // ScanStats::epoch() when it was recorded: `block` indexes that diagram
};

class ScanStats {
 public:
  ScanStats(std::size_t blocks, std::size_t modules);

  Histogram latency_ns;  // wake-up minus deadline
  Histogram scan_ns;     // wake-up to end of scan (read, blocks, write)

  void add_scan() { bump(scans_); }
  void add_overrun(const OverrunRecord& r, std::uint64_t consecutive);
  void add_skipped(std::uint64_t n) { scans_skipped_.store(scans_skipped_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed); }
  // Per-block and per-module times of one scan (executor's block_ns()/module_ns()).
  void add_profile(std::span<const std::int64_t> block_ns, std::span<const std::int64_t> module_ns);

  std::uint64_t scans() const { return scans_.load(std::memory_order_relaxed); }
  std::uint64_t overruns() const { return overruns_.load(std::memory_order_relaxed); }
  std::uint64_t skipped_deadlines() const { return scans_skipped_.load(std::memory_order_relaxed); }
  std::uint64_t max_consecutive_overruns() const { return max_consecutive_.load(std::memory_order_relaxed); }

  struct Cost {
    std::uint64_t runs = 0;
    double mean_ns = 0;
    std::int64_t max_ns = 0;
    std::uint64_t longest_in_overrun = 0;  // overruns in which this block ran longest
  };
  Cost block_cost(std::size_t b) const;
  Cost module_cost(std::size_t m) const;
  std::size_t blocks() const { return profile_.load(std::memory_order_acquire)->nb; }
  std::size_t modules() const { return profile_.load(std::memory_order_acquire)->nm; }

  // The per-block and per-module costs of one diagram. An online change swaps in a profile sized
  // for the new diagram (swap_profile, on the scan thread at the swap: no allocation) and the
  // epoch advances, so an overrun record says which diagram its block index belongs to.
  struct Acc {
    std::atomic<std::uint64_t> runs{0};
    std::atomic<std::int64_t> sum{0}, max{0};
    std::atomic<std::uint64_t> longest{0};
  };
  struct Profile {
    Profile(std::size_t blocks, std::size_t modules) : nb(blocks), nm(modules), block(new Acc[blocks + 1]), module(new Acc[modules + 1]) {}
    std::size_t nb, nm;
    std::unique_ptr<Acc[]> block, module;
  };
  void swap_profile(std::unique_ptr<Profile>& p) noexcept;
  std::uint32_t epoch() const { return epoch_.load(std::memory_order_acquire); }
  // The last overruns, oldest first (at most kOverrunLog).
  static constexpr std::size_t kOverrunLog = 64;
  std::vector<OverrunRecord> recent_overruns() const;

 private:
  static void bump(std::atomic<std::uint64_t>& a) { a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed); }
  std::unique_ptr<Profile> own_;
  std::atomic<Profile*> profile_;
  std::atomic<std::uint32_t> epoch_{0};
  std::atomic<std::uint64_t> scans_{0}, overruns_{0}, scans_skipped_{0}, max_consecutive_{0};
  struct OverrunSlot {
    std::atomic<std::int64_t> tick{0}, scan_ns{0}, late_ns{0}, wake_ns{0}, block_ns{0};
    std::atomic<int> block{-1};
    std::atomic<std::uint32_t> epoch{0};
  };
  std::unique_ptr<OverrunSlot[]> overrun_log_;
};

}  // namespace plcrt
