#include "adaptive.hpp"

namespace plcrt {

// The adaptive family (seed 003) registers its block types here.
void register_adaptive_blocks(Registry& r) {
  adaptive::register_adaptive_core(r);
  adaptive::register_arc_axis(r);
}

}  // namespace plcrt
