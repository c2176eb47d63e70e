#pragma once
// Renders a Scene into an overhead-camera image through a calibrated core::CameraModel
// (projection with OpenCV's distortion model). Silhouettes are projected and rasterised with
// OpenCV's polygon fill, not ray-cast per pixel, so a 1280x960 frame costs a few ms or less.
// Not real-time code: runs in a driver or HIL thread. No heap after init() for the same size.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/core/camera_model.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::sim {

struct CameraRenderOptions {
  bool colour{false};          ///< true: CV_8UC3 BGR; false: CV_8UC1 grey
  double noise_sigma{0.0};     ///< Gaussian sensor noise, grey levels (0 = none)
  std::uint64_t noise_seed{1}; ///< same seed + same frame sequence -> same noise
  int circle_points{32};       ///< samples on each silhouette circle (>= 8)
  int edge_samples{4};         ///< samples per box edge / capsule side, for distortion (>= 1)
};

/// BGR2GRAY luma of a colour after the light gain, saturated to 0..255.
std::uint8_t luma(const Colour& c, double gain) noexcept;

class CameraRenderer {
 public:
  /// Stores the camera (its intrinsics' width x height is the image size) and pre-generates
  /// the noise texture. Errors: camera not ready, options out of range. Not real-time.
  [[nodiscard]] core::Status init(const core::CameraModel& camera, const CameraRenderOptions& options);

  /// Draws scene into out (allocated only when its size or type differs). Each call draws the
  /// next noise sample of the seeded sequence. Returns the number of primitives drawn (those
  /// entirely behind the camera or with invalid geometry are skipped).
  int render(const Scene& scene, cv::Mat& out);

  [[nodiscard]] int width() const noexcept { return camera_.intrinsics().width; }
  [[nodiscard]] int height() const noexcept { return camera_.intrinsics().height; }
  [[nodiscard]] const core::CameraModel& camera() const noexcept { return camera_; }

 private:
  struct DrawItem {
    double key_m;  // distance from the camera to the primitive's nearest point (approx.)
    std::uint8_t kind;
    std::uint8_t index;
  };
  bool project(const Eigen::Vector3d& p_w, cv::Point& out) const noexcept;
  void fill_polygon(cv::Mat& out, const cv::Scalar& colour);
  void fill_hull(cv::Mat& out, const cv::Scalar& colour);
  bool add_circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius);
  bool draw_sphere(cv::Mat& out, const Eigen::Vector3d& c, double r, const cv::Scalar& colour);
  bool draw_capsule(cv::Mat& out, const Capsule& cap, const cv::Scalar& colour);
  bool draw_box(cv::Mat& out, const Box& box, const cv::Scalar& colour);
  bool draw_cylinder(cv::Mat& out, const Cylinder& cyl, const cv::Scalar& colour);
  [[nodiscard]] cv::Scalar shade(const Colour& c, double gain) const noexcept;

  core::CameraModel camera_{};
  CameraRenderOptions options_{};
  Eigen::Vector3d eye_w_{Eigen::Vector3d::Zero()};
  std::vector<cv::Point> pts_;   // scratch polygon, capacity reserved at init
  std::vector<cv::Point> hull_;
  std::array<DrawItem, kMaxSceneSpheres + kMaxSceneCapsules + kMaxSceneBoxes + kMaxSceneCylinders> items_{};
  cv::Mat noise_pos_;            // |noise| where noise > 0, larger than the image
  cv::Mat noise_neg_;            // |noise| where noise < 0
  cv::RNG offset_rng_{1};
  int noise_pad_{0};
  int last_ox_{-1};              // previous frame's noise offset (never reused twice in a row)
  int last_oy_{-1};
};

}  // namespace cellguard::sim
