# The executables: `cellguard` (controller and offline tools, one subcommand per cmd_*.cpp) and,
# from drivers/robot, `cellguard-robot`. They sit on top of every library (STYLE 1).
find_package(CLI11 REQUIRED)

# Every cmd_*.cpp registers one subcommand with a static registrar (command.hpp), so adding a
# subcommand touches no shared file.
file(GLOB _cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cellguard/cmd_*.cpp)
add_executable(cellguard cellguard/main.cpp cellguard/command.cpp ${_cmd_sources})
target_include_directories(cellguard PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cellguard PRIVATE cellguard::core CLI11::CLI11 Threads::Threads)
foreach(lib rt driver_common sim camera kinect config link robot)
  if(TARGET cellguard::${lib})
    target_link_libraries(cellguard PRIVATE cellguard::${lib})
  endif()
endforeach()
cellguard_target_defaults(cellguard)

# cellguard-robot: the robot interface process (drivers/robot), configured from the cell YAML.
if(TARGET cellguard::robot AND TARGET cellguard::config)
  add_executable(cellguard-robot cellguard-robot/main.cpp)
  target_link_libraries(cellguard-robot PRIVATE cellguard::robot cellguard::config CLI11::CLI11 Threads::Threads)
  cellguard_target_defaults(cellguard-robot)
endif()
