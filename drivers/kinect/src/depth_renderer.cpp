#include "cellguard/kinect/depth_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace cellguard::kinect {

namespace {

constexpr int kW = static_cast<int>(kDepthWidth);
constexpr int kH = static_cast<int>(kDepthHeight);
constexpr int kPad = 64;  // texture margin: per-frame offsets in [0, kPad)
constexpr int kTexW = kW + kPad;
constexpr int kTexH = kH + kPad;
constexpr double kNearM = 0.05;  // hits nearer than this (behind or at the lens) are ignored
constexpr float kInfF = std::numeric_limits<float>::infinity();

// Smallest root t > kNearM of a t^2 + 2 k t + c = 0, or +inf.
double smallest_root(double a, double k, double c) noexcept {
  if (std::fabs(a) < 1e-15) {
    return std::numeric_limits<double>::infinity();
  }
  const double h = k * k - a * c;
  if (h < 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  const double s = std::sqrt(h);
  const double t0 = (-k - s) / a;
  const double t1 = (-k + s) / a;
  if (t0 > kNearM) {
    return t0;
  }
  if (t1 > kNearM) {
    return t1;
  }
  return std::numeric_limits<double>::infinity();
}

double hit_sphere(double ox, double oy, double oz, double dx, double dy, double dz, const core::Vec3& c,
                  double r) noexcept {
  const double px = ox - c.x;
  const double py = oy - c.y;
  const double pz = oz - c.z;
  return smallest_root(dx * dx + dy * dy + dz * dz, px * dx + py * dy + pz * dz, px * px + py * py + pz * pz - r * r);
}

double hit_capsule(double ox, double oy, double oz, double dx, double dy, double dz, const sim::Capsule& cap) noexcept {
  const double bax = cap.b_m.x - cap.a_m.x;
  const double bay = cap.b_m.y - cap.a_m.y;
  const double baz = cap.b_m.z - cap.a_m.z;
  const double oax = ox - cap.a_m.x;
  const double oay = oy - cap.a_m.y;
  const double oaz = oz - cap.a_m.z;
  const double baba = bax * bax + bay * bay + baz * baz;
  if (baba < 1e-12) {
    return hit_sphere(ox, oy, oz, dx, dy, dz, cap.a_m, cap.radius_m);
  }
  const double bard = bax * dx + bay * dy + baz * dz;
  const double baoa = bax * oax + bay * oay + baz * oaz;
  const double rdoa = dx * oax + dy * oay + dz * oaz;
  const double oaoa = oax * oax + oay * oay + oaz * oaz;
  const double dd = dx * dx + dy * dy + dz * dz;
  const double r = cap.radius_m;
  // Infinite cylinder around the axis, kept where the hit projects inside the segment.
  double best = std::numeric_limits<double>::infinity();
  const double t = smallest_root(baba * dd - bard * bard, baba * rdoa - baoa * bard, baba * oaoa - baoa * baoa - r * r * baba);
  if (std::isfinite(t)) {
    const double y = baoa + t * bard;
    if (y > 0.0 && y < baba) {
      best = t;
    }
  }
  best = std::min(best, hit_sphere(ox, oy, oz, dx, dy, dz, cap.a_m, r));
  best = std::min(best, hit_sphere(ox, oy, oz, dx, dy, dz, cap.b_m, r));
  return best;
}

double hit_box(double ox, double oy, double oz, double dx, double dy, double dz, const sim::Box& b) noexcept {
  double tmin = -std::numeric_limits<double>::infinity();
  double tmax = std::numeric_limits<double>::infinity();
  const double o[3] = {ox, oy, oz};
  const double d[3] = {dx, dy, dz};
  const double lo[3] = {b.min_m.x, b.min_m.y, b.min_m.z};
  const double hi[3] = {b.max_m.x, b.max_m.y, b.max_m.z};
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-15) {
      if (o[i] < lo[i] || o[i] > hi[i]) {
        return std::numeric_limits<double>::infinity();
      }
      continue;
    }
    double t0 = (lo[i] - o[i]) / d[i];
    double t1 = (hi[i] - o[i]) / d[i];
    if (t0 > t1) {
      std::swap(t0, t1);
    }
    tmin = std::max(tmin, t0);
    tmax = std::min(tmax, t1);
  }
  if (tmax < tmin) {
    return std::numeric_limits<double>::infinity();
  }
  if (tmin > kNearM) {
    return tmin;
  }
  return tmax > kNearM ? tmax : std::numeric_limits<double>::infinity();
}

