#pragma once
// Internal header of the kinematics block family (seed 000 §3).
#include "plcrt/runtime/registry.hpp"

namespace plcrt::kin {
void register_delta_blocks(Registry& r);  // delta_blocks.cpp: kin.delta_ik, kin.delta_fk, kin.delta_jacobian
}  // namespace plcrt::kin
