# cellguard::robot — the robot interface: override monitor (SR-02, SR-10), robot adapters
# (simulated kinematic robot, log-only) and the DDS machinery of the cellguard-robot process.
add_library(cellguard_robot STATIC
  src/log_robot.cpp
  src/override_monitor.cpp
  src/params.cpp
  src/robot_interface.cpp
  src/sim_robot.cpp
  src/writer_pin.cpp)
add_library(cellguard::robot ALIAS cellguard_robot)
target_include_directories(cellguard_robot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_robot PUBLIC cellguard::core cellguard::link Threads::Threads)
cellguard_target_defaults(cellguard_robot)
cellguard_header_checks(cellguard_robot ${CMAKE_CURRENT_SOURCE_DIR}/include)
