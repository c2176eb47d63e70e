// Camera geometry (paper eq. 1-3, SPEC §3.1): hand-computed cases and OpenCV as an
// independent reference for the distortion model.
#include <cellguard/core/camera_model.hpp>
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace {

using cellguard::core::CameraIntrinsics;
using cellguard::core::CameraModel;
using cellguard::core::StatusCode;

CameraIntrinsics pinhole(double f = 1000.0, double cx = 640.0, double cy = 480.0) {
  CameraIntrinsics k;
  k.fx = f;
  k.fy = f;
  k.cx = cx;
  k.cy = cy;
  k.width = 1280;
  k.height = 960;
  return k;
}

/// Down-looking camera at height h above the world origin (z up): camera x = world x,
/// camera y = world -y, camera z = world -z (180 deg about x).
Eigen::Matrix4d down_looking(double h) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  // X_c = R X_w + t, centre at (0, 0, h): t = -R c = (0, 0, h)
  t.topRightCorner<3, 1>() << 0.0, 0.0, h;
  return t;
}

TEST(CameraModel, PaperEq1And2StraightDownIsSpecialCase) {
  CameraModel cam;
  ASSERT_TRUE(cam.init(pinhole(), down_looking(1.8)).ok());
  // Hand: X = (u - u0) d / alpha_x = (740 - 640) * 1.8 / 1000 = 0.18 m
  //       Y = (v - v0) d / alpha_y = (530 - 480) * 1.8 / 1000 = 0.09 m (camera-aligned)
  const Eigen::Vector2d paper = cellguard::core::paper_pixel_to_plane(740, 530, 640, 480, 1000, 1000, 1.8);
  EXPECT_NEAR(paper.x(), 0.18, 1e-12);
  EXPECT_NEAR(paper.y(), 0.09, 1e-12);
  const auto hit = cam.pixel_to_plane({740.0, 530.0}, 0.0);
  ASSERT_TRUE(hit.has_value());
  // World y is camera -y for this mounting, so world = (X, -Y, 0); range = sqrt(0.18^2+0.09^2+1.8^2)
  EXPECT_NEAR(hit->point_m.x, 0.18, 1e-12);
  EXPECT_NEAR(hit->point_m.y, -0.09, 1e-12);
  EXPECT_NEAR(hit->point_m.z, 0.0, 1e-12);
  EXPECT_NEAR(hit->range_m, std::sqrt(0.18 * 0.18 + 0.09 * 0.09 + 1.8 * 1.8), 1e-12);
}

TEST(CameraModel, PaperEq3ExtrinsicsByHand) {
  // Eq. 3 in metres: X_c = [[0,-1,0],[1,0,0],[0,0,1]] X_w + (0.428, -0.105, 1.8).
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  t.topRightCorner<3, 1>() << 0.428, -0.105, 1.8;
  CameraModel cam;
  ASSERT_TRUE(cam.init(pinhole(), t).ok());
  // Camera centre -R^T t = -(-0.105, -0.428, 1.8) = (0.105, 0.428, -1.8): the paper's world z
  // axis points away from the camera (towards the floor), unlike cellguard's z-up world.
  EXPECT_NEAR(cam.center_world().x(), 0.105, 1e-12);
  EXPECT_NEAR(cam.center_world().y(), 0.428, 1e-12);
  EXPECT_NEAR(cam.center_world().z(), -1.8, 1e-12);
  // World (0.1, 0.2, 0) -> camera (-0.2 + 0.428, 0.1 - 0.105, 1.8) = (0.228, -0.005, 1.8)
  // -> u = 640 + 1000 * 0.228 / 1.8 = 766.666..., v = 480 + 1000 * (-0.005) / 1.8 = 477.222...
  const auto px = cam.project({0.1, 0.2, 0.0});
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 640.0 + 1000.0 * 0.228 / 1.8, 1e-9);
  EXPECT_NEAR(px->y(), 480.0 - 1000.0 * 0.005 / 1.8, 1e-9);
  const auto back = cam.pixel_to_plane(*px, 0.0);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR(back->point_m.x, 0.1, 1e-9);
  EXPECT_NEAR(back->point_m.y, 0.2, 1e-9);
}

CameraIntrinsics distorted(bool rational) {
  CameraIntrinsics k = pinhole(1100.0, 650.0, 470.0);
  k.fy = 1090.0;
  k.dist = {-0.21, 0.08, 0.0012, -0.0007, -0.015, 0.0, 0.0, 0.0};
  if (rational) {
    k.dist[5] = 0.02;
    k.dist[6] = -0.01;
    k.dist[7] = 0.003;
  }
  return k;
}

class CameraDistortion : public ::testing::TestWithParam<bool> {};

TEST_P(CameraDistortion, ProjectMatchesOpenCvProjectPoints) {
  const CameraIntrinsics k = distorted(GetParam());
  CameraModel cam;
  ASSERT_TRUE(cam.init(k, down_looking(2.0)).ok());
  const cv::Matx33d cvk(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> cvd(k.dist.begin(), k.dist.end());
  const cv::Matx33d r(1, 0, 0, 0, -1, 0, 0, 0, -1);
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  const cv::Vec3d tvec(0, 0, 2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-1.2, 1.2);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(xy(rng), xy(rng), 0.0);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, tvec, cvk, cvd, ref);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto px = cam.project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR(px->x(), ref[i].x, 1e-7) << i;
    EXPECT_NEAR(px->y(), ref[i].y, 1e-7) << i;
  }
}

