# Unit tests of cellguard::core. OpenCV appears here only as an independent reference
# implementation (cv::KalmanFilter, cv::projectPoints, cv::undistortPoints), never in core/.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d video)

cellguard_add_test(core_camera_model_test SOURCES test_camera_model.cpp
  LIBS cellguard::core ${OpenCV_LIBS} LABELS unit)
cellguard_add_test(core_kalman_test SOURCES test_kalman.cpp
  LIBS cellguard::core ${OpenCV_LIBS} LABELS unit)
cellguard_add_test(core_tracker_test SOURCES test_tracker.cpp LIBS cellguard::core LABELS unit)
cellguard_add_test(core_strategy_test SOURCES test_strategy.cpp LIBS cellguard::core LABELS unit)
cellguard_add_test(core_supervisor_test SOURCES test_supervisor.cpp LIBS cellguard::core LABELS unit)
cellguard_add_test(core_properties_test SOURCES test_properties.cpp LIBS cellguard::core LABELS unit)
cellguard_add_test(core_params_test SOURCES test_params.cpp LIBS cellguard::core LABELS unit)
# Counts heap allocations with a replaced global operator new: its own binary.
cellguard_add_test(core_alloc_test SOURCES test_alloc.cpp LIBS cellguard::core LABELS unit)
