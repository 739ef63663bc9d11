# plcrt_diagrams: YAML text -> DiagramSpec (includes, sub-diagrams, units), test cases, schema.
file(GLOB PLCRT_DIAGRAMS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(plcrt_diagrams STATIC ${PLCRT_DIAGRAMS_SOURCES})
add_library(plcrt::diagrams ALIAS plcrt_diagrams)
set_target_properties(plcrt_diagrams PROPERTIES EXPORT_NAME diagrams)
target_include_directories(plcrt_diagrams PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_diagrams PUBLIC plcrt_runtime PRIVATE yaml-cpp $<BUILD_INTERFACE:plcrt_options>)
