#pragma once
// The compiler's phases, in the order Compiler::compile runs them. Each phase reads and extends
// one CompileState and reports into its diagnostics; exposed so that a test can drive one phase
// alone (a task table, a wiring error) without the rest.
//   tasks -> blocks -> modules -> wiring -> ground_truth -> order -> layout -> retain
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "plcrt/runtime/diagram.hpp"

namespace plcrt {

struct CompileState {
  const DiagramSpec& spec;
  const Registry& reg;
  const IoRegistry* io;
  Diagnostics& diag;
  std::unique_ptr<Diagram> d;
  std::size_t errors_before = 0;
  std::unordered_map<std::string, int> task_index;  // task name -> index into tasks()
  // Names of blocks and modules that could not be built (already reported); those built are in
  // the diagram's name index. One table of every name besides it was a second hash entry a block.
  std::unordered_set<std::string> failed;
  std::vector<const BlockSpec*> built_from;         // per compiled block: its spec
  // Where each compiled block's ports start in the diagram's ports_ (its outputs, then its
  // inputs), while blocks and modules append to it; wiring points the blocks' views there.
  std::vector<int> port_first;
  // The direct-feedthrough edges (source block, driven block), one per input port, found by
  // wiring while each block is at hand, for the execution order: collecting them there spares
  // the order two more passes over every block and its Block object.
  std::vector<std::pair<int, int>> edges;
  // Per compiled block: wired already, by blocks (prewire), so that wiring passes it over.
  std::vector<char> prewired;
  ParamDefaults defaults;                           // converted once per compile, for every block
  int order_in_file = 0;
};

struct CompilePhases {
  // Each returns false when the diagram cannot go on to the next phase (its errors reported).
  static bool tasks(CompileState& st);
  static bool blocks(CompileState& st);
  static bool modules(CompileState& st);
  static bool wiring(CompileState& st);
  static bool ground_truth(CompileState& st);
  static bool order(CompileState& st);
  static bool layout(CompileState& st);
  static bool retain(CompileState& st);
  // For blocks and modules: the signals and port views of the block they just appended.
  static void add_signals(CompileState& st);
  // For blocks: wires the block just appended when nothing is to be said about its inputs;
  // returns false (nothing changed) when wiring must see it.
  static bool prewire(CompileState& st);
};

}  // namespace plcrt
