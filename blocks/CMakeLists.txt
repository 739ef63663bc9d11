# plcrt_blocks: the standard block library. Pure math in blocks/math (usable on its own), block
# adapters per family in blocks/<family>, registration in blocks/src/standard.cpp.
file(GLOB_RECURSE PLCRT_BLOCKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(plcrt_blocks STATIC ${PLCRT_BLOCKS_SOURCES})
add_library(plcrt::blocks ALIAS plcrt_blocks)
set_target_properties(plcrt_blocks PROPERTIES EXPORT_NAME blocks)
target_include_directories(plcrt_blocks PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_blocks PUBLIC plcrt_runtime Eigen3::Eigen
                      PRIVATE $<BUILD_INTERFACE:plcrt_options> fuzzylite slicot
                              LAPACK::LAPACK gfortran)
