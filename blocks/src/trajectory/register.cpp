#include "plcrt/blocks/standard.hpp"
#include "traj.hpp"

namespace plcrt {

// The trajectory family: traj.quintic, traj.star, traj.helix, traj.sine, traj.multisine.
void register_trajectory_blocks(Registry& r) { traj::register_trajectory_family(r); }

}  // namespace plcrt
