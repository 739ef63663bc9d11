#include "plcrt/runtime/executor.hpp"

#include <pthread.h>
#include <sched.h>
#include <semaphore.h>

#include <algorithm>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/io_host.hpp"

namespace plcrt {

// Two single-producer/single-consumer rings between the service thread and the scan thread
// (Boost.Lockfree: wait-free push and pop, no allocation after construction): rebuilt blocks
// in, replaced blocks out. Capacity bounds the changes that can wait for one scan boundary.
struct Executor::Mailboxes {
  static constexpr std::size_t kCapacity = 64;
  boost::lockfree::spsc_queue<TunedBlock*, boost::lockfree::capacity<kCapacity>> incoming;
  boost::lockfree::spsc_queue<TunedBlock*, boost::lockfree::capacity<kCapacity>> retired;
  std::atomic<std::uint64_t> applied{0};
  // Forcing and fault acknowledgement from the service thread (Executor::post(Request)).
  boost::lockfree::spsc_queue<Request, boost::lockfree::capacity<kCapacity>> requests;
  std::atomic<std::uint64_t> requests_applied{0};
};

// The arrays one run of blocks works on: the executor's own (the scan), or a threaded task's
// private copies (its job), so that a job in flight and the scans never touch the same memory.
struct Executor::Frame {
  double* arena;
  double* xs;
  std::uint64_t* xw;
  const unsigned char* forced;
  const double* force_value;
  std::int64_t* block_ns;
};

// One block of an order list as run_blocks() reads it, with every pointer into the frame's
// arrays resolved when the executor is built (none of those arrays moves after): the scan loads
// a block's arguments from here as they are passed, and derives nothing.
struct Executor::Step {
  const Block* const* block;  // the frame's active instance of it (a tuning swap changes that)
  In in;
  Out out;
  ConstState cx;              // its state, as output() reads it
  std::span<double> work;     // its task's scratch
  double* y;                  // its outputs' contiguous range in the frame's arena
  const int* forced_count;    // the frame's count of its forced elements
  std::uint32_t y_size;
  int y_offset;               // of y in the arena (and in the forcing arrays)
  int task;
  int index;                  // into the diagram's blocks
  // For update_with_outputs.
  In outc;
  State x;
};

// An order list as steps: every block, and the same order with only the blocks that have state,
// so that the update pass touches none of the others (block.hpp: update() is for those only).
struct Executor::Steps {
  std::vector<Step> all, stateful;
};

// A threaded task's job: full-size private copies (offsets as in the executor's arrays, so the
// spans and ranges are the diagram's own), the ranges copied at its release and publication,
// and its thread. Sized once in build(); nothing is allocated after.
struct Executor::Job {
  struct Range {
    int offset, size;
  };
  int task = -1;
  std::vector<int> order;           // the task's blocks, in execution order
  Steps steps;                      // the same, on the job's own arrays
  std::vector<double> arena, xs;
  std::vector<std::uint64_t> xw;
  std::vector<std::span<const double>> in, outc;
  std::vector<std::span<double>> out;
  std::vector<unsigned char> forced;
  std::vector<double> force_value;
  std::vector<int> forced_count;
  std::vector<const Block*> active;
  std::vector<std::int64_t> block_ns;
  std::vector<Range> inputs;   // signals of other tasks it reads: sampled at release
  std::vector<Range> outputs;  // its blocks' outputs: published
  std::vector<Range> reals, words;  // its blocks' state: in at release, out at publication
  Frame frame{};
  ScanInfo si{};
  Clock* pc = nullptr;
  // The job's result, read by the scan thread once `done`.
  int fault_block = -1;
  BlockStatus fault_status = BlockStatus::Ok;
  std::int64_t ns = 0;
  // The scan thread's bookkeeping.
  bool in_flight = false;
  std::uint64_t late_run = 0;
  std::uint64_t config_seen = ~std::uint64_t{0};  // config_gen_ at the last copy of forcing and instances
  std::atomic<std::uint64_t> late{0};  // one writer (the scan thread); read by the service thread
  // Its thread (start_task_threads): woken by a POSIX semaphore, whose sem_post is lock-free
  // and async-signal-safe (one futex wake when the thread sleeps on it).
  std::atomic<bool> done{true};
  std::atomic<bool> quit{false};
  std::thread thread;
  sem_t go{};
  Job() { sem_init(&go, 0, 0); }
  ~Job() { sem_destroy(&go); }
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;
};

Executor::Executor(const Diagram& d, IoHost& host) : Executor(d, host.bind(d)) {}

Executor::Executor(const Diagram& d) : Executor(d, std::vector<IoModule*>{}) {}

Executor::Executor(const Diagram& d, IoHost& host, KeepModules k) : Executor(d, host.bind(d), k) {}

Executor::Executor(const Diagram& d, std::vector<IoModule*> modules) : Executor(d, std::move(modules), KeepModules{}) {
  reset();
}

Executor::Executor(const Diagram& d, std::vector<IoModule*> modules, KeepModules) : d_(d), modules_(std::move(modules)) {
  if (modules_.size() != d.modules().size())
    throw std::invalid_argument("diagram '" + d.name() + "' declares " + std::to_string(d.modules().size()) +
                                " I/O modules but " + std::to_string(modules_.size()) + " were given (attach an IoHost)");
  for (std::size_t i = 0; i < modules_.size(); ++i)
    if (!modules_[i])
      throw std::invalid_argument("I/O module '" + d.modules()[i].name + "' has no instance (IoHost::attach first)");
  build();
}

Executor::~Executor() {
  stop_task_threads();
  for (TunedBlock* t : deferred_) delete t;
  // Whatever is still in the rings is owned here now.
  TunedBlock* p = nullptr;
  while (mb_->incoming.pop(p)) delete p;
  while (mb_->retired.pop(p)) delete p;
}

void Executor::build() {
  const Diagram& d = d_;
  mb_ = std::make_unique<Mailboxes>();
  arena_.assign(static_cast<std::size_t>(d.arena_size()), 0.0);
  xs_.assign(static_cast<std::size_t>(d.state_reals()), 0.0);
  xw_.assign(static_cast<std::size_t>(d.state_words()), 0);
  std::vector<int> task_work(d.tasks().size(), 1);
  for (const auto& cb : d.blocks())
    task_work[static_cast<std::size_t>(cb.task)] = std::max(task_work[static_cast<std::size_t>(cb.task)], cb.block->work_reals());
  work_.resize(d.tasks().size());
  for (std::size_t t = 0; t < work_.size(); ++t) work_[t].assign(static_cast<std::size_t>(task_work[t]), 0.0);
  forced_.assign(arena_.size(), 0);
  force_value_.assign(arena_.size(), 0.0);
  forced_count_.assign(d.blocks().size(), 0);
  slots_.resize(d.blocks().size());
  active_.resize(d.blocks().size());
  tuned_.resize(d.blocks().size());
  block_ns_.assign(d.blocks().size(), 0);
  module_ns_.assign(modules_.size(), 0);
  read_status_.assign(modules_.size(), IoStatus::Ok);
  write_status_.assign(modules_.size(), IoStatus::Ok);
  last_run_.assign(d.tasks().size(), -1);
  due_.assign(d.tasks().size(), 0);
  run_now_.assign(d.tasks().size(), 0);
  task_dt_.assign(d.tasks().size(), 0.0);
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
    active_[b] = cb.block.get();
    Slot& s = slots_[b];
    s.task = cb.task;
    s.state_real_offset = cb.state_real_offset;
    s.state_reals = cb.block->state_reals();
    s.state_word_offset = cb.state_word_offset;
    s.state_words = cb.block->state_words();
    s.in_begin = static_cast<int>(in_spans_.size());
    s.in_count = static_cast<int>(cb.input_signal.size());
    for (int sig : cb.input_signal) {
      const auto& si = d.signals()[static_cast<std::size_t>(sig)];
      in_spans_.emplace_back(arena_.data() + si.offset, static_cast<std::size_t>(si.size));
    }
    s.out_begin = static_cast<int>(out_spans_.size());
    s.out_count = static_cast<int>(cb.output_signal.size());
    s.out_offset = 0;
    s.out_size = 0;
    for (std::size_t i = 0; i < cb.output_signal.size(); ++i) {
      const auto& si = d.signals()[static_cast<std::size_t>(cb.output_signal[i])];
      out_spans_.emplace_back(arena_.data() + si.offset, static_cast<std::size_t>(si.size));
      out_cspans_.emplace_back(arena_.data() + si.offset, static_cast<std::size_t>(si.size));
      if (i == 0) s.out_offset = si.offset;
      s.out_size += si.size;  // outputs of one block are contiguous (laid out together)
    }
  }
  // Every module channel maps to an arena range through the module's port block: output
  // channels are the port block's inputs (driven by the diagram), input channels its outputs.
  for (std::size_t mi = 0; mi < d.modules().size(); ++mi) {
    const ModuleDecl& decl = d.modules()[mi];
    IoModule* m = modules_[mi];
    const auto& cb = d.blocks()[static_cast<std::size_t>(decl.port_block)];
    int in_port = 0, out_port = 0;
    for (std::size_t c = 0; c < decl.channels.size(); ++c) {
      const auto& ch = m->channels()[c];
      if (ch.dir == Direction::Output) {
        const auto& si = d.signals()[static_cast<std::size_t>(cb.input_signal[static_cast<std::size_t>(in_port++)])];
        out_copies_.push_back({m, static_cast<int>(c), si.offset, si.size});
      } else {
        const auto& si = d.signals()[static_cast<std::size_t>(cb.output_signal[static_cast<std::size_t>(out_port++)])];
        in_copies_.push_back({m, static_cast<int>(c), si.offset, si.size});
      }
    }
  }
  build_jobs();
  main_steps_ = std::make_unique<Steps>();
  build_steps(*main_steps_, d.order(), -1, main_frame(), in_spans_, out_spans_, out_cspans_, active_.data(),
              forced_count_.data());
  init_state();
}

