# plcrt_runtime: the block contract, registry, compiler and executor. Knows nothing of YAML,
# DDS or CAN.
file(GLOB PLCRT_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(plcrt_runtime STATIC ${PLCRT_RUNTIME_SOURCES})
add_library(plcrt::runtime ALIAS plcrt_runtime)
set_target_properties(plcrt_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(plcrt_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_runtime PUBLIC Threads::Threads Boost::headers PRIVATE $<BUILD_INTERFACE:plcrt_options>)
