#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/io/emulator_cylinder.hpp"
#include "plcrt/io/ni_cards.hpp"
#include "plcrt/io/standard.hpp"

namespace plcrt {

// Every standard I/O module type, registered explicitly (no static self-registration).
void register_standard_io(IoRegistry& r) {
  r.add(ni9215_type());
  r.add(ni9263_type());
  r.add(ni9411_type());
  r.add(EmulatorCylinder::type());
  register_plant_modules(r);  // multi-body plants (io/src/plants/register.cpp, plants engineer)
  r.add(can::canopen_master_type());  // remote I/O over CANopen (io/src/can/)
}

}  // namespace plcrt
