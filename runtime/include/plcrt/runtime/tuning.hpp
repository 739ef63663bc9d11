#pragma once
// Tunable parameters while a diagram runs.
//
// One declaration: ParamSpec::tunable. A change is validated and its derived values (a Riccati
// gain, a normalised table, a loaded network) computed off the scan thread by building a new
// instance of the block with the changed parameters through its type's own factory, the same
// code that built the diagram; the instance must have the same ports, state and scratch as the
// one it replaces (else the parameter is structural after all and is refused). The executor
// swaps it in at the next scan boundary; the instance it replaced comes back to be freed here.
// Nothing on the scan thread allocates, locks or frees. Blocks stay immutable, so no block type
// needs tuning code of its own that could drift from its factory's validation.
//
// Threading: one ParamStager per executor, used from one non-real-time thread (the service
// thread, or the test driving a virtual-clock run between scans).
#include <cstdint>
#include <string>
#include <vector>

#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/registry.hpp"

namespace plcrt {

struct TuneResult {
  bool accepted = false;
  std::string block, param;
  std::string old_value, new_value;  // diagram syntax, SI units
  std::string reason;                // why it was refused
};

// The validation and rebuild behind a tunable change, for one block: `param` must exist and be
// tunable, `value` must convert against its spec, the type's factory must build a block from
// the changed parameters, and that block must have the old one's ports, state and scratch
// sizes. Returns the new block (and the changed parameters in `next`), or nullptr with the
// reason. Off the scan thread: it allocates.
std::unique_ptr<Block> rebuild_block(const BlockType& type, const ParamSet& current, const BlockContext& ctx,
                                     const Block& old, const std::string& param, const Node& value, ParamSet& next,
                                     std::string& reason);

class ParamStager {
 public:
  explicit ParamStager(Executor& ex);

  // Validates and stages "block.param = value" (value in diagram syntax, units allowed:
  // "12.5", "20 ms", "[1, 2, 3]"). Refused (with the reason) when the block or parameter does not
  // exist, the parameter is structural, the value is out of range or the rebuilt block differs
  // in layout; refused also while the executor's mailbox is full (retry after a scan).
  TuneResult set(const std::string& block, const std::string& param, const std::string& value_text);
  TuneResult set(int block, const std::string& param, const Node& value);

  // Frees the blocks the executor has swapped out. Call from the same thread, after scans.
  std::size_t collect();
  // Changes staged but not yet swapped in by the executor.
  std::uint64_t pending() const { return posted_ - ex_.swaps_applied(); }

  // The parameter values as staged (what the next scan runs with).
  const ParamSet& params(int block) const { return current_[static_cast<std::size_t>(block)]; }

 private:
  Executor& ex_;
  std::vector<ParamSet> current_;
  std::uint64_t posted_ = 0;
};

}  // namespace plcrt
