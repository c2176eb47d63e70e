#pragma once
// Plain 3-vector for records (trivially copyable, fixed layout), with Eigen views for the math.
#include <Eigen/Core>
#include <cmath>

namespace cellguard::core {

/// A point or vector in metres or m/s. Records use this POD; computations map it to Eigen.
struct Vec3 {
  double x{0.0};
  double y{0.0};
  double z{0.0};
};

inline Eigen::Vector3d to_eigen(const Vec3& v) noexcept { return {v.x, v.y, v.z}; }
inline Vec3 from_eigen(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

inline bool is_finite(double v) noexcept { return std::isfinite(v); }
inline bool is_finite(const Vec3& v) noexcept {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool is_finite(const Eigen::Vector3d& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace cellguard::core
