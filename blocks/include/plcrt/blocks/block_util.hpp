#pragma once
// Small helpers shared by block implementations: building BlockType records without repeating
// boilerplate, and common parameter checks that report into Diagnostics.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/block.hpp"
#include "plcrt/runtime/registry.hpp"

namespace plcrt::blk {

// Factory adaptor: `T` has a constructor T(const ParamSet&, const BlockContext&, Diagnostics&)
// that reports every problem into the diagnostics. A block whose constructor reported an error
// is discarded.
template <class T>
BlockFactory factory() {
  return [](const ParamSet& p, const BlockContext& c, Diagnostics& d) -> std::unique_ptr<Block> {
    const std::size_t before = d.error_count();
    auto b = std::make_unique<T>(p, c, d);
    if (d.error_count() != before) return nullptr;
    return b;
  };
}

// "block 'name' (type)" for messages.
inline std::string where(const BlockContext& c) { return "block '" + c.instance + "'"; }

// Checks that a vector parameter has `n` elements (or 1, broadcast when allow_scalar).
bool check_size(const ParamSet& p, const std::string& name, std::size_t n, const BlockContext& c,
                Diagnostics& d, bool allow_scalar = false);
// Element i of a vector parameter, broadcasting a single value.
inline double elem(const std::vector<double>& v, std::size_t i) { return v.size() == 1 ? v[0] : v[i]; }

}  // namespace plcrt::blk
