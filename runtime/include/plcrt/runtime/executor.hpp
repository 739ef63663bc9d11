#pragma once
// The deterministic scan-cycle executor. One scan (base tick k):
//   tunable swaps applied -> I/O modules read, input images copied into the arena -> blocks of
//   the tasks due at k, in the fixed order, produce outputs (forced values applied) -> every due
//   block updates its state -> output images filled from the arena -> I/O modules write.
// A block status other than Ok, or a non-finite output, latches a fault: remaining blocks are
// not run, state is not updated, every module writes its safe values until clear_fault().
// Nothing here allocates after construction; the scan reads no clock (time is k * period, or
// the start time the scan loop passes in).
//
// A threaded task (TaskInfo::threaded) runs as a job, with deterministic transfer: released at
// the end of the scan of its due tick r, with the signals it reads from other tasks sampled
// then, and published at the start of its next due tick r + D (D its divisor): its outputs and
// state reach the rest of the diagram then, and never in between. The job works on its own
// copies of the arena, the state and the forcing, so it can run on its own thread while the
// scans go on; without threads (sim, test) it runs inline at its release, and the numbers are
// the same bit for bit. The other tasks therefore see a threaded task's outputs one period of
// it late (the Simulink multitasking rate transition), and 0 before its first publication. The executor runs a const Diagram and owns what
// changes while it runs: signal and state arenas, forcing, the active block of each slot.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

class IoHost;
class Clock;
struct StateDiff;

enum class ScanResult : std::uint8_t { Ok = 0, Faulted, Halted };

struct Fault {
  bool active = false;
  int block = -1;          // index into diagram blocks, -1 when raised by a module or a task
  int module = -1;         // index into modules, when raised by a module
  int task = -1;           // index into tasks, when a threaded task missed its deadlines
  BlockStatus status = BlockStatus::Ok;
  std::int64_t tick = 0;
};

// A block rebuilt with changed tunable parameters, waiting to be swapped in (tuning.hpp).
struct TunedBlock {
  int block = -1;
  std::unique_ptr<const Block> instance;
  ParamSet params;
};

class Executor {
 public:
  // Runs `d` against the modules `host` holds for it (host.attach(d) first).
  Executor(const Diagram& d, IoHost& host);
  // Runs `d` against these modules, one per d.modules() entry, in order (not owned).
  Executor(const Diagram& d, std::vector<IoModule*> modules);
  // A diagram without I/O modules (throws std::invalid_argument if it declares any).
  explicit Executor(const Diagram& d);
  // For an online change: runs `d` against modules that are running for another executor.
  // Construction otherwise resets every module; this one leaves them as they are.
  struct KeepModules {};
  Executor(const Diagram& d, IoHost& host, KeepModules);
  Executor(const Diagram& d, std::vector<IoModule*> modules, KeepModules);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  const Diagram& diagram() const { return d_; }

  // Sets every block's initial state, zeroes the signals, k = 0, clears faults and forces.
  void reset();
  // One scan at tick k (t_ns = k * period), then k + 1.
  ScanResult scan();
  // One scan whose start the clock read as t_ns.
  ScanResult scan(std::int64_t t_ns);
  // Deadlines passed over (an overrun): k advances by `ticks` without a scan, so the next scan's
  // time is the true time and each task's dt covers the time it did not run.
  void skip(std::int64_t ticks);
  // Takes over from `old` at a scan boundary (on the scan thread: copies only, no allocation):
  // the state, signal values and forces that `diff` carries (changeover.hpp), the tick, and the
  // schedule of every task that kept its name and period. Faults are not carried.
  // With threaded tasks, `old` must have no job in flight: wait for at_hand_over_point(), then
  // hand_over() (which may raise a fault a job met: look at old.fault() before adopting).
  void adopt(const Executor& old, const StateDiff& diff) noexcept;
  // True when the next scan would publish every job in flight and each is done, so a hand-over
  // now loses nothing and changes no number. Always true without threaded tasks.
  bool at_hand_over_point() const;
  // Publishes those jobs now, as the next scan would have (call when at_hand_over_point()).
  void hand_over() noexcept;

