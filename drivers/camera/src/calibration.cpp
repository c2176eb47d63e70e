#include "cellguard/camera/calibration.hpp"

#include <opencv2/core.hpp>

#include <cmath>

namespace cellguard::camera {

Eigen::Matrix4d paper_camera_from_world() noexcept {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  // R_paper (90 deg about z) times Rx(180 deg): keeps the paper's x/y pairing, flips z.
  t.topLeftCorner<3, 3>() << 0.0, 1.0, 0.0,  //
      1.0, 0.0, 0.0,                         //
      0.0, 0.0, -1.0;
  t.topRightCorner<3, 1>() << 0.428, -0.105, 1.800;
  return t;
}

core::CameraIntrinsics scale_intrinsics(const core::CameraIntrinsics& in, int width, int height) noexcept {
  core::CameraIntrinsics out = in;
  if (in.width <= 0 || in.height <= 0 || width <= 0 || height <= 0) {
    return out;
  }
  const double sx = static_cast<double>(width) / in.width;
  const double sy = static_cast<double>(height) / in.height;
  out.fx = in.fx * sx;
  out.fy = in.fy * sy;
  // Pixel centres: a pixel's centre u maps to (u + 0.5) * s - 0.5.
  out.cx = (in.cx + 0.5) * sx - 0.5;
  out.cy = (in.cy + 0.5) * sy - 0.5;
  out.width = width;
  out.height = height;
  return out;
}

Calibration default_calibration(int width, int height) noexcept {
  core::CameraIntrinsics ref{};
  ref.fx = kDefaultFocalPx;
  ref.fy = kDefaultFocalPx;
  ref.cx = (kDefaultCalibrationWidth - 1) / 2.0;
  ref.cy = (kDefaultCalibrationHeight - 1) / 2.0;
  ref.width = kDefaultCalibrationWidth;
  ref.height = kDefaultCalibrationHeight;
  Calibration c;
  c.intrinsics = scale_intrinsics(ref, width, height);
  c.camera_from_world = paper_camera_from_world();
  return c;
}

bool load_calibration(const std::string& path, Calibration& out, std::string& error) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) {
      error = "cannot open calibration file '" + path + "'";
      return false;
    }
    cv::Mat k;
    cv::Mat d;
    cv::Mat t;
    fs["camera_matrix"] >> k;
    fs["distortion_coefficients"] >> d;
    fs["camera_from_world"] >> t;
    int w = 0;
    int h = 0;
    fs["image_width"] >> w;
    fs["image_height"] >> h;
    if (k.empty() || k.rows != 3 || k.cols != 3) {
      error = path + ": camera_matrix: missing or not 3x3";
      return false;
    }
    if (!d.empty() && d.total() != 4 && d.total() != 5 && d.total() != 8) {
      error = path + ": distortion_coefficients: must have 4, 5 or 8 values";
      return false;
    }
    if (t.empty() || t.rows != 4 || t.cols != 4) {
      error = path + ": camera_from_world: missing or not 4x4";
      return false;
    }
    if (w <= 0 || h <= 0) {
      error = path + ": image_width/image_height: missing or not positive";
      return false;
    }
    k.convertTo(k, CV_64F);
    t.convertTo(t, CV_64F);
    Calibration c;
    c.intrinsics.fx = k.at<double>(0, 0);
    c.intrinsics.fy = k.at<double>(1, 1);
    c.intrinsics.cx = k.at<double>(0, 2);
    c.intrinsics.cy = k.at<double>(1, 2);
    if (!d.empty()) {
      d.convertTo(d, CV_64F);
      d = d.reshape(1, 1);
      for (int i = 0; i < static_cast<int>(d.total()); ++i) {
        c.intrinsics.dist[static_cast<std::size_t>(i)] = d.at<double>(0, i);
      }
    }
    c.intrinsics.width = w;
    c.intrinsics.height = h;
    for (int r = 0; r < 4; ++r) {
      for (int col = 0; col < 4; ++col) {
        c.camera_from_world(r, col) = t.at<double>(r, col);
      }
    }
    out = c;
    return true;
  } catch (const cv::Exception& e) {
    error = path + ": cannot parse calibration: " + e.what();
    return false;
  }
}

}  // namespace cellguard::camera