namespace {

// The executor's safety net: true when a value of y[0 .. n) is not finite. x - x is +0 for a
// finite x and NaN for an infinite or NaN one, so the sum is NaN exactly when a value is not
// finite, whatever the order of the sum: one test a block rather than a branch a value, and for
// the usual few outputs no loop either.
inline bool any_non_finite(const double* y, std::uint32_t n) {
  double z = 0.0;
  switch (n) {
    case 4: z += y[3] - y[3]; [[fallthrough]];
    case 3: z += y[2] - y[2]; [[fallthrough]];
    case 2: z += y[1] - y[1]; [[fallthrough]];
    case 1: z += y[0] - y[0]; [[fallthrough]];
    case 0: break;
    default:
      for (std::uint32_t e = 0; e < n; ++e) z += y[e] - y[e];
  }
  return z != z;
}

}  // namespace

void Executor::build_steps(Steps& out, const std::vector<int>& order, int task, const Frame& f,
                           const std::vector<std::span<const double>>& in, const std::vector<std::span<double>>& outs,
                           const std::vector<std::span<const double>>& outc, const Block* const* active,
                           const int* forced_count) {
  out.all.clear();
  out.stateful.clear();
  for (int b : order) {
    const auto bi = static_cast<std::size_t>(b);
    const Slot& s = slots_[bi];
    // The main order leaves out the threaded tasks' blocks: their jobs run them.
    if (task >= 0 ? s.task != task : job_of_task_[static_cast<std::size_t>(s.task)] >= 0) continue;
    auto& work = work_[static_cast<std::size_t>(s.task)];
    const auto nx = static_cast<std::size_t>(s.state_reals), nw = static_cast<std::size_t>(s.state_words);
    Step st{};
    st.block = active + b;
    st.in = In(in.data() + s.in_begin, static_cast<std::size_t>(s.in_count));
    st.out = Out(outs.data() + s.out_begin, static_cast<std::size_t>(s.out_count));
    st.cx = ConstState{std::span<const double>(f.xs + s.state_real_offset, nx),
                       std::span<const std::uint64_t>(f.xw + s.state_word_offset, nw)};
    st.work = std::span<double>(work.data(), work.size());
    st.y = f.arena + s.out_offset;
    st.y_offset = s.out_offset;
    st.y_size = static_cast<std::uint32_t>(s.out_size);
    st.forced_count = forced_count + b;
    st.task = s.task;
    st.index = b;
    st.outc = In(outc.data() + s.out_begin, static_cast<std::size_t>(s.out_count));
    st.x = State{std::span<double>(f.xs + s.state_real_offset, nx), std::span<std::uint64_t>(f.xw + s.state_word_offset, nw)};
    out.all.push_back(st);
    if (nx > 0 || nw > 0) out.stateful.push_back(st);
  }
}

