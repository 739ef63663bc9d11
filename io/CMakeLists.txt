# plcrt_io: I/O modules (DAQ cards, valves, sensors, the plant emulator). Every C API is wrapped
# here, once.
# Explicit sources: a new file is added here on purpose, not picked up by a glob.
set(PLCRT_IO_SOURCES
    src/can/bus.cpp
    src/can/canopen.cpp
    src/can/canopen_map.cpp
    src/can/canopen_master.cpp
    src/can/canopen_node.cpp
    src/can/eds.cpp
    src/emulator_cylinder.cpp
    src/io_framework.cpp
    src/module_base.cpp
    src/ni_cards.cpp
    src/plants/angle_manipulator.cpp
    src/plants/ldr_mechanics.cpp
    src/plants/muscle_platform.cpp
    src/plants/ph_ldr.cpp
    src/plants/plant_util.cpp
    src/plants/register.cpp
)
add_library(plcrt_io STATIC ${PLCRT_IO_SOURCES})
add_library(plcrt::io ALIAS plcrt_io)
set_target_properties(plcrt_io PROPERTIES EXPORT_NAME io)
target_include_directories(plcrt_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_io PUBLIC plcrt_runtime Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:plcrt_options>)
# SocketCAN (-DPLCRT_WITH_SOCKETCAN=ON, the default): the kernel's CAN sockets, and libsocketcan
# (Debian libsocketcan-dev) for a controller's state, bit timing and restart, by its plain name:
# the installed static plcrt_io then asks a consumer's link for -lsocketcan, which the .deb's
# Depends provides. OFF: only in-memory buses (mem:NAME), and a real interface is refused with
# that reason.
if(PLCRT_WITH_SOCKETCAN)
  target_sources(plcrt_io PRIVATE src/can/socketcan.cpp)
  target_link_libraries(plcrt_io PRIVATE socketcan)
  target_compile_definitions(plcrt_io PUBLIC PLCRT_WITH_SOCKETCAN=1)
else()
  target_compile_definitions(plcrt_io PUBLIC PLCRT_WITH_SOCKETCAN=0)
endif()
