cmake_minimum_required(VERSION 3.25)
project(plcrt VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PLCRT_WERROR "Treat warnings as errors" OFF)
option(PLCRT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PLCRT_BUILD_TESTS "Build the tests" ON)
option(PLCRT_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(PLCRT_SOAK "Register long soak and fuzz tests with ctest" OFF)

include(GNUInstallDirs)

# One interface target carries the warning and sanitizer flags of the project's own code, so
# that they never leak into a consumer through the exported targets.
add_library(plcrt_options INTERFACE)
target_compile_options(plcrt_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
                       -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
                       # Designated initializers leave fields at their defaults on purpose.
                       -Wno-missing-field-initializers
                       # GCC 12 false positive in std::string concatenation (GCC bug 105651).
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(PLCRT_WERROR)
  target_compile_options(plcrt_options INTERFACE -Werror)
endif()
if(PLCRT_SANITIZE)
  target_compile_options(plcrt_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(plcrt_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# Boost.Lockfree (header-only): the scan thread's single-producer/single-consumer rings.
find_package(Boost 1.74 REQUIRED)
find_package(LAPACK REQUIRED)

add_subdirectory(runtime)
add_subdirectory(blocks)
add_subdirectory(diagrams)
add_subdirectory(io)
add_subdirectory(tools)

if(PLCRT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PLCRT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Install with an exported CMake package: find_package(plcrt) then link plcrt::runtime etc.
include(CMakePackageConfigHelpers)
install(TARGETS plcrt_runtime plcrt_blocks plcrt_diagrams plcrt_io
        EXPORT plcrtTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS plcrt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY runtime/include/ blocks/include/ diagrams/include/ io/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT plcrtTargets NAMESPACE plcrt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plcrt)
configure_package_config_file(cmake/plcrtConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/plcrtConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plcrt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/plcrtConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/plcrtConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/plcrtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plcrt)