void Executor::build_jobs() {
  const Diagram& d = d_;
  job_of_task_.assign(d.tasks().size(), -1);
  for (std::size_t t = 0; t < d.tasks().size(); ++t) {
    if (!d.tasks()[t].threaded) continue;
    job_of_task_[t] = static_cast<int>(jobs_.size());
    auto j = std::make_unique<Job>();
    j->task = static_cast<int>(t);
    j->arena.assign(arena_.size(), 0.0);
    j->xs.assign(xs_.size(), 0.0);
    j->xw.assign(xw_.size(), 0);
    j->forced.assign(arena_.size(), 0);
    j->force_value.assign(arena_.size(), 0.0);
    j->forced_count.assign(d.blocks().size(), 0);
    j->active = active_;
    j->block_ns.assign(d.blocks().size(), 0);
    // The same spans as the executor's, into the private arena.
    auto rebase = [&](auto sp) { return decltype(sp)(j->arena.data() + (sp.data() - arena_.data()), sp.size()); };
    for (const auto& sp : in_spans_) j->in.push_back(rebase(sp));
    for (const auto& sp : out_spans_) j->out.push_back(rebase(sp));
    for (const auto& sp : out_cspans_) j->outc.push_back(rebase(sp));
    std::vector<unsigned char> seen(d.signals().size(), 0);
    for (int b : d.order()) {
      const auto& cb = d.blocks()[static_cast<std::size_t>(b)];
      if (cb.task != static_cast<int>(t)) continue;
      j->order.push_back(b);
      for (int sig : cb.input_signal) {
        const auto& si = d.signals()[static_cast<std::size_t>(sig)];
        if (d.blocks()[static_cast<std::size_t>(si.block)].task == static_cast<int>(t) || seen[static_cast<std::size_t>(sig)]) continue;
        seen[static_cast<std::size_t>(sig)] = 1;
        j->inputs.push_back({si.offset, si.size});
      }
      const Slot& sl = slots_[static_cast<std::size_t>(b)];
      if (sl.out_size > 0) j->outputs.push_back({sl.out_offset, sl.out_size});
      if (cb.block->state_reals() > 0) j->reals.push_back({cb.state_real_offset, cb.block->state_reals()});
      if (cb.block->state_words() > 0) j->words.push_back({cb.state_word_offset, cb.block->state_words()});
    }
    // Blocks are laid out in execution order, so the ranges of consecutive blocks of the task
    // usually touch: merged, a release or a publication is a few copies, not one per block.
    for (auto* v : {&j->outputs, &j->reals, &j->words}) {
      std::vector<Job::Range> merged;
      for (const auto& r : *v) {
        if (!merged.empty() && merged.back().offset + merged.back().size == r.offset) merged.back().size += r.size;
        else merged.push_back(r);
      }
      *v = std::move(merged);
    }
    j->frame = Frame{j->arena.data(), j->xs.data(), j->xw.data(), j->forced.data(), j->force_value.data(), j->block_ns.data()};
    build_steps(j->steps, d.order(), static_cast<int>(t), j->frame, j->in, j->out, j->outc, j->active.data(),
                j->forced_count.data());
    jobs_.push_back(std::move(j));
  }
  deferred_.reserve(Mailboxes::kCapacity);
}

