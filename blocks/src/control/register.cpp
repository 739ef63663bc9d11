#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The control family registers its block types here.
void register_control_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
