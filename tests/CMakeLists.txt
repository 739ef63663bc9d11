# Every folder under tests/ with .cpp files is one GoogleTest executable, plcrt_test_<folder>,
# registered with ctest. tests/support is a helper library shared by all of them.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB PLCRT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(plcrt_test_support STATIC ${PLCRT_TEST_SUPPORT})
target_include_directories(plcrt_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(plcrt_test_support PUBLIC plcrt_runtime plcrt_blocks plcrt_diagrams plcrt_io
                      plcrt_cli GTest::gtest PRIVATE plcrt_options)
# The tests' own code (set-up, assertions, the independent oracles) is compiled at -O1 in a
# Release build: the code under test keeps the libraries' -O3, and a test file compiles a third
# faster (measured: hostile_test.cpp 17.6 -> 11.8 s). GCC takes the last -O, and IEEE arithmetic
# without -ffast-math gives the same numbers at every level. Under the sanitizers it is -O0
# (instrumented code at -O0 compiles 40 % faster than at -O1, measured on the CLI).
# At -O1, -Wmaybe-uninitialized reports false positives inside Eigen, std::regex and
# std::function (GCC documents it; seen also with -fsanitize=address), so the tests drop it; the
# libraries keep it.
set(PLCRT_TEST_OPT $<$<CONFIG:Release>:-O1> $<$<BOOL:${PLCRT_SANITIZE}>:-O0> $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
target_compile_options(plcrt_test_support PRIVATE ${PLCRT_TEST_OPT})
target_compile_definitions(plcrt_test_support PUBLIC
  PLCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PLCRT_BINARY_DIR="${PROJECT_BINARY_DIR}"
  PLCRT_EXE="$<TARGET_FILE:plcrt>")

# The allocation counter (replaces the global operator new) for the executables that prove the
# scan path does not allocate; the others keep the standard operators.
add_library(plcrt_test_alloc STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/alloc/alloc_counter.cpp)
target_include_directories(plcrt_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support/alloc)
target_link_libraries(plcrt_test_alloc PRIVATE plcrt_options)
# The replaced operators pair malloc with free themselves; GCC cannot always see that and warns.
target_compile_options(plcrt_test_alloc PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>)
set(PLCRT_ALLOC_TESTS adaptive can contract dds fuzzy io nn)
# The tests the AddressSanitizer + UndefinedBehaviorSanitizer stage of tools/test.sh builds and
# runs (label `sanitize`, target plcrt_sanitize_tests): those that feed the code input it did
# not write itself (diagrams, station, EDS, CSV, weight and retain files, frames, command
# lines), own memory across threads, restarts and swaps, or drive the blocks through the
# executor. Left out: numeric tests of fixed matrices and trajectories written in the tests
# (lqr, kinematics, trajectory, physics, plants, valve, control, adaptive); every block and
# module type they test is still built and scanned under the sanitizers by the contract tests,
# and leaving them out saves about a third of the stage's build. Within the folders that are in,
# the files of the same numeric kind are left out too (PLCRT_SANITIZE_SKIP): the trainer's
# convergence, the fuzzy oracle comparisons with fuzzylite (135 s under the sanitizers) and with
# the brute-force integration of the spline closed form, the
# closed loop over CAN against the in-process one (and over DDS, four processes), and the
# SocketCAN tests (they need vcan, so they run in the CAN stage's VM from the Release build).
# Of the DDS process tests the sanitized plcrt runs the station's (dds_cli_test.cpp); the
# secure mode's and the benchmark's run the same code with certificates or in a loop. (A secure
# station with a secured module also makes LeakSanitizer report 4 KB that libddsc allocated
# and did not free by the exit; Debian's libddsc has no frames to say where.)
set(PLCRT_SANITIZE_SKIP nn/lm_train_test.cpp fuzzy/oracle_test.cpp fuzzy/quadratic_test.cpp can/one_sync_test.cpp can/socketcan_test.cpp
    dds/distributed_test.cpp dds/security_test.cpp dds/bench_cli_test.cpp)
set(PLCRT_SANITIZE_TESTS blocks_basic can cli contract dds diagrams fuzzy golden hostile integrator io nn preflight runtime service)
add_custom_target(plcrt_sanitize_tests)
add_dependencies(plcrt_sanitize_tests plcrt)

file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child ${children})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND NOT child STREQUAL "support" AND NOT child STREQUAL "data"
     AND NOT child STREQUAL "install_consumer")
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/*.cpp)
    if(NOT PLCRT_WITH_SOCKETCAN)
      list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/can/socketcan_test.cpp)
    endif()
    if(NOT PLCRT_WITH_DDS AND child STREQUAL "dds")
      # Without Cyclone DDS only the remote-command gate is built (it knows nothing of DDS); the
      # rest needs a domain.
      list(FILTER srcs INCLUDE REGEX "/remote_test\\.cpp$")
    endif()
    if(PLCRT_SANITIZE)
      foreach(skip ${PLCRT_SANITIZE_SKIP})
        list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/${skip})
      endforeach()
    endif()
    if(srcs)
      set(t plcrt_test_${child})
      add_executable(${t} ${srcs})
      target_compile_options(${t} PRIVATE ${PLCRT_TEST_OPT})
      if(child STREQUAL "threads")
        # The threaded runtime pieces link plcrt_runtime alone, so the ThreadSanitizer stage of
        # tools/test.sh builds this one target (and the runtime) in about a minute.
        target_link_libraries(${t} PRIVATE plcrt_runtime GTest::gtest_main plcrt_options)
        gtest_discover_tests(${t} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 600 LABELS threads_unit)
        continue()
      endif()
      target_link_libraries(${t} PRIVATE plcrt_test_support GTest::gtest_main plcrt_options)
      if(child IN_LIST PLCRT_ALLOC_TESTS)
        target_link_libraries(${t} PRIVATE plcrt_test_alloc)
      endif()
      add_dependencies(${t} plcrt)
      # One label a test: gtest_discover_tests (CMake 3.25) loses the escaping of a list of
      # labels, and its second element becomes a property name. `ctest -L` takes a regular
      # expression, so -L unit still selects every unit test, -L sanitize these.
      set(label unit)
      if(child IN_LIST PLCRT_SANITIZE_TESTS)
        set(label sanitize_unit)
        add_dependencies(plcrt_sanitize_tests ${t})
      endif()
      gtest_discover_tests(${t} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 600 LABELS ${label})
    endif()
  endif()
endforeach()

# fuzzylite is the oracle of the fuzzy tests only (the block library does not use it).
target_link_libraries(plcrt_test_fuzzy PRIVATE fuzzylite)

if(TARGET plcrt_test_dds AND PLCRT_WITH_DDS)
  target_link_libraries(plcrt_test_dds PRIVATE plcrt_dds)
endif()

# Every diagram must pass `plcrt check`, and every diagram test file (*.test.yaml) runs through
# `plcrt test`, so the examples in the repository cannot rot. Files under a tables/, rules/,
# data/, fuzzy/ or machines/ folder are fragments included by diagrams (or node files of
# `plcrt canopen-node`), not diagrams.
file(GLOB_RECURSE PLCRT_DIAGRAM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/diagrams/*.yaml)
foreach(f ${PLCRT_DIAGRAM_FILES})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${f})
  if(rel MATCHES "\\.test\\.yaml$")
    add_test(NAME "diagram_test:${rel}" COMMAND plcrt test ${rel} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties("diagram_test:${rel}" PROPERTIES LABELS diagram TIMEOUT 900)
  elseif(NOT rel MATCHES "/(tables|rules|data|fuzzy|machines)/")
    file(STRINGS ${f} uses_dds REGEX "type: dds\\.")
    if(uses_dds AND NOT PLCRT_WITH_DDS)
      continue()  # a distributed diagram: this build refuses it, saying why
    endif()
    add_test(NAME "diagram_check:${rel}" COMMAND plcrt check ${rel} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties("diagram_check:${rel}" PROPERTIES LABELS diagram)
  endif()
endforeach()

# The shipped CANopen device descriptions pass `plcrt check` (CiA 306 reader, io/eds/).
file(GLOB PLCRT_EDS_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/io/eds/*.eds)
foreach(f ${PLCRT_EDS_FILES})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${f})
  add_test(NAME "eds_check:${rel}" COMMAND plcrt check ${rel} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("eds_check:${rel}" PROPERTIES LABELS diagram)
endforeach()

# The CAN stage (tools/check_can_vm.sh): Debian's kernel in qemu with vcan, the SocketCAN tests
# for real and the PH-LDR star over CAN in two processes with candump as observer. Skips (77)
# with the reason when qemu or the kernel package cannot be had.
if(PLCRT_WITH_SOCKETCAN)
  add_test(NAME can:vm COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_can_vm.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(can:vm PROPERTIES LABELS can TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()

# The traces of every shipped diagram are byte-identical to the recorded ones
# (tools/check_traces.sh; a deliberate change of numbers re-records them with --record).
add_test(NAME traces:identical COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_traces.sh $<TARGET_FILE:plcrt> ${PROJECT_SOURCE_DIR})
set_tests_properties(traces:identical PROPERTIES LABELS diagram TIMEOUT 900)

# The platform's controller tables are what tools/gen_muscle_tables.py writes (not edited by
# hand); tests/physics/muscle_tables_test.cpp checks them against the emulator's models.
add_test(NAME tables:muscle COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_muscle_tables.sh)
set_tests_properties(tables:muscle PROPERTIES LABELS diagram)

# Every seed machine's envelope script runs (a few Monte Carlo samples each; the full grids are
# the docs' tables, minutes of CPU).
foreach(seed ph_ldr_star angle_manipulator_lqr rodless_stage_fuzzy parallel_platform_cciarc parallel_platform_cciarc_flowinv)
  add_test(NAME "envelope:${seed}" COMMAND bash ${PROJECT_SOURCE_DIR}/tools/sweep_envelope.sh diagrams/seeds/${seed}.yaml
                                           --samples 2 --jobs 1)
  set_tests_properties("envelope:${seed}" PROPERTIES LABELS diagram TIMEOUT 300
                       ENVIRONMENT "PLCRT=$<TARGET_FILE:plcrt>" PASS_REGULAR_EXPRESSION "2 ran to the end, 0 did not")
endforeach()
# A valve-driven platform (drive: valves, the module's default, not named in the diagram) sweeps
# its valves' conductance and the temperature, not the pressure lags' time constants it ignores.
add_test(NAME "envelope:parallel_platform_cciarc_flowinv:valve_ranges"
         COMMAND bash ${PROJECT_SOURCE_DIR}/tools/sweep_envelope.sh diagrams/seeds/parallel_platform_cciarc_flowinv.yaml
                 --samples 1 --jobs 1)
set_tests_properties("envelope:parallel_platform_cciarc_flowinv:valve_ranges" PROPERTIES LABELS diagram TIMEOUT 300
                     ENVIRONMENT "PLCRT=$<TARGET_FILE:plcrt>" PASS_REGULAR_EXPRESSION "valve: 0.85 .. 1.15 times the diagram's \\(2.75e-08\\)")

# The README's five-minute tour runs as written (tools/check_readme_tour.sh).
add_test(NAME readme:tour COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_readme_tour.sh $<TARGET_FILE:plcrt>
                                  ${PROJECT_SOURCE_DIR})
set_tests_properties(readme:tour PROPERTIES LABELS diagram TIMEOUT 300)


# The exported CMake package works for another project (install into a temporary prefix).
add_test(NAME install:find_package COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_install.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install:find_package PROPERTIES LABELS install TIMEOUT 600)

# The .deb: built with cpack, its file list and Depends checked, its systemd unit verified, the
# packaged binary run on an emulator diagram (tools/check_deb.sh; 77 = a tool is missing).
add_test(NAME install:deb COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_deb.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install:deb PROPERTIES LABELS install TIMEOUT 900 SKIP_RETURN_CODE 77)

if(PLCRT_SOAK)
  # Long runs, only with -DPLCRT_SOAK=ON. 200,000 mutated diagrams:
  add_test(NAME soak:fuzz_diagrams COMMAND plcrt_test_diagrams --gtest_filter=Fuzz.*)
  set_tests_properties(soak:fuzz_diagrams PROPERTIES LABELS soak TIMEOUT 7200 ENVIRONMENT PLCRT_FUZZ_ITERATIONS=200000)
  # libFuzzer (clang) on the CAN frame, SDO and EDS decoders, 60 s each (tools/fuzz_can.sh).
  add_test(NAME soak:fuzz_can COMMAND bash ${PROJECT_SOURCE_DIR}/tools/fuzz_can.sh ${PROJECT_BINARY_DIR} 60)
  set_tests_properties(soak:fuzz_can PROPERTIES LABELS soak TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # The shipped NNPC weights are what tools/train_nnpc.sh makes: 50 emulator runs and three
  # trainings, 3-5 min on one core, the longest test of the suite; the trainer itself stays in
  # the default suite (NnTrainCli.*, LmTrain.*).
  add_test(NAME soak:nnpc_weights_reproduce COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_nnpc_weights.sh
                                                    $<TARGET_FILE:plcrt> ${PROJECT_SOURCE_DIR})
  set_tests_properties(soak:nnpc_weights_reproduce PROPERTIES LABELS soak TIMEOUT 1200)
endif()
