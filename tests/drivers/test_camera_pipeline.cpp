// The global-vision pipeline (SPEC §3) on synthetic frames whose ground truth is known:
// learning phase, image -> world accuracy (with and without lens distortion), the three
// threshold policies, minimum area, capacity/truncation, frozen and bad frames, final mask.
// SR-01: frozen, empty and mis-sized frames are flagged, never silently used.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "camera_test_util.hpp"
#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/vision_pipeline.hpp"
#include "cellguard/sim/camera_renderer.hpp"

using namespace cellguard;

namespace {

constexpr int kW = 640;
constexpr int kH = 480;

struct Rig {
  core::CameraModel cam;
  camera::CameraParams params;
  camera::VisionPipeline pipe;
  sim::CameraRenderer renderer;
  cv::Mat img;
  core::ObstacleFrame out{};
  std::int64_t t_ns{0};

  explicit Rig(camera::CameraParams p = small_learning(), core::CameraModel m = test::default_camera(kW, kH),
               double noise = 2.0)
      : cam(m), params(p) {
    sim::CameraRenderOptions ro;
    ro.noise_sigma = noise;
    ro.noise_seed = 7;
    EXPECT_TRUE(renderer.init(cam, ro).ok());
    const auto st = pipe.init(params, cam);
    EXPECT_TRUE(st.ok()) << st.field << ": " << st.reason;
  }
  static camera::CameraParams small_learning() {
    camera::CameraParams p;
    p.background_frames = 5;
    return p;
  }
  camera::ProcessResult feed(const sim::Scene& s) {
    renderer.render(s, img);
    t_ns += 33'333'333;
    return pipe.process(img, t_ns, out);
  }
  /// Renders s, lets edit change the image (a light the renderer cannot model), processes it.
  template <class F>
  camera::ProcessResult feed_edited(const sim::Scene& s, F&& edit) {
    renderer.render(s, img);
    edit(img);
    t_ns += 33'333'333;
    return pipe.process(img, t_ns, out);
  }
  void learn(const sim::Scene& s) {
    for (std::uint32_t i = 0; i < params.background_frames; ++i) {
      feed(s);
      ASSERT_NE(out.flags & core::kObstacleLearning, 0U);
    }
  }
  [[nodiscard]] core::Vec3 below() const { return test::below_camera(cam); }
};

// A thin flat box lying on the floor: its footprint on z = 0 is its true extent.
sim::Box mat_on_floor(double cx, double cy, double lx, double wy, std::uint8_t g = 200) {
  return {{cx - lx / 2, cy - wy / 2, 0.0}, {cx + lx / 2, cy + wy / 2, 0.005}, sim::grey(g)};
}

}  // namespace

TEST(VisionPipeline, LearnsForNFramesThenDetects) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  for (std::uint32_t i = 0; i < rig.params.background_frames; ++i) {
    rig.feed(floor);
    EXPECT_NE(rig.out.flags & core::kObstacleLearning, 0U) << i;
    EXPECT_EQ(rig.out.threshold, 0.0);  // no difference image while learning
    EXPECT_EQ(rig.out.count, 0U);
    EXPECT_EQ(rig.out.seq, i + 1);
  }
  EXPECT_FALSE(rig.pipe.learning());
  // The mean background of a noisy floor is the floor.
  EXPECT_NEAR(cv::mean(rig.pipe.background())[0], 90.0, 0.5);
  rig.feed(floor);
  EXPECT_EQ(rig.out.flags, core::kObstacleFlagNone);
  EXPECT_EQ(rig.out.count, 0U);  // noise only: nothing
  EXPECT_GE(rig.out.threshold, rig.params.otsu_floor);
  EXPECT_EQ(rig.out.seq, rig.params.background_frames + 1);
}

