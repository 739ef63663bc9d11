#include "lqr.hpp"

namespace plcrt {

// The lqr family: Riccati/LQR gain block and the state-feedback law it feeds (seed 002 §2.2).
void register_lqr_blocks(Registry& r) {
  lqr::register_lqr_gain(r);
  lqr::register_state_feedback(r);
}

}  // namespace plcrt
