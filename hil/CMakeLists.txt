# cellguard::hil — the hardware-in-the-loop rig (issue 6): scenario files, the scripted world,
# synthetic sensors, child-process control, the judge; and the `cellguard-hil` executable that
# runs the real controller and robot interface over DDS against it. See README.md.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)

# The rig needs the whole stack; until every module exists the tree must stay configurable.
set(_hil_deps core rt driver_common sim link config)
set(_hil_missing "")
foreach(_d ${_hil_deps})
  if(NOT TARGET cellguard::${_d})
    list(APPEND _hil_missing ${_d})
  endif()
endforeach()
if(_hil_missing)
  message(STATUS "hil: not built yet, missing cellguard::${_hil_missing}")
  return()
endif()

add_library(cellguard_hil STATIC
  src/cell_config.cpp
  src/distance.cpp
  src/judge.cpp
  src/process.cpp
  src/record_log.cpp
  src/robot_log.cpp
  src/scenario.cpp
  src/sensors.cpp
  src/track.cpp
  src/world.cpp)
add_library(cellguard::hil ALIAS cellguard_hil)
target_include_directories(cellguard_hil PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(cellguard_hil SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cellguard_hil PUBLIC cellguard::core cellguard::rt cellguard::driver_common cellguard::sim
  cellguard::link cellguard::config nlohmann_json::nlohmann_json yaml-cpp opencv_core opencv_imgproc
  Threads::Threads)
# The synthetic depth renderer lives in drivers/kinect (depth path, `kinect: depth` scenarios).
if(TARGET cellguard::kinect)
  target_link_libraries(cellguard_hil PUBLIC cellguard::kinect)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/drivers/kinect/include/cellguard/kinect/depth_renderer.hpp AND TARGET cellguard::kinect)
  target_compile_definitions(cellguard_hil PUBLIC CELLGUARD_HIL_HAVE_DEPTH_RENDERER=1)
endif()
cellguard_target_defaults(cellguard_hil)
cellguard_header_checks(cellguard_hil ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(cellguard-hil app/main.cpp app/rig.cpp)
target_include_directories(cellguard-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(cellguard-hil PRIVATE cellguard::hil CLI11::CLI11)
# The rig starts these two; its default paths are the build tree's (overridable on the command line).
if(TARGET cellguard)
  target_compile_definitions(cellguard-hil PRIVATE CELLGUARD_HIL_CONTROLLER="$<TARGET_FILE:cellguard>")
  add_dependencies(cellguard-hil cellguard)
else()
  target_compile_definitions(cellguard-hil PRIVATE CELLGUARD_HIL_CONTROLLER="${CMAKE_BINARY_DIR}/apps/cellguard")
endif()
if(TARGET cellguard-robot)
  target_compile_definitions(cellguard-hil PRIVATE CELLGUARD_HIL_ROBOT="$<TARGET_FILE:cellguard-robot>")
  add_dependencies(cellguard-hil cellguard-robot)
else()
  target_compile_definitions(cellguard-hil PRIVATE CELLGUARD_HIL_ROBOT="${CMAKE_BINARY_DIR}/apps/cellguard-robot")
endif()
target_compile_definitions(cellguard-hil PRIVATE
  CELLGUARD_HIL_TOOLS="${CMAKE_CURRENT_SOURCE_DIR}/tools"
  CELLGUARD_HIL_RT_TOOLS="${CMAKE_SOURCE_DIR}/rt/tools")
cellguard_target_defaults(cellguard-hil)
