#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The lqr family registers its block types here.
void register_lqr_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
