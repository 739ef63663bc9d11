#include "plcrt/blocks/standard.hpp"

namespace plcrt {
namespace fuzzy {
void register_fuzzy_system_blocks(Registry& r);  // blocks.cpp
}

// fuzzy.system, fuzzy.pid_gains (seed 000 §4.1, seed 002 §3.3).
void register_fuzzy_blocks(Registry& r) { fuzzy::register_fuzzy_system_blocks(r); }

}  // namespace plcrt
