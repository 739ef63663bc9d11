# plcrt_diagrams: YAML text -> DiagramSpec (includes, sub-diagrams, units), test cases, schema.
# Explicit sources: a new file is added here on purpose, not picked up by a glob.
set(PLCRT_DIAGRAMS_SOURCES
    src/loader.cpp
    src/station.cpp
    src/testcase.cpp
    src/yaml_reader.cpp
)
add_library(plcrt_diagrams STATIC ${PLCRT_DIAGRAMS_SOURCES})
add_library(plcrt::diagrams ALIAS plcrt_diagrams)
set_target_properties(plcrt_diagrams PROPERTIES EXPORT_NAME diagrams)
target_include_directories(plcrt_diagrams PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_diagrams PUBLIC plcrt_runtime PRIVATE yaml-cpp $<BUILD_INTERFACE:plcrt_options>)