std::vector<std::string> Executor::start_task_threads(int scan_priority) {
  std::vector<std::string> refused;
  if (threads_running_) return refused;
  for (auto& jp : jobs_) {
    Job& j = *jp;
    const TaskInfo& ti = d_.tasks()[static_cast<std::size_t>(j.task)];
    j.quit.store(false);
    j.thread = std::thread([this, &j] {
      // The stack the jobs will use, faulted in now rather than in the first job.
      {
        volatile char pre[256 * 1024];
        for (std::size_t i = 0; i < sizeof pre; i += 4096) pre[i] = 0;
      }
      for (;;) {
        while (sem_wait(&j.go) != 0 && errno == EINTR) {
        }
        if (j.quit.load(std::memory_order_acquire)) return;
        run_job(*this, j);
        j.done.store(true, std::memory_order_release);
      }
    });
    const std::string name = ("plcrt-" + ti.name).substr(0, 15);
    pthread_setname_np(j.thread.native_handle(), name.c_str());
    const int prio = ti.priority > 0 ? ti.priority : scan_priority > 0 ? std::max(1, scan_priority - 10) : 0;
    if (prio > 0 && scan_priority > 0 && prio >= scan_priority)
      refused.push_back("Threaded task '" + ti.name + "' runs at priority " + std::to_string(prio) + ", not below the scan's " +
                        std::to_string(scan_priority) + ": its jobs can delay scans; give it a lower 'priority'.");
    if (prio > 0) {
      sched_param sp{};
      sp.sched_priority = prio;
      if (int e = pthread_setschedparam(j.thread.native_handle(), SCHED_FIFO, &sp); e != 0)
        refused.push_back("SCHED_FIFO priority " + std::to_string(prio) + " for threaded task '" + ti.name + "' was refused (" +
                          std::strerror(e) + "): its jobs run under normal scheduling and may miss their deadlines under load.");
    }
    if (ti.cpu >= 0) {
      cpu_set_t cs;
      CPU_ZERO(&cs);
      CPU_SET(static_cast<unsigned>(ti.cpu), &cs);
      if (int e = pthread_setaffinity_np(j.thread.native_handle(), sizeof cs, &cs); e != 0)
        refused.push_back("Threaded task '" + ti.name + "' could not be pinned to CPU " + std::to_string(ti.cpu) + " (" +
                          std::strerror(e) + "): it may migrate between CPUs; check the CPU is online and in the process's cpuset.");
    }
  }
  threads_running_ = !jobs_.empty();
  return refused;
}

void Executor::stop_task_threads() {
  for (auto& jp : jobs_) {
    if (!jp->thread.joinable()) continue;
    jp->quit.store(true, std::memory_order_release);
    sem_post(&jp->go);
    jp->thread.join();
  }
  threads_running_ = false;
}

std::uint64_t Executor::task_late(int task) const {
  const int j = job_of_task_[static_cast<std::size_t>(task)];
  return j < 0 ? 0 : jobs_[static_cast<std::size_t>(j)]->late.load(std::memory_order_relaxed);
}

std::int64_t Executor::task_job_ns(int task) const {
  const int j = job_of_task_[static_cast<std::size_t>(task)];
  return j < 0 ? 0 : jobs_[static_cast<std::size_t>(j)]->ns;
}

void Executor::reset() {
  for (auto* m : modules_) m->reset();
  init_state();
}

// A job's run: the same block loop as a scan, on the job's own frame.
void Executor::run_job(Executor& ex, Job& j) {
  std::int64_t t_prev = j.pc ? j.pc->now_ns() : 0;
  const std::int64_t t0 = t_prev;
  BlockStatus st = BlockStatus::Ok;
  j.fault_block = ex.run_blocks(j.frame, j.steps, nullptr, j.si, j.pc, t_prev, st);  // its steps are its task's
  j.fault_status = st;
  j.ns = j.pc ? t_prev - t0 : 0;
}

