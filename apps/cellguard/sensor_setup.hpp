#pragma once
// The cell's camera as configured (camera.*), built the same way by the controller
// (`cellguard run`) and by a sensor node (`cellguard node`): the camera model from its
// calibration, the frame source per camera.source (camera::make_cell_frame_source), the driver.
// The depth source is kinect::make_cell_depth_source. Start-up code.
#include <string>

#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"

namespace cellguard::app {

/// Initialises the camera model and the camera driver (not started). false with
/// "key: reason" in error.
bool init_camera(const config::CellConfig& cfg, core::CameraModel& model, camera::CameraDriver& driver,
                 driver_common::RecordSink<core::ObstacleFrame>& sink, driver_common::DriverStatus& status,
                 std::string& error);

}  // namespace cellguard::app
