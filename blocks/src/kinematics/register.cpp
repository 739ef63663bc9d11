#include "kin.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The kinematics family: linear delta robot of seed 000 §3.
void register_kinematics_blocks(Registry& r) { kin::register_delta_blocks(r); }

}  // namespace plcrt
