# Driver tests (STYLE 14, functional tier): drivers run from synthetic, shared-memory and
# recorded sources. Two sections: the shared pieces + global vision (camera), then Kinect.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video)
find_package(nlohmann_json REQUIRED)

# =============================================================================================
# Shared driver pieces (drivers/common, drivers/sim) and global vision (drivers/camera)
# =============================================================================================
# vision_test(<name> SOURCES ...): cellguard_add_test once all its sources exist, so this file
# stays configurable while tests are being written.
macro(vision_test name)
  cmake_parse_arguments(_VT "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  set(_vt_ok TRUE)
  foreach(_s ${_VT_SOURCES})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_s})
      set(_vt_ok FALSE)
    endif()
  endforeach()
  if(_vt_ok)
    cellguard_add_test(${name} SOURCES ${_VT_SOURCES} LIBS ${_VT_LIBS} LABELS ${_VT_LABELS}
      TIMEOUT ${_VT_TIMEOUT})
  endif()
endmacro()

vision_test(test_driver_common
  SOURCES test_driver_status.cpp test_shm_frames.cpp
  LIBS cellguard::driver_common
  LABELS concurrent SR-01 TIMEOUT 120)

vision_test(test_sim_render
  SOURCES test_sim_render.cpp
  LIBS cellguard::sim cellguard::camera LABELS SR-03 SR-06
  TIMEOUT 120)

vision_test(test_camera_pipeline
  SOURCES test_camera_params.cpp test_camera_pipeline.cpp
  LIBS cellguard::camera cellguard::sim LABELS SR-01 SR-06 SR-09
  TIMEOUT 300)

vision_test(test_camera_sources
  SOURCES test_camera_sources.cpp
  LIBS cellguard::camera cellguard::camera_sim LABELS SR-01 SR-09
  TIMEOUT 120)

vision_test(test_camera_driver
  SOURCES test_camera_driver.cpp
  LIBS cellguard::camera cellguard::camera_sim
  LABELS concurrent SR-01 TIMEOUT 300)

# Real data: CDnet 2014 baseline/highway (../shared/data/cdnet-highway), scored as CDnet does,
# side by side with OpenCV's MOG2.
vision_test(test_camera_cdnet
  SOURCES test_camera_cdnet.cpp
  LIBS cellguard::camera cellguard::sim opencv_video
  LABELS data SR-03 SR-06 TIMEOUT 600)

# `cellguard detect --camera`: runs the real executable.
if(TARGET cellguard AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_camera.cpp)
  cellguard_add_test(test_detect_camera
    SOURCES test_detect_camera.cpp
    LIBS cellguard::camera cellguard::sim nlohmann_json::nlohmann_json
    LABELS data SR-01 SR-06 SR-09 TIMEOUT 600)
  target_compile_definitions(test_detect_camera PRIVATE CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
  add_dependencies(test_detect_camera cellguard)
endif()

# =============================================================================================
# Kinect (drivers/kinect) -- owned by the Kinect half of issue 4. Data: ../shared/data
# (CELLGUARD_SHARED_DATA) and tests/drivers/data/kinect/ (annotations, README).
# =============================================================================================
if(TARGET cellguard::kinect)
  set(_kinect_libs cellguard::kinect cellguard::kinect_sim cellguard::sim cellguard::driver_common)
  cellguard_add_test(test_kinect_params_model
    SOURCES kinect_params_model.cpp LIBS ${_kinect_libs} LABELS SR-09 TIMEOUT 60)
  cellguard_add_test(test_kinect_extractor
    SOURCES kinect_extractor.cpp LIBS ${_kinect_libs} LABELS SR-01 SR-03 SR-09 TIMEOUT 300)
  cellguard_add_test(test_kinect_renderer
    SOURCES kinect_renderer.cpp LIBS ${_kinect_libs} LABELS SR-03 TIMEOUT 300)
  # Spawns cellguard-kinect-host with fakenect's libfreenect.
  cellguard_add_test(test_kinect_fakenect
    SOURCES kinect_fakenect.cpp LIBS ${_kinect_libs} LABELS SR-01 SR-03 TIMEOUT 300)
  add_dependencies(test_kinect_fakenect cellguard-kinect-host)
  cellguard_add_test(test_kinect_sources_driver
    SOURCES kinect_sources_driver.cpp LIBS ${_kinect_libs} LABELS concurrent SR-01 TIMEOUT 300)
  add_dependencies(test_kinect_sources_driver cellguard-kinect-host)
  # Real data: skeltrack-depth through convert -> fakenect -> driver, against annotations.
  cellguard_add_test(test_kinect_skeltrack
    SOURCES kinect_skeltrack.cpp LIBS ${_kinect_libs} nlohmann_json::nlohmann_json LABELS data SR-03 TIMEOUT 300)
  add_dependencies(test_kinect_skeltrack cellguard-kinect-host)
  # `cellguard convert mm-to-fakenect` and `cellguard detect --kinect-dump`: the real executable.
  if(TARGET cellguard)
    cellguard_add_test(test_kinect_detect_cli
      SOURCES kinect_detect_cli.cpp LIBS ${_kinect_libs} nlohmann_json::nlohmann_json LABELS data SR-03 SR-09 TIMEOUT 600)
    target_compile_definitions(test_kinect_detect_cli PRIVATE CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
    add_dependencies(test_kinect_detect_cli cellguard cellguard-kinect-host)
  endif()
endif()
