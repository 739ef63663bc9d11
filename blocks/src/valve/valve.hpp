#pragma once
// Internal header of the valve family.
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::valve {
void register_valve_signal_blocks(Registry& r);  // valve_signal_blocks.cpp
}  // namespace plcrt::valve
