cmake_minimum_required(VERSION 3.25)
project(cellguard VERSION 0.1.0 LANGUAGES CXX C)
# C is enabled for Cyclone DDS's idlc-generated type support.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/toolchain/cmake)
include(CellguardOptions)

# CELLGUARD_CORE_ONLY builds the pure core (and its dependency-free checks) alone,
# e.g. for the aarch64 cross build of the safety co-processor part.
option(CELLGUARD_CORE_ONLY "Build only core/ (cross builds)" OFF)
option(CELLGUARD_BUILD_TESTS "Build tests" ON)
option(CELLGUARD_BUILD_BENCHMARKS "Build benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(CELLGUARD_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(core)
if(CELLGUARD_CORE_ONLY)
  return()
endif()

find_package(Threads REQUIRED)
# Dependencies point one way: core <- rt <- drivers <- config <- apps <- hil (packaging: install rules).
add_subdirectory(rt)
add_subdirectory(drivers)
add_subdirectory(config)
add_subdirectory(apps)
add_subdirectory(hil)
add_subdirectory(packaging)

if(CELLGUARD_BUILD_TESTS)
  add_subdirectory(tests)
endif()
