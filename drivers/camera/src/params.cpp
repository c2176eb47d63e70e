#include "cellguard/camera/params.hpp"

#include <cmath>
#include <utility>

namespace cellguard::camera {

namespace {
using core::Status;
using core::StatusCode;

Status range(const char* field, const char* reason) { return Status::error(StatusCode::kOutOfRange, field, reason); }
}  // namespace

Status CameraParams::validate() const noexcept {
  for (const auto& [v, f] : {std::pair{capture_latency_ms, "camera.capture_latency_ms"},
                             std::pair{fixed_threshold, "camera.threshold.fixed"},
                             std::pair{otsu_floor, "camera.threshold.otsu_floor"},
                             std::pair{plane_z_m, "camera.plane_z_m"}}) {
    if (!std::isfinite(v)) {
      return Status::error(StatusCode::kNonFinite, f, "must be a finite number");
    }
  }
  if (capture_latency_ms < 0.0 || capture_latency_ms > 1000.0) {
    return range("camera.capture_latency_ms", "must be in [0, 1000] ms");
  }
  if (pyramid_levels < 0 || pyramid_levels > kMaxPyramidLevels) {
    return range("camera.pyramid_levels", "must be in [0, 4]");
  }
  if (background_frames < 1 || background_frames > kMaxBackgroundFrames) {
    return range("camera.background.frames", "must be in [1, 1000]");
  }
  if (background_skip > 10000) {
    return range("camera.background.skip", "must be in [0, 10000]");
  }
  if (background_stride < 1 || background_stride > 100) {
    return range("camera.background.stride", "must be in [1, 100]");
  }
  if (threshold_policy != ThresholdPolicy::kFixed && threshold_policy != ThresholdPolicy::kTable &&
      threshold_policy != ThresholdPolicy::kOtsu) {
    return range("camera.threshold.policy", "must be fixed, table or otsu");
  }
  if (fixed_threshold < 1.0 || fixed_threshold > 254.0) {
    return range("camera.threshold.fixed", "must be in [1, 254] grey levels");
  }
  if (otsu_floor < 0.0 || otsu_floor > 254.0) {
    return range("camera.threshold.otsu_floor", "must be in [0, 254] grey levels");
  }
  if (table.count < 1 || table.count > kMaxLightLevels) {
    return range("camera.threshold.table", "needs 1..8 levels");
  }
  double prev = 0.0;
  for (std::uint32_t i = 0; i < table.count; ++i) {
    const double b = table.brightness_max[i];
    const double t = table.threshold[i];
    if (!std::isfinite(b)) {
      return Status::error(StatusCode::kNonFinite, "camera.threshold.table.brightness_max", "must be finite");
    }
    if (!std::isfinite(t)) {
      return Status::error(StatusCode::kNonFinite, "camera.threshold.table.threshold", "must be finite");
    }
    if (!(b > prev) || b > 256.0) {
      return Status::error(StatusCode::kInconsistent, "camera.threshold.table.brightness_max",
                           "bands must strictly increase within (0, 256]");
    }
    if (t < 1.0 || t > 254.0) {
      return range("camera.threshold.table.threshold", "must be in [1, 254] grey levels");
    }
    prev = b;
  }
  if (prev < 256.0) {
    return Status::error(StatusCode::kInconsistent, "camera.threshold.table.brightness_max",
                         "the last band must reach 256 so every brightness has a level");
  }
  if (morph_kernel_px < 1 || morph_kernel_px > 31 || morph_kernel_px % 2 == 0) {
    return range("camera.morphology.kernel_px", "must be odd, in [1, 31]");
  }
  if (morph_shape != KernelShape::kRect && morph_shape != KernelShape::kEllipse &&
      morph_shape != KernelShape::kCross) {
    return range("camera.morphology.shape", "must be rect, ellipse or cross");
  }
  if (morph_iterations < 0 || morph_iterations > 10) {
    return range("camera.morphology.iterations", "must be in [0, 10]");
  }
  if (min_area_px < 0 || min_area_px > 10'000'000) {
    return range("camera.min_area_px", "must be in [0, 1e7] px");
  }
  if (std::abs(plane_z_m) > 100.0) {
    return range("camera.plane_z_m", "must be within +-100 m");
  }
  if (frozen_frames_limit < 1 || frozen_frames_limit > 1000) {
    return range("camera.health.frozen_frames", "must be in [1, 1000]");
  }
  if (empty_frames_limit < 1 || empty_frames_limit > 1000) {
    return range("camera.health.empty_frames", "must be in [1, 1000]");
  }
  if (stall_timeout_ns < 10'000'000 || stall_timeout_ns > 60'000'000'000) {
    return range("camera.health.stall_timeout_ms", "must be in [10, 60000] ms");
  }
  if (reopen_backoff_min_ns < 1'000'000 || reopen_backoff_min_ns > 60'000'000'000) {
    return range("camera.health.reopen_backoff_min_ms", "must be in [1, 60000] ms");
  }
  if (reopen_backoff_max_ns < reopen_backoff_min_ns || reopen_backoff_max_ns > 600'000'000'000) {
    return Status::error(StatusCode::kInconsistent, "camera.health.reopen_backoff_max_ms",
                         "must be >= reopen_backoff_min_ms and <= 600000 ms");
  }
  return Status::success();
}

bool parse_threshold_policy(const std::string& name, ThresholdPolicy& out) noexcept {
  if (name == "fixed") {
    out = ThresholdPolicy::kFixed;
  } else if (name == "table") {
    out = ThresholdPolicy::kTable;
  } else if (name == "otsu") {
    out = ThresholdPolicy::kOtsu;
  } else {
    return false;
  }
  return true;
}

const char* to_string(ThresholdPolicy p) noexcept {
  switch (p) {
    case ThresholdPolicy::kFixed: return "fixed";
    case ThresholdPolicy::kTable: return "table";
    case ThresholdPolicy::kOtsu: return "otsu";
  }
  return "unknown";
}

bool parse_kernel_shape(const std::string& name, KernelShape& out) noexcept {
  if (name == "rect") {
    out = KernelShape::kRect;
  } else if (name == "ellipse") {
    out = KernelShape::kEllipse;
  } else if (name == "cross") {
    out = KernelShape::kCross;
  } else {
    return false;
  }
  return true;
}

const char* to_string(KernelShape s) noexcept {
  switch (s) {
    case KernelShape::kRect: return "rect";
    case KernelShape::kEllipse: return "ellipse";
    case KernelShape::kCross: return "cross";
  }
  return "unknown";
}

}  // namespace cellguard::camera
