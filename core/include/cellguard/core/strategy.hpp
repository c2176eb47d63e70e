#pragma once
// The paper's motion-control strategies (§4, SPEC §6-§7) as pure functions, plus the small
// memory the supervisor keeps between ticks for hysteresis, hold-off and re-planning.
// Every function is real-time safe and returns finite values for finite inputs.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/params.hpp"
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

/// ISO/TS 15066 protective separation distance S_p for robot speed v_r towards the human:
/// S_p = v_h (T_r + T_s) + v_r T_r + v_r^2 / (2 a_stop) + C + Z_d + Z_r.
[[nodiscard]] double ssm_protective_distance(double v_h_mps, double v_r_mps, const SsmParams& p) noexcept;

/// Largest robot speed towards the human with S_p <= separation (0 when even v_r = 0 violates
/// it). The inverse of ssm_protective_distance in v_r.
[[nodiscard]] double ssm_speed_cap(double separation_m, double v_h_mps, const SsmParams& p) noexcept;

// ---- combination ------------------------------------------------------------------------------

/// A linear constraint on the override velocity: V . n <= limit (n unit, limit >= 0).
struct VelocityConstraint {
  Eigen::Vector3d n{Eigen::Vector3d::UnitX()};
  double limit{0.0};
};

inline constexpr std::size_t kMaxConstraints = kMaxObstacles + kMaxPersons;

/// Fixed-capacity set of constraints.
struct ConstraintSet {
  std::array<VelocityConstraint, kMaxConstraints> items{};
  std::size_t count{0};
  std::uint32_t dropped{0};
  /// Adds a constraint; when full, returns false and counts it (the caller then stops).
  bool add(const Eigen::Vector3d& n, double limit) noexcept;
};

/// Projects v onto the intersection of the constraints' half-spaces (cyclic projections, a
/// bounded number of sweeps). Returns false when the result still violates a constraint by
/// more than tol; the caller then uses V = 0, which satisfies every constraint (limits >= 0).
[[nodiscard]] bool enforce_constraints(Eigen::Vector3d& v, const ConstraintSet& set, double tol = 1e-9) noexcept;

/// Largest s in [0, 1] with s * (v_r . n) <= limit for every constraint: the speed ratio a
/// path-following robot may use.
[[nodiscard]] double speed_scale_for(const Eigen::Vector3d& v_r, const ConstraintSet& set) noexcept;

// ---- memory between ticks ---------------------------------------------------------------------

/// Phase of the arm strategy (SR-05): deflect, then follow a re-planned path around the arm.
enum class ArmPhase : std::uint8_t {
  kIdle = 0,
  kDeflecting = 1,  ///< rotating V_r away from the arm (minimum dwell, until outside its box)
  kReplanning = 2,  ///< following via points around the arm's box to the original target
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
  Eigen::Vector3d via_point{Eigen::Vector3d::Zero()};
  Eigen::Vector3d replan_target{Eigen::Vector3d::Zero()};
};

}  // namespace cellguard::core
