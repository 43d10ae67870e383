cmake_minimum_required(VERSION 3.16)

# The version lives here only; the config-version file and the header are generated from it.
project(flatlattice VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FLATLATTICE_TOP_LEVEL ON)
else()
  set(FLATLATTICE_TOP_LEVEL OFF)
endif()

option(FLATLATTICE_BUILD_TESTS "Build the tests" ${FLATLATTICE_TOP_LEVEL})
option(FLATLATTICE_BUILD_EXAMPLES "Build the examples and command-line tools" ${FLATLATTICE_TOP_LEVEL})
option(FLATLATTICE_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ${FLATLATTICE_TOP_LEVEL})
option(FLATLATTICE_WERROR "Treat compiler warnings as errors" OFF)
option(FLATLATTICE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLATLATTICE_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Binaries name their sources relative to the project (OMPL's log macros use __FILE__): an
# installed library or tool holds no path of the machine it was built on.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)

if(FLATLATTICE_SANITIZE)
  # every target, tests and tools included; any finding stops the program (no recovery)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FLATLATTICE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLATLATTICE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # coverage instrumentation for everything; the fuzz targets add libFuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fcl 0.7 REQUIRED)         # also finds octomap, which Debian's FCL is built with
find_package(octomap REQUIRED)
find_package(assimp REQUIRED)
find_package(nanoflann REQUIRED)
include(FlatlatticeOmpl) # defines ompl::ompl from OMPL_INCLUDE_DIRS / OMPL_LIBRARIES
# The OMPL found (any from 1.5 to 2.0; CMAKE_PREFIX_PATH=PREFIX picks a user's own) is recorded in
# the installed flatlattice-config.cmake, which finds that same one for consumers.
message(STATUS "flatlattice: OMPL ${FLATLATTICE_OMPL_VERSION} in ${FLATLATTICE_OMPL_PREFIX} (${FLATLATTICE_OMPL_LIBRARY})")
if(FLATLATTICE_OMPL_VERSION VERSION_LESS 1.5 OR FLATLATTICE_OMPL_VERSION VERSION_GREATER_EQUAL 2.1)
  message(WARNING "flatlattice: OMPL ${FLATLATTICE_OMPL_VERSION} is untested (supported: 1.5 to 2.0)")
endif()
# scripts/test --ompl sets it: the configure fails unless OMPL comes from that prefix
set(FLATLATTICE_EXPECT_OMPL_PREFIX "" CACHE PATH "Fail unless OMPL is found in this prefix")
if(FLATLATTICE_EXPECT_OMPL_PREFIX)
  get_filename_component(_expected "${FLATLATTICE_EXPECT_OMPL_PREFIX}" REALPATH)
  if(NOT FLATLATTICE_OMPL_PREFIX STREQUAL _expected)
    message(FATAL_ERROR "flatlattice: OMPL found in ${FLATLATTICE_OMPL_PREFIX} (${ompl_DIR}), not in "
      "FLATLATTICE_EXPECT_OMPL_PREFIX=${_expected}: set CMAKE_PREFIX_PATH or ompl_DIR")
  endif()
  string(FIND "${FLATLATTICE_OMPL_LIBRARY}" "${_expected}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "flatlattice: the OMPL of ${_expected} links ${FLATLATTICE_OMPL_LIBRARY}, outside it")
  endif()
endif()

# Strict warnings for our own code only (dependencies' headers are SYSTEM includes).
add_library(flatlattice_warnings INTERFACE)
target_compile_options(flatlattice_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wdouble-promotion -Wformat=2
  $<$<BOOL:${FLATLATTICE_WERROR}>:-Werror>)

set(FLATLATTICE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/flatlattice)
add_subdirectory(src)  # the rooms: flatlattice::core, ompl, planner, collision, io; flatlattice::flatlattice
install(DIRECTORY include/flatlattice DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_package_config_file(cmake/flatlattice-config.cmake.in
  ${PROJECT_BINARY_DIR}/flatlattice-config.cmake
  INSTALL_DESTINATION ${FLATLATTICE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flatlattice-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/flatlattice-config.cmake
  ${PROJECT_BINARY_DIR}/flatlattice-config-version.cmake
  cmake/FlatlatticeOmpl.cmake
  DESTINATION ${FLATLATTICE_CMAKE_DIR})

if(FLATLATTICE_BUILD_BENCHMARKS OR FLATLATTICE_BUILD_TESTS)
  add_subdirectory(benchmarks/support)  # flatlattice_bench_support: the dense oracle, the queries
endif()
if(FLATLATTICE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FLATLATTICE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(FLATLATTICE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
