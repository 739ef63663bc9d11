#pragma once
// Internal header of the basic block family: one registration function per source file.
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::basic {
void register_math_core(Registry& r);      // math_core.cpp
void register_discrete_core(Registry& r);  // discrete_core.cpp
void register_signal_core(Registry& r);    // signal_core.cpp
void register_plant_core(Registry& r);     // plant_core.cpp
}  // namespace plcrt::basic
