#pragma once
// The deterministic scan-cycle executor. One scan (base tick k):
//   I/O modules read -> blocks of the tasks due at k, in the fixed order, produce outputs
//   (forced values applied) -> every due block updates its state -> I/O modules write.
// A block status other than Ok, or a non-finite output, latches a fault: remaining blocks are
// not run, state is not updated, every module writes its safe values until clear_fault().
// Nothing here allocates after construction; the scan reads no clock (time is k * period).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

enum class ScanResult : std::uint8_t { Ok = 0, Faulted, Halted };

struct Fault {
  bool active = false;
  int block = -1;          // index into diagram blocks, -1 when raised by a module
  int module = -1;         // index into modules, when raised by a module
  BlockStatus status = BlockStatus::Ok;
  std::int64_t tick = 0;
};

class Executor {
 public:
  explicit Executor(Diagram& d);

  Diagram& diagram() { return d_; }
  const Diagram& diagram() const { return d_; }

  // Sets every block's initial state, zeroes the signals, k = 0, clears faults and forces.
  void reset();
  ScanResult scan();

  std::int64_t tick() const { return k_; }             // ticks done so far
  double time() const { return static_cast<double>(k_) * d_.base_period(); }
  std::span<const double> arena() const { return arena_; }
  std::span<double> arena_mut() { return arena_; }
  double value(int signal, int element = 0) const {
    return arena_[static_cast<std::size_t>(d_.signals()[static_cast<std::size_t>(signal)].offset + element)];
  }
  std::span<const double> signal(int s) const;

  // Forcing, between scans: the forced element keeps `value` whatever its block computes.
  void force(int signal, int element, double value);
  void unforce(int signal, int element);
  void unforce_all();

  const Fault& fault() const { return fault_; }
  std::string fault_message() const;
  void clear_fault();

  // I/O modules, called at the scan boundaries in the order added. Not owned.
  void add_module(IoModule* m) { modules_.push_back(m); }
  const std::vector<IoModule*>& modules() const { return modules_; }

  // Retained state (for carry-over and restart): the state arenas as they are now.
  std::span<const double> state_reals() const { return xs_; }
  std::span<const std::uint64_t> state_words() const { return xw_; }
  std::span<double> state_reals_mut() { return xs_; }
  std::span<std::uint64_t> state_words_mut() { return xw_; }

  std::uint64_t scans() const { return scans_; }
  std::uint64_t faults_raised() const { return faults_raised_; }

 private:
  void raise(int block, BlockStatus s);
  Diagram& d_;
  std::vector<double> arena_;
  std::vector<double> xs_;
  std::vector<std::uint64_t> xw_;
  std::vector<double> work_;
  // Per block, precomputed spans (no allocation per scan).
  std::vector<std::span<const double>> in_spans_;
  std::vector<std::span<double>> out_spans_;
  struct Slot {
    int in_begin, in_count, out_begin, out_count;
    int out_offset, out_size;  // contiguous arena range of its outputs
  };
  std::vector<Slot> slots_;
  std::vector<unsigned char> forced_;
  std::vector<double> force_value_;
  std::vector<int> forced_count_;  // per block
  std::vector<IoModule*> modules_;
  Fault fault_;
  std::int64_t k_ = 0;
  std::uint64_t scans_ = 0, faults_raised_ = 0;
};

}  // namespace plcrt
