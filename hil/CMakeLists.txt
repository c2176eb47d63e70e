# cellguard::hil — the hardware-in-the-loop rig (issue 6): scenario files, the scripted world,
# synthetic sensors, child-process control, the judge; and the `cellguard-hil` executable that
# runs the real controller and robot interface over DDS against it. See README.md.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)

add_library(cellguard_hil STATIC
  src/cell_config.cpp
  src/dds_monitor.cpp
  src/distance.cpp
  src/faults.cpp
  src/judge.cpp
  src/link_judge.cpp
  src/process.cpp
  src/record_log.cpp
  src/reports.cpp
  src/robot_log.cpp
  src/scenario.cpp
  src/sensors.cpp
  src/ssm_truth.cpp
  src/track.cpp
  src/world.cpp)
add_library(cellguard::hil ALIAS cellguard_hil)
target_include_directories(cellguard_hil PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(cellguard_hil SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The synthetic depth renderer lives in drivers/kinect (depth path, `kinect: depth` scenarios).
target_link_libraries(cellguard_hil PUBLIC cellguard::core cellguard::rt cellguard::driver_common cellguard::sim
  cellguard::kinect cellguard::kinect_sim cellguard::link cellguard::config nlohmann_json::nlohmann_json yaml-cpp opencv_core
  opencv_imgproc Threads::Threads)
cellguard_target_defaults(cellguard_hil)
cellguard_header_checks(cellguard_hil ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(cellguard-hil app/main.cpp app/relay.cpp app/rig.cpp)
target_include_directories(cellguard-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(cellguard-hil PRIVATE cellguard::hil CLI11::CLI11)
# The rig starts these two; its default paths are the build tree's (overridable on the command line).
target_compile_definitions(cellguard-hil PRIVATE CELLGUARD_HIL_CONTROLLER="$<TARGET_FILE:cellguard>"
  CELLGUARD_HIL_ROBOT="$<TARGET_FILE:cellguard-robot>")
add_dependencies(cellguard-hil cellguard cellguard-robot)
target_compile_definitions(cellguard-hil PRIVATE
  CELLGUARD_HIL_TOOLS="${CMAKE_CURRENT_SOURCE_DIR}/tools"
  CELLGUARD_HIL_RT_TOOLS="${CMAKE_SOURCE_DIR}/rt/tools")
cellguard_target_defaults(cellguard-hil)
