#include "cellguard/core/camera_model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace cellguard::core {

namespace {
constexpr int kUndistortMaxIterations = 30;
constexpr double kUndistortResidualPx = 1e-3;  // reprojection residual accepted
constexpr double kRotationTolerance = 1e-6;
}  // namespace

Status CameraModel::init(const CameraIntrinsics& intr, const Eigen::Matrix4d& camera_from_world) {
  ready_ = false;
  for (double v : {intr.fx, intr.fy, intr.cx, intr.cy}) {
    if (!std::isfinite(v)) {
      return Status::error(StatusCode::kNonFinite, "camera_matrix", "non-finite value");
    }
  }
  for (double v : intr.dist) {
    if (!std::isfinite(v)) {
      return Status::error(StatusCode::kNonFinite, "distortion_coefficients", "non-finite value");
    }
  }
  if (!(intr.fx > 0.0) || !(intr.fy > 0.0)) {
    return Status::error(StatusCode::kOutOfRange, "camera_matrix", "focal lengths must be > 0");
  }
  if (intr.width <= 0 || intr.height <= 0) {
    return Status::error(StatusCode::kOutOfRange, "image_size", "width and height must be > 0");
  }
  if (!camera_from_world.allFinite()) {
    return Status::error(StatusCode::kNonFinite, "camera_from_world", "non-finite value");
  }
  const Eigen::Matrix3d r_cw = camera_from_world.topLeftCorner<3, 3>();
  const double orth_err = (r_cw * r_cw.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth_err > kRotationTolerance || std::abs(r_cw.determinant() - 1.0) > kRotationTolerance) {
    return Status::error(StatusCode::kInconsistent, "camera_from_world",
                         "rotation block is not a proper rotation (orthonormal, det +1)");
  }
  const Eigen::RowVector4d bottom = camera_from_world.row(3);
  if ((bottom - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff() > 0.0) {
    return Status::error(StatusCode::kInconsistent, "camera_from_world", "bottom row must be 0 0 0 1");
  }
  intr_ = intr;
  t_cw_ = camera_from_world;
  r_wc_ = r_cw.transpose();
  // X_c = R X_w + t  =>  camera centre (X_c = 0) is X_w = -R^T t.
  center_w_ = -r_wc_ * camera_from_world.topRightCorner<3, 1>();
  ready_ = true;
  return Status::success();
}

Eigen::Vector2d CameraModel::distort_normalized(const Eigen::Vector2d& xn) const noexcept {
  const auto& d = intr_.dist;
  const double x = xn.x();
  const double y = xn.y();
  const double r2 = x * x + y * y;
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  const double radial = (1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6);
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {intr_.fx * xd + intr_.cx, intr_.fy * yd + intr_.cy};
}

std::optional<Eigen::Vector2d> CameraModel::undistort_pixel(const Eigen::Vector2d& px) const noexcept {
  if (!ready_ || !px.allFinite()) {
    return std::nullopt;
  }
  const auto& d = intr_.dist;
  const double xd = (px.x() - intr_.cx) / intr_.fx;
  const double yd = (px.y() - intr_.cy) / intr_.fy;
  double x = xd;
  double y = yd;
  // Fixed-point iteration of OpenCV's model; converges for calibrations within their image.
  for (int i = 0; i < kUndistortMaxIterations; ++i) {
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double icdist = (1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6) / (1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6);
    if (!std::isfinite(icdist) || icdist <= 0.0) {
      return std::nullopt;
    }
    const double dx = 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const double dy = d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    x = (xd - dx) * icdist;
    y = (yd - dy) * icdist;
  }
  const Eigen::Vector2d xn(x, y);
  const Eigen::Vector2d back = distort_normalized(xn);
  const double err = (back - px).norm();
  if (!std::isfinite(err) || err > kUndistortResidualPx) {
    return std::nullopt;  // did not converge to a consistent solution
  }
  return xn;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_w) const noexcept {
  if (!ready_ || !p_w.allFinite()) {
    return std::nullopt;
  }
  const Eigen::Vector3d p_c = t_cw_.topLeftCorner<3, 3>() * p_w + t_cw_.topRightCorner<3, 1>();
  if (!(p_c.z() > 0.0)) {
    return std::nullopt;
  }
  return distort_normalized({p_c.x() / p_c.z(), p_c.y() / p_c.z()});
}

std::optional<Eigen::Vector3d> CameraModel::pixel_ray_world(const Eigen::Vector2d& px) const noexcept {
  const auto xn = undistort_pixel(px);
  if (!xn) {
    return std::nullopt;
  }
  const Eigen::Vector3d dir_c(xn->x(), xn->y(), 1.0);
  return (r_wc_ * dir_c).normalized();
}

std::optional<PlaneHit> CameraModel::pixel_to_plane(const Eigen::Vector2d& px, double plane_z_m) const noexcept {
  if (!std::isfinite(plane_z_m)) {
    return std::nullopt;
  }
  const auto dir = pixel_ray_world(px);
  if (!dir) {
    return std::nullopt;
  }
  constexpr double kParallel = 1e-12;
  if (std::abs(dir->z()) < kParallel) {
    return std::nullopt;
  }
  const double s = (plane_z_m - center_w_.z()) / dir->z();
  if (!(s > 0.0)) {
    return std::nullopt;  // plane behind the camera
  }
  const Eigen::Vector3d p = center_w_ + s * (*dir);
  return PlaneHit{from_eigen(p), s};
}

}  // namespace cellguard::core
