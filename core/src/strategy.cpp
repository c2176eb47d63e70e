#include "cellguard/core/strategy.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cellguard::core {

namespace {
constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr int kProjectionSweeps = 32;

double logistic(double x) noexcept { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

double danger_index(const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r, const Eigen::Vector3d& p_h,
                    const Eigen::Vector3d& v_h, bool danger_condition) noexcept {
  if (!danger_condition) {
    return 0.0;
  }
  const Eigen::Vector3d rel = v_r - v_h;
  UnitResult u = unit(p_h - p_r);
  if (!u.ok) {
    u = unit(rel);  // contact: every relative motion closes in
    if (!u.ok) {
      return 0.0;
    }
  }
  return rel.dot(u.u);
}

double danger_index_paper_literal(const Eigen::Vector2d& robot_xy, const Eigen::Vector2d& target_xy,
                                  double robot_speed, const Eigen::Vector2d& joint_xy,
                                  const Eigen::Vector2d& joint_vel) noexcept {
  const double dx = joint_xy.x() - robot_xy.x();
  const double beta = std::atan((joint_xy.y() - robot_xy.y()) / dx);                        // eq. 18
  const double gamma = std::atan((target_xy.y() - robot_xy.y()) / (target_xy.x() - robot_xy.x()));  // eq. 19
  const double alpha = beta - gamma;                                                          // eq. 20
  const double v_m = robot_speed * std::cos(alpha);                                           // eq. 21
  const double v_k = joint_vel.x() * std::cos(beta) + joint_vel.y() * std::sin(beta);         // eq. 22
  return (dx / std::abs(dx)) * (v_k - v_m);                                                   // eq. 23
}

Eigen::Vector3d avoid_non_human(const Eigen::Vector3d& v_r, const Eigen::Vector3d& a) noexcept {
  const UnitResult au = unit(a);
  if (!au.ok) {
    return v_r;  // no direction to the obstacle: nothing defined to remove (caller stops)
  }
  const double approach = v_r.dot(au.u);  // |V_r| cos(beta)
  if (!(approach > 0.0)) {
    return v_r;  // beta >= pi/2: moving apart, no change
  }
  return v_r - approach * au.u;  // |V| = |V_r| sin(beta) = |V_r| cos(gamma), gamma = pi/2 - beta
}

double head_retreat_scale(double v_h_mps, double v0_mps, double k_shape) noexcept {
  if (!(v_h_mps > 0.0) || !std::isfinite(v_h_mps)) {
    return 0.0;
  }
  const double x = k_shape * (v0_mps / v_h_mps - 1.0);
  const double s = 1.0 / (1.0 + std::exp(x));
  return std::isfinite(s) ? std::clamp(s, 0.0, 1.0) : 0.0;
}

Eigen::Vector3d head_retreat(const Eigen::Vector3d& v_r, const Eigen::Vector3d& u_head, double s) noexcept {
  const double speed = v_r.norm() * std::clamp(s, 0.0, 1.0);
  if (!(speed > 0.0)) {
    return Eigen::Vector3d::Zero();
  }
  const UnitResult r = unit(v_r);
  const UnitResult uh = unit(u_head);
  Eigen::Vector3d dir = -r.u;
  if (uh.ok && dir.dot(uh.u) > 0.0) {
    dir = -uh.u;  // -r would approach the head: move straight away from it instead
  }
  return speed * dir;
}

double arm_deflection_angle(double beta, double di, double f_h, double c) noexcept {
  const double x = f_h > 0.0 ? c * (di - f_h) / f_h : 0.0;
  return beta + (kHalfPi - beta) * logistic(x);
}

Eigen::Vector3d arm_deflect(const Eigen::Vector3d& v_r, const Eigen::Vector3d& a, double di, double f_h,
                            double c) noexcept {
  const UnitResult r = unit(v_r);
  const UnitResult au = unit(a);
  if (!r.ok || !au.ok) {
    return v_r;
  }
  const double cos_beta = std::clamp(au.u.dot(r.u), -1.0, 1.0);
  if (!(cos_beta > 0.0)) {
    return v_r;  // beta >= pi/2: not approaching the arm
  }
  const double beta = std::acos(cos_beta);
  UnitResult v = unit(r.u - cos_beta * au.u, 1e-9);
  if (!v.ok) {
    // r parallel to a: deflect sideways in the horizontal plane (or along x for a vertical a).
    v = unit(Eigen::Vector3d(-au.u.y(), au.u.x(), 0.0));
    if (!v.ok) {
      v = {Eigen::Vector3d::UnitX(), true};
    }
  }
  const double gamma = arm_deflection_angle(beta, di, f_h, c);
  return v_r.norm() * (std::cos(gamma) * au.u + std::sin(gamma) * v.u);
}

bool ConstraintSet::add(const Eigen::Vector3d& n, double limit) noexcept {
  const UnitResult u = unit(n);
  if (!u.ok || !std::isfinite(limit)) {
    ++dropped;
    return false;
  }
  if (count >= items.size()) {
    ++dropped;
    return false;
  }
  items[count++] = {u.u, std::max(limit, 0.0)};
  return true;
}

bool ConstraintSet::add_scaled(const Eigen::Vector3d& n, double limit) noexcept {
  const double len = n.norm();
  if (!std::isfinite(len) || !std::isfinite(limit)) {
    ++dropped;
    return false;
  }
  if (len < 1e-9) {
    return true;  // the point does not move under the command: nothing to bound
  }
  if (count >= items.size()) {
    ++dropped;
    return false;
  }
  items[count++] = {n / len, std::max(limit, 0.0) / len};
  return true;
}

EnforceResult enforce_constraints(Eigen::Vector3d& v, const ConstraintSet& set, double tol) noexcept {
  if (set.dropped != 0 || !v.allFinite()) {
    v.setZero();
    return EnforceResult::kStopped;
  }
  for (int sweep = 0; sweep < kProjectionSweeps; ++sweep) {
    bool changed = false;
    for (std::size_t i = 0; i < set.count; ++i) {
      const double excess = v.dot(set.items[i].n) - set.items[i].limit;
      if (excess > 0.0) {
        v -= excess * set.items[i].n;
        changed = true;
      }
    }
    if (!changed) {
      break;
    }
  }
  bool ok = v.allFinite();
  for (std::size_t i = 0; i < set.count && ok; ++i) {
    ok = v.dot(set.items[i].n) <= set.items[i].limit + tol;
  }
  if (ok) {
    return EnforceResult::kProjected;
  }
  if (!v.allFinite()) {
    v.setZero();
    return EnforceResult::kStopped;
  }
  v *= speed_scale_for(v, set);
  return EnforceResult::kScaled;
}

double speed_scale_for(const Eigen::Vector3d& v_r, const ConstraintSet& set) noexcept {
  double s = 1.0;
  for (std::size_t i = 0; i < set.count; ++i) {
    const double vn = v_r.dot(set.items[i].n);
    if (vn > set.items[i].limit) {
      s = std::min(s, set.items[i].limit / vn);
    }
  }
  return std::isfinite(s) ? std::clamp(s, 0.0, 1.0) : 0.0;
}

}  // namespace cellguard::core
