#include "plcrt/runtime/executor.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt {

Executor::Executor(Diagram& d) : d_(d) {
  arena_.assign(static_cast<std::size_t>(d.arena_size()), 0.0);
  xs_.assign(static_cast<std::size_t>(d.state_reals()), 0.0);
  xw_.assign(static_cast<std::size_t>(d.state_words()), 0);
  work_.assign(static_cast<std::size_t>(std::max(1, d.work_reals())), 0.0);
  forced_.assign(arena_.size(), 0);
  force_value_.assign(arena_.size(), 0.0);
  forced_count_.assign(d.blocks().size(), 0);
  slots_.resize(d.blocks().size());
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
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
      if (i == 0) s.out_offset = si.offset;
      s.out_size += si.size;  // outputs of one block are contiguous (laid out together)
    }
  }
  // Bind every module's channels to the arena through its port block, and schedule it.
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
    if (cb.module < 0) continue;
    IoModule& m = *d.modules()[static_cast<std::size_t>(cb.module)];
    int in_port = 0, out_port = 0;
    for (std::size_t c = 0; c < m.channels().size(); ++c) {
      const Slot& s = slots_[b];
      (void)s;
      if (m.channels()[c].dir == Direction::Output) {
        const auto& si = d.signals()[static_cast<std::size_t>(cb.input_signal[static_cast<std::size_t>(in_port++)])];
        m.bind(static_cast<int>(c), std::span<double>(arena_.data() + si.offset, static_cast<std::size_t>(si.size)));
      } else {
        m.bind(static_cast<int>(c), out_spans_[static_cast<std::size_t>(s.out_begin + out_port++)]);
      }
    }
    modules_.push_back(&m);
  }
  reset();
}

void Executor::reset() {
  for (auto* m : modules_) m->reset();
  std::fill(arena_.begin(), arena_.end(), 0.0);
  for (const auto& cb : d_.blocks()) {
    State st{std::span<double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(cb.block->state_reals())),
             std::span<std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(cb.block->state_words()))};
    cb.block->initialize(st);
  }
  unforce_all();
  fault_ = Fault();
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

ScanResult Executor::scan() {
  const double base = d_.base_period();
  ScanInfo si{k_, static_cast<double>(k_) * base, base};
  for (auto* m : modules_) m->read(si);
  for (std::size_t i = 0; !fault_.active && i < modules_.size(); ++i) {
    if (modules_[i]->fault_requested()) {
      raise(-1, BlockStatus::Tripped);
      fault_.module = static_cast<int>(i);
    }
  }
  ScanResult result = ScanResult::Ok;
  if (fault_.active) {
    result = ScanResult::Halted;
  } else {
    const auto& blocks = d_.blocks();
    const std::span<double> work(work_.data(), work_.size());
    for (int b : d_.order()) {
      const auto& cb = blocks[static_cast<std::size_t>(b)];
      if (k_ % cb.divisor != 0) continue;
      const Slot& s = slots_[static_cast<std::size_t>(b)];
      si.dt = base * cb.divisor;
      In u(in_spans_.data() + s.in_begin, static_cast<std::size_t>(s.in_count));
      Out y(out_spans_.data() + s.out_begin, static_cast<std::size_t>(s.out_count));
      ConstState x{std::span<const double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(cb.block->state_reals())),
                   std::span<const std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(cb.block->state_words()))};
      BlockStatus st = cb.block->output(si, u, x, y, work);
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
      if (forced_count_[static_cast<std::size_t>(b)] > 0) {
        for (int e = 0; e < s.out_size; ++e) {
          auto idx = static_cast<std::size_t>(s.out_offset + e);
          if (forced_[idx]) arena_[idx] = force_value_[idx];
        }
      }
    }
    if (!fault_.active) {
      for (int b : d_.order()) {
        const auto& cb = blocks[static_cast<std::size_t>(b)];
        if (k_ % cb.divisor != 0) continue;
        const Slot& s = slots_[static_cast<std::size_t>(b)];
        si.dt = base * cb.divisor;
        In u(in_spans_.data() + s.in_begin, static_cast<std::size_t>(s.in_count));
        State x{std::span<double>(xs_.data() + cb.state_real_offset, static_cast<std::size_t>(cb.block->state_reals())),
                std::span<std::uint64_t>(xw_.data() + cb.state_word_offset, static_cast<std::size_t>(cb.block->state_words()))};
        cb.block->update(si, u, x);
      }
    }
  }
  si.dt = base;
  if (fault_.active) {
    for (auto* m : modules_) m->write_safe(si);
  } else {
    for (auto* m : modules_) m->write(si);
  }
  ++k_;
  ++scans_;
  return result;
}

}  // namespace plcrt
