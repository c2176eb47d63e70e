#include "cellguard/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::core {

Box2 footprint(const Obstacle& o) noexcept {
  const double hx = 0.5 * std::abs(o.length_m);
  const double hy = 0.5 * std::abs(o.width_m);
  return {o.center_m.x - hx, o.center_m.y - hy, o.center_m.x + hx, o.center_m.y + hy};
}

Box2 grow(const Box2& b, double margin) noexcept {
  return {b.min_x - margin, b.min_y - margin, b.max_x + margin, b.max_y + margin};
}

bool contains(const Box2& b, const Eigen::Vector2d& p) noexcept {
  return p.x() >= b.min_x && p.x() <= b.max_x && p.y() >= b.min_y && p.y() <= b.max_y;
}

double distance(const Box2& b, const Eigen::Vector2d& p) noexcept {
  const double dx = std::max({b.min_x - p.x(), 0.0, p.x() - b.max_x});
  const double dy = std::max({b.min_y - p.y(), 0.0, p.y() - b.max_y});
  return std::hypot(dx, dy);
}

bool segment_hits(const Box2& b, const Eigen::Vector2d& a, const Eigen::Vector2d& c) noexcept {
  // Liang-Barsky slab clipping of a + t (c - a), t in [0, 1].
  double t0 = 0.0;
  double t1 = 1.0;
  const Eigen::Vector2d d = c - a;
  const double lo[2] = {b.min_x, b.min_y};
  const double hi[2] = {b.max_x, b.max_y};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (a[i] < lo[i] || a[i] > hi[i]) {
        return false;
      }
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i];
    double tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) {
      return false;
    }
  }
  return true;
}

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 < 1e-18) {
    return a;
  }
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return a + t * d;
}

Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   const Eigen::Vector2d& p) noexcept {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 < 1e-18) {
    return a;
  }
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return a + t * d;
}

RobotPoint nearest_robot_point(const RobotState& robot, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d tcp = to_eigen(robot.tcp_pos_m);
  RobotPoint best{tcp, (p - tcp).norm()};
  const std::size_t n = std::min<std::size_t>(robot.capsule_count, kMaxCapsules);
  for (std::size_t i = 0; i < n; ++i) {
    const Capsule& c = robot.capsules[i];
    const Eigen::Vector3d q = closest_on_segment(to_eigen(c.a_m), to_eigen(c.b_m), p);
    const double d_axis = (p - q).norm();
    const double d = std::max(0.0, d_axis - c.radius_m);
    if (d < best.distance_m) {
      // surface point towards p (the axis point itself when p is on the axis)
      const Eigen::Vector3d surf = d_axis > 1e-12 ? Eigen::Vector3d(q + (p - q) * (c.radius_m / d_axis)) : q;
      best = {d_axis > c.radius_m ? surf : p, d};
    }
  }
  return best;
}

UnitResult unit(const Eigen::Vector3d& v, double eps) noexcept {
  const double n = v.norm();
  if (!(n > eps) || !std::isfinite(n)) {
    return {};
  }
  return {v / n, true};
}

}  // namespace cellguard::core