double hit_cylinder(double ox, double oy, double oz, double dx, double dy, double dz, const sim::Cylinder& c) noexcept {
  const double z0 = c.base_m.z;
  const double z1 = c.base_m.z + c.height_m;
  const double r2 = c.radius_m * c.radius_m;
  double best = std::numeric_limits<double>::infinity();
  const double px = ox - c.base_m.x;
  const double py = oy - c.base_m.y;
  // Side: (px + t dx)^2 + (py + t dy)^2 = r^2, both roots (the far wall is seen from inside).
  const double a = dx * dx + dy * dy;
  if (a > 1e-15) {
    const double k = px * dx + py * dy;
    const double h = k * k - a * (px * px + py * py - r2);
    if (h >= 0.0) {
      const double s = std::sqrt(h);
      for (const double t : {(-k - s) / a, (-k + s) / a}) {
        const double z = oz + t * dz;
        if (t > kNearM && z >= z0 && z <= z1) {
          best = std::min(best, t);
        }
      }
    }
  }
  // Caps.
  if (std::fabs(dz) > 1e-15) {
    for (const double zc : {z0, z1}) {
      const double t = (zc - oz) / dz;
      const double x = px + t * dx;
      const double y = py + t * dy;
      if (t > kNearM && x * x + y * y <= r2) {
        best = std::min(best, t);
      }
    }
  }
  return best;
}

bool valid_geometry(double v) noexcept { return std::isfinite(v); }

}  // namespace

