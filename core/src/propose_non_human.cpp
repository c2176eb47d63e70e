// Non-human avoidance (paper eq. 24-28, SPEC §7, SR-06).
#include <cmath>
#include <limits>

#include "decide.hpp"

namespace cellguard::core::detail {

Proposal propose_non_human(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem,
                           ConstraintSet& set) noexcept {
  const StrategyParams& sp = p.strategy;
  Proposal out;
  out.mode = SafetyMode::kAvoidObstacle;
  out.dominant = ObstacleClass::kNonHuman;
  out.v = tv.v_r;
  // Approaching component removed for every non-human obstacle within rho (as a constraint, so
  // it also binds every other strategy); inside the escape distance: retreat along -a (5.2.1).
  const double escape_limit = sp.escape_distance_m + (mem.escaping ? sp.escape_hysteresis_m : 0.0);
  double escape_dist = std::numeric_limits<double>::infinity();
  Eigen::Vector3d escape_a = Eigen::Vector3d::Zero();
  bool approaching = false;
  for (std::size_t i = 0; i < tv.obstacle_count; ++i) {
    const ObstacleView& ov = tv.obstacles[i];
    if (ov.cls != ObstacleClass::kNonHuman || ov.distance_m > p.danger.rho_m) {
      continue;
    }
    const Eigen::Vector2d& c = ov.center;
    const UnitResult a = unit(Eigen::Vector3d(c.x() - tv.tcp.x(), c.y() - tv.tcp.y(), 0.0));
    if (!a.ok) {
      escape_dist = 0.0;  // TCP above the obstacle centre: no direction to escape along; stop
      escape_a.setZero();
      continue;
    }
    if (!set.add(a.u, 0.0)) {
      out.reasons |= kReasonCapacity;
    }
    approaching = approaching || tv.v_r.dot(a.u) > 0.0;
    if (ov.distance_m <= escape_limit && ov.distance_m < escape_dist) {
      escape_dist = ov.distance_m;
      escape_a = a.u;
    }
  }
  mem.escaping = std::isfinite(escape_dist);
  if (mem.escaping) {
    out.active = true;
    out.reasons |= kReasonObstacle | kReasonObstacleEscape;
    out.v = -std::max(tv.v_r.norm() * sp.escape_speed_ratio, sp.escape_min_speed_mps) * escape_a;
  } else if (approaching) {
    out.active = true;  // the constraint removes the approaching component (eq. 27-28)
    out.reasons |= kReasonObstacle;
  }
  return out;
}

}  // namespace cellguard::core::detail
