#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The nn family registers its block types here.
void register_nn_blocks(Registry& r) { (void)r; }

}  // namespace plcrt
