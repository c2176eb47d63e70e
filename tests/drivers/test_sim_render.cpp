// Synthetic overhead-camera renderer (drivers/sim): geometry against core::CameraModel's
// projection (with and without lens distortion), occlusion, lighting gain, seeded noise, and
// robustness to degenerate primitives.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "camera_test_util.hpp"
#include "cellguard/sim/camera_renderer.hpp"

using namespace cellguard;

namespace {

struct Blob {
  double cx{0};
  double cy{0};
  double area{0};
};

Blob blob_of(const cv::Mat& img, int level) {
  cv::Mat m;
  cv::compare(img, level, m, cv::CMP_EQ);
  const cv::Moments mo = cv::moments(m, true);
  Blob b;
  b.area = mo.m00;
  if (mo.m00 > 0) {
    b.cx = mo.m10 / mo.m00;
    b.cy = mo.m01 / mo.m00;
  }
  return b;
}

sim::CameraRenderer renderer_for(const core::CameraModel& cam, sim::CameraRenderOptions opt = {}) {
  sim::CameraRenderer r;
  const auto st = r.init(cam, opt);
  EXPECT_TRUE(st.ok()) << st.field << ": " << st.reason;
  return r;
}

// Reference silhouette by brute force: a pixel is inside when its back-projected ray (through
// core::CameraModel's undistortion, independent of the renderer's polygon code) hits the ball.
cv::Mat raycast_sphere(const core::CameraModel& cam, const Eigen::Vector3d& c, double r) {
  const auto& in = cam.intrinsics();
  cv::Mat m(in.height, in.width, CV_8UC1, cv::Scalar(0));
  const Eigen::Vector3d eye = cam.center_world();
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const auto dir = cam.pixel_ray_world(Eigen::Vector2d(u, v));
      if (!dir) {
        continue;
      }
      const Eigen::Vector3d oc = c - eye;
      const double t = oc.dot(*dir);
      if (t > 0 && (oc - t * *dir).squaredNorm() <= r * r) {
        m.at<std::uint8_t>(v, u) = 255;
      }
    }
  }
  return m;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b);
  const double uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

void expect_sphere_matches_raycast(const core::CameraModel& cam, const core::Vec3& c, double radius) {
  auto r = renderer_for(cam);
  auto scene = test::empty_scene(90);
  ASSERT_TRUE(scene.add(sim::Sphere{c, radius, sim::grey(200)}));
  cv::Mat img;
  EXPECT_EQ(r.render(scene, img), 1);
  ASSERT_EQ(img.type(), CV_8UC1);
  cv::Mat drawn;
  cv::compare(img, 200, drawn, cv::CMP_EQ);
  const cv::Mat ref = raycast_sphere(cam, core::to_eigen(c), radius);
  ASSERT_GT(cv::countNonZero(ref), 100);
  const Blob b = blob_of(img, 200);
  const Blob rb = blob_of(ref, 255);
  EXPECT_NEAR(b.cx, rb.cx, 0.5);
  EXPECT_NEAR(b.cy, rb.cy, 0.5);
  // cv::fillPoly covers boundary pixels a little generously: allow half a pixel of growth
  // along the outline (perimeter ~ 2 sqrt(pi A)), no more.
  const double half_px_ring = 0.5 * 2.0 * std::sqrt(M_PI * rb.area);
  EXPECT_LE(std::abs(b.area - rb.area), half_px_ring + 2.0);
  EXPECT_GT(iou(drawn, ref), 1.0 - 2.0 * half_px_ring / rb.area);
}

}  // namespace

TEST(SimRender, SphereSilhouetteMatchesRayCasting) {
  const auto cam = test::default_camera(320, 240);
  const core::Vec3 below = test::below_camera(cam);
  expect_sphere_matches_raycast(cam, {below.x + 0.3, below.y - 0.2, 0.9}, 0.1);
  expect_sphere_matches_raycast(cam, {below.x, below.y, 1.2}, 0.12);
}

TEST(SimRender, DistortedSphereSilhouetteMatchesRayCasting) {
  auto calib = camera::default_calibration(320, 240);
  calib.intrinsics.dist[0] = -0.25;  // barrel
  calib.intrinsics.dist[1] = 0.05;
  core::CameraModel cam;
  ASSERT_TRUE(cam.init(calib.intrinsics, calib.camera_from_world).ok());
  const auto below = test::below_camera(cam);
  const core::Vec3 c{below.x + 0.55, below.y + 0.4, 0.1};  // far off-axis: strong distortion
  // Distortion must matter here, or the test proves nothing.
  const auto distorted = cam.project(core::to_eigen(c));
  ASSERT_TRUE(distorted.has_value());
  const auto& in = cam.intrinsics();
  const Eigen::Vector3d pc = cam.camera_from_world().topLeftCorner<3, 3>() * core::to_eigen(c) +
                             cam.camera_from_world().topRightCorner<3, 1>();
  ASSERT_GT(std::hypot(in.fx * pc.x() / pc.z() + in.cx - distorted->x(), in.fy * pc.y() / pc.z() + in.cy - distorted->y()),
            4.0);
  expect_sphere_matches_raycast(cam, c, 0.08);
}