TEST(VisionPipeline, BackgroundIsTheMeanOfTheLearningFrames_Eq4) {
  Rig rig(Rig::small_learning(), test::default_camera(kW, kH), 0.0);
  // Floor brightness 80, 90, ..., 120 over the 5 frames: mean 100 everywhere.
  for (int i = 0; i < 5; ++i) {
    rig.feed(test::empty_scene(static_cast<std::uint8_t>(80 + 10 * i)));
  }
  ASSERT_FALSE(rig.pipe.learning());
  double lo = 0;
  double hi = 0;
  cv::minMaxLoc(rig.pipe.background(), &lo, &hi);
  EXPECT_EQ(lo, 100.0);
  EXPECT_EQ(hi, 100.0);
}

TEST(VisionPipeline, FootprintOnTheFloorIsInWorldMetres) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  const double cx = b.x + 0.25;
  const double cy = b.y - 0.30;
  scene.add(mat_on_floor(cx, cy, 0.20, 0.30));
  rig.feed(scene);
  ASSERT_EQ(rig.out.count, 1U);
  const auto& o = rig.out.obstacles[0];
  // One working pixel (2 input px at 1.8 m, f = 550 px) is ~3.3 mm per input px; the rect is
  // quantised to working pixels and opened with a 3x3 kernel: 1.5 cm is generous.
  EXPECT_NEAR(o.center_m.x, cx, 0.015);
  EXPECT_NEAR(o.center_m.y, cy, 0.015);
  EXPECT_NEAR(o.length_m, 0.20, 0.02);
  EXPECT_NEAR(o.width_m, 0.30, 0.02);
  EXPECT_EQ(o.center_m.z, 0.0);
  // Pixel rect at input resolution contains the projected centre.
  const auto px = rig.cam.project(Eigen::Vector3d(cx, cy, 0.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_GE(px->x(), o.px.x);
  EXPECT_LE(px->x(), o.px.x + o.px.w);
  EXPECT_GE(px->y(), o.px.y);
  EXPECT_LE(px->y(), o.px.y + o.px.h);
  // Area at input resolution: 0.2 x 0.3 m at 1.8 m with f = 1100 * 0.5 px.
  const double m_per_px = 1.8 / 550.0;
  EXPECT_NEAR(o.area_px, 0.2 * 0.3 / (m_per_px * m_per_px), 0.12 * 0.2 * 0.3 / (m_per_px * m_per_px));
}

TEST(VisionPipeline, WorkingPlaneHeightIsHonoured) {
  auto p = Rig::small_learning();
  p.plane_z_m = 0.8;  // e.g. the height of heads and arms over a table
  Rig rig(p);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  scene.add(sim::Box{{b.x - 0.1, b.y + 0.1, 0.79}, {b.x + 0.1, b.y + 0.3, 0.80}, sim::grey(220)});
  rig.feed(scene);
  ASSERT_EQ(rig.out.count, 1U);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.x, b.x, 0.01);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.y, b.y + 0.2, 0.01);
  EXPECT_NEAR(rig.out.obstacles[0].length_m, 0.2, 0.015);
  EXPECT_EQ(rig.out.obstacles[0].center_m.z, 0.8);
}

TEST(VisionPipeline, DistortedCameraStillMapsToTheRightPlace) {
  auto calib = camera::default_calibration(kW, kH);
  calib.intrinsics.dist[0] = -0.3;
  calib.intrinsics.dist[1] = 0.08;
  calib.intrinsics.dist[2] = 0.001;
  core::CameraModel cam;
  ASSERT_TRUE(cam.init(calib.intrinsics, calib.camera_from_world).ok());
  Rig rig(Rig::small_learning(), cam);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  const double cx = b.x - 0.45;  // near the image corner, where distortion is strongest
  const double cy = b.y + 0.55;
  scene.add(mat_on_floor(cx, cy, 0.15, 0.15));
  rig.feed(scene);
  ASSERT_EQ(rig.out.count, 1U);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.x, cx, 0.015);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.y, cy, 0.015);
  EXPECT_NEAR(rig.out.obstacles[0].length_m, 0.15, 0.025);
}

