#include "plcrt/runtime/stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace plcrt {

Histogram::Histogram() : buckets_(new std::atomic<std::uint64_t>[kBuckets]) { reset(); }

void Histogram::reset() {
  for (int i = 0; i < kBuckets; ++i) buckets_[i].store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  min_.store(INT64_MAX, std::memory_order_relaxed);
  max_.store(0, std::memory_order_relaxed);
  sum_.store(0.0, std::memory_order_relaxed);
}

// Values below 2^kSubBits have a bucket each; above, a value with its highest bit at position
// m (m >= kSubBits) falls in octave m - kSubBits + 1, sub-bucket = the kSubBits bits below the
// highest bit. Bucket widths are 2^(m - kSubBits), i.e. 1/64 of the value at most.
int Histogram::bucket_of(std::int64_t v) {
  if (v < kSub) return v < 0 ? 0 : static_cast<int>(v);
  const auto u = static_cast<std::uint64_t>(v);
  const int m = 63 - std::countl_zero(u);
  const int shift = m - kSubBits;
  const int sub = static_cast<int>((u >> shift) & (kSub - 1));
  return (shift + 1) * kSub + sub;
}

std::int64_t Histogram::bucket_upper(int b) {
  if (b < kSub) return b;
  const int shift = b / kSub - 1;
  const int sub = b % kSub;
  const std::uint64_t lo = (static_cast<std::uint64_t>(kSub + sub)) << shift;
  const std::uint64_t hi = lo + ((1ULL << shift) - 1);
  return hi > static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<std::int64_t>(hi);
}

void Histogram::record(std::int64_t v) {
  if (v < 0) v = 0;
  auto& c = buckets_[bucket_of(v)];
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (v < min_.load(std::memory_order_relaxed)) min_.store(v, std::memory_order_relaxed);
  if (v > max_.load(std::memory_order_relaxed)) max_.store(v, std::memory_order_relaxed);
  sum_.store(sum_.load(std::memory_order_relaxed) + static_cast<double>(v), std::memory_order_relaxed);
}

std::int64_t Histogram::min() const {
  const auto m = min_.load(std::memory_order_relaxed);
  return m == INT64_MAX ? 0 : m;
}
std::int64_t Histogram::max() const { return max_.load(std::memory_order_relaxed); }
double Histogram::mean() const {
  const auto n = count();
  return n ? sum_.load(std::memory_order_relaxed) / static_cast<double>(n) : 0.0;
}

std::int64_t Histogram::percentile(double q) const {
  std::uint64_t total = 0;
  for (int i = 0; i < kBuckets; ++i) total += buckets_[i].load(std::memory_order_relaxed);
  if (total == 0) return 0;
  // The rank of the sample at quantile q (nearest-rank definition).
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBuckets; ++i) {
    seen += buckets_[i].load(std::memory_order_relaxed);
    if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(bucket_upper(i), max());
  }
  return max();
}

ScanStats::ScanStats(std::size_t blocks, std::size_t modules)
    : own_(std::make_unique<Profile>(blocks, modules)), profile_(own_.get()),
      overrun_log_(new OverrunSlot[kOverrunLog]) {}

