#pragma once
// The block contract (DESIGN.md): a block declares its ports with sizes, which inputs each output
// depends on directly (feedthrough, default: all), and how much discrete state it keeps. The
// state lives in the executor's arenas, apart from the block, so a diagram can be rebuilt and its
// state carried over. Per scan: y_k = g(x_k, u_k, p) in output(), x_{k+1} = f(x_k, u_k, p) in
// update(); both const. Neither may allocate, lock, throw, log or read a clock. A block is
// immutable once built: a tunable parameter changes by building a new instance from the changed
// parameters off the scan thread and swapping it in at a scan boundary (tuning.hpp), so the
// factory is the one place that validates parameters and derives values from them.
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/param.hpp"

namespace plcrt {

struct PortSpec {
  std::string name;
  int size = 1;
  std::string unit;  // informational ("m", "V", "Pa"); empty = unspecified
  std::string doc;
};

// What a block knows of the scan it runs in. Time comes from here, never from a clock.
struct ScanInfo {
  std::int64_t k = 0;   // base tick number since start (deadlines passed over included)
  double t = 0.0;       // k * base period [s]
  double dt = 0.0;      // time since the block's task last ran [s]: its period, or a multiple
                        // of it after deadlines were skipped
  std::int64_t t_ns = 0;  // the scan's start time from the clock [ns] (virtual clock: k * period);
                          // for I/O drivers that judge staleness, never for control laws
};

// Status values on the hot path, never exceptions. Anything but Ok latches a diagram fault.
enum class BlockStatus : std::uint8_t {
  Ok = 0,
  NonFiniteInput,   // NaN or Inf reached an input
  NonFiniteOutput,  // the block produced NaN or Inf (checked by the executor for every block)
  DomainError,      // input outside the block's domain (out of reach, negative sqrt, ...)
  NumericalFailure, // an iteration did not converge
  Tripped,          // a block whose job is to trip (a watchdog, a limit monitor) tripped
};
const char* block_status_name(BlockStatus s);

using In = std::span<const std::span<const double>>;  // one span per input port
using Out = std::span<const std::span<double>>;       // one span per output port

// Discrete state and scratch memory of one block instance, inside the executor's arenas.
struct State {
  std::span<double> x;          // real state, retained
  std::span<std::uint64_t> w;   // integer words (counters, RNG state), retained
};
struct ConstState {
  std::span<const double> x;
  std::span<const std::uint64_t> w;
};

// A named piece of a block's state, so that a saved value (a retain file, an online change) is
// matched to its meaning and not only to its offset: `integral`, `theta` (4 reals), `rng` (4
// words). Elements are laid out in declaration order, reals in x and words in w.
struct StateVar {
  std::string name;
  int size = 1;
};
struct StateElement {
  std::string name;
  int size = 1;
  bool word = false;  // in w (integer words) rather than x (reals)
  int offset = 0;     // within the block's x or w
};

class Block {
 public:
  virtual ~Block() = default;
  Block(const Block&) = delete;
  Block& operator=(const Block&) = delete;

  const std::vector<PortSpec>& inputs() const { return inputs_; }
  const std::vector<PortSpec>& outputs() const { return outputs_; }
  int input_index(const std::string& name) const;   // -1 when absent
  int output_index(const std::string& name) const;  // -1 when absent
  bool feedthrough(int out, int in) const;
  bool any_feedthrough(int in) const;
  int state_reals() const { return state_reals_; }
  int state_words() const { return state_words_; }
  const std::vector<StateElement>& state_elements() const { return state_elements_; }
  int work_reals() const { return work_reals_; }
  // A rate-transition block may connect blocks of different tasks (see the compiler).
  bool is_rate_transition() const { return rate_transition_; }

  // Sets the initial state (not on the scan path; may be called again on reset).
  virtual void initialize(State s) const;
  // y_k = g(x_k, u_k). `work` is scratch memory of work_reals() doubles, not retained.
  virtual BlockStatus output(const ScanInfo& si, In u, ConstState x, Out y,
                             std::span<double> work) const = 0;
  // x_{k+1} = f(x_k, u_k); called after every block of the scan has produced its outputs.
  // Only for a block with state: being const, a block without state has nothing update() could
  // change, so the executor does not call it (half of a typical diagram's virtual calls).
  virtual void update(const ScanInfo& si, In u, State x) const;
  // The same step given also y_k, the outputs this block produced in this scan (forced values
  // included): x_{k+1} = f(x_k, u_k, y_k). The executor calls this one; by default it is
  // update(si, u, x). A block whose next state is its own output (a gain scheduler that
  // integrates what it output) overrides it rather than computing the output a second time.
  virtual void update_with_outputs(const ScanInfo& si, In u, In /*y*/, State x) const { update(si, u, x); }

  // What the block derived at compile time (a Riccati gain, a compiled rule count), for
  // `plcrt inspect`: key -> value in diagram syntax.
  virtual std::vector<std::pair<std::string, std::string>> derived() const { return {}; }

 protected:
  Block() = default;
  int add_input(std::string name, int size, std::string unit = {}, std::string doc = {});
  int add_output(std::string name, int size, std::string unit = {}, std::string doc = {});
  // Output `out` depends directly on exactly the listed inputs (call after adding ports).
  void set_feedthrough(int out, std::vector<int> ins);
  // No output depends directly on any input (the block breaks algebraic loops).
  void set_no_feedthrough();
  // The block's state, element by element (names unique within the block; an element of size 0
  // is left out). Throws std::logic_error on a repeated or empty name: a bug in the block.
  void declare_state(const std::vector<StateVar>& reals, const std::vector<StateVar>& words = {});
  void declare_work(int reals) { work_reals_ = reals; }
  void mark_rate_transition() { rate_transition_ = true; }

 private:
  std::vector<PortSpec> inputs_, outputs_;
  // feed_[out] = list of inputs it depends on; absent entry = all inputs.
  std::map<int, std::vector<int>> feed_;
  int state_reals_ = 0, state_words_ = 0, work_reals_ = 0;
  std::vector<StateElement> state_elements_;
  bool rate_transition_ = false;
};

// Non-finite check helpers for blocks (NaN/Inf on an input raises the block's fault). Inline:
// most blocks call them on every output and update, on a few values each, and the call cost
// more than the check (3 % of the PH-LDR star's scan out of line).
inline bool all_finite(std::span<const double> v) {
  for (double d : v)
    if (!std::isfinite(d)) return false;
  return true;
}
inline bool all_finite(In u) {
  for (auto s : u)
    if (!all_finite(s)) return false;
  return true;
}

}  // namespace plcrt
