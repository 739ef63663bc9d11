# libFuzzer targets for the CAN decoders: frames (EMCY, heartbeat, NMT, PDO values), the SDO
# client and server state machines, and the EDS/DCF reader. A project of its own, built with
# clang (libFuzzer is clang's) by tools/fuzz_can.sh, not part of the main build: it compiles
# only the decoders' sources, so a fuzz build takes seconds, not the whole runtime's minutes.
cmake_minimum_required(VERSION 3.25)
project(plcrt_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

add_library(plcrt_can_decoders STATIC
  ${ROOT}/io/src/can/canopen.cpp ${ROOT}/io/src/can/eds.cpp ${ROOT}/io/src/can/bus.cpp
  ${ROOT}/runtime/src/diagnostics.cpp)
target_include_directories(plcrt_can_decoders PUBLIC ${ROOT}/io/include ${ROOT}/runtime/include)
# Instrumented for coverage and checked by ASan and UBSan (every UB report aborts: a finding).
set(FUZZ_FLAGS -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
target_compile_options(plcrt_can_decoders PRIVATE ${FUZZ_FLAGS})
target_compile_definitions(plcrt_can_decoders PUBLIC PLCRT_SOURCE_DIR="${ROOT}")

foreach(t can_frames sdo eds)
  add_executable(fuzz_${t} ${t}_fuzz.cpp)
  target_compile_options(fuzz_${t} PRIVATE ${FUZZ_FLAGS})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE plcrt_can_decoders)
endforeach()