void Executor::init_state() {
  // A job still running (a reset between runs of `plcrt run`) ends before its arrays are reset.
  for (auto& jp : jobs_) {
    while (!jp->done.load(std::memory_order_acquire)) std::this_thread::yield();
    jp->in_flight = false;
    jp->late.store(0, std::memory_order_relaxed);
    jp->late_run = 0;
    jp->fault_block = -1;
    std::fill(jp->arena.begin(), jp->arena.end(), 0.0);
  }
  std::fill(arena_.begin(), arena_.end(), 0.0);
  for (std::size_t b = 0; b < d_.blocks().size(); ++b) {
    const auto& cb = d_.blocks()[b];
    const Block& blk = *active_[b];
    State st{std::span<double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(blk.state_reals())),
             std::span<std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(blk.state_words()))};
    blk.initialize(st);
  }
  unforce_all();
  fault_ = Fault();
  std::fill(last_run_.begin(), last_run_.end(), -1);
  k_ = 0;
}

std::span<const double> Executor::signal(int s) const {
  const auto& si = d_.signals()[static_cast<std::size_t>(s)];
  return {arena_.data() + si.offset, static_cast<std::size_t>(si.size)};
}

void Executor::force(int signal, int element, double value) {
  ++config_gen_;
  const auto& si = d_.signals()[static_cast<std::size_t>(signal)];
  int lo = element < 0 ? 0 : element, hi = element < 0 ? si.size : element + 1;
  for (int e = lo; e < hi; ++e) {
    auto idx = static_cast<std::size_t>(si.offset + e);
    if (!forced_[idx]) ++forced_count_[static_cast<std::size_t>(si.block)];
    forced_[idx] = 1;
    force_value_[idx] = value;
    arena_[idx] = value;
  }
}

void Executor::unforce(int signal, int element) {
  ++config_gen_;
  const auto& si = d_.signals()[static_cast<std::size_t>(signal)];
  int lo = element < 0 ? 0 : element, hi = element < 0 ? si.size : element + 1;
  for (int e = lo; e < hi; ++e) {
    auto idx = static_cast<std::size_t>(si.offset + e);
    if (forced_[idx]) --forced_count_[static_cast<std::size_t>(si.block)];
    forced_[idx] = 0;
  }
}

bool Executor::forced(int signal, int element) const {
  const auto& si = d_.signals()[static_cast<std::size_t>(signal)];
  return forced_[static_cast<std::size_t>(si.offset + (element < 0 ? 0 : element))] != 0;
}

void Executor::unforce_all() {
  ++config_gen_;
  std::fill(forced_.begin(), forced_.end(), 0);
  std::fill(forced_count_.begin(), forced_count_.end(), 0);
}

void Executor::raise(int block, BlockStatus s) {
  fault_.active = true;
  fault_.block = block;
  fault_.module = -1;
  fault_.status = s;
  fault_.tick = k_;
  ++faults_raised_;
}

void Executor::clear_fault() { fault_ = Fault(); }

std::string Executor::fault_message() const {
  if (!fault_.active) return "no fault";
  std::string at = "at t = " + std::to_string(static_cast<double>(fault_.tick) * d_.base_period()) + " s (scan " +
                   std::to_string(fault_.tick) + ")";
  if (fault_.task >= 0) {
    const auto& t = d_.tasks()[static_cast<std::size_t>(fault_.task)];
    return "threaded task '" + t.name + "' missed " + std::to_string(task_fault_after_) + " deadlines in a row " + at +
           " (its jobs ran longer than its period " + std::to_string(t.period) + " s); outputs driven to their safe values";
  }
  if (fault_.module >= 0) {
    const auto* m = modules_[static_cast<std::size_t>(fault_.module)];
    return "I/O module '" + m->name() + "' faulted the diagram " + at + ": " + m->fault_reason();
  }
  const auto& cb = d_.blocks()[static_cast<std::size_t>(fault_.block)];
  return "block '" + cb.name + "' (" + cb.type + ") faulted " + at + ": " + block_status_name(fault_.status) +
         "; outputs driven to their safe values";
}

bool Executor::post(std::unique_ptr<TunedBlock>& tb) {
  if (!tb || tb->block < 0 || static_cast<std::size_t>(tb->block) >= active_.size()) return false;
  if (!mb_->incoming.push(tb.get())) return false;
  tb.release();
  return true;
}

std::unique_ptr<TunedBlock> Executor::take_retired() {
  TunedBlock* p = nullptr;
  if (!mb_->retired.pop(p)) return nullptr;
  return std::unique_ptr<TunedBlock>(p);
}

bool Executor::post(const Request& r) {
  if (r.kind != Request::Kind::ClearFault &&
      (r.signal < 0 || static_cast<std::size_t>(r.signal) >= d_.signals().size() ||
       r.element >= d_.signals()[static_cast<std::size_t>(r.signal)].size))
    return false;
  return mb_->requests.push(r);
}

std::uint64_t Executor::requests_applied() const { return mb_->requests_applied.load(std::memory_order_acquire); }

