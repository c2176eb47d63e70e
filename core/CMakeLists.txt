# cellguard::core — the pure, firmware-like library (SPEC §1): Eigen and heap-free std only.
add_library(cellguard_core STATIC
  src/arbitrate.cpp
  src/camera_model.cpp
  src/geometry.cpp
  src/kalman.cpp
  src/param_table.cpp
  src/params.cpp
  src/planner.cpp
  src/propose_arm.cpp
  src/propose_head.cpp
  src/propose_hold.cpp
  src/propose_non_human.cpp
  src/ssm.cpp
  src/ssm_monitor.cpp
  src/strategy.cpp
  src/supervisor.cpp
  src/tracker.cpp
  src/views.cpp)
add_library(cellguard::core ALIAS cellguard_core)
target_include_directories(cellguard_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_core PUBLIC Eigen3::Eigen)
# Eigen must never reach for the heap or print: fixed-size types only, asserts stay (debug).
target_compile_definitions(cellguard_core PRIVATE EIGEN_NO_MALLOC EIGEN_NO_IO)
cellguard_target_defaults(cellguard_core PURE)
set_target_properties(cellguard_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

cellguard_header_checks(cellguard_core ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The build proves purity (STYLE 2): sources scanned, compiled archive's symbols scanned.
add_custom_command(TARGET cellguard_core POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DARCHIVE=$<TARGET_FILE:cellguard_core> -DNM=${CMAKE_NM}
          -P ${PROJECT_SOURCE_DIR}/toolchain/cmake/check_core_purity.cmake
  COMMENT "Checking that core/ is pure"
  VERBATIM)
