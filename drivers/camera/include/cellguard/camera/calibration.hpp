#pragma once
// Camera calibration: OpenCV intrinsics + a 4x4 camera-from-world transform (SPEC §3.1), the
// default calibration used when none is configured, and a cv::FileStorage reader.
//
// Frames. cellguard's world is the robot base frame, z up (SPEC §2). The paper's eq. 3
// (R = 90 deg about z, t = (428, -105, 1800) mm) maps a world whose z axis points away from
// the camera, i.e. down, into a camera looking along +z_c. In a z-up world a camera looking
// down has z_c = -z_w, so its rotation also flips z: cellguard writes eq. 3 as
//   T_cw = [R_paper * Rx(180 deg) | t],  R = [[0 1 0], [1 0 0], [0 0 -1]] (det +1),
// which puts the camera centre at (0.105, -0.428, 1.8) m, 1.8 m above the plane z = 0.
#include <Eigen/Core>
#include <string>

#include "cellguard/core/camera_model.hpp"

namespace cellguard::camera {

struct Calibration {
  core::CameraIntrinsics intrinsics{};
  Eigen::Matrix4d camera_from_world{Eigen::Matrix4d::Identity()};  ///< metres
};

/// Reference image size of the default calibration.
inline constexpr int kDefaultCalibrationWidth = 1280;
inline constexpr int kDefaultCalibrationHeight = 960;
/// Default focal length at the reference size (px): about 60 deg horizontal field of view,
/// so from 1.8 m the image spans about 2.1 m x 1.6 m of floor.
inline constexpr double kDefaultFocalPx = 1100.0;

/// The paper's eq. 3 in metres, written for cellguard's z-up world (see above).
Eigen::Matrix4d paper_camera_from_world() noexcept;

/// Intrinsics rescaled to another image size (focal lengths and principal point scale with
/// the size; distortion coefficients, being in normalised coordinates, do not).
core::CameraIntrinsics scale_intrinsics(const core::CameraIntrinsics& in, int width, int height) noexcept;

/// The documented default: undistorted pinhole, fx = fy = 1100 px and the principal point at
/// the centre at 1280x960, scaled to width x height; extrinsics paper_camera_from_world().
/// For `cellguard detect` without a configuration (image -> world is then only indicative).
Calibration default_calibration(int width, int height) noexcept;

}  // namespace cellguard::camera