void Executor::apply_requests() {
  Request r;
  while (mb_->requests.pop(r)) {
    switch (r.kind) {
      case Request::Kind::Force: force(r.signal, r.element, r.value); break;
      case Request::Kind::Unforce: unforce(r.signal, r.element); break;
      case Request::Kind::ClearFault: clear_fault(); break;
    }
    mb_->requests_applied.fetch_add(1, std::memory_order_release);
  }
}

std::uint64_t Executor::swaps_applied() const { return mb_->applied.load(std::memory_order_acquire); }

void Executor::apply_swaps() {
  // At the scan boundary: swap pointers only. The replaced block goes back to the service
  // thread through the second ring; a swap waits while that ring is full (it never frees here).
  // A block of a threaded task swapped while its job is in flight: the job runs the instance it
  // took at its release, so the replaced one waits (deferred_) until the job is published.
  TunedBlock* p = nullptr;
  while (mb_->retired.write_available() > 0 && deferred_.size() < deferred_.capacity() && mb_->incoming.pop(p)) {
    const auto b = static_cast<std::size_t>(p->block);
    std::unique_ptr<TunedBlock> in(p);
    active_[b] = in->instance.get();
    ++config_gen_;
    std::swap(tuned_[b], in);
    // `in` now holds the block swapped in before (none when the diagram's own instance was the
    // active one: that stays with the diagram).
    if (in) {
      const int j = job_of_task_[static_cast<std::size_t>(d_.blocks()[b].task)];
      if (j >= 0 && jobs_[static_cast<std::size_t>(j)]->in_flight) deferred_.push_back(in.release());
      else mb_->retired.push(in.release());
    }
    mb_->applied.fetch_add(1, std::memory_order_release);
  }
}

void Executor::retire_deferred() {
  std::size_t keep = 0;
  for (TunedBlock* t : deferred_) {
    const int j = job_of_task_[static_cast<std::size_t>(d_.blocks()[static_cast<std::size_t>(t->block)].task)];
    if (!jobs_[static_cast<std::size_t>(j)]->in_flight && mb_->retired.push(t)) continue;
    deferred_[keep++] = t;
  }
  deferred_.resize(keep);  // shrinking never allocates
}

bool Executor::is_due(std::size_t t, std::int64_t k) const {
  const std::int64_t div = d_.tasks()[t].divisor;
  const std::int64_t last = last_run_[t];
  return k % div == 0 || (last >= 0 && k - last >= 2 * div);
}

void Executor::release(Job& j, const ScanInfo& si) {
  for (const auto& r : j.inputs) std::copy_n(arena_.begin() + r.offset, r.size, j.arena.begin() + r.offset);
  for (const auto& r : j.reals) std::copy_n(xs_.begin() + r.offset, r.size, j.xs.begin() + r.offset);
  for (const auto& r : j.words) std::copy_n(xw_.begin() + r.offset, r.size, j.xw.begin() + r.offset);
  // Forcing and the active instances change rarely: copied only when they did, so that a
  // release writes nothing else the job's thread must fetch again.
  if (j.config_seen != config_gen_) {
    for (const auto& r : j.outputs) {
      std::copy_n(forced_.begin() + r.offset, r.size, j.forced.begin() + r.offset);
      std::copy_n(force_value_.begin() + r.offset, r.size, j.force_value.begin() + r.offset);
    }
    for (int b : j.order) {
      j.forced_count[static_cast<std::size_t>(b)] = forced_count_[static_cast<std::size_t>(b)];
      j.active[static_cast<std::size_t>(b)] = active_[static_cast<std::size_t>(b)];
    }
    j.config_seen = config_gen_;
  }
  j.si = si;
  j.si.dt = task_dt_[static_cast<std::size_t>(j.task)];
  j.pc = profile_clock_;
  j.fault_block = -1;
  j.in_flight = true;
  if (j.thread.joinable()) {
    j.done.store(false, std::memory_order_relaxed);
    sem_post(&j.go);  // orders everything above before the job's start
  } else {
    run_job(*this, j);
  }
}

bool Executor::publish(Job& j) {
  for (const auto& r : j.outputs) {
    std::copy_n(j.arena.begin() + r.offset, r.size, arena_.begin() + r.offset);
    // A force posted while the job was in flight shows at once, as on any other signal.
    for (int e = r.offset; e < r.offset + r.size; ++e)
      if (forced_[static_cast<std::size_t>(e)]) arena_[static_cast<std::size_t>(e)] = force_value_[static_cast<std::size_t>(e)];
  }
  for (const auto& r : j.reals) std::copy_n(j.xs.begin() + r.offset, r.size, xs_.begin() + r.offset);
  for (const auto& r : j.words) std::copy_n(j.xw.begin() + r.offset, r.size, xw_.begin() + r.offset);
  if (j.pc)
    for (int b : j.order) block_ns_[static_cast<std::size_t>(b)] = j.block_ns[static_cast<std::size_t>(b)];
  j.in_flight = false;
  if (!deferred_.empty()) retire_deferred();
  if (j.fault_block >= 0 && !fault_.active) {
    raise(j.fault_block, j.fault_status);
    return true;
  }
  return false;
}