TEST_P(CameraDistortion, UndistortMatchesOpenCvAndRoundTrips) {
  const CameraIntrinsics k = distorted(GetParam());
  CameraModel cam;
  ASSERT_TRUE(cam.init(k, down_looking(2.0)).ok());
  const cv::Matx33d cvk(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> cvd(k.dist.begin(), k.dist.end());
  std::vector<cv::Point2d> px;
  for (int u = 40; u < 1280; u += 150) {
    for (int v = 40; v < 960; v += 130) px.emplace_back(u, v);
  }
  std::vector<cv::Point2d> ref;
  cv::undistortPoints(px, ref, cvk, cvd, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  for (std::size_t i = 0; i < px.size(); ++i) {
    const auto xn = cam.undistort_pixel({px[i].x, px[i].y});
    ASSERT_TRUE(xn.has_value()) << px[i];
    EXPECT_NEAR(xn->x(), ref[i].x, 1e-6) << px[i];
    EXPECT_NEAR(xn->y(), ref[i].y, 1e-6) << px[i];
    // and back: distorting the undistorted point gives the pixel again
    const Eigen::Vector2d again = cam.distort_normalized(*xn);
    EXPECT_NEAR(again.x(), px[i].x, 1e-3);
    EXPECT_NEAR(again.y(), px[i].y, 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(PlumbBobAndRational, CameraDistortion, ::testing::Values(false, true));

TEST(CameraModel, PixelToPlaneInvertsProjectWithDistortion) {
  CameraModel cam;
  ASSERT_TRUE(cam.init(distorted(false), down_looking(2.2)).ok());
  for (double x = -0.8; x <= 0.8; x += 0.4) {
    for (double y = -0.6; y <= 0.6; y += 0.3) {
      const auto px = cam.project({x, y, 0.25});
      ASSERT_TRUE(px.has_value());
      const auto hit = cam.pixel_to_plane(*px, 0.25);
      ASSERT_TRUE(hit.has_value());
      EXPECT_NEAR(hit->point_m.x, x, 1e-6);
      EXPECT_NEAR(hit->point_m.y, y, 1e-6);
      EXPECT_NEAR(hit->point_m.z, 0.25, 1e-12);
    }
  }
}

TEST(CameraModel, RejectsInvalidCalibration) {
  CameraModel cam;
  CameraIntrinsics k = pinhole();
  k.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cam.init(k, down_looking(1.8)).code, StatusCode::kNonFinite);
  EXPECT_FALSE(cam.ready());
  k = pinhole();
  k.dist[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(cam.init(k, down_looking(1.8)).code, StatusCode::kNonFinite);
  k = pinhole();
  k.fy = 0.0;
  EXPECT_EQ(cam.init(k, down_looking(1.8)).code, StatusCode::kOutOfRange);
  k = pinhole();
  k.width = 0;
  EXPECT_EQ(cam.init(k, down_looking(1.8)).code, StatusCode::kOutOfRange);
  Eigen::Matrix4d t = down_looking(1.8);
  t(0, 0) = 2.0;  // not orthonormal
  EXPECT_EQ(cam.init(pinhole(), t).code, StatusCode::kInconsistent);
  t = down_looking(1.8);
  t(0, 0) = -1.0;  // mirror: det -1
  EXPECT_EQ(cam.init(pinhole(), t).code, StatusCode::kInconsistent);
  t = down_looking(1.8);
  t(3, 0) = 0.5;
  EXPECT_EQ(cam.init(pinhole(), t).code, StatusCode::kInconsistent);
  t = down_looking(1.8);
  t(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cam.init(pinhole(), t).code, StatusCode::kNonFinite);
  EXPECT_FALSE(cam.ready());
  EXPECT_FALSE(cam.pixel_to_plane({640.0, 480.0}, 0.0).has_value());  // not ready: no answer
}

TEST(CameraModel, DegenerateRaysGiveNoHit) {
  CameraModel cam;
  // Camera looking horizontally along world x: optical axis parallel to the floor.
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  // camera z = world x, camera x = world -y, camera y = world -z
  t.topLeftCorner<3, 3>() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  t.topRightCorner<3, 1>() << 0.0, 1.0, 0.0;  // centre at (0, 0, 1)
  ASSERT_TRUE(cam.init(pinhole(), t).ok());
  EXPECT_FALSE(cam.pixel_to_plane({640.0, 480.0}, 0.0).has_value());  // principal ray parallel
  EXPECT_FALSE(cam.pixel_to_plane({640.0, 400.0}, 0.0).has_value());  // looks up: floor behind
  EXPECT_TRUE(cam.pixel_to_plane({640.0, 700.0}, 0.0).has_value());   // looks down: hits
  CameraModel down;
  ASSERT_TRUE(down.init(pinhole(), down_looking(1.8)).ok());
  EXPECT_FALSE(down.pixel_to_plane({640.0, 480.0}, 2.5).has_value());  // plane above the camera
  EXPECT_FALSE(down.project({0.0, 0.0, 3.0}).has_value());             // point behind the camera
  EXPECT_FALSE(down.pixel_to_plane({std::numeric_limits<double>::quiet_NaN(), 1.0}, 0.0).has_value());
  EXPECT_FALSE(down.pixel_to_plane({640.0, 480.0}, std::numeric_limits<double>::infinity()).has_value());
}

}  // namespace
