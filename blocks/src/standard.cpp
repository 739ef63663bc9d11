#include "plcrt/blocks/standard.hpp"

#include "plcrt/blocks/block_util.hpp"

namespace plcrt {

void register_standard_blocks(Registry& r) {
  register_basic_blocks(r);
  register_fuzzy_blocks(r);
  register_control_blocks(r);
  register_nn_blocks(r);
  register_valve_blocks(r);
  register_lqr_blocks(r);
  register_kinematics_blocks(r);
  register_trajectory_blocks(r);
  register_adaptive_blocks(r);
}

namespace blk {

bool check_size(const ParamSet& p, const std::string& name, std::size_t n, const BlockContext& c, Diagnostics& d,
                bool allow_scalar) {
  const auto& v = p.vec(name);
  if (v.size() == n || (allow_scalar && v.size() == 1)) return true;
  d.error(p.mark(name), where(c) + ": parameter '" + name + "' has " + std::to_string(v.size()) +
                            " element" + (v.size() == 1 ? "" : "s") + "; expected " + std::to_string(n) +
                            (allow_scalar ? " (or 1, used for every element)" : ""));
  return false;
}

}  // namespace blk
}  // namespace plcrt
