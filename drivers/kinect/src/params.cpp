#include "cellguard/kinect/params.hpp"

#include <cmath>

namespace cellguard::kinect {

namespace {

using core::Status;
using core::StatusCode;

constexpr double kMs = 1e6;  // nanoseconds per millisecond

bool finite(double v) noexcept { return std::isfinite(v); }

// Each helper returns the first problem, with the YAML key of the offending member.
Status check_range(double v, double lo, double hi, const char* field, const char* why) noexcept {
  if (!finite(v)) {
    return Status::error(StatusCode::kNonFinite, field, "must be a finite number");
  }
  if (!(v >= lo && v <= hi)) {
    return Status::error(StatusCode::kOutOfRange, field, why);
  }
  return Status::success();
}

#define CG_TRY(expr)              \
  do {                            \
    const Status s_ = (expr);     \
    if (!s_.ok()) {               \
      return s_;                  \
    }                             \
  } while (false)

Status validate_source(const SourceParams& s) noexcept {
  switch (s.kind) {
    case SourceKind::kFreenect:
    case SourceKind::kFakenect:
    case SourceKind::kShm:
    case SourceKind::kSynthetic:
      break;
    default:
      return Status::error(StatusCode::kOutOfRange, "kinect.source.kind",
                           "must be one of freenect, fakenect, shm, synthetic");
  }
  CG_TRY(check_range(s.device_index, 0, 63, "kinect.source.device_index", "must be in [0, 63]"));
  if (s.kind == SourceKind::kFreenect && s.freenect_library.empty()) {
    return Status::error(StatusCode::kInconsistent, "kinect.source.freenect_library",
                         "must name a libfreenect shared object");
  }
  if (s.kind == SourceKind::kFakenect) {
    if (s.fakenect_library.empty()) {
      return Status::error(StatusCode::kInconsistent, "kinect.source.fakenect_library",
                           "must name fakenect's libfreenect shared object");
    }
    if (s.fakenect_dump.empty()) {
      return Status::error(StatusCode::kInconsistent, "kinect.source.fakenect_dump",
                           "must name a fakenect dump folder when kind is fakenect");
    }
  }
  if (s.kind == SourceKind::kShm && (s.shm_name.empty() || s.shm_name.size() > 200)) {
    return Status::error(StatusCode::kInconsistent, "kinect.source.shm_name",
                         "must be a name of 1..200 characters when kind is shm");
  }
  CG_TRY(check_range(static_cast<double>(s.start_timeout_ns), 10 * kMs, 120'000 * kMs,
                     "kinect.source.start_timeout_ms", "must be in [10, 120000] ms"));
  CG_TRY(check_range(static_cast<double>(s.stall_timeout_ns), 10 * kMs, 10'000 * kMs,
                     "kinect.source.stall_timeout_ms", "must be in [10, 10000] ms"));
  CG_TRY(check_range(static_cast<double>(s.restart_timeout_ns), 10 * kMs, 60'000 * kMs,
                     "kinect.source.restart_timeout_ms", "must be in [10, 60000] ms"));
  if (s.restart_timeout_ns < s.stall_timeout_ns) {
    return Status::error(StatusCode::kInconsistent, "kinect.source.restart_timeout_ms",
                         "must not be below kinect.source.stall_timeout_ms");
  }
  CG_TRY(check_range(static_cast<double>(s.reopen_backoff_ns), 0.0, 60'000 * kMs,
                     "kinect.source.reopen_backoff_ms", "must be in [0, 60000] ms"));
  CG_TRY(check_range(static_cast<double>(s.max_index_gap_ns), 1 * kMs, 60'000 * kMs,
                     "kinect.source.max_index_gap_ms", "must be in [1, 60000] ms"));
  return Status::success();
}

Status validate_depth_model(const DepthModelParams& d) noexcept {
  CG_TRY(check_range(d.a_m, 10.0, 10'000.0, "kinect.depth_model.a_m", "must be in [10, 10000] m"));
  CG_TRY(check_range(d.b_raw, 100.0, 2047.0, "kinect.depth_model.b_raw", "must be in [100, 2047]"));
  CG_TRY(check_range(d.min_depth_m, 0.05, 20.0, "kinect.depth_model.min_depth_m", "must be in [0.05, 20] m"));
  CG_TRY(check_range(d.max_depth_m, 0.1, 20.0, "kinect.depth_model.max_depth_m", "must be in [0.1, 20] m"));
  if (d.max_depth_m <= d.min_depth_m) {
    return Status::error(StatusCode::kInconsistent, "kinect.depth_model.max_depth_m",
                         "must exceed kinect.depth_model.min_depth_m");
  }
  // The nearest depth the model can express is a / b (raw = 0).
  if (d.max_depth_m <= d.a_m / d.b_raw) {
    return Status::error(StatusCode::kInconsistent, "kinect.depth_model.max_depth_m",
                         "lies below the nearest depth the model can express (a_m / b_raw)");
  }
  return Status::success();
}

Status validate_intrinsics(const IntrinsicsParams& in) noexcept {
  if (in.width_px != kDepthWidth) {
    return Status::error(StatusCode::kOutOfRange, "kinect.intrinsics.width_px",
                         "must be 640 (FREENECT_RESOLUTION_MEDIUM)");
  }
  if (in.height_px != kDepthHeight) {
    return Status::error(StatusCode::kOutOfRange, "kinect.intrinsics.height_px",
                         "must be 480 (FREENECT_RESOLUTION_MEDIUM)");
  }
  CG_TRY(check_range(in.fx_px, 100.0, 5000.0, "kinect.intrinsics.fx_px", "must be in [100, 5000] px"));
  CG_TRY(check_range(in.fy_px, 100.0, 5000.0, "kinect.intrinsics.fy_px", "must be in [100, 5000] px"));
  CG_TRY(check_range(in.cx_px, 0.0, kDepthWidth, "kinect.intrinsics.cx_px", "must lie inside the image"));
  CG_TRY(check_range(in.cy_px, 0.0, kDepthHeight, "kinect.intrinsics.cy_px", "must lie inside the image"));
  return Status::success();
}

Status validate_extrinsics(const ExtrinsicsParams& e) noexcept {
  const auto& m = e.world_from_kinect;
  for (double v : m) {
    if (!finite(v)) {
      return Status::error(StatusCode::kNonFinite, "kinect.extrinsics.world_from_kinect",
                           "must hold 16 finite numbers");
    }
  }
  if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0) {
    return Status::error(StatusCode::kInconsistent, "kinect.extrinsics.world_from_kinect",
                         "bottom row must be 0 0 0 1");
  }
  // Rotation block: R^T R = I and det R = +1 (tolerance 1e-6).
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) {
        dot += m[static_cast<std::size_t>(4 * k + i)] * m[static_cast<std::size_t>(4 * k + j)];
      }
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > 1e-6) {
        return Status::error(StatusCode::kInconsistent, "kinect.extrinsics.world_from_kinect",
                             "rotation block must be orthonormal");
      }
    }
  }
  const double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                     m[2] * (m[4] * m[9] - m[5] * m[8]);
  if (std::fabs(det - 1.0) > 1e-6) {
    return Status::error(StatusCode::kInconsistent, "kinect.extrinsics.world_from_kinect",
                         "rotation block must have determinant +1 (no reflection)");
  }
  CG_TRY(check_range(std::fabs(m[3]) + std::fabs(m[7]) + std::fabs(m[11]), 0.0, 100.0,
                     "kinect.extrinsics.world_from_kinect", "translation must be within 100 m"));
  return Status::success();
}

