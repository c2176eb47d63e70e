# Unit tests of cellguard::core. OpenCV appears here only as an independent reference
# implementation (cv::KalmanFilter, cv::projectPoints, cv::undistortPoints), never in core/.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d video)

cellguard_add_test(core_camera_model_test SOURCES test_camera_model.cpp
  LIBS cellguard::core ${OpenCV_LIBS} LABELS unit SR-03 SR-06)
cellguard_add_test(core_kalman_test SOURCES test_kalman.cpp
  LIBS cellguard::core ${OpenCV_LIBS} LABELS unit SR-03 SR-04)
cellguard_add_test(core_tracker_test SOURCES test_tracker.cpp LIBS cellguard::core LABELS unit SR-01 SR-03)
cellguard_add_test(core_strategy_test SOURCES test_strategy.cpp LIBS cellguard::core LABELS unit SR-03 SR-04 SR-05 SR-06)
cellguard_add_test(core_supervisor_test SOURCES test_supervisor.cpp LIBS cellguard::core
  LABELS unit SR-01 SR-03 SR-04 SR-05 SR-06 SR-08 SR-10 SR-11)
cellguard_add_test(core_properties_test SOURCES test_properties.cpp LIBS cellguard::core LABELS unit SR-03 SR-06 SR-10)
# SSM against an oracle written in the test, unknown is human, stamps and time arithmetic.
cellguard_add_test(core_ssm_test SOURCES test_ssm.cpp LIBS cellguard::core LABELS unit SR-01 SR-03)
# The re-planner against geometry and a grid-search oracle written in the test (issue 15).
cellguard_add_test(core_planner_test SOURCES test_planner.cpp LIBS cellguard::core LABELS unit SR-05)
# Closed loop (cell_sim.hpp): arms across the path re-planned around, judged by the scripted geometry.
cellguard_add_test(core_replan_loop_test SOURCES test_replan_loop.cpp LIBS cellguard::core LABELS unit SR-05)
# The head trigger above the noise: no retreat without a true approach, one for a slow approach.
cellguard_add_test(core_head_trigger_test SOURCES test_head_trigger.cpp LIBS cellguard::core LABELS unit SR-04)
cellguard_add_test(core_params_test SOURCES test_params.cpp LIBS cellguard::core LABELS unit SR-04 SR-09)
# Counts heap allocations with a replaced global operator new: its own binary.
cellguard_add_test(core_alloc_test SOURCES test_alloc.cpp LIBS cellguard::core LABELS unit SR-07)

# clang-tidy over core with the project's naming rule (.clang-tidy), every finding an error.
# Registered in unsanitized trees only: its result does not depend on the sanitizer, and CI
# (toolchain/test.sh) runs it once, in the Release suite.
find_program(CELLGUARD_TIDY NAMES clang-tidy-14 clang-tidy)
if(CELLGUARD_TIDY AND NOT CELLGUARD_SANITIZE)
  file(GLOB _core_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/src/*.cpp)
  # Two clang-tidy processes at a time over the files (xargs exits non-zero if any finds one).
  string(REPLACE ";" "\n" _core_lines "${_core_sources}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/core_tidy_files.txt "${_core_lines}\n")
  add_test(NAME core_clang_tidy
    COMMAND xargs -a ${CMAKE_CURRENT_BINARY_DIR}/core_tidy_files.txt -P 2 -n 4
            ${CELLGUARD_TIDY} -p ${CMAKE_BINARY_DIR} --quiet --warnings-as-errors=*)
  set_tests_properties(core_clang_tidy PROPERTIES LABELS "lint;cpu;SR-07" TIMEOUT 900)
elseif(NOT CELLGUARD_TIDY)
  message(WARNING "clang-tidy not found: core_clang_tidy is not registered (toolchain/setup.sh installs it)")
endif()
