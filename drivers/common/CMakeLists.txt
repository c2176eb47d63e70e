# cellguard::driver_common — what every driver shares: the record sink a driver pushes into,
# the driver status block (heartbeat, health, counters) and the shared-memory frame transport.
add_library(cellguard_driver_common STATIC
  src/driver_status.cpp
  src/shm_frames.cpp
  src/source.cpp)
add_library(cellguard::driver_common ALIAS cellguard_driver_common)
target_include_directories(cellguard_driver_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_driver_common PUBLIC cellguard::core cellguard::rt_clock Threads::Threads)
# No exceptions: the frame transport and status block are used from driver threads whose
# error handling is by value (STYLE 9); the control loop may read DriverStatus.
cellguard_target_defaults(cellguard_driver_common RT)
cellguard_header_checks(cellguard_driver_common ${CMAKE_CURRENT_SOURCE_DIR}/include)
