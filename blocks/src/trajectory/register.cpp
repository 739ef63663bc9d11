#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The trajectory family registers its block types here.
void register_trajectory_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
