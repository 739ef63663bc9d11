#pragma once
// A compiled diagram: blocks built, ports resolved, sizes checked, loops rejected, a fixed
// execution order, one signal arena layout. Immutable after compilation: shared as const by the
// executors that run it; a tunable change builds a new block off the scan thread and the
// executor swaps it in (tuning.hpp), the diagram itself never changes. It owns no device: its
// I/O modules are declarations that an IoHost instantiates (io_host.hpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "plcrt/runtime/block.hpp"
#include "plcrt/runtime/io_module.hpp"
#include "plcrt/runtime/registry.hpp"
#include "plcrt/runtime/spec.hpp"

namespace plcrt {

struct SignalInfo {
  std::string name;    // "block.port"
  int block = -1;      // index into blocks()
  int port = -1;
  int offset = 0;      // into the signal arena
  int size = 1;
  std::string unit;
};

struct CompiledBlock {
  std::string name;
  std::string type;
  const BlockType* type_info = nullptr;  // the registry entry (factory, parameter specs); null for module port blocks
  SourceMark mark;
  std::unique_ptr<Block> block;
  ParamSet params;
  int task = 0;            // index into tasks()
  int divisor = 1;         // task period / base period
  // Resolved wiring: for each input port, the signal index that drives it; for each output
  // port, its signal. Views of one array the diagram owns (all blocks' ports, block after
  // block) rather than two vectors a block: two heap objects less a block, and the passes over
  // every block read them in order instead of chasing pointers across the heap.
  std::span<const int> input_signal;
  std::span<const int> output_signal;
  int state_real_offset = 0, state_word_offset = 0, work_offset = 0;
  int file_order = 0;
  int module = -1;         // >= 0: this is the port block of modules()[module]
};

// An I/O module as the diagram declares it: what an IoHost needs to instantiate it, and the
// channels the compiler wired (learned from an instance built at compile time, which opened
// no device and was then dropped).
struct ModuleDecl {
  std::string name;
  std::string type;
  const IoModuleType* type_info = nullptr;
  SourceMark mark;
  ParamSet params;
  IoContext context;
  std::vector<ChannelSpec> channels;
  std::vector<std::pair<std::string, std::string>> derived;  // for `plcrt inspect`
  std::vector<std::string> check_notes;                     // for `plcrt check`
  int port_block = -1;  // index into Diagram::blocks()
};

struct TaskInfo {
  std::string name;
  double period = 0;
  int divisor = 1;
  bool threaded = false;  // a job on its own thread, deterministic transfer (executor.hpp)
  int priority = 0;       // its thread's SCHED_FIFO priority under `plcrt run` (0: the scan's less 10)
  int cpu = -1;           // its thread's CPU (-1: not pinned)
};

class Diagram {
 public:
  const std::string& name() const { return name_; }
  double base_period() const { return base_period_; }
  const std::vector<CompiledBlock>& blocks() const { return blocks_; }
  const std::vector<TaskInfo>& tasks() const { return tasks_; }
  const std::vector<SignalInfo>& signals() const { return signals_; }
  // Execution order: indices into blocks().
  const std::vector<int>& order() const { return order_; }
  int arena_size() const { return arena_size_; }
  int state_reals() const { return state_reals_; }
  int state_words() const { return state_words_; }
  int work_reals() const { return work_reals_; }
  // I/O module declarations; each has a port block (CompiledBlock::module).
  const std::vector<ModuleDecl>& modules() const { return modules_; }
  int find_module(const std::string& name) const;  // -1 when absent

  int find_block(const std::string& name) const;  // -1 when absent
  // The blocks the `retain:` section names (indices into blocks(), ascending; each has state).
  const std::vector<int>& retained() const { return retained_; }
  // "block.port", "block" (single output) or "block.port[i]": signal index and element (-1 =
  // whole port). Returns false with a message listing the choices.
  bool resolve_signal(const std::string& ref, int& signal, int& element, std::string& error) const;

 private:
  friend class Compiler;
  friend struct CompilePhases;
  std::string name_;
  double base_period_ = 0.001;
  std::vector<CompiledBlock> blocks_;
  std::vector<TaskInfo> tasks_;
  std::vector<SignalInfo> signals_;
  std::vector<int> order_;
  std::vector<int> ports_;  // what every block's input_signal and output_signal view
  // Block names (module port blocks' included) -> indices into blocks_: open addressing in one
  // array, a slot holding 32 bits of the name's hash and the index + 1 (0: empty), probed
  // linearly, at most half full. A std::unordered_map allocated a node a name and chased two
  // pointers a lookup, each a cache miss once a diagram of 100,000 blocks outgrows the caches.
  std::vector<std::uint64_t> name_slots_;
  std::size_t names_ = 0;
  void reserve_names(std::size_t n);
  void index_name(int block);  // blocks_[block].name, not yet indexed
  std::unordered_map<std::string, int> by_module_;
  std::vector<ModuleDecl> modules_;
  std::vector<int> retained_;
  int arena_size_ = 0, state_reals_ = 0, state_words_ = 0, work_reals_ = 0;
};

class Compiler {
 public:
  explicit Compiler(const Registry& reg, const IoRegistry* io = nullptr) : reg_(reg), io_(io) {}
  // Builds the diagram, or returns nullptr with every problem in `diag`.
  std::unique_ptr<Diagram> compile(const DiagramSpec& spec, Diagnostics& diag) const;

 private:
  const Registry& reg_;
  const IoRegistry* io_;
};

}  // namespace plcrt
