#pragma once
// Explicit registration of the standard I/O module types (DAQ cards, valves, sensors, the plant
// emulator).
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

// Every standard module type: the NI c-RIO cards in loopback form, the single-cylinder emulator,
// and (through register_plant_modules) the multi-body plant emulators.
void register_standard_io(IoRegistry& r);

// The multi-body plant emulators (PH-LDR, angle manipulator, muscle platform). Defined by the
// plants engineer in io/src/plants/register.cpp; called from register_standard_io().
void register_plant_modules(IoRegistry& r);

}  // namespace plcrt
