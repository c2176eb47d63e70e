#include "cellguard/camera/params.hpp"

namespace cellguard::camera {

using core::Status;
using core::StatusCode;

Status CameraParams::validate() const noexcept {
  if (const Status s = core::check_table(kCameraTable, this); !s.ok()) return s;
  double prev = 0.0;
  for (std::uint32_t i = 0; i < table.count; ++i) {
    const double b = table.brightness_max[i];
    if (!(b > prev)) {
      return Status::error(StatusCode::kInconsistent, "camera.threshold.table.brightness_max",
                           "bands must strictly increase within (0, 256]");
    }
    prev = b;
  }
  if (prev < 256.0) {
    return Status::error(StatusCode::kInconsistent, "camera.threshold.table.brightness_max",
                         "the last band must reach 256 so every brightness has a level");
  }
  if (otsu_ceiling < otsu_floor) {
    return Status::error(StatusCode::kInconsistent, "camera.threshold.otsu_ceiling", "must be >= otsu_floor");
  }
  if (morph_kernel_px % 2 == 0) {
    return Status::error(StatusCode::kOutOfRange, "camera.morphology.kernel_px", "must be odd, in [1, 31]");
  }
  if (reopen_backoff_max_ns < reopen_backoff_min_ns) {
    return Status::error(StatusCode::kInconsistent, "camera.health.reopen_backoff_max_ms",
                         "must be >= reopen_backoff_min_ms and <= 600000 ms");
  }
  return Status::success();
}

}  // namespace cellguard::camera
