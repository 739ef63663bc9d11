#pragma once
// The nn family's block adapters (nn_blocks.cpp); registered by register_nn_blocks.
#include "plcrt/runtime/registry.hpp"

namespace plcrt::nnblk {

void register_nn_blocks_impl(Registry& r);  // nn.mlp, nn.nnpc, nn.linear_precomp

}  // namespace plcrt::nnblk
