#include "cellguard/sim/camera_renderer.hpp"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cellguard::sim {

namespace {
constexpr int kShift = 4;  // sub-pixel bits for cv::fillPoly
constexpr double kOne = 1 << kShift;
constexpr int kNoisePad = 64;  // noise texture margin: frames take random offsets into it
constexpr std::size_t kMaxPoints = 1024;
enum Kind : std::uint8_t { kSphere, kCapsule, kBox, kCylinder };

Eigen::Vector3d v(const core::Vec3& p) { return {p.x, p.y, p.z}; }

// Two unit vectors completing n (unit) to an orthonormal basis.
void basis(const Eigen::Vector3d& n, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d ref = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1 = n.cross(ref).normalized();
  e2 = n.cross(e1);
}

bool finite(const core::Vec3& p) { return core::is_finite(p); }
}  // namespace

std::uint8_t luma(const Colour& c, double gain) noexcept {
  const double y = (0.299 * c.r + 0.587 * c.g + 0.114 * c.b) * gain;
  return cv::saturate_cast<std::uint8_t>(y);
}

core::Status CameraRenderer::init(const core::CameraModel& camera, const CameraRenderOptions& options) {
  using core::Status;
  using core::StatusCode;
  if (!camera.ready()) {
    return Status::error(StatusCode::kNotReady, "camera", "camera model not initialised");
  }
  if (!std::isfinite(options.noise_sigma) || options.noise_sigma < 0.0 || options.noise_sigma > 64.0) {
    return Status::error(StatusCode::kOutOfRange, "noise_sigma", "must be in [0, 64] grey levels");
  }
  if (options.circle_points < 8 || options.circle_points > 256 || options.edge_samples < 1 ||
      options.edge_samples > 32) {
    return Status::error(StatusCode::kOutOfRange, "circle_points", "circle_points 8..256, edge_samples 1..32");
  }
  camera_ = camera;
  options_ = options;
  eye_w_ = camera.center_world();
  pts_.reserve(kMaxPoints);
  hull_.reserve(kMaxPoints);
  noise_pad_ = kNoisePad;
  noise_pos_.release();
  noise_neg_.release();
  if (options.noise_sigma > 0.0) {
    const int type = options.colour ? CV_16SC3 : CV_16SC1;
    cv::Mat noise(height() + noise_pad_, width() + noise_pad_, type);
    cv::RNG rng(options.noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
    const int out_type = options.colour ? CV_8UC3 : CV_8UC1;
    cv::Mat pos;
    cv::Mat neg;
    cv::max(noise, 0, pos);
    cv::min(noise, 0, neg);
    neg = -neg;
    pos.convertTo(noise_pos_, out_type);
    neg.convertTo(noise_neg_, out_type);
  }
  offset_rng_ = cv::RNG(options.noise_seed ^ 0x9E3779B97F4A7C15ULL);
  last_ox_ = -1;
  last_oy_ = -1;
  return Status::success();
}

cv::Scalar CameraRenderer::shade(const Colour& c, double gain) const noexcept {
  if (!options_.colour) {
    const double y = luma(c, gain);
    return {y, y, y};
  }
  return {cv::saturate_cast<std::uint8_t>(c.b * gain) * 1.0, cv::saturate_cast<std::uint8_t>(c.g * gain) * 1.0,
          cv::saturate_cast<std::uint8_t>(c.r * gain) * 1.0};
}

bool CameraRenderer::project(const Eigen::Vector3d& p_w, cv::Point& out) const noexcept {
  const auto px = camera_.project(p_w);
  if (!px) {
    return false;
  }
  // Clamp far-off points so the fixed-point coordinates cannot overflow.
  constexpr double kLimit = 1.0e5;
  const double x = std::clamp(px->x(), -kLimit, kLimit);
  const double y = std::clamp(px->y(), -kLimit, kLimit);
  out = cv::Point(static_cast<int>(std::lround(x * kOne)), static_cast<int>(std::lround(y * kOne)));
  return true;
}

void CameraRenderer::fill_polygon(cv::Mat& out, const cv::Scalar& colour) {
  if (pts_.size() < 3) {
    return;
  }
  const cv::Point* p = pts_.data();
  const int n = static_cast<int>(pts_.size());
  cv::fillPoly(out, &p, &n, 1, colour, cv::LINE_8, kShift);
}

void CameraRenderer::fill_hull(cv::Mat& out, const cv::Scalar& colour) {
  if (pts_.size() < 3) {
    return;
  }
  cv::convexHull(pts_, hull_, false, true);
  if (hull_.size() >= 3) {
    cv::fillConvexPoly(out, hull_.data(), static_cast<int>(hull_.size()), colour, cv::LINE_8, kShift);
  }
}

bool CameraRenderer::add_circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius) {
  Eigen::Vector3d e1;
  Eigen::Vector3d e2;
  basis(normal, e1, e2);
  const int n = options_.circle_points;
  bool any = false;
  for (int i = 0; i < n && pts_.size() < kMaxPoints; ++i) {
    const double th = 2.0 * M_PI * i / n;
    cv::Point p;
    if (project(centre + radius * (std::cos(th) * e1 + std::sin(th) * e2), p)) {
      pts_.push_back(p);
      any = true;
    }
  }
  return any;
}

