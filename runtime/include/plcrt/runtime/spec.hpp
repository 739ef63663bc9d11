#pragma once
// DiagramSpec: what the diagram file says, after parsing and after sub-diagrams were flattened,
// but before any block is built. Every element keeps its source mark for diagnostics.
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt {

struct PortRef {
  std::string block;  // instance name
  std::string port;   // empty = the block's only output
  SourceMark mark;
  std::string str() const { return port.empty() ? block : block + "." + port; }
};

struct InputSpec {
  std::string port;   // destination port name; empty = positional (index below)
  int index = -1;     // positional index when port is empty
  PortRef source;
};

struct BlockSpec {
  std::string name;
  std::string type;
  SourceMark mark;       // of the block's key
  SourceMark type_mark;
  std::string task;      // empty = base task
  SourceMark task_mark;
  std::vector<Node::Entry> params;  // raw values, converted against the type's specs
  std::vector<InputSpec> inputs;
  std::string base_dir;  // directory of the file the block was written in
};

struct TaskSpec {
  std::string name;
  double period = 0;  // [s]
  SourceMark mark;
  // `{period:, thread: true}`: the task runs as a job on its own thread with deterministic
  // transfer (docs/runtime.md, "Threaded tasks"); priority 1..99 (0: the scan's less 10) and cpu
  // (-1: not pinned) are its thread's under `plcrt run`.
  bool thread = false;
  int priority = 0;
  int cpu = -1;
};

// An I/O module instance in the `io:` section: like a block, its `in:` wires diagram signals to
// its output channels.
using ModuleSpec = BlockSpec;

// One entry of the `retain:` section: a block path or a pattern over block paths (fnmatch(3)
// with FNM_PATHNAME: `*` and `?` stop at '/', so `ax*/pid` is the pid of every top-level ax
// subsystem), or `all`.
struct RetainSpec {
  std::string pattern;
  SourceMark mark;
};

struct DiagramSpec {
  std::string name;
  SourceMark mark;
  double base_period = 0.001;  // [s]
  SourceMark period_mark;
  std::vector<TaskSpec> tasks;  // besides the base task, which is named "base"
  std::vector<BlockSpec> blocks;
  std::vector<ModuleSpec> modules;
  std::vector<RetainSpec> retain;  // the blocks whose state outlives the process
};

}  // namespace plcrt
