#pragma once
// The paper's motion-control strategies (§4, SPEC §6-§7) as pure functions, plus the small
// memory the supervisor keeps between ticks for hysteresis, hold-off and re-planning.
// Every function is real-time safe and returns finite values for finite inputs.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/params.hpp"
#include "cellguard/core/planner.hpp"
#include "cellguard/core/records.hpp"

namespace cellguard::core {

// ---- danger index (SPEC §6, eq. 18-23 rewritten) ----------------------------------------------

/// DI = (v_r - v_h) . u, u = unit(p_h - p_r): the closing speed, positive when approaching.
/// When p_h == p_r (contact) u is taken along (v_r - v_h), so DI = |v_r - v_h| >= 0.
/// Returns 0 when the danger condition does not hold.
[[nodiscard]] double danger_index(const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r,
                                  const Eigen::Vector3d& p_h, const Eigen::Vector3d& v_h,
                                  bool danger_condition) noexcept;

/// The paper's literal eq. 18-23 (planar, tan-based, with its sign factor), for comparison in
/// tests only: returns the paper's DI, which is positive when the two separate.
[[nodiscard]] double danger_index_paper_literal(const Eigen::Vector2d& robot_xy,
                                                const Eigen::Vector2d& target_xy,
                                                double robot_speed,
                                                const Eigen::Vector2d& joint_xy,
                                                const Eigen::Vector2d& joint_vel) noexcept;

// ---- strategies -------------------------------------------------------------------------------

/// Non-human (eq. 24-28): a = unit(A - B), r = unit(V_r), beta = acos(a.r). If beta < pi/2 the
/// approaching component is removed, V = V_r - (V_r.a) a, |V| = |V_r| sin(beta); else V = V_r.
[[nodiscard]] Eigen::Vector3d avoid_non_human(const Eigen::Vector3d& v_r, const Eigen::Vector3d& a) noexcept;

/// Head retreat factor (eq. 30 as SPEC §7 reads it): s = 1 / (1 + exp(k (v0 / v_h - 1))).
/// v_h <= 0 (head not approaching) gives s = 0: nothing to retreat from faster than holding.
[[nodiscard]] double head_retreat_scale(double v_h_mps, double v0_mps, double k_shape) noexcept;

/// Head retreat velocity: along -r with speed |V_r| s; if -r would approach the head (u_head
/// points robot -> head), along -u_head instead; with V_r = 0, along -u_head.
[[nodiscard]] Eigen::Vector3d head_retreat(const Eigen::Vector3d& v_r, const Eigen::Vector3d& u_head,
                                           double s) noexcept;

/// Arm deflection angle (SPEC §7): gamma = beta + (pi/2 - beta) sigma(c (DI - F_h) / F_h),
/// sigma the logistic function.
[[nodiscard]] double arm_deflection_angle(double beta, double di, double f_h, double c) noexcept;

/// Arm deflection (eq. 32-38 as SPEC §7 reads them): rotate V_r away from a (towards the arm
/// centre) in the plane of a and r, keeping |V_r|: V = |V_r| (cos g a + sin g v),
/// v = unit(r - (r.a) a), a defined perpendicular when r is parallel to a. Only when
/// beta = acos(a.r) < pi/2; otherwise V_r unchanged.
[[nodiscard]] Eigen::Vector3d arm_deflect(const Eigen::Vector3d& v_r, const Eigen::Vector3d& a,
                                          double di, double f_h, double c) noexcept;

// ---- combination ------------------------------------------------------------------------------

/// A linear constraint on the override velocity: V . n <= limit (n unit, limit >= 0).
struct VelocityConstraint {
  Eigen::Vector3d n{Eigen::Vector3d::UnitX()};
  double limit{0.0};
};

/// Fixed-capacity set of constraints (kMaxConstraints, capacity.hpp).
struct ConstraintSet {
  std::array<VelocityConstraint, kMaxConstraints> items{};
  std::size_t count{0};
  std::uint32_t dropped{0};
  /// Adds V . unit(n) <= limit; when full or n is not a direction, returns false and counts it
  /// (the caller then stops).
  bool add(const Eigen::Vector3d& n, double limit) noexcept;
  /// Adds V . n <= limit for a non-unit n (a velocity map's row combination, SSM): stored as
  /// V . n/|n| <= limit/|n|. An n below 1e-9 (the point does not move under the command) is
  /// vacuous and skipped (true). Full: false, counted.
  bool add_scaled(const Eigen::Vector3d& n, double limit) noexcept;
  void clear() noexcept {
    count = 0;
    dropped = 0;
  }
};

/// How enforce_constraints() met the constraints.
enum class EnforceResult : std::uint8_t {
  kProjected = 0,  ///< v moved onto the intersection of the half-spaces (or already inside)
  kScaled = 1,     ///< projection did not converge in the sweep bound: v scaled down instead
  kStopped = 2,    ///< a constraint was dropped (capacity) or v is not finite: v = 0
};

/// Makes v satisfy every constraint: cyclic projections onto the half-spaces (at most
/// kProjectionSweeps sweeps, so bounded time), then, if some constraint is still violated by more
/// than tol, v scaled by speed_scale_for(v) (always feasible: every limit is >= 0). v = 0 when
/// the set is incomplete. Real-time safe; cost <= sweeps x count dot products.
[[nodiscard]] EnforceResult enforce_constraints(Eigen::Vector3d& v, const ConstraintSet& set, double tol = 1e-9) noexcept;

/// Largest s in [0, 1] with s * (v_r . n) <= limit for every constraint: the speed ratio a
/// path-following robot may use.
[[nodiscard]] double speed_scale_for(const Eigen::Vector3d& v_r, const ConstraintSet& set) noexcept;

// ---- memory between ticks ---------------------------------------------------------------------

/// Phase of the arm strategy (SR-05): deflect, then follow a re-planned path around the arm.
enum class ArmPhase : std::uint8_t {
  kIdle = 0,
  kDeflecting = 1,  ///< rotating V_r away from the arm (minimum dwell, until outside its box)
  kReplanning = 2,  ///< following the planned way points around the boxes to the original target
  kBlocked = 3,     ///< no path within reach (e.g. the target inside the arm's box): hold, re-plan per camera frame
};

/// Latches and timers of the strategies (hysteresis, hold-off, re-plan).
struct StrategyMemory {
  bool hold_latched{false};               ///< head in the movement area / blocking (SR-04)
  std::int64_t area_clear_since_ns{-1};   ///< when the area was first seen clear (-1: not clear)
  bool retreating{false};
  std::int64_t retreat_since_ns{0};
  bool escaping{false};                   ///< non-human escape (hysteresis band)
  bool lost_in_zone{false};               ///< person lost inside rho: hold until camera clear
  ArmPhase arm_phase{ArmPhase::kIdle};
  std::int64_t arm_since_ns{0};           ///< entry time of the current arm phase
  Box2 arm_box{};                         ///< the arm's footprint grown by replan_margin_m
  Eigen::Vector3d via_point{Eigen::Vector3d::Zero()};  ///< the way point being approached
  Eigen::Vector3d replan_target{Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector2d, kMaxPlanWaypoints> plan{};  ///< planned way points (last = target)
  std::size_t plan_count{0};
  std::size_t plan_next{0};            ///< index of via_point in plan
  std::uint64_t plan_camera_seq{0};    ///< camera frame the plan was last checked against
  PlanBoxes plan_boxes{};              ///< the boxes of that check (the shortcut test, each tick)
  /// Bit k: tracked person k had a valid joint at the previous tick (a person whose last joint
  /// times out inside the zone latches lost_in_zone; SPEC §7 "Unknown is human").
  std::uint32_t persons_seen_mask{0};
  /// Until this time camera blobs that no tracked person explains are humans of unknown speed
  /// (a frame was truncated, or a person found no track); -1: not latched.
  std::int64_t unknown_blobs_until_ns{-1};
};

}  // namespace cellguard::core
