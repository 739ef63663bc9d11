#pragma once
// Explicit registration of the standard block library (DESIGN.md: no static self-registration,
// no global singleton). Each family registers itself in its own function.
#include "plcrt/runtime/registry.hpp"

namespace plcrt {

void register_standard_blocks(Registry& r);

// Families (blocks/src/<family>/register.cpp).
void register_basic_blocks(Registry& r);       // math, signal, discrete, logic, lookup, plant, rate
void register_fuzzy_blocks(Registry& r);       // fuzzy.* (seed 000 §4.1, seed 002 §3.3)
void register_control_blocks(Registry& r);     // control.pid, position controllers, fuzzy-PID
void register_nn_blocks(Registry& r);          // nn.* (seed 000 §4.2)
void register_valve_blocks(Registry& r);       // dead-zone compensation, dither, DAC (seed 002 §3.2)
void register_lqr_blocks(Registry& r);         // lqr.*, state feedback (seed 002 §2.2)
void register_kinematics_blocks(Registry& r);  // kin.* linear delta robot (seed 000 §3)
void register_trajectory_blocks(Registry& r);  // traj.* (seed 000 §5, seed 003 §5)
void register_adaptive_blocks(Registry& r);    // seed 003: cross-coupling, RLS, ARC, friction, filters

}  // namespace plcrt
