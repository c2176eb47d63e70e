#pragma once
// Calibrated pinhole camera with OpenCV's distortion model, and image <-> world-plane mapping
// (paper eq. 1-3, SPEC §3.1). Pure and allocation-free; real-time safe after init().
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "cellguard/core/status.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::core {

/// Intrinsics as OpenCV's calibration writes them: camera_matrix [fx 0 cx; 0 fy cy; 0 0 1] and
/// distortion_coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]); missing terms are zero.
/// width/height: image size the calibration belongs to, in pixels.
struct CameraIntrinsics {
  double fx{0.0};
  double fy{0.0};
  double cx{0.0};
  double cy{0.0};
  std::array<double, 8> dist{};  ///< k1, k2, p1, p2, k3, k4, k5, k6
  std::int32_t width{0};
  std::int32_t height{0};
};

/// A world point on the working plane hit by a pixel's ray.
struct PlaneHit {
  Vec3 point_m{};
  double range_m{0.0};  ///< distance from the camera centre along the ray
};

/// Pinhole camera, extrinsics as a 4x4 camera-from-world transform (X_c = T * X_w, metres).
class CameraModel {
 public:
  CameraModel() = default;

  /// Validates and stores the calibration. Rejects non-finite values, fx/fy <= 0, a size <= 0,
  /// a rotation block that is not orthonormal with det +1 (tolerance 1e-6), and a bottom row
  /// other than (0 0 0 1). Not real-time (called once at start-up).
  [[nodiscard]] Status init(const CameraIntrinsics& intr, const Eigen::Matrix4d& camera_from_world);

  [[nodiscard]] bool ready() const noexcept { return ready_; }
  [[nodiscard]] const CameraIntrinsics& intrinsics() const noexcept { return intr_; }
  [[nodiscard]] const Eigen::Matrix4d& camera_from_world() const noexcept { return t_cw_; }
  /// Camera centre in world coordinates (metres).
  [[nodiscard]] Eigen::Vector3d center_world() const noexcept { return center_w_; }

  /// Normalised, undistorted image coordinates -> distorted pixel (OpenCV's forward model).
  [[nodiscard]] Eigen::Vector2d distort_normalized(const Eigen::Vector2d& xn) const noexcept;
  /// Distorted pixel -> undistorted normalised coordinates (iterative inverse, as
  /// cv::undistortPoints). Returns nullopt when the iteration does not converge.
  [[nodiscard]] std::optional<Eigen::Vector2d> undistort_pixel(const Eigen::Vector2d& px) const noexcept;

  /// World point -> pixel (with distortion). nullopt when the point is behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_w) const noexcept;

  /// Unit ray direction in the world frame through a (distorted) pixel.
  [[nodiscard]] std::optional<Eigen::Vector3d> pixel_ray_world(const Eigen::Vector2d& px) const noexcept;

  /// Back-projects a pixel onto the plane z = plane_z_m (world). nullopt when the ray is
  /// parallel to the plane or the plane is behind the camera. Real-time safe.
  [[nodiscard]] std::optional<PlaneHit> pixel_to_plane(const Eigen::Vector2d& px,
                                                       double plane_z_m) const noexcept;

 private:
  CameraIntrinsics intr_{};
  Eigen::Matrix4d t_cw_{Eigen::Matrix4d::Identity()};
  Eigen::Matrix3d r_wc_{Eigen::Matrix3d::Identity()};  // world-from-camera rotation
  Eigen::Vector3d center_w_{Eigen::Vector3d::Zero()};
  bool ready_{false};
};

/// The paper's eq. 1-2: an undistorted camera looking straight down along its optical axis,
/// image distance d (metres from the camera to the plane): X = (u - u0) d / alpha_x,
/// Y = (v - v0) d / alpha_y, in camera-aligned plane coordinates.
inline Eigen::Vector2d paper_pixel_to_plane(double u, double v, double u0, double v0,
                                               double alpha_x, double alpha_y, double d) noexcept {
  return {(u * d - u0 * d) / alpha_x, (v * d - v0 * d) / alpha_y};
}

}  // namespace cellguard::core