Status validate_background(const BackgroundParams& b) noexcept {
  if (b.mode != BackgroundMode::kNone && b.mode != BackgroundMode::kLearn) {
    return Status::error(StatusCode::kOutOfRange, "kinect.background.mode", "must be none or learn");
  }
  CG_TRY(check_range(b.learn_frames, 1, 10'000, "kinect.background.learn_frames", "must be in [1, 10000]"));
  CG_TRY(check_range(b.margin_m, 0.0, 1.0, "kinect.background.margin_m", "must be in [0, 1] m"));
  CG_TRY(check_range(b.margin_sigmas, 0.0, 20.0, "kinect.background.margin_sigmas", "must be in [0, 20]"));
  CG_TRY(check_range(b.min_valid_fraction, 0.0, 1.0, "kinect.background.min_valid_fraction",
                     "must be in [0, 1]"));
  return Status::success();
}

Status validate_segmentation(const SegmentationParams& s) noexcept {
  CG_TRY(check_range(s.stride_px, 1, 8, "kinect.segmentation.stride_px", "must be in [1, 8] px"));
  CG_TRY(check_range(s.edge_max_m, 0.005, 0.5, "kinect.segmentation.edge_max_m", "must be in [0.005, 0.5] m"));
  CG_TRY(check_range(s.min_fragment_nodes, 1, 100'000, "kinect.segmentation.min_fragment_nodes",
                     "must be in [1, 100000]"));
  CG_TRY(check_range(s.link_gap_m, 0.0, 1.0, "kinect.segmentation.link_gap_m", "must be in [0, 1] m"));
  CG_TRY(check_range(s.occlusion_depth_m, 0.0, 2.0, "kinect.segmentation.occlusion_depth_m",
                     "must be in [0, 2] m"));
  CG_TRY(check_range(s.occluder_max_area_m2, 0.0, 1.0, "kinect.segmentation.occluder_max_area_m2",
                     "must be in [0, 1] m^2"));
  CG_TRY(check_range(s.min_person_area_m2, 0.0, 10.0, "kinect.segmentation.min_person_area_m2",
                     "must be in [0, 10] m^2"));
  CG_TRY(check_range(s.min_person_height_m, 0.0, 5.0, "kinect.segmentation.min_person_height_m",
                     "must be in [0, 5] m"));
  CG_TRY(check_range(s.max_person_height_m, 0.1, 10.0, "kinect.segmentation.max_person_height_m",
                     "must be in [0.1, 10] m"));
  if (s.max_person_height_m <= s.min_person_height_m) {
    return Status::error(StatusCode::kInconsistent, "kinect.segmentation.max_person_height_m",
                         "must exceed kinect.segmentation.min_person_height_m");
  }
  CG_TRY(check_range(s.max_person_width_m, 0.1, 10.0, "kinect.segmentation.max_person_width_m",
                     "must be in [0.1, 10] m"));
  if (s.crop_enabled) {
    const double lo[3] = {s.crop_min_m.x, s.crop_min_m.y, s.crop_min_m.z};
    const double hi[3] = {s.crop_max_m.x, s.crop_max_m.y, s.crop_max_m.z};
    for (int i = 0; i < 3; ++i) {
      if (!finite(lo[i])) {
        return Status::error(StatusCode::kNonFinite, "kinect.segmentation.crop_min_m", "must be finite");
      }
      if (!finite(hi[i])) {
        return Status::error(StatusCode::kNonFinite, "kinect.segmentation.crop_max_m", "must be finite");
      }
      if (!(hi[i] > lo[i])) {
        return Status::error(StatusCode::kInconsistent, "kinect.segmentation.crop_max_m",
                             "must exceed kinect.segmentation.crop_min_m on every axis");
      }
    }
  }
  return Status::success();
}

Status validate_skeleton(const SkeletonParams& k) noexcept {
  CG_TRY(check_range(k.max_extrema, 1, 8, "kinect.skeleton.max_extrema", "must be in [1, 8]"));
  CG_TRY(check_range(k.min_extremum_geodesic_m, 0.01, 2.0, "kinect.skeleton.min_extremum_geodesic_m",
                     "must be in [0.01, 2] m"));
  CG_TRY(check_range(k.core_half_width_m, 0.01, 0.5, "kinect.skeleton.core_half_width_m",
                     "must be in [0.01, 0.5] m"));
  CG_TRY(check_range(k.head_radius_m, 0.01, 0.5, "kinect.skeleton.head_radius_m", "must be in [0.01, 0.5] m"));
  CG_TRY(check_range(k.hand_radius_m, 0.01, 0.5, "kinect.skeleton.hand_radius_m", "must be in [0.01, 0.5] m"));
  CG_TRY(check_range(k.min_head_rise_m, 0.0, 1.0, "kinect.skeleton.min_head_rise_m", "must be in [0, 1] m"));
  CG_TRY(check_range(k.max_hand_half_width_m, 0.01, 0.5, "kinect.skeleton.max_hand_half_width_m",
                     "must be in [0.01, 0.5] m"));
  CG_TRY(check_range(k.min_hand_geodesic_m, 0.0, 2.0, "kinect.skeleton.min_hand_geodesic_m",
                     "must be in [0, 2] m"));
  CG_TRY(check_range(k.crown_to_neck_m, 0.05, 0.6, "kinect.skeleton.crown_to_neck_m",
                     "must be in [0.05, 0.6] m"));
  CG_TRY(check_range(k.shoulder_half_width_m, 0.05, 0.5, "kinect.skeleton.shoulder_half_width_m",
                     "must be in [0.05, 0.5] m"));
  CG_TRY(check_range(k.shoulder_drop_m, 0.0, 0.5, "kinect.skeleton.shoulder_drop_m", "must be in [0, 0.5] m"));
  CG_TRY(check_range(k.shoulder_snap_m, 0.01, 0.5, "kinect.skeleton.shoulder_snap_m",
                     "must be in [0.01, 0.5] m"));
  CG_TRY(check_range(k.wrist_from_tip_m, 0.0, 0.5, "kinect.skeleton.wrist_from_tip_m", "must be in [0, 0.5] m"));
  CG_TRY(check_range(k.torso_below_neck_m, 0.05, 1.0, "kinect.skeleton.torso_below_neck_m",
                     "must be in [0.05, 1] m"));
  CG_TRY(check_range(k.joint_depth_offset_m, 0.0, 0.3, "kinect.skeleton.joint_depth_offset_m",
                     "must be in [0, 0.3] m"));
  return Status::success();
}

Status validate_health(const HealthParams& h) noexcept {
  CG_TRY(check_range(h.min_valid_fraction, 0.0, 1.0, "kinect.health.min_valid_fraction", "must be in [0, 1]"));
  CG_TRY(check_range(h.frozen_frames, 1, 1000, "kinect.health.frozen_frames", "must be in [1, 1000]"));
  return Status::success();
}

Status validate_synthetic(const SyntheticParams& s) noexcept {
  CG_TRY(check_range(s.axial_sigma_a_m, 0.0, 0.5, "kinect.synthetic.axial_sigma_a_m", "must be in [0, 0.5] m"));
  CG_TRY(check_range(s.axial_sigma_b_per_m, 0.0, 1.0, "kinect.synthetic.axial_sigma_b_per_m",
                     "must be in [0, 1] 1/m"));
  CG_TRY(check_range(s.axial_sigma_z0_m, 0.0, 5.0, "kinect.synthetic.axial_sigma_z0_m", "must be in [0, 5] m"));
  CG_TRY(check_range(s.lateral_sigma_px, 0.0, 10.0, "kinect.synthetic.lateral_sigma_px", "must be in [0, 10] px"));
  CG_TRY(check_range(s.dropout_fraction, 0.0, 1.0, "kinect.synthetic.dropout_fraction", "must be in [0, 1]"));
  CG_TRY(check_range(s.edge_dropout_fraction, 0.0, 1.0, "kinect.synthetic.edge_dropout_fraction",
                     "must be in [0, 1]"));
  CG_TRY(check_range(s.edge_jump_m, 0.001, 5.0, "kinect.synthetic.edge_jump_m", "must be in [0.001, 5] m"));
  CG_TRY(check_range(s.projector_offset_m, -0.5, 0.5, "kinect.synthetic.projector_offset_m",
                     "must be in [-0.5, 0.5] m"));
  CG_TRY(check_range(static_cast<double>(s.period_ns), 1 * kMs, 10'000 * kMs, "kinect.synthetic.period_ms",
                     "must be in [1, 10000] ms"));
  return Status::success();
}

#undef CG_TRY

}  // namespace

core::Status validate(const KinectParams& p) noexcept {
  const Status checks[] = {validate_source(p.source),       validate_depth_model(p.depth_model),
                           validate_intrinsics(p.intrinsics), validate_extrinsics(p.extrinsics),
                           validate_background(p.background), validate_segmentation(p.segmentation),
                           validate_skeleton(p.skeleton),     validate_health(p.health),
                           validate_synthetic(p.synthetic)};
  for (const Status& s : checks) {
    if (!s.ok()) {
      return s;
    }
  }
  return Status::success();
}

bool parse_source_kind(std::string_view name, SourceKind& out) noexcept {
  if (name == "freenect") {
    out = SourceKind::kFreenect;
  } else if (name == "fakenect") {
    out = SourceKind::kFakenect;
  } else if (name == "shm") {
    out = SourceKind::kShm;
  } else if (name == "synthetic") {
    out = SourceKind::kSynthetic;
  } else {
    return false;
  }
  return true;
}

bool parse_background_mode(std::string_view name, BackgroundMode& out) noexcept {
  if (name == "none") {
    out = BackgroundMode::kNone;
  } else if (name == "learn") {
    out = BackgroundMode::kLearn;
  } else {
    return false;
  }
  return true;
}

const char* to_string(SourceKind k) noexcept {
  switch (k) {
    case SourceKind::kFreenect:
      return "freenect";
    case SourceKind::kFakenect:
      return "fakenect";
    case SourceKind::kShm:
      return "shm";
    case SourceKind::kSynthetic:
      return "synthetic";
  }
  return "unknown";
}

const char* to_string(BackgroundMode m) noexcept {
  switch (m) {
    case BackgroundMode::kNone:
      return "none";
    case BackgroundMode::kLearn:
      return "learn";
  }
  return "unknown";
}

}  // namespace cellguard::kinect
