#include "cellguard/kinect/params.hpp"

#include <cmath>

namespace cellguard::kinect {

namespace {

using core::Status;
using core::StatusCode;

Status inconsistent(const char* field, const char* why) noexcept {
  return Status::error(StatusCode::kInconsistent, field, why);
}

Status check_source(const SourceParams& s) noexcept {
  if (s.kind == SourceKind::kFreenect && s.freenect_library.empty()) {
    return inconsistent("kinect.source.freenect_library", "must name a libfreenect shared object");
  }
  if (s.kind == SourceKind::kFakenect) {
    if (s.fakenect_library.empty()) {
      return inconsistent("kinect.source.fakenect_library", "must name fakenect's libfreenect shared object");
    }
    if (s.fakenect_dump.empty()) {
      return inconsistent("kinect.source.fakenect_dump", "must name a fakenect dump folder when kind is fakenect");
    }
  }
  if (s.kind == SourceKind::kShm && (s.shm_name.empty() || s.shm_name.size() > 200)) {
    return inconsistent("kinect.source.shm_name", "must be a name of 1..200 characters when kind is shm");
  }
  if (s.restart_timeout_ns < s.stall_timeout_ns) {
    return inconsistent("kinect.source.restart_timeout_ms", "must not be below kinect.source.stall_timeout_ms");
  }
  return Status::success();
}

Status check_depth_model(const DepthModelParams& d) noexcept {
  if (d.max_depth_m <= d.min_depth_m) {
    return inconsistent("kinect.depth_model.max_depth_m", "must exceed kinect.depth_model.min_depth_m");
  }
  // The nearest depth the model can express is a / b (raw = 0).
  if (d.max_depth_m <= d.a_m / d.b_raw) {
    return inconsistent("kinect.depth_model.max_depth_m",
                        "lies below the nearest depth the model can express (a_m / b_raw)");
  }
  return Status::success();
}

Status check_extrinsics(const ExtrinsicsParams& e) noexcept {
  const auto& m = e.world_from_kinect;
  constexpr const char* kKey = "kinect.extrinsics.world_from_kinect";
  if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0) {
    return inconsistent(kKey, "bottom row must be 0 0 0 1");
  }
  // Rotation block: R^T R = I and det R = +1 (tolerance 1e-6).
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) {
        dot += m[static_cast<std::size_t>(4 * k + i)] * m[static_cast<std::size_t>(4 * k + j)];
      }
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > 1e-6) {
        return inconsistent(kKey, "rotation block must be orthonormal");
      }
    }
  }
  const double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                     m[2] * (m[4] * m[9] - m[5] * m[8]);
  if (std::fabs(det - 1.0) > 1e-6) {
    return inconsistent(kKey, "rotation block must have determinant +1 (no reflection)");
  }
  if (std::fabs(m[3]) + std::fabs(m[7]) + std::fabs(m[11]) > 100.0) {
    return Status::error(StatusCode::kOutOfRange, kKey, "translation must be within 100 m");
  }
  return Status::success();
}

Status check_segmentation(const SegmentationParams& s) noexcept {
  if (s.max_person_height_m <= s.min_person_height_m) {
    return inconsistent("kinect.segmentation.max_person_height_m", "must exceed kinect.segmentation.min_person_height_m");
  }
  if (s.crop_enabled && !(s.crop_max_m.x > s.crop_min_m.x && s.crop_max_m.y > s.crop_min_m.y &&
                          s.crop_max_m.z > s.crop_min_m.z)) {
    return inconsistent("kinect.segmentation.crop_max_m", "must exceed kinect.segmentation.crop_min_m on every axis");
  }
  return Status::success();
}

}  // namespace

core::Status validate(const KinectParams& p) noexcept {
  // Every key's own range, from the table; then the consistency between keys.
  const Status checks[] = {core::check_table(kKinectTable, &p), check_source(p.source),
                           check_depth_model(p.depth_model), check_extrinsics(p.extrinsics),
                           check_segmentation(p.segmentation)};
  for (const Status& s : checks) {
    if (!s.ok()) {
      return s;
    }
  }
  return Status::success();
}

}  // namespace cellguard::kinect
