#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The adaptive family registers its block types here.
void register_adaptive_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
