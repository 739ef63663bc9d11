# plcrt_io: I/O modules (DAQ cards, valves, sensors, the plant emulator). Every C API is wrapped
# here, once.
file(GLOB_RECURSE PLCRT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(plcrt_io STATIC ${PLCRT_IO_SOURCES})
add_library(plcrt::io ALIAS plcrt_io)
set_target_properties(plcrt_io PROPERTIES EXPORT_NAME io)
target_include_directories(plcrt_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_io PUBLIC plcrt_runtime plcrt_blocks Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:plcrt_options>)
