# Google Benchmark executables, one per .cpp file: bench_<name>. Not run by ctest; see README
# "Performance" for the commands and the measured numbers.
find_package(benchmark REQUIRED)
file(GLOB PLCRT_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${PLCRT_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE plcrt_runtime plcrt_blocks plcrt_diagrams plcrt_io
                        benchmark::benchmark plcrt_options)
  target_compile_definitions(bench_${name} PRIVATE PLCRT_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# fuzzylite only where it is the comparison (bench_fuzzy).
if(TARGET bench_fuzzy)
  target_link_libraries(bench_fuzzy PRIVATE fuzzylite)
endif()
