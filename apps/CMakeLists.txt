# The executables: `cellguard` (controller and offline tools, one subcommand per cmd_*.cpp) and,
# from drivers/robot, `cellguard-robot`. They sit on top of every library (STYLE 1).
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# cellguard::service: readiness, watchdog and structured journal entries (libsystemd), shared by
# both executables; a no-op outside systemd.
add_library(cellguard_service STATIC service/src/systemd.cpp)
add_library(cellguard::service ALIAS cellguard_service)
target_include_directories(cellguard_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/service/include)
target_link_libraries(cellguard_service PRIVATE PkgConfig::LIBSYSTEMD)
cellguard_target_defaults(cellguard_service)

# Every cmd_*.cpp registers one subcommand with a static registrar (command.hpp), so adding a
# subcommand touches no shared file.
file(GLOB _cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cellguard/cmd_*.cpp)
add_executable(cellguard cellguard/main.cpp cellguard/command.cpp cellguard/service_monitor.cpp
  cellguard/audit_report.cpp cellguard/sensor_setup.cpp cellguard/link_check.cpp ${_cmd_sources})
target_include_directories(cellguard PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The simulator's sources (camera.source: synthetic, kinect.source.kind: synthetic) come from the
# *_sim libraries; the driver libraries do not link the simulator.
target_link_libraries(cellguard PRIVATE cellguard::core cellguard::service cellguard::rt cellguard::driver_common
  cellguard::sim cellguard::camera cellguard::camera_sim cellguard::kinect cellguard::kinect_sim cellguard::config
  cellguard::link cellguard::robot CLI11::CLI11 Threads::Threads)
cellguard_target_defaults(cellguard)
# `cellguard audit` (issue 14): budgets.yaml through yaml-cpp; the requirements from SPEC.md,
# found beside the checkout as the tests find ../shared/data (--spec overrides, absence is an error).
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
target_link_libraries(cellguard PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)
set(_spec_candidates ${CMAKE_SOURCE_DIR}/../shared/SPEC.md /work/shared/SPEC.md)
set(_spec_default "")
foreach(c IN LISTS _spec_candidates)
  if(_spec_default STREQUAL "" AND EXISTS ${c})
    get_filename_component(_spec_default ${c} REALPATH)
  endif()
endforeach()
set(CELLGUARD_SPEC "${_spec_default}" CACHE FILEPATH "SPEC.md of the requirements the audit traces")
if(CELLGUARD_SPEC STREQUAL "")
  message(WARNING "cellguard: SPEC.md not found (looked in ${_spec_candidates}): `cellguard audit` needs --spec")
endif()
set_source_files_properties(cellguard/cmd_audit.cpp PROPERTIES COMPILE_DEFINITIONS "CELLGUARD_DEFAULT_SPEC=\"${CELLGUARD_SPEC}\"")

# cellguard-robot: the robot interface process (drivers/robot), configured from the cell YAML.
add_executable(cellguard-robot cellguard-robot/main.cpp)
target_link_libraries(cellguard-robot PRIVATE cellguard::robot cellguard::config cellguard::service CLI11::CLI11
  Threads::Threads)
cellguard_target_defaults(cellguard-robot)
