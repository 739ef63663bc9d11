#pragma once
// Internal header of the control family: one registration function per source file.
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::control {
void register_pid(Registry& r);                   // pid_block.cpp
void register_position_controllers(Registry& r);  // position_blocks.cpp
}  // namespace plcrt::control
