# Tests in tiers (STYLE 14): unit tests per module, functional tests of rt/drivers with file or
# synthetic sources, process-level tests over DDS, HIL scenarios. Benchmarks in bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

# Aggregate target of the tests labelled "concurrent", so the TSan preset builds only those:
#   cmake --build --preset ci-tsan --target cellguard_concurrent_tests
add_custom_target(cellguard_concurrent_tests)

# cellguard_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
#   One GoogleTest executable, registered with CTest as a single test (so labels and timeouts
#   apply to the whole binary). Label "concurrent" marks tests the TSan preset runs.
function(cellguard_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  cellguard_target_defaults(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if("concurrent" IN_LIST ARG_LABELS)
    add_dependencies(cellguard_concurrent_tests ${name})
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    ENVIRONMENT "CELLGUARD_SOURCE_DIR=${CMAKE_SOURCE_DIR};CELLGUARD_SHARED_DATA=${CMAKE_SOURCE_DIR}/../shared/data")
endfunction()

foreach(tier core rt drivers config link hil)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/CMakeLists.txt)
    add_subdirectory(${tier})
  endif()
endforeach()
if(CELLGUARD_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