void ScanStats::add_overrun(const OverrunRecord& r, std::uint64_t consecutive) {
  const std::uint64_t n = overruns_.load(std::memory_order_relaxed);
  OverrunSlot& s = overrun_log_[n % kOverrunLog];
  s.tick.store(r.tick, std::memory_order_relaxed);
  s.scan_ns.store(r.scan_ns, std::memory_order_relaxed);
  s.late_ns.store(r.late_ns, std::memory_order_relaxed);
  s.wake_ns.store(r.wake_ns, std::memory_order_relaxed);
  s.block.store(r.block, std::memory_order_relaxed);
  s.block_ns.store(r.block_ns, std::memory_order_relaxed);
  s.epoch.store(epoch_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  overruns_.store(n + 1, std::memory_order_release);  // the slot is whole before it counts
  if (consecutive > max_consecutive_.load(std::memory_order_relaxed)) max_consecutive_.store(consecutive, std::memory_order_relaxed);
  Profile* p = profile_.load(std::memory_order_relaxed);
  if (r.block >= 0 && static_cast<std::size_t>(r.block) < p->nb) bump(p->block[static_cast<std::size_t>(r.block)].longest);
}

void ScanStats::add_profile(std::span<const std::int64_t> block_ns, std::span<const std::int64_t> module_ns) {
  auto acc = [](Acc& a, std::int64_t v) {
    a.runs.store(a.runs.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    a.sum.store(a.sum.load(std::memory_order_relaxed) + v, std::memory_order_relaxed);
    if (v > a.max.load(std::memory_order_relaxed)) a.max.store(v, std::memory_order_relaxed);
  };
  Profile* p = profile_.load(std::memory_order_relaxed);
  const std::size_t nb = std::min(p->nb, block_ns.size());
  for (std::size_t b = 0; b < nb; ++b)
    if (block_ns[b] > 0) acc(p->block[b], block_ns[b]);
  const std::size_t nm = std::min(p->nm, module_ns.size());
  for (std::size_t m = 0; m < nm; ++m) acc(p->module[m], module_ns[m]);
}

namespace {
template <class A>
ScanStats::Cost cost_of(const A& a) {
  ScanStats::Cost c;
  c.runs = a.runs.load(std::memory_order_relaxed);
  c.mean_ns = c.runs ? static_cast<double>(a.sum.load(std::memory_order_relaxed)) / static_cast<double>(c.runs) : 0.0;
  c.max_ns = a.max.load(std::memory_order_relaxed);
  c.longest_in_overrun = a.longest.load(std::memory_order_relaxed);
  return c;
}
}  // namespace

// Out of range (a caller that still holds the diagram from before an online change): no cost.
ScanStats::Cost ScanStats::block_cost(std::size_t b) const {
  const Profile* p = profile_.load(std::memory_order_acquire);
  return b < p->nb ? cost_of(p->block[b]) : Cost{};
}
ScanStats::Cost ScanStats::module_cost(std::size_t m) const {
  const Profile* p = profile_.load(std::memory_order_acquire);
  return m < p->nm ? cost_of(p->module[m]) : Cost{};
}

void ScanStats::swap_profile(std::unique_ptr<Profile>& p) noexcept {
  if (!p) return;
  own_.swap(p);
  profile_.store(own_.get(), std::memory_order_release);
  epoch_.store(epoch_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}

std::vector<OverrunRecord> ScanStats::recent_overruns() const {
  // The writer fills slot n % kOverrunLog, then publishes n + 1: the newest kOverrunLog - 1
  // published slots are whole unless the writer laps us while we read, checked after.
  const std::uint64_t n = overruns_.load(std::memory_order_acquire);
  const std::uint64_t first = n > kOverrunLog - 1 ? n - (kOverrunLog - 1) : 0;
  std::vector<OverrunRecord> out;
  for (std::uint64_t i = first; i < n; ++i) {
    const OverrunSlot& s = overrun_log_[i % kOverrunLog];
    out.push_back({s.tick.load(std::memory_order_relaxed), s.scan_ns.load(std::memory_order_relaxed),
                   s.late_ns.load(std::memory_order_relaxed), s.wake_ns.load(std::memory_order_relaxed),
                   s.block.load(std::memory_order_relaxed),
                   s.block_ns.load(std::memory_order_relaxed), s.epoch.load(std::memory_order_relaxed)});
  }
  const std::uint64_t n2 = overruns_.load(std::memory_order_acquire);
  // Slots rewritten meanwhile belong to records first .. n2 - kOverrunLog: drop those.
  const std::uint64_t stale_below = n2 >= kOverrunLog ? n2 - kOverrunLog + 1 : 0;
  if (stale_below > first) out.erase(out.begin(), out.begin() + static_cast<long>(std::min<std::uint64_t>(stale_below - first, out.size())));
  return out;
}

}  // namespace plcrt
