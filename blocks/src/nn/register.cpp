#include "nn_blocks.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt {

// The nn family (seed 000 §4.2): nn.mlp, nn.nnpc, nn.linear_precomp.
void register_nn_blocks(Registry& r) { nnblk::register_nn_blocks_impl(r); }

}  // namespace plcrt