bool Executor::at_hand_over_point() const {
  for (const auto& jp : jobs_)
    if (jp->in_flight && (!jp->done.load(std::memory_order_acquire) || !is_due(static_cast<std::size_t>(jp->task), k_)))
      return false;
  return true;
}

void Executor::hand_over() noexcept {
  for (auto& jp : jobs_)
    if (jp->in_flight && jp->done.load(std::memory_order_acquire)) publish(*jp);
}

std::int64_t Executor::period_ns() const { return std::llround(d_.base_period() * 1e9); }

void Executor::adopt(const Executor& old, const StateDiff& diff) noexcept {
  ++config_gen_;
  for (const auto& c : diff.reals) std::copy_n(old.xs_.begin() + c.from, c.n, xs_.begin() + c.to);
  for (const auto& c : diff.words) std::copy_n(old.xw_.begin() + c.from, c.n, xw_.begin() + c.to);
  for (const auto& c : diff.signals) {
    std::copy_n(old.arena_.begin() + c.from, c.n, arena_.begin() + c.to);
    std::copy_n(old.forced_.begin() + c.from, c.n, forced_.begin() + c.to);
    std::copy_n(old.force_value_.begin() + c.from, c.n, force_value_.begin() + c.to);
  }
  for (std::size_t b = 0; b < slots_.size(); ++b) {
    int n = 0;
    for (int e = 0; e < slots_[b].out_size; ++e) n += forced_[static_cast<std::size_t>(slots_[b].out_offset + e)] ? 1 : 0;
    forced_count_[b] = n;
  }
  for (const auto& [from, to] : diff.tasks) last_run_[static_cast<std::size_t>(to)] = old.last_run_[static_cast<std::size_t>(from)];
  k_ = old.k_;
}

void Executor::skip(std::int64_t ticks) {
  if (ticks > 0) k_ += ticks;
}

// The virtual clock's time k T in nanoseconds, saturating at 2^63 - 1 (292 years) rather than
// overflowing: a run of 10^10 scans of a long period would pass it.
ScanResult Executor::scan() {
  std::int64_t t = 0;
  if (__builtin_mul_overflow(k_, period_ns(), &t)) t = std::numeric_limits<std::int64_t>::max();
  return run_scan(t);
}
ScanResult Executor::scan(std::int64_t t_ns) { return run_scan(t_ns); }

Executor::Frame Executor::main_frame() {
  return Frame{arena_.data(), xs_.data(), xw_.data(), forced_.data(), force_value_.data(), block_ns_.data()};
}

int Executor::run_blocks(const Frame& f, const Steps& steps, const unsigned char* run, ScanInfo si, Clock* pc,
                         std::int64_t& t_prev, BlockStatus& status) {
  // Profiling is its own instantiation, so that the common loop tests no clock; so is the usual
  // scan that runs every task (a job's always does), so that it tests no task.
  if (pc) return run ? run_steps<true, false>(f, steps, run, si, pc, t_prev, status) : run_steps<true, true>(f, steps, run, si, pc, t_prev, status);
  return run ? run_steps<false, false>(f, steps, run, si, pc, t_prev, status) : run_steps<false, true>(f, steps, run, si, pc, t_prev, status);
}

template <bool Profile, bool All>
int Executor::run_steps(const Frame& f, const Steps& steps, [[maybe_unused]] const unsigned char* run, ScanInfo si,
                        [[maybe_unused]] Clock* pc, std::int64_t& t_prev, BlockStatus& status) {
  const double* const dt = task_dt_.data();
  for (const Step *s = steps.all.data(), *end = s + steps.all.size(); s != end; ++s) {
    const int task = s->task;
    if constexpr (!All) {
      if (!run[task]) {
        if constexpr (Profile) f.block_ns[s->index] = 0;
        continue;
      }
    }
    si.dt = dt[task];
    const BlockStatus st = (*s->block)->output(si, s->in, s->cx, s->out, s->work);
    // Safety net for every block: a non-finite value never leaves a block.
    if (st != BlockStatus::Ok || any_non_finite(s->y, s->y_size)) [[unlikely]] {
      status = st != BlockStatus::Ok ? st : BlockStatus::NonFiniteOutput;
      return s->index;
    }
    if (*s->forced_count > 0) [[unlikely]] {
      for (std::uint32_t e = 0; e < s->y_size; ++e) {
        const auto idx = static_cast<std::size_t>(s->y_offset) + e;
        if (f.forced[idx]) s->y[e] = f.force_value[idx];
      }
    }
    if constexpr (Profile) {
      const std::int64_t t = pc->now_ns();
      f.block_ns[s->index] = t - t_prev;
      t_prev = t;
    }
  }
  for (const Step *s = steps.stateful.data(), *end = s + steps.stateful.size(); s != end; ++s) {
    const int task = s->task;
    if constexpr (!All) {
      if (!run[task]) continue;
    }
    si.dt = dt[task];
    (*s->block)->update_with_outputs(si, s->in, s->outc, s->x);
    if constexpr (Profile) {
      const std::int64_t t = pc->now_ns();
      f.block_ns[s->index] += t - t_prev;
      t_prev = t;
    }
  }
  return -1;
}

