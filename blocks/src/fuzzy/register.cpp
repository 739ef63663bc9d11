#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The fuzzy family registers its block types here.
void register_fuzzy_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
