#pragma once
// Exact Euclidean distances from a point to the surfaces of the scene's primitives (negative
// inside), for the collision judge. A robot ball of radius r collides with a primitive when
// the distance from its centre is <= r. Pure functions, allocation-free.
#include <Eigen/Core>
#include <cstdint>

#include "cellguard/hil/world.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::hil {

/// Signed distance from p to the surface (negative inside), metres.
[[nodiscard]] double signed_distance(const sim::Sphere& s, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const sim::Capsule& c, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const sim::Box& b, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const sim::Cylinder& c, const Eigen::Vector3d& p) noexcept;

/// Planar (x-y) distance from p to the primitive's footprint (0 inside), metres. Used for the
/// ground-truth danger condition, which the controller evaluates in the plane (SPEC §6).
[[nodiscard]] double planar_distance(const sim::Sphere& s, const Eigen::Vector2d& p) noexcept;
[[nodiscard]] double planar_distance(const sim::Capsule& c, const Eigen::Vector2d& p) noexcept;
[[nodiscard]] double planar_distance(const sim::Box& b, const Eigen::Vector2d& p) noexcept;
[[nodiscard]] double planar_distance(const sim::Cylinder& c, const Eigen::Vector2d& p) noexcept;

/// The nearest primitive of a world frame to a point.
struct Nearest {
  double distance_m{1e9};        ///< signed 3-D distance to its surface
  double planar_m{1e9};          ///< planar distance of the planar-nearest primitive
  bool found{false};
  PrimitiveTag tag{};            ///< of the 3-D nearest
  PrimitiveTag planar_tag{};     ///< of the planar-nearest
  bool planar_found{false};
};

/// Filter for nearest(): which owners count.
enum class OwnerFilter : std::uint8_t { kAll, kObstacles, kPeople };

/// Nearest primitive to p (3-D signed distance) and planar-nearest footprint, over the
/// primitives selected by filter. Primitives entirely below min_z_m are ignored (body parts
/// hidden below the working plane cannot be reached by the robot above it).
[[nodiscard]] Nearest nearest(const WorldFrame& w, const Eigen::Vector3d& p, OwnerFilter filter = OwnerFilter::kAll,
                              double min_z_m = -1e9) noexcept;

}  // namespace cellguard::hil
