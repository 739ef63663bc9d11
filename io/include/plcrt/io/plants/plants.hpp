#pragma once
// Registration of the multi-body plant emulators: emulator.ph_ldr (seed 000),
// emulator.angle_manipulator (seed 002 §2), emulator.muscle_platform (seed 003).
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

void register_plant_modules(IoRegistry& r);

}  // namespace plcrt