bool CameraRenderer::draw_sphere(cv::Mat& out, const Eigen::Vector3d& c, double r, const cv::Scalar& colour) {
  const Eigen::Vector3d to = c - eye_w_;
  const double d = to.norm();
  if (!(d > r) || !(r > 0.0)) {
    return false;  // camera inside the ball or degenerate
  }
  const Eigen::Vector3d u = to / d;
  // Silhouette: the circle of tangency of the cone from the eye to the ball.
  const Eigen::Vector3d centre = eye_w_ + u * ((d * d - r * r) / d);
  const double rho = r * std::sqrt(d * d - r * r) / d;
  pts_.clear();
  if (!add_circle(centre, u, rho)) {
    return false;
  }
  fill_polygon(out, colour);
  return true;
}

bool CameraRenderer::draw_capsule(cv::Mat& out, const Capsule& cap, const cv::Scalar& colour) {
  const Eigen::Vector3d a = v(cap.a_m);
  const Eigen::Vector3d b = v(cap.b_m);
  const double r = cap.radius_m;
  bool drawn = draw_sphere(out, a, r, colour);
  drawn = draw_sphere(out, b, r, colour) || drawn;
  const Eigen::Vector3d axis = b - a;
  if (axis.norm() < 1e-9) {
    return drawn;
  }
  // Side of the swept cylinder: at samples along the axis, offset by r perpendicular to the
  // axis and the line of sight (exact for a distant eye, close enough at cell distances).
  const int n = options_.edge_samples;
  pts_.clear();
  std::array<cv::Point, 33> right{};
  int nr = 0;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = a + axis * (static_cast<double>(i) / n);
    const Eigen::Vector3d side = axis.cross(p - eye_w_);
    if (side.norm() < 1e-12) {
      return drawn;  // seen end-on: the end balls are the silhouette
    }
    const Eigen::Vector3d off = side.normalized() * r;
    cv::Point pl;
    cv::Point pr;
    if (!project(p + off, pl) || !project(p - off, pr)) {
      return drawn;
    }
    pts_.push_back(pl);
    right[static_cast<std::size_t>(nr++)] = pr;
  }
  for (int i = nr - 1; i >= 0; --i) {
    pts_.push_back(right[static_cast<std::size_t>(i)]);
  }
  fill_polygon(out, colour);
  return true;
}

bool CameraRenderer::draw_box(cv::Mat& out, const Box& box, const cv::Scalar& colour) {
  const Eigen::Vector3d lo = v(box.min_m);
  const Eigen::Vector3d hi = v(box.max_m);
  if (!((hi - lo).array() > 0.0).all()) {
    return false;
  }
  pts_.clear();
  const int n = options_.edge_samples;
  // Sample all 12 edges: with lens distortion the silhouette's edges are curves.
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3;
    const int a2 = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3d p0 = lo;
      p0[a1] = (corner & 1) != 0 ? hi[a1] : lo[a1];
      p0[a2] = (corner & 2) != 0 ? hi[a2] : lo[a2];
      for (int i = 0; i <= n; ++i) {
        Eigen::Vector3d p = p0;
        p[axis] = lo[axis] + (hi[axis] - lo[axis]) * (static_cast<double>(i) / n);
        cv::Point q;
        if (project(p, q)) {
          pts_.push_back(q);
        }
      }
    }
  }
  fill_hull(out, colour);
  return pts_.size() >= 3;
}

bool CameraRenderer::draw_cylinder(cv::Mat& out, const Cylinder& cyl, const cv::Scalar& colour) {
  if (!(cyl.radius_m > 0.0) || !(cyl.height_m > 0.0)) {
    return false;
  }
  const Eigen::Vector3d base = v(cyl.base_m);
  pts_.clear();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  add_circle(base, up, cyl.radius_m);
  add_circle(base + up * cyl.height_m, up, cyl.radius_m);
  fill_hull(out, colour);
  return pts_.size() >= 3;
}

