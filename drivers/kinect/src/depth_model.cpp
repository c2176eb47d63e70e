#include "cellguard/kinect/depth_model.hpp"

#include <cmath>

namespace cellguard::kinect {

core::Status DepthModel::init(const DepthModelParams& p) noexcept {
  KinectParams all{};
  all.depth_model = p;
  // Reuse the one range check (fields "kinect.depth_model.*"); other sections are defaults.
  const core::Status s = validate(all);
  if (!s.ok()) {
    ready_ = false;
    return s;
  }
  p_ = p;
  for (std::size_t raw = 0; raw < kRawCodes; ++raw) {
    float z = 0.0F;
    if (raw != kRawNoDepth) {
      const double m = model_m(static_cast<double>(raw));
      if (m >= p.min_depth_m && m <= p.max_depth_m) {
        z = static_cast<float>(m);
      }
    }
    lut_m_[raw] = z;
  }
  ready_ = true;
  return core::Status::success();
}

double DepthModel::model_m(double raw) const noexcept {
  const double den = p_.b_raw - raw;
  return den > 0.0 ? p_.a_m / den : 0.0;
}

std::uint16_t DepthModel::m_to_raw(double z_m) const noexcept {
  if (!std::isfinite(z_m) || z_m <= 0.0) {
    return kRawNoDepth;
  }
  const double raw = std::round(p_.b_raw - p_.a_m / z_m);
  // Code 2047 is reserved for "no depth"; negative codes are nearer than the model reaches.
  if (!(raw >= 0.0) || raw > static_cast<double>(kRawNoDepth - 1) || raw >= p_.b_raw) {
    return kRawNoDepth;
  }
  return static_cast<std::uint16_t>(raw);
}

core::Status DepthCamera::init(const KinectParams& p) noexcept {
  core::Status s = validate(p);
  if (!s.ok()) {
    return s;
  }
  s = model.init(p.depth_model);
  if (!s.ok()) {
    return s;
  }
  pinhole = PinholeDepth::from(p.intrinsics);
  world_from_kinect = p.extrinsics.world_from_kinect;
  return core::Status::success();
}

}  // namespace cellguard::kinect
