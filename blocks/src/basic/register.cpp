#include "basic.hpp"

namespace plcrt {

void register_basic_blocks(Registry& r) {
  basic::register_math_core(r);
  basic::register_discrete_core(r);
  basic::register_signal_core(r);
  basic::register_plant_core(r);
}

}  // namespace plcrt
