#include "cellguard/hil/distance.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::hil {

namespace {

Eigen::Vector3d e(const core::Vec3& v) noexcept { return {v.x, v.y, v.z}; }

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
  return a + t * ab;
}

Eigen::Vector2d closest_on_segment2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) noexcept {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
  return a + t * ab;
}

bool pass(const PrimitiveTag& t, OwnerFilter f) noexcept {
  switch (f) {
    case OwnerFilter::kAll: return true;
    case OwnerFilter::kObstacles: return t.owner == PrimitiveTag::Owner::kObstacle;
    case OwnerFilter::kPeople: return t.owner == PrimitiveTag::Owner::kPerson;
  }
  return false;
}

}  // namespace

double signed_distance(const sim::Sphere& s, const Eigen::Vector3d& p) noexcept {
  return (p - e(s.center_m)).norm() - s.radius_m;
}

double signed_distance(const sim::Capsule& c, const Eigen::Vector3d& p) noexcept {
  return (p - closest_on_segment(e(c.a_m), e(c.b_m), p)).norm() - c.radius_m;
}

double signed_distance(const sim::Box& b, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d mn = e(b.min_m);
  const Eigen::Vector3d mx = e(b.max_m);
  const Eigen::Vector3d c = 0.5 * (mn + mx);
  const Eigen::Vector3d h = 0.5 * (mx - mn);
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

double signed_distance(const sim::Cylinder& c, const Eigen::Vector3d& p) noexcept {
  // Vertical cylinder: radial and axial excess, combined as for a box in (r, z).
  const Eigen::Vector2d d(p.x() - c.base_m.x, p.y() - c.base_m.y);
  const double half_h = 0.5 * c.height_m;
  const double zc = c.base_m.z + half_h;
  const double qr = d.norm() - c.radius_m;
  const double qz = std::abs(p.z() - zc) - half_h;
  const double outside = std::hypot(std::max(qr, 0.0), std::max(qz, 0.0));
  const double inside = std::min(std::max(qr, qz), 0.0);
  return outside + inside;
}

double planar_distance(const sim::Sphere& s, const Eigen::Vector2d& p) noexcept {
  return std::max(0.0, (p - Eigen::Vector2d(s.center_m.x, s.center_m.y)).norm() - s.radius_m);
}

double planar_distance(const sim::Capsule& c, const Eigen::Vector2d& p) noexcept {
  const Eigen::Vector2d a(c.a_m.x, c.a_m.y);
  const Eigen::Vector2d b(c.b_m.x, c.b_m.y);
  return std::max(0.0, (p - closest_on_segment2(a, b, p)).norm() - c.radius_m);
}

double planar_distance(const sim::Box& b, const Eigen::Vector2d& p) noexcept {
  const double dx = std::max({b.min_m.x - p.x(), 0.0, p.x() - b.max_m.x});
  const double dy = std::max({b.min_m.y - p.y(), 0.0, p.y() - b.max_m.y});
  return std::hypot(dx, dy);
}

double planar_distance(const sim::Cylinder& c, const Eigen::Vector2d& p) noexcept {
  return std::max(0.0, (p - Eigen::Vector2d(c.base_m.x, c.base_m.y)).norm() - c.radius_m);
}

Nearest nearest(const WorldFrame& w, const Eigen::Vector3d& p, OwnerFilter filter, double min_z_m) noexcept {
  Nearest n;
  const Eigen::Vector2d p2(p.x(), p.y());
  auto consider = [&](double d3, double d2, const PrimitiveTag& tag, double top_z) {
    if (!pass(tag, filter) || top_z < min_z_m) return;
    if (!n.found || d3 < n.distance_m) {
      n.distance_m = d3;
      n.tag = tag;
      n.found = true;
    }
    if (!n.planar_found || d2 < n.planar_m) {
      n.planar_m = d2;
      n.planar_tag = tag;
      n.planar_found = true;
    }
  };
  const sim::Scene& s = w.scene;
  for (std::uint32_t i = 0; i < s.sphere_count; ++i) {
    const auto& x = s.spheres[i];
    consider(signed_distance(x, p), planar_distance(x, p2), w.sphere_tag[i], x.center_m.z + x.radius_m);
  }
  for (std::uint32_t i = 0; i < s.capsule_count; ++i) {
    const auto& x = s.capsules[i];
    consider(signed_distance(x, p), planar_distance(x, p2), w.capsule_tag[i],
             std::max(x.a_m.z, x.b_m.z) + x.radius_m);
  }
  for (std::uint32_t i = 0; i < s.box_count; ++i) {
    const auto& x = s.boxes[i];
    consider(signed_distance(x, p), planar_distance(x, p2), w.box_tag[i], x.max_m.z);
  }
  for (std::uint32_t i = 0; i < s.cylinder_count; ++i) {
    const auto& x = s.cylinders[i];
    consider(signed_distance(x, p), planar_distance(x, p2), w.cylinder_tag[i], x.base_m.z + x.height_m);
  }
  return n;
}

}  // namespace cellguard::hil
