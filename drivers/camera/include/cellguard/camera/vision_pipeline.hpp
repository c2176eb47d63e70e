#pragma once
// The global-vision pipeline of SPEC §3 on one frame: grey -> Gaussian pyramid -> mean
// background of N frames (eq. 4) -> |frame - background| -> threshold (fixed / table / Otsu with
// floor) -> opening (erode n, dilate n) -> external contours -> bounding rectangles -> image ->
// world on the plane z = plane_z_m -> a fixed-size core::ObstacleFrame.
// Every image buffer is allocated in init(); process() reuses them (OpenCV's findContours and
// some filters still allocate internally: counted in cellguard-bench-vision).
// Not real-time code: runs on the camera driver thread (or offline), never on the loop.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/camera/params.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"

namespace cellguard::camera {

/// What process() saw, for the driver's health logic.
struct ProcessResult {
  std::uint32_t flags{core::kObstacleFlagNone};  ///< as written into the ObstacleFrame
  bool empty{false};              ///< the image was empty (a subset of kObstacleFrameBad)
  std::uint32_t identical_run{0}; ///< consecutive frames identical to their predecessor
  bool world_failed{false};       ///< a blob could not be mapped to the plane (frame flagged bad)
  bool lighting_unknown{false};   ///< a global change no gain explains: flagged kObstacleLearning (blind)
  double gain{1.0};               ///< global gain measured against the background (1: none applied)
};

class VisionPipeline {
 public:
  /// Validates params and camera, and allocates every buffer for frames of the camera's
  /// calibrated size (intrinsics width x height). Not real-time.
  [[nodiscard]] core::Status init(const CameraParams& params, const core::CameraModel& camera);

  /// Processes one frame (CV_8UC1 grey or CV_8UC3 BGR, of the calibrated size) captured at
  /// stamp_ns. Always fills out completely: seq (1, 2, ... per call, strictly increasing),
  /// stamp, threshold (0 while learning or for a bad frame: no difference image exists),
  /// flags, obstacles (largest first, at most kMaxObstacles; the rest counted in dropped).
  /// An empty, mis-sized or wrongly typed frame is flagged kObstacleFrameBad, not an error.
  ProcessResult process(const cv::Mat& image, std::int64_t stamp_ns, core::ObstacleFrame& out);

  /// Writes the final binary foreground mask of the last processed frame into out: 0/255,
  /// input resolution, blobs below min_area_px removed; all zero while learning or for a bad
  /// frame. Call before the next process(). Allocates out if needed (offline use).
  void final_mask(cv::Mat& out);

  /// Restarts background learning (an explicit operator action: the cell must be clear).
  void relearn() noexcept;

  [[nodiscard]] bool learning() const noexcept { return learned_ < params_.background_frames; }
  [[nodiscard]] int input_width() const noexcept { return in_w_; }
  [[nodiscard]] int input_height() const noexcept { return in_h_; }
  [[nodiscard]] int work_width() const noexcept { return work_w_; }
  [[nodiscard]] int work_height() const noexcept { return work_h_; }
  /// Background image at pyramid resolution (CV_8UC1; valid once learning is over).
  [[nodiscard]] const cv::Mat& background() const noexcept { return background_; }
  /// Opened binary mask at pyramid resolution of the last processed frame.
  [[nodiscard]] const cv::Mat& opened_mask() const noexcept { return mask_; }
  [[nodiscard]] const CameraParams& params() const noexcept { return params_; }
  /// Frames whose global gain was applied to the background, and frames flagged lighting-unknown.
  [[nodiscard]] std::uint64_t gain_corrections() const noexcept { return gain_corrections_; }
  [[nodiscard]] std::uint64_t lighting_unknown_frames() const noexcept { return lighting_unknown_frames_; }

 private:
  double choose_threshold_and_apply();
  /// Median of frame / background over a sampled grid outside the guard mask, and the share of
  /// those samples that gain explains (|frame - gain * background| below the noise floor).
  double estimate_gain(const cv::Mat& work, double& agreement);
  void update_background(const cv::Mat& work);
  bool to_world(const core::PixelRect& r, core::Obstacle& o) const noexcept;

  CameraParams params_{};
  core::CameraModel camera_{};
  int in_w_{0};
  int in_h_{0};
  int work_w_{0};
  int work_h_{0};
  int scale_{1};  // 2^levels
  std::uint64_t seq_{0};

  cv::Mat grey_;                          // input converted to grey (colour input only)
  std::array<cv::Mat, kMaxPyramidLevels> pyr_;  // intermediate levels 1..levels-1
  std::array<cv::Mat, 2> work_;           // working image, double-buffered for the frozen check
  int cur_{0};
  bool have_prev_{false};
  std::uint32_t identical_run_{0};

  cv::Mat acc_;         // CV_32F sum for eq. 4
  cv::Mat background_;  // CV_8U mean (rounded bgf_)
  cv::Mat bgf_;         // CV_32F background kept by the running average and the gain
  cv::Mat guard_;       // CV_8U detections of the last frame, grown by guard_px: never learned
  cv::Mat learn_;       // CV_8U complement of guard_ (the update mask)
  cv::Mat guard_kernel_;
  std::vector<float> samples_;  // gain samples (capacity fixed in init())
  double update_weight_{0.0};       // running-average weight per update (kUpdateEvery frames' worth)
  std::uint32_t upkeep_phase_{0};   // trusted frames since learning; every kUpdateEvery-th updates
  std::uint64_t gain_corrections_{0};
  std::uint64_t lighting_unknown_frames_{0};
  std::uint32_t learned_{0};
  std::uint64_t good_seen_{0};

  cv::Mat diff_;
  cv::Mat mask_;
  cv::Mat morph_tmp_;
  cv::Mat kernel_;
  std::vector<std::vector<cv::Point>> contours_;
  cv::Mat final_tmp_;
  bool last_valid_{false};  // last frame produced a detection mask
};

}  // namespace cellguard::camera
