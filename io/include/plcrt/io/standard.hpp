#pragma once
// Explicit registration of the standard I/O module types (DAQ cards, valves, sensors, the plant
// emulator).
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

void register_standard_io(IoRegistry& r);

}  // namespace plcrt
