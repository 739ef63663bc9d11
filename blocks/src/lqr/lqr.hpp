#pragma once
// Internal header of the lqr block family (seed 002 §2.2).
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::lqr {
void register_lqr_gain(Registry& r);       // lqr_gain.cpp: lqr.gain
void register_state_feedback(Registry& r); // state_feedback.cpp: control.state_feedback
}  // namespace plcrt::lqr
