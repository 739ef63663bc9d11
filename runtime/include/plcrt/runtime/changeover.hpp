#pragma once
// Online change: a running diagram replaced by another at a scan boundary, with its state.
//
// diff_diagrams() compares two compiled diagrams block by block, by name, type and state
// elements (names, kinds, sizes, as the blocks declare them):
//   carried         same name, type and elements: state, output values and forces carry over
//   re-initialised  same name, another type or other elements: starts from its initial state
//   added           only in the new diagram: starts from its initial state
//   removed         only in the old diagram
// and precomputes every copy as arena ranges, so that Executor::adopt() on the scan thread only
// copies. A carried block whose parameters changed (a gain) keeps its state: a PID keeps its
// integral, so its output moves only by the change's own effect (bumpless).
//
// Changeover is the mailbox between the service thread, which prepares the new executor, and the
// scan loop, which swaps it in at the next scan boundary and watches it for `watch_scans` scans:
// a fault in that window swaps the old executor back (it resumes from the state it had at the
// swap, at the current tick), otherwise the change is committed and the old executor returns to
// the service thread to be freed.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/stats.hpp"

namespace plcrt {

class Executor;
class IoHost;
class ScanHooks;

struct StateDiff {
  std::vector<std::string> carried, reinitialised, added, removed;
  std::vector<std::string> reasons;  // one line per re-initialised block: what changed
  struct Copy {
    int from = 0, to = 0, n = 0;
  };
  std::vector<Copy> reals, words;  // state arenas
  std::vector<Copy> signals;       // signal arena (outputs of carried blocks, forces with them)
  std::vector<std::pair<int, int>> tasks;  // old task -> new task (same name and period)
  bool modules_changed = false;     // a module was added, removed, or changed type or parameters
  std::vector<std::string> module_changes;
};

StateDiff diff_diagrams(const Diagram& from, const Diagram& to);
// "carried 12, re-initialised 1 (ax1/pid: ...), added 1 (f), removed 0", one line.
std::string summarize(const StateDiff& d);

// Prepares an online change on the service thread: checks that `to` can take over from `from`
// (the same base period; every module that runs keeps its type and parameters, since replacing a
// device while the scan uses it is not an online change), brings up the modules `to` adds (the
// running ones untouched), and builds the executor for `to`. False with diagnostics otherwise;
// nothing that runs is then changed. Modules `to` drops are the caller's to drop after commit
// (IoHost::drop_unused).
struct PreparedChange {
  std::unique_ptr<Executor> ex;
  StateDiff diff;
};
bool prepare_change(const Diagram& from, const Diagram& to, IoHost& host, PreparedChange& out, Diagnostics& diag);

struct Changeover {
  enum Status : int { Pending = 0, Watching, Committed, RolledBack, Refused };
  // Prepared by the service thread:
  Executor* next = nullptr;
  const StateDiff* diff = nullptr;
  ScanHooks* hooks = nullptr;            // the new executor's hooks (null: none)
  std::unique_ptr<ScanStats::Profile> profile;  // sized for the new diagram; swapped with the old
  int watch_scans = 0;
  // Set by the scan thread:
  std::atomic<int> status{Pending};
  Executor* previous = nullptr;          // the executor that ran before
  std::int64_t swap_tick = 0, end_tick = 0;
  // RolledBack: next->fault() says why; Refused: the running executor was faulted.
};

}  // namespace plcrt
