# Tests in tiers (STYLE 14): unit tests per module, functional tests of rt/drivers with file or
# synthetic sources, process-level tests over DDS, HIL scenarios. Benchmarks in bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

# Aggregate target of the tests labelled "concurrent", so the TSan preset builds only those:
#   cmake --build --preset ci-tsan --target cellguard_concurrent_tests
add_custom_target(cellguard_concurrent_tests)

# Real sensor data that nobody here made (../shared/data beside the checkout). Tests labelled
# "data" need it: without it they are not registered, and configure says so loudly (a missing
# data set is never reported as a passing test; with the data present a test fails if a file
# it needs is missing).
set(_data_candidates ${CMAKE_SOURCE_DIR}/../shared/data /work/shared/data)
set(_data_default "")
foreach(c IN LISTS _data_candidates)
  if(_data_default STREQUAL "" AND EXISTS ${c}/cdnet-highway AND EXISTS ${c}/skeltrack-depth)
    get_filename_component(_data_default ${c} REALPATH)
  endif()
endforeach()
set(CELLGUARD_SHARED_DATA "${_data_default}" CACHE PATH "shared real sensor data (cdnet-highway, skeltrack-depth)")
if(CELLGUARD_SHARED_DATA STREQUAL "" OR NOT EXISTS "${CELLGUARD_SHARED_DATA}")
  message(WARNING "cellguard: shared sensor data not found (looked in ${_data_candidates}); the tests labelled "
                  "'data' (CDnet and skeltrack quality) are NOT registered. Pass -DCELLGUARD_SHARED_DATA=DIR.")
  set(CELLGUARD_HAVE_SHARED_DATA OFF)
else()
  message(STATUS "cellguard: shared sensor data: ${CELLGUARD_SHARED_DATA}")
  set(CELLGUARD_HAVE_SHARED_DATA ON)
endif()

# cellguard_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
#   One GoogleTest executable, registered with CTest as a single test (so labels and timeouts
#   apply to the whole binary). Label "concurrent" marks tests the TSan preset runs; "cpu" is
#   added to unit and data tests that are not concurrent (see below).
function(cellguard_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  cellguard_target_defaults(${name})
  if("data" IN_LIST ARG_LABELS AND NOT CELLGUARD_HAVE_SHARED_DATA)
    message(STATUS "cellguard: ${name} not registered (no shared sensor data)")
    return()
  endif()
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if("concurrent" IN_LIST ARG_LABELS)
    add_dependencies(cellguard_concurrent_tests ${name})
  endif()
  # "cpu": pure computation (unit tests, sensor-data quality tests) with no threads, timing,
  # processes or network: toolchain/test.sh runs these two at a time (ctest -L cpu -j 2), every
  # other test alone. A test with threads, clocks or processes never gets this label.
  if(("unit" IN_LIST ARG_LABELS OR "data" IN_LIST ARG_LABELS) AND NOT "concurrent" IN_LIST ARG_LABELS)
    list(APPEND ARG_LABELS cpu)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    ENVIRONMENT "CELLGUARD_SOURCE_DIR=${CMAKE_SOURCE_DIR};CELLGUARD_SHARED_DATA=${CELLGUARD_SHARED_DATA}")
endfunction()

# The shipped cell (config/cell.yaml) runs secured with its PKI beside it (config/security,
# gitignored, never committed): made here when missing, for the tests that run the shipped cell.
add_test(NAME config_pki COMMAND ${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh ${CMAKE_SOURCE_DIR}/config/security)
set_tests_properties(config_pki PROPERTIES FIXTURES_SETUP config_pki LABELS "security;SR-13" TIMEOUT 120)

foreach(tier core rt drivers config link hil net fuzz audit deploy)
  add_subdirectory(${tier})
endforeach()
if(CELLGUARD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
