#include "cellguard/hil/track.hpp"

namespace cellguard::hil {

Eigen::Vector3d Track::at(double t_s) const noexcept {
  if (points_.empty()) {
    return Eigen::Vector3d::Zero();
  }
  if (t_s <= points_.front().t_s) {
    return points_.front().p_m;
  }
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const Waypoint& a = points_[i - 1];
    const Waypoint& b = points_[i];
    if (t_s <= b.t_s) {
      const double span = b.t_s - a.t_s;
      if (span <= 0.0) {
        return b.p_m;  // a jump (two waypoints at the same time)
      }
      const double f = (t_s - a.t_s) / span;
      return a.p_m + f * (b.p_m - a.p_m);
    }
  }
  return points_.back().p_m;
}

Eigen::Vector3d Track::velocity(double t_s) const noexcept {
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const Waypoint& a = points_[i - 1];
    const Waypoint& b = points_[i];
    if (t_s >= a.t_s && t_s < b.t_s && b.t_s > a.t_s) {
      return (b.p_m - a.p_m) / (b.t_s - a.t_s);
    }
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace cellguard::hil