core::Status DepthRenderer::init(const KinectParams& p) {
  ready_ = false;
  if (const core::Status s = camera_.init(p); !s.ok()) {
    return s;
  }
  p_ = p;
  const auto& m = camera_.world_from_kinect;
  r_[0] = m[0];
  r_[1] = m[1];
  r_[2] = m[2];
  r_[3] = m[4];
  r_[4] = m[5];
  r_[5] = m[6];
  r_[6] = m[8];
  r_[7] = m[9];
  r_[8] = m[10];
  t_[0] = m[3];
  t_[1] = m[7];
  t_[2] = m[11];
  ztrue_.assign(kDepthPixels, 0.0F);
  zwork_.assign(kDepthPixels, 0.0F);
  const std::size_t tex = static_cast<std::size_t>(kTexW) * kTexH;
  axial_.resize(tex);
  lat_u_.resize(tex);
  lat_v_.resize(tex);
  uni_a_.resize(tex);
  uni_b_.resize(tex);
  std::mt19937_64 rng(p.synthetic.seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  std::uniform_int_distribution<int> uni(0, 65535);
  const double lat = p.synthetic.lateral_sigma_px;
  for (std::size_t i = 0; i < tex; ++i) {
    axial_[i] = normal(rng);
    lat_u_[i] = static_cast<std::int8_t>(std::clamp(std::lround(lat * static_cast<double>(normal(rng))), -8L, 8L));
    lat_v_[i] = static_cast<std::int8_t>(std::clamp(std::lround(lat * static_cast<double>(normal(rng))), -8L, 8L));
    uni_a_[i] = static_cast<std::uint16_t>(uni(rng));
    uni_b_[i] = static_cast<std::uint16_t>(uni(rng));
  }
  ready_ = true;
  return core::Status::success();
}

DepthRenderer::Ray DepthRenderer::ray(int u, int v) const noexcept {
  // Direction with unit optical-axis component, so the ray parameter is the depth z.
  const double xn = (static_cast<double>(u) - camera_.pinhole.cx) / camera_.pinhole.fx;
  const double yn = (static_cast<double>(v) - camera_.pinhole.cy) / camera_.pinhole.fy;
  return {t_[0],
          t_[1],
          t_[2],
          r_[0] * xn + r_[1] * yn + r_[2],
          r_[3] * xn + r_[4] * yn + r_[5],
          r_[6] * xn + r_[7] * yn + r_[8]};
}

void DepthRenderer::bbox(const double lo[3], const double hi[3], int& u0, int& v0, int& u1, int& v1) const noexcept {
  // Projected box of the 8 corners; anything reaching behind the lens covers the whole image.
  double umin = 1e18;
  double umax = -1e18;
  double vmin = 1e18;
  double vmax = -1e18;
  for (int c = 0; c < 8; ++c) {
    const double w[3] = {(c & 1) != 0 ? hi[0] : lo[0], (c & 2) != 0 ? hi[1] : lo[1], (c & 4) != 0 ? hi[2] : lo[2]};
    const double q[3] = {w[0] - t_[0], w[1] - t_[1], w[2] - t_[2]};
    // Kinect frame: R^T q.
    const double x = r_[0] * q[0] + r_[3] * q[1] + r_[6] * q[2];
    const double y = r_[1] * q[0] + r_[4] * q[1] + r_[7] * q[2];
    const double z = r_[2] * q[0] + r_[5] * q[1] + r_[8] * q[2];
    if (z <= kNearM) {
      u0 = 0;
      v0 = 0;
      u1 = kW - 1;
      v1 = kH - 1;
      return;
    }
    const double u = camera_.pinhole.fx * x / z + camera_.pinhole.cx;
    const double v = camera_.pinhole.fy * y / z + camera_.pinhole.cy;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  u0 = static_cast<int>(std::clamp(std::floor(umin) - 1.0, 0.0, static_cast<double>(kW)));
  v0 = static_cast<int>(std::clamp(std::floor(vmin) - 1.0, 0.0, static_cast<double>(kH)));
  u1 = static_cast<int>(std::clamp(std::ceil(umax) + 1.0, -1.0, static_cast<double>(kW - 1)));
  v1 = static_cast<int>(std::clamp(std::ceil(vmax) + 1.0, -1.0, static_cast<double>(kH - 1)));
}

std::uint32_t DepthRenderer::render_true(const sim::Scene& scene, float* z) noexcept {
  std::fill(z, z + kDepthPixels, kInfF);
  std::uint32_t drawn = 0;
  // Floor: the plane z_world = floor_z_m, seen from above only.
  if (p_.synthetic.render_floor && valid_geometry(scene.floor_z_m) && t_[2] > scene.floor_z_m) {
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const Ray r = ray(u, v);
        if (r.dz < -1e-12) {
          const double t = (scene.floor_z_m - r.oz) / r.dz;
          if (t > kNearM) {
            z[static_cast<std::size_t>(v * kW + u)] = static_cast<float>(t);
          }
        }
      }
    }
    ++drawn;
  }
  // One pass per primitive over its projected bounding box, keeping the nearest hit.
  auto draw = [&](const double lo[3], const double hi[3], auto&& hit) noexcept {
    int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
    bbox(lo, hi, u0, v0, u1, v1);
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const Ray r = ray(u, v);
        const double t = hit(r);
        float& zz = z[static_cast<std::size_t>(v * kW + u)];
        if (t < static_cast<double>(zz)) {
          zz = static_cast<float>(t);
        }
      }
    }
    ++drawn;
  };
  const std::uint32_t ns = std::min<std::uint32_t>(scene.sphere_count, sim::kMaxSceneSpheres);
  for (std::uint32_t i = 0; i < ns; ++i) {
    const sim::Sphere& s = scene.spheres[i];
    if (!core::is_finite(s.center_m) || !(s.radius_m > 0.0) || !std::isfinite(s.radius_m)) {
      continue;
    }
    const double lo[3] = {s.center_m.x - s.radius_m, s.center_m.y - s.radius_m, s.center_m.z - s.radius_m};
    const double hi[3] = {s.center_m.x + s.radius_m, s.center_m.y + s.radius_m, s.center_m.z + s.radius_m};
    draw(lo, hi, [&](const Ray& r) noexcept { return hit_sphere(r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, s.center_m, s.radius_m); });
  }
  const std::uint32_t nc = std::min<std::uint32_t>(scene.capsule_count, sim::kMaxSceneCapsules);
  for (std::uint32_t i = 0; i < nc; ++i) {
    const sim::Capsule& c = scene.capsules[i];
    if (!core::is_finite(c.a_m) || !core::is_finite(c.b_m) || !(c.radius_m > 0.0) || !std::isfinite(c.radius_m)) {
      continue;
    }
    const double lo[3] = {std::min(c.a_m.x, c.b_m.x) - c.radius_m, std::min(c.a_m.y, c.b_m.y) - c.radius_m,
                          std::min(c.a_m.z, c.b_m.z) - c.radius_m};
    const double hi[3] = {std::max(c.a_m.x, c.b_m.x) + c.radius_m, std::max(c.a_m.y, c.b_m.y) + c.radius_m,
                          std::max(c.a_m.z, c.b_m.z) + c.radius_m};
    draw(lo, hi, [&](const Ray& r) noexcept { return hit_capsule(r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, c); });
  }
  const std::uint32_t nb = std::min<std::uint32_t>(scene.box_count, sim::kMaxSceneBoxes);
  for (std::uint32_t i = 0; i < nb; ++i) {
    const sim::Box& b = scene.boxes[i];
    if (!core::is_finite(b.min_m) || !core::is_finite(b.max_m) || !(b.max_m.x > b.min_m.x) ||
        !(b.max_m.y > b.min_m.y) || !(b.max_m.z > b.min_m.z)) {
      continue;
    }
    const double lo[3] = {b.min_m.x, b.min_m.y, b.min_m.z};
    const double hi[3] = {b.max_m.x, b.max_m.y, b.max_m.z};
    draw(lo, hi, [&](const Ray& r) noexcept { return hit_box(r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, b); });
  }
  const std::uint32_t ny = std::min<std::uint32_t>(scene.cylinder_count, sim::kMaxSceneCylinders);
  for (std::uint32_t i = 0; i < ny; ++i) {
    const sim::Cylinder& c = scene.cylinders[i];
    if (!core::is_finite(c.base_m) || !(c.radius_m > 0.0) || !(c.height_m > 0.0) || !std::isfinite(c.radius_m) ||
        !std::isfinite(c.height_m)) {
      continue;
    }
    const double lo[3] = {c.base_m.x - c.radius_m, c.base_m.y - c.radius_m, c.base_m.z};
    const double hi[3] = {c.base_m.x + c.radius_m, c.base_m.y + c.radius_m, c.base_m.z + c.height_m};
    draw(lo, hi, [&](const Ray& r) noexcept { return hit_cylinder(r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, c); });
  }
  for (std::size_t i = 0; i < kDepthPixels; ++i) {
    if (!std::isfinite(z[i])) {
      z[i] = 0.0F;
    }
  }
  return drawn;
}

