#pragma once
// Small geometry helpers for the strategies: planar boxes (obstacle footprints), segments,
// capsules. All pure, allocation-free, real-time safe.
#include <Eigen/Core>
#include <cstdint>

#include "cellguard/core/records.hpp"

namespace cellguard::core {

/// Axis-aligned box on the world X-Y plane (an obstacle footprint; infinite in z).
struct Box2 {
  double min_x{0.0};
  double min_y{0.0};
  double max_x{0.0};
  double max_y{0.0};
};

/// Footprint of a camera obstacle: centre +- (L/2, W/2).
[[nodiscard]] Box2 footprint(const Obstacle& o) noexcept;
/// The box grown by margin on every side.
[[nodiscard]] Box2 grow(const Box2& b, double margin) noexcept;
[[nodiscard]] bool contains(const Box2& b, const Eigen::Vector2d& p) noexcept;
/// Planar distance from p to the box (0 inside).
[[nodiscard]] double distance(const Box2& b, const Eigen::Vector2d& p) noexcept;
/// True when the segment a-b intersects the box (slab test).
[[nodiscard]] bool segment_hits(const Box2& b, const Eigen::Vector2d& a, const Eigen::Vector2d& c) noexcept;

/// Closest point to p on the segment a-b (a == b allowed).
[[nodiscard]] Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& p) noexcept;
[[nodiscard]] Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                 const Eigen::Vector2d& p) noexcept;

/// The robot's point nearest to p: the TCP, or the surface point of the nearest link capsule
/// when the robot publishes capsules (SPEC §6). Distance is to the capsule surface (>= 0).
struct RobotPoint {
  Eigen::Vector3d point{Eigen::Vector3d::Zero()};
  double distance_m{0.0};
};
[[nodiscard]] RobotPoint nearest_robot_point(const RobotState& robot, const Eigen::Vector3d& p) noexcept;

/// Unit vector of v, or nullopt-like zero with ok=false when |v| is below eps.
struct UnitResult {
  Eigen::Vector3d u{Eigen::Vector3d::Zero()};
  bool ok{false};
};
[[nodiscard]] UnitResult unit(const Eigen::Vector3d& v, double eps = 1e-9) noexcept;

}  // namespace cellguard::core
