#include "cellguard/camera/calibration.hpp"

#include <cmath>

namespace cellguard::camera {

Eigen::Matrix4d paper_camera_from_world() noexcept {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  // R_paper (90 deg about z) times Rx(180 deg): keeps the paper's x/y pairing, flips z.
  t.topLeftCorner<3, 3>() << 0.0, 1.0, 0.0,  //
      1.0, 0.0, 0.0,                         //
      0.0, 0.0, -1.0;
  t.topRightCorner<3, 1>() << 0.428, -0.105, 1.800;
  return t;
}

core::CameraIntrinsics scale_intrinsics(const core::CameraIntrinsics& in, int width, int height) noexcept {
  core::CameraIntrinsics out = in;
  if (in.width <= 0 || in.height <= 0 || width <= 0 || height <= 0) {
    return out;
  }
  const double sx = static_cast<double>(width) / in.width;
  const double sy = static_cast<double>(height) / in.height;
  out.fx = in.fx * sx;
  out.fy = in.fy * sy;
  // Pixel centres: a pixel's centre u maps to (u + 0.5) * s - 0.5.
  out.cx = (in.cx + 0.5) * sx - 0.5;
  out.cy = (in.cy + 0.5) * sy - 0.5;
  out.width = width;
  out.height = height;
  return out;
}

Calibration default_calibration(int width, int height) noexcept {
  core::CameraIntrinsics ref{};
  ref.fx = kDefaultFocalPx;
  ref.fy = kDefaultFocalPx;
  ref.cx = (kDefaultCalibrationWidth - 1) / 2.0;
  ref.cy = (kDefaultCalibrationHeight - 1) / 2.0;
  ref.width = kDefaultCalibrationWidth;
  ref.height = kDefaultCalibrationHeight;
  Calibration c;
  c.intrinsics = scale_intrinsics(ref, width, height);
  c.camera_from_world = paper_camera_from_world();
  return c;
}

}  // namespace cellguard::camera