  // Threaded tasks on threads of their own (`plcrt run`); before the first scan, off the scan
  // thread. A task's priority is its TaskInfo::priority, or `scan_priority` less 10 (at least 1)
  // when the diagram leaves it at 0, normal scheduling when both are 0; its CPU is
  // TaskInfo::cpu. Returns what was refused (whole sentences); the threads run either way.
  std::vector<std::string> start_task_threads(int scan_priority);
  bool task_threads_running() const { return threads_running_; }
  // Deadlines a threaded task's job missed (it was still running at its next due tick): then
  // the other tasks keep its last outputs, and it is published at the first scan after it ended.
  // With a limit set, that many missed in a row latch a fault (Fault::task).
  std::uint64_t task_late(int task) const;
  void set_task_fault_after(int n) { task_fault_after_ = n; }
  // The last job's duration [ns] of a threaded task, with a profile clock set (0 otherwise).
  std::int64_t task_job_ns(int task) const;

  std::int64_t tick() const { return k_; }             // the next scan's tick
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
  bool forced(int signal, int element) const;

  // The same from another thread (the service thread taking a remote command): queued without
  // a lock or an allocation and applied at the start of the next scan, in the order posted,
  // before the tunable swaps. False when the queue is full (retry after a scan).
  struct Request {
    enum class Kind : std::uint8_t { Force, Unforce, ClearFault } kind = Kind::Force;
    int signal = -1, element = -1;  // element -1: every element of the signal
    double value = 0;
  };
  bool post(const Request& r);
  std::uint64_t requests_applied() const;

  const Fault& fault() const { return fault_; }
  std::string fault_message() const;
  void clear_fault();

  const std::vector<IoModule*>& modules() const { return modules_; }
  // What each module's last read() and write() returned.
  IoStatus module_read_status(int m) const { return read_status_[static_cast<std::size_t>(m)]; }
  IoStatus module_write_status(int m) const { return write_status_[static_cast<std::size_t>(m)]; }

  // Retained state (for carry-over and restart): the state arenas as they are now.
  std::span<const double> state_reals() const { return xs_; }
  std::span<const std::uint64_t> state_words() const { return xw_; }
  std::span<double> state_reals_mut() { return xs_; }
  std::span<std::uint64_t> state_words_mut() { return xw_; }

  // Tunable changes (tuning.hpp builds them). post() hands a rebuilt block to the scan thread
  // (lock-free, single producer); the next scan swaps it in at its start. The block it replaced
  // comes back through take_retired() (single consumer), to be freed off the scan thread.
  // Returns false when the mailbox is full (the caller keeps ownership and may retry).
  bool post(std::unique_ptr<TunedBlock>& tb);
  std::unique_ptr<TunedBlock> take_retired();
  const Block& active_block(int b) const { return *active_[static_cast<std::size_t>(b)]; }
  std::uint64_t swaps_applied() const;

  // Profiling: with a clock set, each scan records every block's and module's execution time
  // (block_ns, module_ns; one clock read per block boundary). Off by default: the scan then
  // reads no clock at all.
  void set_profile_clock(Clock* c) { profile_clock_ = c; }
  std::span<const std::int64_t> block_ns() const { return block_ns_; }     // per block, last scan (0 = not run)
  std::span<const std::int64_t> module_ns() const { return module_ns_; }   // per module, read + write, last scan

  std::uint64_t scans() const { return scans_; }
  std::uint64_t faults_raised() const { return faults_raised_; }

