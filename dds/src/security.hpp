#pragma once
// Inside plcrt_dds only (it needs dds.h): DDS Security on a participant's QoS, for the station's
// endpoints (link.cpp) and the dds.publish / dds.subscribe modules (modules.cpp).
#include <dds/dds.h>

#include "plcrt/dds/link.hpp"

namespace plcrt::dds {

// Sets the DDS Security properties of `s` on the participant QoS `q`; throws std::runtime_error
// naming a file that cannot be read.
void set_participant_security(dds_qos_t* q, const Security& s);

}  // namespace plcrt::dds