TEST(VisionPipeline, FixedThresholdIsUsedAsConfigured) {
  auto p = Rig::small_learning();
  p.threshold_policy = camera::ThresholdPolicy::kFixed;
  p.fixed_threshold = 60.0;
  Rig rig(p);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  scene.add(mat_on_floor(b.x, b.y - 0.3, 0.2, 0.2, 140));  // contrast 50 < 60: not seen
  scene.add(mat_on_floor(b.x, b.y + 0.3, 0.2, 0.2, 170));  // contrast 80 > 60: seen
  rig.feed(scene);
  EXPECT_EQ(rig.out.threshold, 60.0);
  ASSERT_EQ(rig.out.count, 1U);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.y, b.y + 0.3, 0.015);
}

TEST(VisionPipeline, TableThresholdFollowsMeasuredBrightness_Table1) {
  auto p = Rig::small_learning();
  p.threshold_policy = camera::ThresholdPolicy::kTable;
  p.table.brightness_max = {60.0, 120.0, 256.0};  // 2 lights: dark, 3: medium, 4: bright
  Rig rig(p);
  rig.learn(test::empty_scene(90));
  // Same floor under three lighting gains -> the three bands of Table 1.
  rig.feed(test::empty_scene(90, 0.5));  // mean 45 -> 2 lights
  EXPECT_EQ(rig.out.threshold, 90.0);
  rig.feed(test::empty_scene(90, 1.0));  // 90 -> 3 lights
  EXPECT_EQ(rig.out.threshold, 86.0);
  rig.feed(test::empty_scene(90, 1.6));  // 144 -> 4 lights
  EXPECT_EQ(rig.out.threshold, 78.0);
}

TEST(VisionPipeline, OtsuFloorStopsNoiseFromBecomingObstacles) {
  auto p = Rig::small_learning();
  p.otsu_floor = 25.0;
  Rig rig(p, test::default_camera(kW, kH), 4.0);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  rig.feed(floor);
  EXPECT_EQ(rig.out.threshold, 25.0);  // Otsu on noise is tiny; the floor wins
  EXPECT_EQ(rig.out.count, 0U);
  auto scene = floor;
  const auto b = rig.below();
  scene.add(mat_on_floor(b.x, b.y, 0.3, 0.3, 190));  // contrast 100
  rig.feed(scene);
  EXPECT_GT(rig.out.threshold, 25.0);  // Otsu splits noise from object
  EXPECT_LT(rig.out.threshold, 100.0);
  EXPECT_EQ(rig.out.count, 1U);
}

TEST(VisionPipeline, BlobsBelowMinimumAreaAreInterference) {
  auto p = Rig::small_learning();
  p.min_area_px = 2000;  // input pixels
  Rig rig(p);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  // 0.1 m square ~ 930 input px at this scale: dropped; 0.25 m ~ 5800 px: kept.
  scene.add(mat_on_floor(b.x - 0.3, b.y, 0.1, 0.1));
  scene.add(mat_on_floor(b.x + 0.3, b.y, 0.25, 0.25));
  rig.feed(scene);
  ASSERT_EQ(rig.out.count, 1U);
  EXPECT_EQ(rig.out.dropped, 0U);  // interference is not "dropped for capacity"
  EXPECT_NEAR(rig.out.obstacles[0].center_m.x, b.x + 0.3, 0.015);
  cv::Mat mask;
  rig.pipe.final_mask(mask);
  // The final mask no longer holds the small blob.
  const auto small_px = rig.cam.project(Eigen::Vector3d(b.x - 0.3, b.y, 0.0));
  const auto big_px = rig.cam.project(Eigen::Vector3d(b.x + 0.3, b.y, 0.0));
  EXPECT_EQ(mask.at<std::uint8_t>(static_cast<int>(small_px->y()), static_cast<int>(small_px->x())), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(static_cast<int>(big_px->y()), static_cast<int>(big_px->x())), 255);
}

