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
target_link_libraries(cellguard_camera PUBLIC cellguard::core cellguard::driver_common cellguard::sim
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio Threads::Threads)
cellguard_target_defaults(cellguard_camera)
cellguard_header_checks(cellguard_camera ${CMAKE_CURRENT_SOURCE_DIR}/include)
