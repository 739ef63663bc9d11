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
option(PLCRT_WITH_DDS "Cyclone DDS: telemetry, remote commands and distributed diagrams (docs/dds.md)" ON)
option(PLCRT_WITH_SOCKETCAN "SocketCAN buses for canopen.master and plcrt canopen-node (libsocketcan); OFF: in-memory buses only" ON)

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
# sd_notify(3) for `plcrt run` under systemd (Type=notify, WatchdogSec); Debian libsystemd-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_subdirectory(runtime)
add_subdirectory(blocks)
add_subdirectory(diagrams)
add_subdirectory(io)
if(PLCRT_WITH_DDS)
  add_subdirectory(dds)
endif()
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

# Data and documentation under share/plcrt: the diagrams (examples, seeds, emulator; their
# tables and data files keep their relative paths), the README and docs/.
install(DIRECTORY diagrams/examples diagrams/seeds diagrams/emulator DESTINATION ${CMAKE_INSTALL_DATADIR}/plcrt/diagrams)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/plcrt/doc)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/plcrt/doc)
# The systemd unit, one instance per station: systemctl enable --now plcrt@NAME runs
# /etc/plcrt/NAME.station.yaml. It goes to lib/systemd/system under the prefix (/usr in the
# .deb). Its ExecStart names the installed binary, so it is configured at install time, when
# the prefix is known (`cmake --install --prefix P` and cpack's /usr differ from the build's).
set(PLCRT_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "Where the systemd unit goes, relative to the prefix")
install(CODE "set(PLCRT_UNIT_IN \"${PROJECT_SOURCE_DIR}/packaging/systemd/plcrt@.service.in\")
              set(PLCRT_UNIT_DIR \"${PLCRT_SYSTEMD_UNIT_DIR}\")
              set(PLCRT_BINDIR_REL \"${CMAKE_INSTALL_BINDIR}\")")
install(CODE [[
  # Written straight to its destination (no shared file in the build tree), so that two
  # installs with different prefixes may run at the same time.
  file(READ "${PLCRT_UNIT_IN}" unit)
  string(REPLACE "@PLCRT_BINDIR@" "${CMAKE_INSTALL_PREFIX}/${PLCRT_BINDIR_REL}" unit "${unit}")
  set(dest "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${PLCRT_UNIT_DIR}/plcrt@.service")
  message(STATUS "Installing: ${dest}")
  file(WRITE "${dest}" "${unit}")
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES "${dest}")
]])

# A Debian package: `cpack -G DEB` in the build tree makes plcrt_<version>_<arch>.deb. Installed
# under /usr; the library dependencies are what dpkg-shlibdeps finds in the binary.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME plcrt)
set(CPACK_PACKAGE_VENDOR plcrt)
set(CPACK_PACKAGE_CONTACT "plcrt maintainers <plcrt@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "PLC-style scan-cycle runtime for block diagrams")
set(CPACK_PACKAGE_DESCRIPTION "Block diagrams in YAML compiled and run by a deterministic scan-cycle executor, on a virtual clock (simulation, diagram tests) or on the real-time clock, with a systemd unit per station.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Stage with DESTDIR and the real prefix (not a staging path as the prefix), so that the unit's
# ExecStart says /usr/bin/plcrt.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "graphviz, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "rt-tests, linux-image-rt-amd64")
include(CPack)
