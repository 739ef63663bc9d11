#include "plcrt/runtime/executor.hpp"

#include <algorithm>
#include <limits>
#include <boost/lockfree/spsc_queue.hpp>
#include <cmath>
#include <stdexcept>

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
  task_dt_.assign(d.tasks().size(), 0.0);
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
    active_[b] = cb.block.get();
    Slot& s = slots_[b];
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
  init_state();
}

void Executor::reset() {
  for (auto* m : modules_) m->reset();
  init_state();
}

void Executor::init_state() {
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
  TunedBlock* p = nullptr;
  while (mb_->retired.write_available() > 0 && mb_->incoming.pop(p)) {
    const auto b = static_cast<std::size_t>(p->block);
    std::unique_ptr<TunedBlock> in(p);
    active_[b] = in->instance.get();
    std::swap(tuned_[b], in);
    // `in` now holds the block swapped in before (none when the diagram's own instance was the
    // active one: that stays with the diagram).
    if (in) mb_->retired.push(in.release());
    mb_->applied.fetch_add(1, std::memory_order_release);
  }
}

std::int64_t Executor::period_ns() const { return std::llround(d_.base_period() * 1e9); }

void Executor::adopt(const Executor& old, const StateDiff& diff) noexcept {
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
  for (std::size_t t = 0; t < due_.size(); ++t) {
    const std::int64_t div = d_.tasks()[t].divisor;
    const std::int64_t last = last_run_[t];
    due_[t] = k_ % div == 0 || (last >= 0 && k_ - last >= 2 * div);
    if (!due_[t]) continue;
    const std::int64_t elapsed = last < 0 ? div : k_ - last;
    task_dt_[t] = base * static_cast<double>(elapsed);
    last_run_[t] = k_;
  }
  ScanResult result = ScanResult::Ok;
  if (fault_.active) {
    result = ScanResult::Halted;
  } else {
    const auto& blocks = d_.blocks();
    for (int b : d_.order()) {
      const auto bi = static_cast<std::size_t>(b);
      const auto& cb = blocks[bi];
      const auto task = static_cast<std::size_t>(cb.task);
      if (!due_[task]) {
        if (pc) block_ns_[bi] = 0;
        continue;
      }
      const Block& blk = *active_[bi];
      const Slot& s = slots_[bi];
      si.dt = task_dt_[task];
      In u(in_spans_.data() + s.in_begin, static_cast<std::size_t>(s.in_count));
      Out y(out_spans_.data() + s.out_begin, static_cast<std::size_t>(s.out_count));
      ConstState x{std::span<const double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(blk.state_reals())),
                   std::span<const std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(blk.state_words()))};
      BlockStatus st = blk.output(si, u, x, y, std::span<double>(work_[task].data(), work_[task].size()));
      if (st == BlockStatus::Ok) {
        // Safety net for every block: a non-finite value never leaves a block.
        const double* o = arena_.data() + s.out_offset;
        for (int e = 0; e < s.out_size; ++e) {
          if (!std::isfinite(o[e])) { st = BlockStatus::NonFiniteOutput; break; }
        }
      }
      if (st != BlockStatus::Ok) {
        raise(b, st);
        result = ScanResult::Faulted;
        break;
      }
      if (forced_count_[bi] > 0) {
        for (int e = 0; e < s.out_size; ++e) {
          auto idx = static_cast<std::size_t>(s.out_offset + e);
          if (forced_[idx]) arena_[idx] = force_value_[idx];
        }
      }
      if (pc) {
        const std::int64_t t = pc->now_ns();
        block_ns_[bi] = t - t_prev;
        t_prev = t;
      }
    }
    if (!fault_.active) {
      for (int b : d_.order()) {
        const auto bi = static_cast<std::size_t>(b);
        const auto& cb = blocks[bi];
        const auto task = static_cast<std::size_t>(cb.task);
        if (!due_[task]) continue;
        const Block& blk = *active_[bi];
        if (blk.state_reals() == 0 && blk.state_words() == 0) continue;  // nothing to update (block.hpp)
        const Slot& s = slots_[bi];
        si.dt = task_dt_[task];
        In u(in_spans_.data() + s.in_begin, static_cast<std::size_t>(s.in_count));
        State x{std::span<double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(blk.state_reals())),
                std::span<std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(blk.state_words()))};
        In y(out_cspans_.data() + s.out_begin, static_cast<std::size_t>(s.out_count));
        blk.update_with_outputs(si, u, y, x);
        if (pc) {
          const std::int64_t t = pc->now_ns();
          block_ns_[bi] += t - t_prev;
          t_prev = t;
        }
      }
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
