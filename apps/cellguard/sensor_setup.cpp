#include "sensor_setup.hpp"

#include <memory>

#include "cellguard/camera/synthetic_source.hpp"

namespace cellguard::app {

bool init_camera(const config::CellConfig& cfg, core::CameraModel& model, camera::CameraDriver& driver,
                 driver_common::RecordSink<core::ObstacleFrame>& sink, driver_common::DriverStatus& status,
                 std::string& error) {
  if (const core::Status s = model.init(cfg.camera_calibration.intrinsics, cfg.camera_calibration.camera_from_world);
      !s.ok()) {
    error = std::string("camera.calibration_file: ") + s.field + ": " + s.reason;
    return false;
  }
  // The default synthetic cell is empty: floor only (people and objects come from the HIL).
  camera::SyntheticOptions synthetic;
  synthetic.fps = cfg.camera_synthetic.fps;
  synthetic.render.noise_sigma = cfg.camera_synthetic.noise_sigma;
  synthetic.render.noise_seed = cfg.camera_synthetic.seed;
  std::string why;
  std::unique_ptr<camera::FrameSource> source = camera::make_cell_frame_source(cfg.camera, model, synthetic, {}, why);
  if (!source) {
    error = "camera.source: " + why;
    return false;
  }
  if (const core::Status s = driver.init(cfg.camera, model, std::move(source), sink, status); !s.ok()) {
    error = std::string(s.field) + ": " + s.reason;
    return false;
  }
  return true;
}

}  // namespace cellguard::app
