cmake_minimum_required(VERSION 3.25)
project(earshot
  VERSION 0.1.0
  DESCRIPTION "Real-time multi-speaker detection and localization for robot microphone arrays"
  LANGUAGES C CXX)  # C: the code idlc generates for the DDS types

# What to build. A cross build for the robot (toolchains/) usually wants the
# computation and its tests only; the command line needs libsndfile and CLI11.
option(EARSHOT_BUILD_IO "Build earshot::io (audio files, .npy, geometry files)" ON)
option(EARSHOT_BUILD_TOOLS "Build the earshot command line (and earshot::sim, its simulator)" ON)
option(EARSHOT_BUILD_DAEMON "Build earshotd" ON)
option(EARSHOT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(EARSHOT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(EARSHOT_STATIC_RUNTIME "Link libstdc++ and libgcc statically (older robot systems)" OFF)
option(EARSHOT_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
set(EARSHOT_SANITIZE "" CACHE STRING
    "Sanitizers for every target, for example address,undefined (empty: none)")
if(EARSHOT_SANITIZE)
  # Everything, the generated DDS code and the test helpers included; a report aborts.
  # GCC 12's -Wmaybe-uninitialized misfires on instrumented code (inside libstdc++'s
  # <regex>, for one): the sanitizers themselves check what that warning guesses at.
  add_compile_options(-fsanitize=${EARSHOT_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=${EARSHOT_SANITIZE})
endif()

if((EARSHOT_BUILD_TOOLS OR EARSHOT_BUILD_DAEMON) AND NOT EARSHOT_BUILD_IO)
  message(FATAL_ERROR "EARSHOT_BUILD_TOOLS and EARSHOT_BUILD_DAEMON need EARSHOT_BUILD_IO")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(EarshotTargetDefaults)
include(GNUInstallDirs)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# The version header, shared by the earshot command line and earshotd.
configure_file(tools/version.hpp.in ${PROJECT_BINARY_DIR}/generated/earshot/version.hpp @ONLY)
# ... and its git revision, looked up at every build (cmake/WriteRevision.cmake). A
# build outside a git checkout can name it: -DEARSHOT_REVISION=...
set(EARSHOT_REVISION "" CACHE STRING "Revision for --version (empty: ask git at build time)")
add_custom_target(earshot_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${PROJECT_BINARY_DIR}/generated/earshot/revision.cpp
          -DREVISION=${EARSHOT_REVISION} -P ${PROJECT_SOURCE_DIR}/cmake/WriteRevision.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/earshot/revision.cpp
  COMMENT "Looking up the git revision for --version" VERBATIM)
configure_file(tools/revision.hpp ${PROJECT_BINARY_DIR}/generated/earshot/revision.hpp COPYONLY)
# kRevision in a library of its own (tools/revision.hpp says why), linked by earshot and
# earshotd.
add_library(earshot_revision_definition STATIC
            ${PROJECT_BINARY_DIR}/generated/earshot/revision.cpp)
target_include_directories(earshot_revision_definition PUBLIC ${PROJECT_BINARY_DIR}/generated)
add_dependencies(earshot_revision_definition earshot_revision)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
include(EarshotFindEigen)

# What the packages install (scripts/package.sh) is the "runtime" component; headers,
# the static library and the CMake package are "development".
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)
add_subdirectory(core)
if(EARSHOT_BUILD_IO)
  pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
  pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
  pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
  # Debian's package brings idlc_generate(); idlc itself is cyclonedds-tools.
  find_package(CycloneDDS REQUIRED)
  # Debian's toml++ is header-only but installs its CMake package under the build
  # machine's multiarch folder, out of a cross build's sight: fall back to the header.
  find_package(tomlplusplus QUIET)
  if(NOT TARGET tomlplusplus::tomlplusplus)
    find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
    add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
    target_include_directories(tomlplusplus::tomlplusplus INTERFACE ${TOMLPP_INCLUDE_DIR})
  endif()
  add_subdirectory(io)
endif()
if(EARSHOT_BUILD_TOOLS OR EARSHOT_BUILD_DAEMON)
  find_package(CLI11 QUIET)
  if(NOT TARGET CLI11::CLI11)
    find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
    add_library(CLI11::CLI11 INTERFACE IMPORTED)
    target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
  endif()
endif()
if(EARSHOT_BUILD_TOOLS)
  # The simulator serves `earshot sim` only: resampling of speech files is its own need.
  pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
  add_subdirectory(sim)
  add_subdirectory(tools)
endif()
if(EARSHOT_BUILD_DAEMON)
  add_subdirectory(daemon)
endif()
if(EARSHOT_BUILD_TESTS OR EARSHOT_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EARSHOT_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# The CMake package: find_package(earshot CONFIG REQUIRED) and earshot::core for a
# downstream C++ project (a ROS 2 node embedding the localizer, say).
include(CMakePackageConfigHelpers)
set(EARSHOT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/earshot)
install(EXPORT earshotTargets NAMESPACE earshot:: DESTINATION ${EARSHOT_CMAKE_DIR}
        COMPONENT development)
configure_package_config_file(cmake/earshotConfig.cmake.in
  ${PROJECT_BINARY_DIR}/earshotConfig.cmake INSTALL_DESTINATION ${EARSHOT_CMAKE_DIR})
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/earshotConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/earshotConfig.cmake
              ${PROJECT_BINARY_DIR}/earshotConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/EarshotFindEigen.cmake
        DESTINATION ${EARSHOT_CMAKE_DIR} COMPONENT development)
