#include "valve.hpp"

namespace plcrt {

// The valve family registers its block types here.
void register_valve_blocks(Registry& r) { valve::register_valve_signal_blocks(r); }

}  // namespace plcrt
