# cellguard::sim — synthetic scenes (scene.hpp) rendered into overhead-camera images.
# The Kinect half adds its depth renderer for the same Scene in drivers/kinect.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
add_library(cellguard_sim STATIC src/camera_renderer.cpp)
add_library(cellguard::sim ALIAS cellguard_sim)
target_include_directories(cellguard_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(cellguard_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cellguard_sim PUBLIC cellguard::core opencv_core opencv_imgproc)
cellguard_target_defaults(cellguard_sim)
cellguard_header_checks(cellguard_sim ${CMAKE_CURRENT_SOURCE_DIR}/include)
