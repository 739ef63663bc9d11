#pragma once
// Internal header of the adaptive family (seed 003).
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::adaptive {
void register_adaptive_core(Registry& r);  // adaptive_blocks.cpp: cross coupling, RLS, Stribeck, Butterworth
void register_arc_axis(Registry& r);       // arc_axis.cpp
}  // namespace plcrt::adaptive
