# cellguard::camera — global vision (SPEC §3): frame sources, the detection pipeline, the
# driver thread, calibration helpers.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(cellguard_camera STATIC
  src/calibration.cpp
  src/camera_driver.cpp
  src/frame_sources.cpp
  src/params.cpp
  src/vision_pipeline.cpp)
add_library(cellguard::camera ALIAS cellguard_camera)
target_include_directories(cellguard_camera PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(cellguard_camera SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cellguard_camera PUBLIC cellguard::core cellguard::driver_common
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio Threads::Threads)
cellguard_target_defaults(cellguard_camera)

# The simulator's half of the camera (the synthetic source, make_cell_frame_source): linked by
# the apps, the HIL rig and tests, not by the driver.
add_library(cellguard_camera_sim STATIC src/synthetic_source.cpp)
add_library(cellguard::camera_sim ALIAS cellguard_camera_sim)
target_link_libraries(cellguard_camera_sim PUBLIC cellguard::camera cellguard::sim)
cellguard_target_defaults(cellguard_camera_sim)
# Every public header compiles on its own (with the simulator's, which the sim headers need).
cellguard_header_checks(cellguard_camera_sim ${CMAKE_CURRENT_SOURCE_DIR}/include)
