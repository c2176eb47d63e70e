#pragma once
// A scripted trajectory: piecewise-linear waypoints in scenario time. Before the first
// waypoint the track holds the first position, after the last one the last position, so a
// single waypoint is a fixed position. Not real-time code (HIL rig threads).
#include <Eigen/Core>
#include <vector>

namespace cellguard::hil {

struct Waypoint {
  double t_s{0.0};                                    ///< scenario time, seconds
  Eigen::Vector3d p_m{Eigen::Vector3d::Zero()};       ///< world position, metres
};

class Track {
 public:
  Track() = default;
  /// Waypoints must be in non-decreasing time (the parser guarantees it).
  explicit Track(std::vector<Waypoint> points) : points_(std::move(points)) {}

  [[nodiscard]] bool empty() const noexcept { return points_.empty(); }
  [[nodiscard]] const std::vector<Waypoint>& points() const noexcept { return points_; }

  /// Position at scenario time t_s (metres). Zero for an empty track.
  [[nodiscard]] Eigen::Vector3d at(double t_s) const noexcept;
  /// Velocity at t_s (m/s): the slope of the segment containing t_s, zero outside the track.
  [[nodiscard]] Eigen::Vector3d velocity(double t_s) const noexcept;

 private:
  std::vector<Waypoint> points_;
};

}  // namespace cellguard::hil