TEST(VisionPipeline, MoreBlobsThanCapacityKeepsTheLargestAndCountsTheRest) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  // 5 x 4 grid of squares of growing size: 20 blobs > kMaxObstacles = 16.
  int k = 0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double side = 0.05 + 0.004 * k++;
      scene.add(mat_on_floor(b.x - 0.5 + 0.25 * j, b.y - 0.8 + 0.33 * i, side, side));
    }
  }
  rig.feed(scene);
  EXPECT_EQ(rig.out.count, core::kMaxObstacles);
  EXPECT_EQ(rig.out.dropped, 20U - core::kMaxObstacles);
  EXPECT_NE(rig.out.flags & core::kObstacleTruncated, 0U);
  for (std::uint32_t i = 1; i < rig.out.count; ++i) {
    EXPECT_GE(rig.out.obstacles[i - 1].area_px, rig.out.obstacles[i].area_px);  // largest first
  }
  // The four smallest (the first four squares) are the ones dropped.
  const double smallest_kept_side = 0.05 + 0.004 * 4;
  const double m_per_px = 1.8 / 550.0;
  EXPECT_GT(rig.out.obstacles[core::kMaxObstacles - 1].area_px,
            0.7 * smallest_kept_side * smallest_kept_side / (m_per_px * m_per_px));
}

TEST(VisionPipeline, IdenticalFramesAreFlaggedFrozen_SR01) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  rig.feed(floor);
  EXPECT_EQ(rig.out.flags & core::kObstacleFrozen, 0U);
  const cv::Mat same = rig.img.clone();
  auto r = rig.pipe.process(same, 1, rig.out);
  EXPECT_NE(r.flags & core::kObstacleFrozen, 0U);
  EXPECT_EQ(r.identical_run, 1U);
  r = rig.pipe.process(same, 2, rig.out);
  EXPECT_EQ(r.identical_run, 2U);
  rig.feed(floor);  // fresh noise: no longer frozen
  EXPECT_EQ(rig.out.flags & core::kObstacleFrozen, 0U);
}

TEST(VisionPipeline, FrozenFramesDoNotEnterTheBackground_SR01) {
  Rig rig;
  rig.feed(test::empty_scene(90));
  const cv::Mat same = rig.img.clone();
  for (int i = 0; i < 10; ++i) {
    rig.pipe.process(same, i, rig.out);
  }
  EXPECT_TRUE(rig.pipe.learning());  // 1 distinct frame of 5 learned
}

TEST(VisionPipeline, EmptyMisSizedAndWrongTypeFramesAreBadNotFatal_SR01) {
  Rig rig;
  rig.learn(test::empty_scene(90));
  const std::uint64_t seq0 = rig.out.seq;
  auto r = rig.pipe.process(cv::Mat(), 1, rig.out);
  EXPECT_TRUE(r.empty);
  EXPECT_NE(rig.out.flags & core::kObstacleFrameBad, 0U);
  EXPECT_EQ(rig.out.count, 0U);
  EXPECT_EQ(rig.out.seq, seq0 + 1);  // seq advances for every frame, bad ones too
  r = rig.pipe.process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)), 2, rig.out);
  EXPECT_FALSE(r.empty);
  EXPECT_NE(rig.out.flags & core::kObstacleFrameBad, 0U);
  r = rig.pipe.process(cv::Mat(kH, kW, CV_16UC1, cv::Scalar(90)), 3, rig.out);
  EXPECT_NE(rig.out.flags & core::kObstacleFrameBad, 0U);
  r = rig.pipe.process(cv::Mat(kH, kW, CV_8UC4, cv::Scalar(90, 90, 90, 0)), 4, rig.out);
  EXPECT_NE(rig.out.flags & core::kObstacleFrameBad, 0U);
  cv::Mat mask;
  rig.pipe.final_mask(mask);
  EXPECT_EQ(mask.cols, kW);
  EXPECT_EQ(cv::countNonZero(mask), 0);
  rig.feed(test::empty_scene(90));  // and the next good frame is fine
  EXPECT_EQ(rig.out.flags, core::kObstacleFlagNone);
}

