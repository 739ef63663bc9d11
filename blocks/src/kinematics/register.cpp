#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The kinematics family registers its block types here.
void register_kinematics_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
