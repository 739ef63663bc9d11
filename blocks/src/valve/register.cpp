#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The valve family registers its block types here.
void register_valve_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
