# cellguard::kinect — the built-in Kinect skeleton source (SPEC §4): depth sources (libfreenect
# through a helper process, fakenect dumps, shared memory, synthetic), the raw->metres model,
# segmentation and geodesic body parts. See README.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FREENECT REQUIRED IMPORTED_TARGET libfreenect)

# The helper process that runs the libfreenect API (real device or fakenect). It only needs
# libfreenect's header: the library itself is dlopen()ed by path at run time.
add_executable(cellguard-kinect-host host/kinect_host.cpp)
target_include_directories(cellguard-kinect-host PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${FREENECT_INCLUDE_DIRS})
target_link_libraries(cellguard-kinect-host PRIVATE cellguard::rt_clock ${CMAKE_DL_LIBS})
cellguard_target_defaults(cellguard-kinect-host)

add_library(cellguard_kinect STATIC
  src/params.cpp
  src/depth_model.cpp
  src/depth_source.cpp
  src/fakenect_dump.cpp
  src/freenect_source.cpp
  src/shm_depth_source.cpp
  src/extractor/depth_grid.cpp
  src/extractor/background_model.cpp
  src/extractor/segmentation.cpp
  src/extractor/geodesic.cpp
  src/extractor/body_fit.cpp
  src/skeleton_extractor.cpp
  src/kinect_driver.cpp)
add_library(cellguard::kinect ALIAS cellguard_kinect)
target_include_directories(cellguard_kinect PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_kinect PUBLIC cellguard::core cellguard::driver_common Threads::Threads)
# Build-tree location of the helper: the last place find_host_executable() looks.
target_compile_definitions(cellguard_kinect PRIVATE
  CELLGUARD_KINECT_HOST_BUILD_PATH="$<TARGET_FILE:cellguard-kinect-host>")
add_dependencies(cellguard_kinect cellguard-kinect-host)
# Driver thread code, not the control loop: normal flags (UBSan needs RTTI for the sources'
# vtables); errors are still values and nothing here throws.
cellguard_target_defaults(cellguard_kinect)

# The simulator's half of the Kinect (synthetic depth: DepthRenderer, SyntheticDepthSource,
# make_cell_depth_source): linked by the apps, the HIL rig and tests, not by the driver.
add_library(cellguard_kinect_sim STATIC
  src/depth_renderer.cpp
  src/synthetic_source.cpp)
add_library(cellguard::kinect_sim ALIAS cellguard_kinect_sim)
target_link_libraries(cellguard_kinect_sim PUBLIC cellguard::kinect cellguard::sim)
cellguard_target_defaults(cellguard_kinect_sim)
# Every public header compiles on its own (with the simulator's, which the sim headers need).
cellguard_header_checks(cellguard_kinect_sim ${CMAKE_CURRENT_SOURCE_DIR}/include)
