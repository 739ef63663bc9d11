#pragma once
// Internal header of the basic block family: one registration function per source file.
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::basic {
void register_math_core(Registry& r);         // math_core.cpp
void register_math_ops(Registry& r);          // math_ops.cpp
void register_discrete_core(Registry& r);     // discrete_core.cpp
void register_discrete_filters(Registry& r);  // discrete_filters.cpp
void register_signal_core(Registry& r);       // signal_core.cpp
void register_signal_routing(Registry& r);    // signal_routing.cpp (also logic.*)
void register_signal_sources(Registry& r);    // signal_sources.cpp
void register_lookup_rate(Registry& r);       // lookup_rate.cpp (lookup.*, rate.*)
void register_plant_core(Registry& r);        // plant_core.cpp
void register_debug_load(Registry& r);        // debug_load.cpp
}  // namespace plcrt::basic