int CameraRenderer::render(const Scene& scene, cv::Mat& out) {
  const int type = options_.colour ? CV_8UC3 : CV_8UC1;
  out.create(height(), width(), type);
  const double gain = std::isfinite(scene.light_gain) && scene.light_gain > 0.0 ? scene.light_gain : 0.0;
  out.setTo(shade(scene.floor_colour, gain));

  // Painter's order: farthest primitive first.
  std::size_t n = 0;
  auto dist_to_box = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return (eye_w_.cwiseMax(lo).cwiseMin(hi) - eye_w_).norm();
  };
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(scene.sphere_count, kMaxSceneSpheres); ++i) {
    const auto& s = scene.spheres[i];
    if (finite(s.center_m) && std::isfinite(s.radius_m)) {
      items_[n++] = {(v(s.center_m) - eye_w_).norm() - s.radius_m, kSphere, static_cast<std::uint8_t>(i)};
    }
  }
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(scene.capsule_count, kMaxSceneCapsules); ++i) {
    const auto& c = scene.capsules[i];
    if (finite(c.a_m) && finite(c.b_m) && std::isfinite(c.radius_m)) {
      const double k = std::min((v(c.a_m) - eye_w_).norm(), (v(c.b_m) - eye_w_).norm()) - c.radius_m;
      items_[n++] = {k, kCapsule, static_cast<std::uint8_t>(i)};
    }
  }
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(scene.box_count, kMaxSceneBoxes); ++i) {
    const auto& b = scene.boxes[i];
    if (finite(b.min_m) && finite(b.max_m)) {
      items_[n++] = {dist_to_box(v(b.min_m), v(b.max_m)), kBox, static_cast<std::uint8_t>(i)};
    }
  }
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(scene.cylinder_count, kMaxSceneCylinders); ++i) {
    const auto& c = scene.cylinders[i];
    if (finite(c.base_m) && std::isfinite(c.radius_m) && std::isfinite(c.height_m)) {
      const Eigen::Vector3d lo = v(c.base_m) - Eigen::Vector3d(c.radius_m, c.radius_m, 0.0);
      const Eigen::Vector3d hi = v(c.base_m) + Eigen::Vector3d(c.radius_m, c.radius_m, c.height_m);
      items_[n++] = {dist_to_box(lo, hi), kCylinder, static_cast<std::uint8_t>(i)};
    }
  }
  std::sort(items_.begin(), items_.begin() + static_cast<std::ptrdiff_t>(n),
            [](const DrawItem& x, const DrawItem& y) { return x.key_m > y.key_m; });

  int drawn = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const DrawItem& it = items_[k];
    bool ok = false;
    switch (it.kind) {
      case kSphere: {
        const auto& s = scene.spheres[it.index];
        ok = draw_sphere(out, v(s.center_m), s.radius_m, shade(s.colour, gain));
        break;
      }
      case kCapsule: {
        const auto& c = scene.capsules[it.index];
        ok = draw_capsule(out, c, shade(c.colour, gain));
        break;
      }
      case kBox: {
        const auto& b = scene.boxes[it.index];
        ok = draw_box(out, b, shade(b.colour, gain));
        break;
      }
      default: {
        const auto& c = scene.cylinders[it.index];
        ok = draw_cylinder(out, c, shade(c.colour, gain));
        break;
      }
    }
    drawn += ok ? 1 : 0;
  }

  if (!noise_pos_.empty()) {
    int ox = offset_rng_.uniform(0, noise_pad_);
    int oy = offset_rng_.uniform(0, noise_pad_);
    // Never the previous frame's offset: a static scene would repeat a frame bit for bit (about
    // once in noise_pad^2 frames), which a camera pipeline rightly calls frozen. A real sensor's
    // noise never repeats; stepping to the next offset keeps the sequence deterministic.
    if (ox == last_ox_ && oy == last_oy_) {
      ox = (ox + 1) % noise_pad_;
    }
    last_ox_ = ox;
    last_oy_ = oy;
    const cv::Rect roi(ox, oy, width(), height());
    cv::add(out, noise_pos_(roi), out);
    cv::subtract(out, noise_neg_(roi), out);
  }
  return drawn;
}

}  // namespace cellguard::sim
