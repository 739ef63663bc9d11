# plcrt_dds: a running station and its clients on a DDS domain (Cyclone DDS, C API from
# Debian's cyclonedds-dev; include/plcrt/dds/link.hpp). The wire types are compiled from
# idl/plcrt.idl by idlc (cyclonedds-tools) at build time. Built with -DPLCRT_WITH_DDS=ON (the
# default).
find_package(CycloneDDS REQUIRED)
# Final extensibility written down (idlc's default today, which it says may change).
idlc_generate(TARGET plcrt_dds_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/plcrt.idl DEFAULT_EXTENSIBILITY final)
# The generated C on its own: the project's C++ warning flags do not apply to it, and its
# sources (an interface property of plcrt_dds_idl) are compiled here once.
add_library(plcrt_dds_wire STATIC)
target_link_libraries(plcrt_dds_wire PRIVATE plcrt_dds_idl PUBLIC CycloneDDS::ddsc)
get_target_property(PLCRT_DDS_IDL_INCLUDE plcrt_dds_idl INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(plcrt_dds_wire PUBLIC ${PLCRT_DDS_IDL_INCLUDE})

# link.cpp: a station's telemetry and commands; modules.cpp: the dds.publish / dds.subscribe
# I/O modules of distributed diagrams.
add_library(plcrt_dds STATIC src/link.cpp src/modules.cpp)
target_include_directories(plcrt_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# plcrt_diagrams for the one definition of the secure mode's folder layout (station.hpp).
target_link_libraries(plcrt_dds PUBLIC plcrt_runtime PRIVATE plcrt_io plcrt_diagrams plcrt_dds_wire plcrt_options Threads::Threads)
