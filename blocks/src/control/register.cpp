#include "control.hpp"

namespace plcrt {

// The control family registers its block types here.
void register_control_blocks(Registry& r) {
  control::register_pid(r);
  control::register_position_controllers(r);
}

}  // namespace plcrt
