#pragma once
// The explicit registry of block types. No static self-registration, no global singleton:
// register_standard_blocks(Registry&) (blocks/) fills one, and the CLI and tests own theirs.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/runtime/block.hpp"
#include "plcrt/runtime/param.hpp"

namespace plcrt {

struct BlockContext {
  std::string instance;    // the block's name in the diagram, for messages
  SourceMark mark;         // where the block is written
  double base_period = 0;  // [s]
  double period = 0;       // the block's task period [s]
};

using BlockFactory = std::function<std::unique_ptr<Block>(const ParamSet&, const BlockContext&,
                                                          Diagnostics&)>;

struct BlockType {
  std::string name;       // namespaced: "math.gain"
  std::string category;   // "math", "signal", ... (the part before the dot by default)
  std::string summary;    // one line
  std::string doc;        // what it computes; equations; behaviour on faults
  std::string reference;  // paper and equation it follows, or the textbook definition
  std::vector<ParamSpec> params;
  // Parameter values (diagram syntax) that build a representative instance: used by
  // `plcrt blocks` to list ports and by the contract test over every block type.
  std::vector<std::pair<std::string, std::string>> example;
  BlockFactory factory;
  // Constant input values for the example (one vector per input port, in port order); empty =
  // zeros. For blocks whose domain excludes zero (a division, an out-of-reach kinematics).
  std::vector<std::vector<double>> example_inputs;
};

class Registry {
 public:
  // Throws std::logic_error on a duplicate name or an inconsistent description (a programming
  // error found at registration, long before any scan).
  void add(BlockType t);
  const BlockType* find(const std::string& name) const;
  std::vector<std::string> names() const;  // sorted
  std::size_t size() const { return types_.size(); }

 private:
  std::map<std::string, BlockType> types_;
};

// Builds a block from its type's documented example parameters (for `plcrt blocks` and the
// contract test over every type). nullptr with diagnostics when the example does not build.
std::unique_ptr<Block> build_example(const BlockType& t, double period, Diagnostics& diag,
                                     const std::string& base_dir = {});

}  // namespace plcrt