void DepthRenderer::render(const sim::Scene& scene, std::uint64_t frame_index, std::uint16_t* raw) noexcept {
  if (!ready_) {
    std::fill(raw, raw + kDepthPixels, kRawNoDepth);
    return;
  }
  render_true(scene, ztrue_.data());
  const SyntheticParams& sp = p_.synthetic;
  // Per-frame texture offsets from the frame index (splitmix64), reproducible run to run.
  std::uint64_t h = sp.seed ^ (frame_index * 0x9E3779B97F4A7C15ULL);
  h = (h ^ (h >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  h = (h ^ (h >> 27U)) * 0x94D049BB133111EBULL;
  h ^= h >> 31U;
  const int ox = static_cast<int>(h % kPad);
  const int oy = static_cast<int>((h >> 16U) % kPad);
  auto tex = [&](int u, int v) noexcept { return static_cast<std::size_t>(v + oy) * kTexW + static_cast<std::size_t>(u + ox); };

  // Lateral noise: take a neighbour's depth.
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const std::size_t t = tex(u, v);
      const int su = std::clamp(u + lat_u_[t], 0, kW - 1);
      const int sv = std::clamp(v + lat_v_[t], 0, kH - 1);
      zwork_[static_cast<std::size_t>(v * kW + u)] = ztrue_[static_cast<std::size_t>(sv * kW + su)];
    }
  }
  // Projector shadow: with the projector at +x·b, a point's projector column is
  // u - f·b/z; along a row these must increase, a point whose column falls behind the running
  // maximum is hidden from the projector (mirrored for a negative offset).
  const double fb = camera_.pinhole.fx * sp.projector_offset_m;
  if (sp.projector_shadow && std::fabs(fb) > 0.0) {
    for (int v = 0; v < kH; ++v) {
      float* row = &zwork_[static_cast<std::size_t>(v) * kW];
      if (fb > 0.0) {
        double best = -1e18;
        for (int u = 0; u < kW; ++u) {
          if (row[u] <= 0.0F) {
            continue;
          }
          const double col = u - fb / static_cast<double>(row[u]);
          if (col < best) {
            row[u] = 0.0F;
          } else {
            best = col;
          }
        }
      } else {
        double best = 1e18;
        for (int u = kW - 1; u >= 0; --u) {
          if (row[u] <= 0.0F) {
            continue;
          }
          const double col = u - fb / static_cast<double>(row[u]);
          if (col > best) {
            row[u] = 0.0F;
          } else {
            best = col;
          }
        }
      }
    }
  }
  const auto edge_p = static_cast<std::uint32_t>(sp.edge_dropout_fraction * 65536.0);
  const auto drop_p = static_cast<std::uint32_t>(sp.dropout_fraction * 65536.0);
  const float jump = static_cast<float>(sp.edge_jump_m);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * kW + u);
      const float zt = zwork_[i];
      const std::size_t t = tex(u, v);
      std::uint16_t out = kRawNoDepth;
      if (zt > 0.0F) {
        bool edge = false;
        if (u > 0 && u + 1 < kW && v > 0 && v + 1 < kH) {
          const float n4[4] = {zwork_[i - 1], zwork_[i + 1], zwork_[i - kW], zwork_[i + kW]};
          for (const float zn : n4) {
            edge = edge || std::fabs(zn - zt) > jump;
          }
        }
        const bool dropped = uni_a_[t] < drop_p || (edge && uni_b_[t] < edge_p);
        if (!dropped) {
          const double dz = static_cast<double>(zt) - sp.axial_sigma_z0_m;
          const double sigma = sp.axial_sigma_a_m + sp.axial_sigma_b_per_m * dz * dz;
          const double z = static_cast<double>(zt) + sigma * static_cast<double>(axial_[t]);
          if (z >= p_.depth_model.min_depth_m && z <= p_.depth_model.max_depth_m) {
            out = camera_.model.m_to_raw(z);
          }
        }
      }
      raw[i] = out;
    }
  }
}

}  // namespace cellguard::kinect
