#include "basic.hpp"

namespace plcrt {

void register_basic_blocks(Registry& r) {
  basic::register_math_core(r);
  basic::register_math_ops(r);
  basic::register_discrete_core(r);
  basic::register_discrete_filters(r);
  basic::register_signal_core(r);
  basic::register_signal_routing(r);
  basic::register_signal_sources(r);
  basic::register_lookup_rate(r);
  basic::register_plant_core(r);
  basic::register_debug_load(r);
}

}  // namespace plcrt