 private:
  void build();
  void init_state();
  void raise(int block, BlockStatus s);
  void apply_swaps();
  void apply_requests();
  ScanResult run_scan(std::int64_t t_ns);
  std::int64_t period_ns() const;
  bool is_due(std::size_t task, std::int64_t k) const;
  struct Frame;
  struct Job;
  struct Step;
  struct Steps;
  Frame main_frame();
  // Builds the steps of the blocks in `order` (those of `task` only, when >= 0; those of the
  // unthreaded tasks, when -1) on the given frame's arrays.
  void build_steps(Steps& out, const std::vector<int>& order, int task, const Frame& f,
                   const std::vector<std::span<const double>>& in, const std::vector<std::span<double>>& outs,
                   const std::vector<std::span<const double>>& outc, const Block* const* active, const int* forced_count);
  // Runs the outputs of the steps whose task `run` marks (nullptr: every step's task runs), then
  // the updates of those with state. Returns the block that failed (-1: none) and its status.
  int run_blocks(const Frame& f, const Steps& steps, const unsigned char* run, ScanInfo si, Clock* pc,
                 std::int64_t& t_prev, BlockStatus& status);
  template <bool Profile, bool All>
  int run_steps(const Frame& f, const Steps& steps, const unsigned char* run, ScanInfo si, Clock* pc,
                std::int64_t& t_prev, BlockStatus& status);
  void build_jobs();
  void release(Job& j, const ScanInfo& si);
  bool publish(Job& j);  // true when it raised the fault the job met
  static void run_job(Executor& ex, Job& j);
  void retire_deferred();
  void stop_task_threads();

  const Diagram& d_;
  std::vector<double> arena_;
  std::vector<double> xs_;
  std::vector<std::uint64_t> xw_;
  // Scratch per task (blocks of one task run one at a time; tasks may later run on their own
  // threads, so they do not share it).
  std::vector<std::vector<double>> work_;
  // Per block, precomputed spans (no allocation per scan).
  std::vector<std::span<const double>> in_spans_;
  std::vector<std::span<double>> out_spans_;
  std::vector<std::span<const double>> out_cspans_;  // the same, read-only, for update_with_outputs
  // What run_blocks() reads of a block, in one compact record: its ports' spans, its outputs'
  // arena range, its task and its state (whose sizes a tuning swap keeps: tuning.cpp), so that
  // the scan does not reach into the compiled block or the Block object for them.
  struct Slot {
    int in_begin, in_count, out_begin, out_count;
    int out_offset, out_size;  // contiguous arena range of its outputs
    int task;
    int state_real_offset, state_reals, state_word_offset, state_words;
  };
  std::vector<Slot> slots_;
  // The scan's order of the blocks of the unthreaded tasks, as steps (a threaded task's job has
  // its own): everything run_blocks() reads of a block, with the pointers resolved at build.
  std::unique_ptr<Steps> main_steps_;
  std::vector<const Block*> active_;                 // per block: the instance that runs
  std::vector<std::unique_ptr<TunedBlock>> tuned_;   // per block: the swapped-in one, if any
  std::vector<unsigned char> forced_;
  std::vector<double> force_value_;
  std::vector<int> forced_count_;  // per block
  // Module channels <-> arena, copied at the scan boundaries.
  struct ChannelCopy {
    IoModule* m;
    int channel;
    int offset, size;  // arena range
  };
  std::vector<ChannelCopy> in_copies_, out_copies_;
  std::vector<IoModule*> modules_;
  std::vector<IoStatus> read_status_, write_status_;
  // Task scheduling: a task runs on its own ticks; dt covers what it missed (run_scan).
  std::vector<std::int64_t> last_run_;
  std::vector<unsigned char> due_;
  std::vector<double> task_dt_;
  Clock* profile_clock_ = nullptr;
  std::vector<std::int64_t> block_ns_, module_ns_;
  std::vector<unsigned char> run_now_;  // per task: due and not threaded (run by this scan)
  // Threaded tasks: one job each; job_of_task_[t] indexes jobs_ (-1: not threaded).
  std::vector<std::unique_ptr<Job>> jobs_;
  std::vector<int> job_of_task_;
  // Tuned blocks replaced while their task's job was in flight: retired after its publication.
  std::vector<TunedBlock*> deferred_;
  bool threads_running_ = false;
  std::uint64_t config_gen_ = 0;  // counts changes of forcing and of active instances (release())
  int task_fault_after_ = 0;
  struct Mailboxes;
  std::unique_ptr<Mailboxes> mb_;
  Fault fault_;
  std::int64_t k_ = 0;
  std::uint64_t scans_ = 0, faults_raised_ = 0;
};

}  // namespace plcrt