TEST(VisionPipeline, ColourFramesGiveTheSameAnswerAsGrey) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  auto scene = floor;
  const auto b = rig.below();
  scene.add(mat_on_floor(b.x, b.y, 0.2, 0.2, 200));
  rig.renderer.render(scene, rig.img);
  cv::Mat bgr;
  cv::cvtColor(rig.img, bgr, cv::COLOR_GRAY2BGR);
  rig.pipe.process(bgr, 1, rig.out);
  ASSERT_EQ(rig.out.count, 1U);
  EXPECT_NEAR(rig.out.obstacles[0].center_m.x, b.x, 0.015);
}

TEST(VisionPipeline, FinalMaskIsBinaryAtInputResolution) {
  Rig rig;
  const auto floor = test::empty_scene(90);
  cv::Mat mask;
  rig.feed(floor);
  rig.pipe.final_mask(mask);
  EXPECT_EQ(cv::countNonZero(mask), 0);  // learning: all zero
  while (rig.pipe.learning()) {
    rig.feed(floor);
  }
  auto scene = floor;
  const auto b = rig.below();
  scene.add(mat_on_floor(b.x, b.y, 0.3, 0.2, 220));
  rig.feed(scene);
  rig.pipe.final_mask(mask);
  ASSERT_EQ(mask.size(), cv::Size(kW, kH));
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
  // Mask area vs the rendered object's area, within the opening/pyramid quantisation.
  cv::Mat obj;
  cv::compare(rig.img, 180, obj, cv::CMP_GT);
  const double a_obj = cv::countNonZero(obj);
  EXPECT_NEAR(cv::countNonZero(mask), a_obj, 0.1 * a_obj);
}

TEST(VisionPipeline, InitRejectsBadParamsAndUnreadyCamera_SR09) {
  camera::VisionPipeline pipe;
  camera::CameraParams p;
  p.morph_kernel_px = 2;
  auto st = pipe.init(p, test::default_camera(kW, kH));
  EXPECT_FALSE(st.ok());
  EXPECT_STREQ(st.field, "camera.morphology.kernel_px");
  core::CameraModel unready;
  st = pipe.init(camera::CameraParams{}, unready);
  EXPECT_FALSE(st.ok());
  // NaN in the calibration is refused by the camera model, so no pipeline can use it.
  auto calib = camera::default_calibration(kW, kH);
  calib.intrinsics.fx = std::nan("");
  core::CameraModel bad;
  EXPECT_FALSE(bad.init(calib.intrinsics, calib.camera_from_world).ok());
  EXPECT_FALSE(pipe.init(camera::CameraParams{}, bad).ok());
  calib = camera::default_calibration(kW, kH);
  calib.camera_from_world(1, 3) = std::nan("");
  EXPECT_FALSE(bad.init(calib.intrinsics, calib.camera_from_world).ok());
}

// ---- background upkeep and lighting (issue 15 item 3; README "Background upkeep and lighting") ----
// Oracle: the scene's geometry (the mat's true footprint) and the scripted light, never the
// pipeline's own output.

namespace {
// One obstacle, where the mat truly is, with its true size (the footprint accuracy of
// FootprintOnTheFloorIsInWorldMetres), and the frame trusted (not blind).
void expect_the_mat(const Rig& rig, const core::Vec3& c, double size_m, const std::string& what) {
  EXPECT_EQ(rig.out.flags & (core::kObstacleLearning | core::kObstacleFrameBad), 0U) << what;
  ASSERT_EQ(rig.out.count, 1U) << what;
  const auto& o = rig.out.obstacles[0];
  EXPECT_NEAR(o.center_m.x, c.x, 0.02) << what;
  EXPECT_NEAR(o.center_m.y, c.y, 0.02) << what;
  EXPECT_NEAR(o.length_m, size_m, 0.03) << what;  // a phantom grown from the floor would be far larger
  EXPECT_NEAR(o.width_m, size_m, 0.03) << what;
}
}  // namespace