TEST(SimRender, BoxAndCylinderCoverTheirProjectedOutline) {
  const auto cam = test::default_camera(640, 480);
  auto r = renderer_for(cam);
  auto scene = test::empty_scene(80);
  const auto below = test::below_camera(cam);
  const sim::Box box{{below.x - 0.4, below.y - 0.1, 0.0}, {below.x - 0.2, below.y + 0.2, 0.3}, sim::grey(150)};
  ASSERT_TRUE(scene.add(box));
  const sim::Cylinder cyl{{below.x, below.y + 0.25, 0.0}, 0.08, 1.2, sim::grey(240)};
  ASSERT_TRUE(scene.add(cyl));
  cv::Mat img;
  EXPECT_EQ(r.render(scene, img), 2);
  // Box: the image of its top face must be entirely box-coloured; the pixels bounding box must
  // match the projected corners' bounding box within a pixel.
  double min_u = 1e9;
  double max_u = -1e9;
  double min_v = 1e9;
  double max_v = -1e9;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p((i & 1) ? box.max_m.x : box.min_m.x, (i & 2) ? box.max_m.y : box.min_m.y,
                            (i & 4) ? box.max_m.z : box.min_m.z);
    const auto px = cam.project(p);
    ASSERT_TRUE(px.has_value());
    min_u = std::min(min_u, px->x());
    max_u = std::max(max_u, px->x());
    min_v = std::min(min_v, px->y());
    max_v = std::max(max_v, px->y());
  }
  cv::Mat m;
  cv::compare(img, 150, m, cv::CMP_EQ);
  const cv::Rect br = cv::boundingRect(m);
  EXPECT_NEAR(br.x, min_u, 1.0);
  EXPECT_NEAR(br.y, min_v, 1.0);
  EXPECT_NEAR(br.x + br.width - 1, max_u, 1.0);
  EXPECT_NEAR(br.y + br.height - 1, max_v, 1.0);
  // Cylinder: its top disc's centre pixel is cylinder-coloured.
  const auto top = cam.project(Eigen::Vector3d(cyl.base_m.x, cyl.base_m.y, cyl.height_m));
  ASSERT_TRUE(top.has_value());
  ASSERT_TRUE(top->x() >= 0 && top->x() < img.cols - 1 && top->y() >= 0 && top->y() < img.rows - 1);
  EXPECT_EQ(img.at<std::uint8_t>(static_cast<int>(std::lround(top->y())), static_cast<int>(std::lround(top->x()))), 240);
}

TEST(SimRender, NearerPrimitiveOccludesFartherWhateverTheInsertionOrder) {
  const auto cam = test::default_camera(320, 240);
  auto r = renderer_for(cam);
  const auto below = test::below_camera(cam);
  const sim::Box table{{below.x - 0.3, below.y - 0.3, 0.0}, {below.x + 0.3, below.y + 0.3, 0.7}, sim::grey(100)};
  const sim::Sphere head{{below.x, below.y, 1.5}, 0.1, sim::grey(210)};
  for (int order = 0; order < 2; ++order) {
    auto scene = test::empty_scene(50);
    if (order == 0) {
      scene.add(table);
      scene.add(head);
    } else {
      scene.add(head);
      scene.add(table);
    }
    cv::Mat img;
    r.render(scene, img);
    const auto px = cam.project(core::to_eigen(head.center_m));
    ASSERT_TRUE(px.has_value());
    EXPECT_EQ(img.at<std::uint8_t>(static_cast<int>(px->y()), static_cast<int>(px->x())), 210) << order;
  }
}

TEST(SimRender, LightGainScalesAndSaturatesEverything) {
  const auto cam = test::default_camera(160, 120);
  auto r = renderer_for(cam);
  cv::Mat img;
  r.render(test::empty_scene(100, 0.5), img);
  EXPECT_EQ(cv::countNonZero(img != 50), 0);
  r.render(test::empty_scene(100, 3.0), img);
  EXPECT_EQ(cv::countNonZero(img != 255), 0);
  r.render(test::empty_scene(100, std::nan("")), img);  // invalid gain: dark, not garbage
  EXPECT_EQ(cv::countNonZero(img), 0);
  EXPECT_EQ(sim::luma(sim::Colour{0, 0, 255}, 1.0), 76);  // BGR2GRAY weights
}

TEST(SimRender, ColourOutputKeepsBgrOrder) {
  const auto cam = test::default_camera(160, 120);
  sim::CameraRenderOptions opt;
  opt.colour = true;
  auto r = renderer_for(cam, opt);
  auto scene = test::empty_scene();
  scene.floor_colour = sim::Colour{10, 20, 30};
  cv::Mat img;
  r.render(scene, img);
  ASSERT_EQ(img.type(), CV_8UC3);
  const auto px = img.at<cv::Vec3b>(60, 80);
  EXPECT_EQ(px[0], 10);
  EXPECT_EQ(px[1], 20);
  EXPECT_EQ(px[2], 30);
}

