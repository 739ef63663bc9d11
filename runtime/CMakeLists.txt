# plcrt_runtime: the block contract, registry, compiler and executor. Knows nothing of YAML,
# DDS or CAN.
# Explicit sources: a new file is added here on purpose, not picked up by a glob.
set(PLCRT_RUNTIME_SOURCES
    src/block.cpp
    src/changeover.cpp
    src/clock.cpp
    src/compiler.cpp
    src/diagnostics.cpp
    src/executor.cpp
    src/io_host.cpp
    src/node.cpp
    src/observer.cpp
    src/param.cpp
    src/preflight.cpp
    src/probe.cpp
    src/retain.cpp
    src/registry.cpp
    src/remote.cpp
    src/scan_loop.cpp
    src/sim.cpp
    src/stats.cpp
    src/tuning.cpp
    src/units.cpp
    src/watchdog.cpp
)
add_library(plcrt_runtime STATIC ${PLCRT_RUNTIME_SOURCES})
add_library(plcrt::runtime ALIAS plcrt_runtime)
set_target_properties(plcrt_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(plcrt_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_runtime PUBLIC Threads::Threads Boost::headers PRIVATE $<BUILD_INTERFACE:plcrt_options>)