TEST(VisionPipelineLighting, GlobalStepsAndRampsKeepTheObjectAndMakeNoPhantom_SR06) {
  Rig rig(Rig::small_learning(), test::default_camera(kW, kH), 3.0);
  rig.learn(test::empty_scene(90));
  const auto b = rig.below();
  const core::Vec3 c{b.x + 0.2, b.y - 0.1, 0.0};
  auto with_mat = [&](double gain) {
    auto s = test::empty_scene(90, gain);
    s.add(mat_on_floor(c.x, c.y, 0.3, 0.3, 200));
    return s;
  };
  rig.feed(with_mat(1.0));
  expect_the_mat(rig, c, 0.3, "before");
  // Steps: a light off (0.6: the dimming), back on, brighter (1.4); then a 1 s ramp
  // down to 0.7 and back up to 1.2. The mat is in view throughout.
  std::vector<double> gains;
  for (double g : {0.6, 1.0, 1.4}) {
    for (int i = 0; i < 20; ++i) gains.push_back(g);
  }
  for (int i = 1; i <= 30; ++i) gains.push_back(1.4 + (0.7 - 1.4) * i / 30.0);
  for (int i = 1; i <= 30; ++i) gains.push_back(0.7 + (1.2 - 0.7) * i / 30.0);
  for (int i = 0; i < 20; ++i) gains.push_back(1.2);
  std::size_t corrected = 0;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const auto r = rig.feed(with_mat(gains[i]));
    EXPECT_FALSE(r.lighting_unknown) << i;
    corrected += r.gain != 1.0 ? 1U : 0U;
    expect_the_mat(rig, c, 0.3, "frame " + std::to_string(i) + " gain " + std::to_string(gains[i]));
  }
  EXPECT_GE(corrected, 4U);  // every step and the ramps were measured and applied
  // The background followed the light: the floor reads 90 * 1.2 = 108.
  const auto floor_px = rig.cam.project(Eigen::Vector3d(b.x - 0.3, b.y + 0.2, 0.0));
  ASSERT_TRUE(floor_px.has_value());
  EXPECT_NEAR(rig.pipe.background().at<std::uint8_t>(static_cast<int>(floor_px->y() / 2), static_cast<int>(floor_px->x() / 2)),
              108.0, 3.0);
}

TEST(VisionPipelineLighting, WithoutCompensationADimmedFloorIsOneGiantBlob) {
  // The defect the compensation removes (the permanent phantom), shown on the same
  // scene: the frame is then blind (global_fraction), never one giant "obstacle" reported as trusted.
  auto p = Rig::small_learning();
  p.lighting_compensate = false;
  Rig rig(p, test::default_camera(kW, kH), 3.0);
  rig.learn(test::empty_scene(90));
  const auto r = rig.feed(test::empty_scene(90, 0.6));
  EXPECT_TRUE(r.lighting_unknown);
  EXPECT_NE(rig.out.flags & core::kObstacleLearning, 0U);
  p.lighting_global_fraction = 1.0;  // and with the share check off too: the phantom itself
  Rig bare(p, test::default_camera(kW, kH), 3.0);
  bare.learn(test::empty_scene(90));
  bare.feed(test::empty_scene(90, 0.6));
  ASSERT_GE(bare.out.count, 1U);
  EXPECT_GT(bare.out.obstacles[0].length_m, 1.0);
}