TEST(SimRender, SeededNoiseIsReproducibleAndHasTheRequestedSigma) {
  const auto cam = test::default_camera(320, 240);
  sim::CameraRenderOptions opt;
  opt.noise_sigma = 4.0;
  opt.noise_seed = 42;
  auto a = renderer_for(cam, opt);
  auto b = renderer_for(cam, opt);
  opt.noise_seed = 43;
  auto c = renderer_for(cam, opt);
  const auto scene = test::empty_scene(128);
  cv::Mat ia;
  cv::Mat ib;
  cv::Mat ic;
  cv::Mat prev;
  for (int i = 0; i < 3; ++i) {
    a.render(scene, ia);
    b.render(scene, ib);
    c.render(scene, ic);
    EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);  // same seed -> same frames
    EXPECT_GT(cv::norm(ia, ic, cv::NORM_L1), 0.0);   // other seed -> other frames
    if (!prev.empty()) {
      EXPECT_GT(cv::norm(ia, prev, cv::NORM_L1), 0.0);  // consecutive frames differ (not frozen)
    }
    ia.copyTo(prev);
    cv::Scalar mean;
    cv::Scalar sd;
    cv::meanStdDev(ia, mean, sd);
    EXPECT_NEAR(mean[0], 128.0, 0.5);
    EXPECT_NEAR(sd[0], 4.0, 0.4);
  }
}

TEST(SimRender, AStaticSceneNeverRepeatsTheStillFrameBitForBit) {
  // With 64 x 64 noise offsets, 20,000 frames would repeat their predecessor about 5 times if
  // offsets were drawn independently; the camera pipeline would call each of those frozen.
  const auto cam = test::default_camera(64, 48);
  sim::CameraRenderOptions opt;
  opt.noise_sigma = 2.0;
  opt.noise_seed = 7;
  auto r = renderer_for(cam, opt);
  const auto scene = test::empty_scene(128);
  cv::Mat img;
  cv::Mat prev;
  int repeats = 0;
  for (int i = 0; i < 20000; ++i) {
    r.render(scene, img);
    if (!prev.empty() && cv::norm(img, prev, cv::NORM_INF) == 0.0) ++repeats;
    img.copyTo(prev);
  }
  EXPECT_EQ(repeats, 0);
}

TEST(SimRender, DegeneratePrimitivesAreSkippedNotDrawn) {
  const auto cam = test::default_camera(160, 120);
  auto r = renderer_for(cam);
  auto scene = test::empty_scene(70);
  const auto eye = cam.center_world();
  scene.add(sim::Sphere{{eye.x(), eye.y(), eye.z() + 1.0}, 0.1, sim::grey(255)});  // behind the camera
  scene.add(sim::Sphere{{eye.x(), eye.y(), eye.z()}, 0.5, sim::grey(255)});        // camera inside it
  scene.add(sim::Sphere{{std::nan(""), 0.0, 0.0}, 0.1, sim::grey(255)});
  scene.add(sim::Box{{0.0, 0.0, 0.0}, {-1.0, 1.0, 1.0}, sim::grey(255)});  // inverted box
  scene.add(sim::Cylinder{{0.0, 0.0, 0.0}, -0.1, 1.0, sim::grey(255)});
  scene.add(sim::Capsule{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0, sim::grey(255)});
  cv::Mat img;
  EXPECT_EQ(r.render(scene, img), 0);
  EXPECT_EQ(cv::countNonZero(img != 70), 0);
}

TEST(SimRender, SceneCapacityIsEnforced) {
  sim::Scene s;
  for (std::size_t i = 0; i < sim::kMaxSceneSpheres; ++i) {
    ASSERT_TRUE(s.add(sim::Sphere{}));
  }
  EXPECT_FALSE(s.add(sim::Sphere{}));
  EXPECT_EQ(s.sphere_count, sim::kMaxSceneSpheres);
  s.clear_primitives();
  EXPECT_EQ(s.sphere_count, 0U);
}

TEST(SimRender, InitRejectsUnreadyCameraAndBadOptions) {
  sim::CameraRenderer r;
  core::CameraModel unready;
  EXPECT_FALSE(r.init(unready, {}).ok());
  const auto cam = test::default_camera(160, 120);
  sim::CameraRenderOptions opt;
  opt.noise_sigma = -1.0;
  EXPECT_FALSE(r.init(cam, opt).ok());
  opt.noise_sigma = std::nan("");
  EXPECT_FALSE(r.init(cam, opt).ok());
  opt = {};
  opt.circle_points = 3;
  EXPECT_FALSE(r.init(cam, opt).ok());
}