ScanResult Executor::run_scan(std::int64_t t_ns) {
  if (mb_->requests.read_available() > 0) apply_requests();
  if (mb_->incoming.read_available() > 0) apply_swaps();
  const double base = d_.base_period();
  ScanInfo si{k_, static_cast<double>(k_) * base, base, t_ns};
  Clock* pc = profile_clock_;
  std::int64_t t_prev = pc ? pc->now_ns() : 0;
  for (std::size_t i = 0; i < modules_.size(); ++i) {
    read_status_[i] = modules_[i]->read(si);
    if (pc) {
      const std::int64_t t = pc->now_ns();
      module_ns_[i] = t - t_prev;
      t_prev = t;
    }
  }
  for (const auto& c : in_copies_) {
    const auto src = c.m->image(c.channel);
    std::copy(src.begin(), src.end(), arena_.begin() + c.offset);
  }
  for (std::size_t i = 0; !fault_.active && i < modules_.size(); ++i) {
    if (modules_[i]->fault_requested()) {
      raise(-1, BlockStatus::Tripped);
      fault_.module = static_cast<int>(i);
    }
  }
  // Which tasks run in this scan, and the time since each last ran. A task runs on the ticks
  // that are its own (k a multiple of its divisor: phase-aligned); when skipped deadlines took
  // its tick away it runs on the next one, and only a task that missed a whole period more runs
  // at once, so overruns can delay a slow task but never starve it. dt is the time since it
  // last ran (its period, except after skipped deadlines).
  ScanResult result = ScanResult::Ok;
  bool all_run = true;  // every unthreaded task runs in this scan
  for (std::size_t t = 0; t < due_.size(); ++t) {
    due_[t] = is_due(t, k_);
    if (const int ji = job_of_task_[t]; ji >= 0) {
      // A threaded task: its job in flight is published at its due tick; one that is not done
      // then has missed its deadline, keeps its last outputs, and is published as soon as it ends.
      Job& j = *jobs_[static_cast<std::size_t>(ji)];
      if (pc) for (int b : j.order) block_ns_[static_cast<std::size_t>(b)] = 0;
      if (j.in_flight) {
        const bool done = j.done.load(std::memory_order_acquire);
        if (due_[t] && !done) {
          due_[t] = 0;
          run_now_[t] = 0;
          j.late.store(j.late.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
          if (++j.late_run >= static_cast<std::uint64_t>(task_fault_after_) && task_fault_after_ > 0 && !fault_.active) {
            raise(-1, BlockStatus::Tripped);
            fault_.task = static_cast<int>(t);
            result = ScanResult::Faulted;
          }
          continue;
        }
        if (due_[t] || (done && j.late_run > 0)) {
          if (due_[t]) j.late_run = 0;
          if (publish(j)) result = ScanResult::Faulted;
        }
      }
    }
    run_now_[t] = due_[t] && job_of_task_[t] < 0;
    if (job_of_task_[t] < 0 && !due_[t]) all_run = false;
    if (!due_[t]) continue;
    const std::int64_t last = last_run_[t];
    const std::int64_t elapsed = last < 0 ? d_.tasks()[t].divisor : k_ - last;
    task_dt_[t] = base * static_cast<double>(elapsed);
    last_run_[t] = k_;
  }
  if (fault_.active) {
    if (result == ScanResult::Ok) result = ScanResult::Halted;
  } else {
    BlockStatus st = BlockStatus::Ok;
    const int failed = run_blocks(main_frame(), *main_steps_, all_run ? nullptr : run_now_.data(), si, pc, t_prev, st);
    if (failed >= 0) {
      raise(failed, st);
      result = ScanResult::Faulted;
    } else {
      // The threaded tasks due now start their jobs, on this scan's values.
      for (auto& jp : jobs_)
        if (due_[static_cast<std::size_t>(jp->task)]) release(*jp, si);
      if (pc && !jobs_.empty()) t_prev = pc->now_ns();  // an inline job's time is its blocks', not the modules'
    }
  }
  si.dt = base;
  for (const auto& c : out_copies_) {
    auto dst = c.m->image(c.channel);
    std::copy(arena_.begin() + c.offset, arena_.begin() + c.offset + c.size, dst.begin());
  }
  for (std::size_t i = 0; i < modules_.size(); ++i) {
    write_status_[i] = fault_.active ? modules_[i]->write_safe(si) : modules_[i]->write(si);
    if (pc) {
      const std::int64_t t = pc->now_ns();
      module_ns_[i] += t - t_prev;
      t_prev = t;
    }
  }
  ++k_;
  ++scans_;
  return result;
}

}  // namespace plcrt
