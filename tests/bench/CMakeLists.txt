# Benchmarks (Google Benchmark or harnesses that print their figures). Each bench_<name>.cpp
# becomes the executable cellguard-bench-<name>, linked with every cellguard library that exists.
find_package(benchmark REQUIRED)
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${_bench_sources})
  get_filename_component(_stem ${src} NAME_WE)
  string(REPLACE "bench_" "" _name ${_stem})
  set(_exe cellguard-bench-${_name})
  add_executable(${_exe} ${src})
  target_link_libraries(${_exe} PRIVATE cellguard::core benchmark::benchmark Threads::Threads)
  foreach(lib rt driver_common sim camera camera_sim kinect kinect_sim config link robot)
    if(TARGET cellguard::${lib})
      target_link_libraries(${_exe} PRIVATE cellguard::${lib})
    endif()
  endforeach()
  target_include_directories(${_exe} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  cellguard_target_defaults(${_exe})
endforeach()
if(TARGET cellguard-bench-link)
  target_compile_definitions(cellguard-bench-link PRIVATE CELLGUARD_MAKE_PKI="${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh")
endif()

# Instruction budgets per stage (toolchain/budgets.yaml; the audit's budget table): counted by
# callgrind in optimised builds only (a sanitizer's instrumentation would count too). Fails when
# a stage exceeds its budget. Reuses the core step count of the HIL's core_step_instructions.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CELLGUARD_SANITIZE AND TARGET cellguard)
  add_test(NAME instruction_budgets
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/instruction_budgets.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/instruction_counts.json
            --core-json ${CMAKE_BINARY_DIR}/core_step_instructions.json
            --check ${CMAKE_SOURCE_DIR}/toolchain/budgets.yaml $<TARGET_FILE:cellguard>)
  # The depth-frame budget is for the real frames of the shared data (skeltrack-depth).
  set_tests_properties(instruction_budgets PROPERTIES LABELS "budget;SR-08;SR-12" TIMEOUT 900
    ENVIRONMENT "CELLGUARD_SHARED_DATA=${CELLGUARD_SHARED_DATA}")
  set_tests_properties(instruction_budgets PROPERTIES FIXTURES_REQUIRED core_cg)
endif()

# The many-cells bench runs the real processes and reads their logs with the rig's readers.
if(TARGET cellguard-bench-cells)
  if(TARGET cellguard::hil AND TARGET cellguard AND TARGET cellguard-robot)
    target_link_libraries(cellguard-bench-cells PRIVATE cellguard::hil)
    target_compile_definitions(cellguard-bench-cells PRIVATE
      CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      CELLGUARD_BENCH_CONTROLLER="$<TARGET_FILE:cellguard>"
      CELLGUARD_BENCH_ROBOT="$<TARGET_FILE:cellguard-robot>")
    add_dependencies(cellguard-bench-cells cellguard cellguard-robot)
  else()
    set_target_properties(cellguard-bench-cells PROPERTIES EXCLUDE_FROM_ALL TRUE)
    message(STATUS "tests/bench: cellguard-bench-cells needs cellguard::hil and both executables: not built")
  endif()
endif()