TEST(VisionPipelineLighting, AChangeNoGainExplainsIsBlindUntilExplained_SR01) {
  Rig rig(Rig::small_learning(), test::default_camera(kW, kH), 3.0);
  const auto floor = test::empty_scene(90);
  rig.learn(floor);
  // One of the lights off on the left half only: no single gain explains it.
  auto half_dark = [](cv::Mat& img) {
    cv::Mat left = img(cv::Rect(0, 0, img.cols / 2, img.rows));
    left.convertTo(left, -1, 0.5);
  };
  for (int i = 0; i < 60; ++i) {
    const auto r = rig.feed_edited(floor, half_dark);
    EXPECT_TRUE(r.lighting_unknown) << i;  // blind every frame: the change is never learned in
    EXPECT_NE(rig.out.flags & core::kObstacleLearning, 0U) << i;
  }
  EXPECT_EQ(rig.pipe.lighting_unknown_frames(), 60U);
  EXPECT_NEAR(cv::mean(rig.pipe.background())[0], 90.0, 1.0);  // nothing of it was learned
  // The light comes back: trusted again, nothing in view.
  const auto r = rig.feed(floor);
  EXPECT_FALSE(r.lighting_unknown);
  EXPECT_EQ(rig.out.flags, core::kObstacleFlagNone);
  EXPECT_EQ(rig.out.count, 0U);
}

TEST(VisionPipelineLighting, AnObjectStandingStillIsNeverLearned) {
  auto p = Rig::small_learning();
  p.background_update_rate = 0.2;  // fast: a plain running average absorbs it within ~20 frames
  Rig rig(p, test::default_camera(kW, kH), 3.0);
  rig.learn(test::empty_scene(90));
  const auto b = rig.below();
  auto s = test::empty_scene(90);
  s.add(mat_on_floor(b.x, b.y, 0.25, 0.25, 150));
  for (int i = 0; i < 300; ++i) {
    rig.feed(s);
  }
  expect_the_mat(rig, b, 0.25, "after 300 frames (10 s) standing still");
  // The background under the mat is still the floor (a plain running average at this rate would
  // have moved it to the mat's 150 within a second).
  const auto px = rig.cam.project(Eigen::Vector3d(b.x, b.y, 0.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(rig.pipe.background().at<std::uint8_t>(static_cast<int>(px->y() / 2), static_cast<int>(px->x() / 2)), 90.0, 3.0);
}

TEST(VisionPipelineLighting, SlowChangesWhereNothingIsDetectedAreLearned) {
  // A patch of floor brightening slowly (sun on the floor: 90 -> 140 over 500 frames, 0.1 grey
  // a frame) is not an object: the selective update follows it; learned once, it becomes an
  // obstacle of contrast 50.
  const auto run = [](double rate) {
    auto p = Rig::small_learning();
    p.background_update_rate = rate;
    Rig rig(p, test::default_camera(kW, kH), 3.0);
    rig.learn(test::empty_scene(90));
    const auto b = rig.below();
    for (int i = 0; i <= 500; ++i) {
      auto s = test::empty_scene(90);
      s.add(mat_on_floor(b.x, b.y, 0.3, 0.3, static_cast<std::uint8_t>(90 + i / 10)));
      rig.feed(s);
    }
    return rig.out.count;
  };
  EXPECT_EQ(run(0.02), 0U);
  EXPECT_EQ(run(0.0), 1U);
}

TEST(VisionPipelineLighting, OtsuCeilingKeepsTheWeakerOfTwoObjects) {
  // Otsu on a frame with a high- and a low-contrast object splits between them and drops the
  // weak one (the crate at 30 against a split at 32); the ceiling keeps both.
  const auto run = [](double ceiling) {
    auto p = Rig::small_learning();
    p.otsu_ceiling = ceiling;
    Rig rig(p, test::default_camera(kW, kH), 3.0);
    rig.learn(test::empty_scene(90));
    const auto b = rig.below();
    auto s = test::empty_scene(90);
    s.add(mat_on_floor(b.x - 0.3, b.y, 0.3, 0.3, 130));  // contrast 40
    s.add(mat_on_floor(b.x + 0.3, b.y, 0.4, 0.4, 250));  // contrast 160
    rig.feed(s);
    return rig.out.count;
  };
  EXPECT_EQ(run(camera::CameraParams{}.otsu_ceiling), 2U);
  EXPECT_EQ(run(254.0), 1U);
}
