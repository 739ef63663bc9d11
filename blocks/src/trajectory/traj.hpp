#pragma once
// Internal header of the trajectory block family (seed 000 §5, seed 003 §5).
#include "plcrt/runtime/registry.hpp"

namespace plcrt::traj {
void register_trajectory_family(Registry& r);  // trajectory_blocks.cpp
}  // namespace plcrt::traj
