#pragma once
// Re-planning in the working plane (SPEC §7 arm strategy, SR-05): the shortest path from the
// TCP to the target that stays out of a union of axis-aligned boxes (obstacle footprints grown
// by the re-plan margin) and within the robot's reach. A visibility graph over the boxes'
// corners, searched with A* (Euclidean heuristic) over a dense node set whose edges are tested
// lazily, each pair at most once. Fixed capacities, no allocation, bounded work: at most
// kMaxPlanNodes expansions x kMaxPlanNodes edge tests x (kMaxPlanBoxes + 1) slab tests
// (worst case measured with callgrind: core/README.md). Real-time safe.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/core/geometry.hpp"

namespace cellguard::core {

/// Boxes the planner avoids (the arm's and the nearest other obstacles'), plus the base keep-out.
inline constexpr std::size_t kMaxPlanBoxes = 8;
/// Exits from boxes that contain the start: two sides per box (those facing away from its centre).
inline constexpr std::size_t kMaxPlanExits = 2 * (kMaxPlanBoxes + 1);
/// start + corners + exits + target.
inline constexpr std::size_t kMaxPlanNodes = 2 + 4 * (kMaxPlanBoxes + 1) + kMaxPlanExits;
/// Way points of a plan (excluding the start, ending at the target).
inline constexpr std::size_t kMaxPlanWaypoints = kMaxPlanNodes - 1;

/// Where the TCP can go in the working plane: a disc of radius reach_max_m around the robot
/// base, outside a square keep-out of half side reach_min_m around it (the robot's own column;
/// 0 = none). Positions beyond reach are never way points.
struct PlanArea {
  Eigen::Vector2d base{Eigen::Vector2d::Zero()};
  double reach_min_m{0.0};
  double reach_max_m{1.0};
};

/// The boxes to avoid (already grown by the clearance the path must keep).
struct PlanBoxes {
  std::array<Box2, kMaxPlanBoxes> items{};
  std::size_t count{0};
  /// Adds b; false when full (the caller chose the nearest boxes first).
  bool add(const Box2& b) noexcept {
    if (count >= items.size()) {
      return false;
    }
    items[count++] = b;
    return true;
  }
};

enum class PlanStatus : std::uint8_t {
  kDirect = 0,         ///< the straight segment start -> target is clear: no detour needed
  kPath = 1,           ///< waypoints hold a clear path (its first leg may leave a box that holds the start)
  kNoPath = 2,         ///< no clear path within reach
  kTargetBlocked = 3,  ///< the target lies inside a box: nowhere to go (hold)
};

struct PlanResult {
  PlanStatus status{PlanStatus::kNoPath};
  std::array<Eigen::Vector2d, kMaxPlanWaypoints> waypoints{};  ///< after the start; last = target
  std::size_t count{0};
  double length_m{0.0};
};

/// The shortest path from start to target clear of every box's interior (touching its boundary
/// is clear), within area. When the start lies inside boxes, the path first leaves them by the
/// shortest way out on a side facing away from that box's centre (never across the box), then
/// goes around. Real-time safe; bounded (see above).
[[nodiscard]] PlanResult plan_path(const Eigen::Vector2d& start, const Eigen::Vector2d& target, const PlanBoxes& boxes,
                                   const PlanArea& area) noexcept;

/// True when the segment a-b crosses the interior of any box (touching a boundary does not).
[[nodiscard]] bool segment_blocked(const PlanBoxes& boxes, const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept;

}  // namespace cellguard::core
