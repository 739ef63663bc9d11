# The `plcrt` command line: a thin layer over the libraries. The commands live in plcrt_cli so
# tests can call them in-process (run_cli) as well as through the executable.
file(GLOB PLCRT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plcrt/*.cpp)
list(REMOVE_ITEM PLCRT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/plcrt/main.cpp)
add_library(plcrt_cli STATIC ${PLCRT_CLI_SOURCES})
# A unity build in batches of six: every command file includes CLI11 2.1.2, header-only in
# Debian and about 11 s of compile time per file at -O3 (measured), so the files share it.
set_target_properties(plcrt_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
if(PLCRT_SANITIZE)
  # Instrumented, at -O0: 40 % less compile time than -O1 (measured); the CLI parses and
  # dispatches, the work it starts runs in the libraries, which keep -O1.
  target_compile_options(plcrt_cli PRIVATE -O0)
endif()
target_include_directories(plcrt_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/plcrt)
target_compile_definitions(plcrt_cli PRIVATE PLCRT_SOURCE_DIR_FOR_DOCS="${PROJECT_SOURCE_DIR}")
target_link_libraries(plcrt_cli PUBLIC plcrt_runtime plcrt_blocks plcrt_diagrams plcrt_io
                      CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog
                      PRIVATE plcrt_options PkgConfig::SYSTEMD)
if(PLCRT_WITH_DDS)
  target_link_libraries(plcrt_cli PRIVATE plcrt_dds)
  target_compile_definitions(plcrt_cli PRIVATE PLCRT_WITH_DDS=1)
endif()
add_executable(plcrt plcrt/main.cpp)
target_link_libraries(plcrt PRIVATE plcrt_cli plcrt_options)
