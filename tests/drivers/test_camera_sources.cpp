// Frame sources (drivers/camera): image sequences, video files, devices, GStreamer strings,
// shared memory, synthetic; and calibration files. Bad input of every kind -> a clear error
// or a bad (empty) frame the pipeline flags; never a crash or a hang (SR-01, SR-09).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <fstream>

#include "camera_test_util.hpp"
#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/frame_source.hpp"
#include "cellguard/camera/synthetic_source.hpp"
#include "cellguard/driver_common/shm_frames.hpp"

using namespace cellguard;
using camera::GrabStatus;

namespace {
void write_garbage(const std::string& path, std::size_t n) {
  std::ofstream f(path, std::ios::binary);
  for (std::size_t i = 0; i < n; ++i) {
    f.put(static_cast<char>((i * 131 + 7) & 0xFF));
  }
}
std::unique_ptr<camera::FrameSource> make(const std::string& spec) {
  std::string err;
  auto s = camera::make_frame_source(spec, {}, err);
  EXPECT_NE(s, nullptr) << spec << ": " << err;
  return s;
}
}  // namespace

TEST(FrameSources, SpecStringsChooseTheRightSource) {
  EXPECT_EQ(make("shm:cam0")->describe(), "shm:cam0");
  EXPECT_EQ(make("0")->describe(), "v4l2:0");
  EXPECT_EQ(make("/dev/video3")->describe(), "v4l2:/dev/video3");
  EXPECT_EQ(make("v4l2:/dev/video1")->describe(), "v4l2:/dev/video1");
  EXPECT_EQ(make("gst:videotestsrc ! appsink")->describe(), "gst:videotestsrc ! appsink");
  EXPECT_EQ(make("videotestsrc ! appsink")->describe(), "gst:videotestsrc ! appsink");
  EXPECT_EQ(make("/data/in%06d.jpg")->describe(), "images:/data/in%06d.jpg");
  EXPECT_EQ(make("/data/run.avi")->describe(), "file:/data/run.avi");
  EXPECT_TRUE(make("shm:cam0")->live());
  EXPECT_FALSE(make("/data/run.avi")->live());
  std::string err;
  EXPECT_EQ(camera::make_frame_source("", {}, err), nullptr);
  EXPECT_EQ(camera::make_frame_source("shm:", {}, err), nullptr);
}

TEST(FrameSources, BadImagePatternsAreRejectedBeforeUse) {
  for (const char* bad : {"in%s.png", "in%d_%d.png", "in%n.png", "in%123d.png", "in%", "noconversion%%.png"}) {
    std::string err;
    EXPECT_EQ(camera::make_image_sequence_source(bad, {}, err), nullptr) << bad;
    EXPECT_FALSE(err.empty()) << bad;
  }
}

TEST(FrameSources, ImagePatternMatchingNothingIsAClearError) {
  const auto dir = test::scratch_dir("nomatch");
  auto s = make(dir + "/in%06d.jpg");
  EXPECT_FALSE(s->open());
  EXPECT_NE(std::string(s->error()).find("matches no file"), std::string::npos) << s->error();
}

TEST(FrameSources, ImageSequenceKeepsTheInputNumberingAndEnds) {
  const auto dir = test::scratch_dir("seq");
  for (int n = 5; n <= 7; ++n) {
    cv::Mat img(48, 64, CV_8UC1, cv::Scalar(n * 10));
    char name[64];
    std::snprintf(name, sizeof(name), "/f%03d.png", n);
    ASSERT_TRUE(cv::imwrite(dir + name, img));
  }
  camera::SourceOptions opt;
  opt.recording_fps = 10.0;
  std::string err;
  auto s = camera::make_frame_source(dir + "/f%03d.png", opt, err);
  ASSERT_TRUE(s->open()) << s->error();
  camera::Frame f;
  for (int n = 5; n <= 7; ++n) {
    ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
    EXPECT_EQ(f.index, static_cast<std::uint64_t>(n));
    EXPECT_EQ(f.stamp_ns, (n - 5) * 100'000'000LL);
    EXPECT_EQ(f.image.at<std::uint8_t>(0, 0), n * 10);
  }
  EXPECT_EQ(s->grab(f), GrabStatus::kEnd);
}

TEST(FrameSources, CorruptImageInASequenceIsAnEmptyFrameWithAReason) {
  const auto dir = test::scratch_dir("corruptimg");
  ASSERT_TRUE(cv::imwrite(dir + "/in000001.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
  write_garbage(dir + "/in000002.jpg", 5000);
  { std::ofstream(dir + "/in000003.jpg"); }  // zero bytes
  auto s = make(dir + "/in%06d.jpg");
  ASSERT_TRUE(s->open());
  camera::Frame f;
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  EXPECT_FALSE(f.image.empty());
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  EXPECT_TRUE(f.image.empty());
  EXPECT_EQ(f.index, 2U);
  EXPECT_NE(std::string(s->error()).find("unreadable"), std::string::npos);
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  EXPECT_TRUE(f.image.empty());
  EXPECT_EQ(s->grab(f), GrabStatus::kEnd);
}

TEST(FrameSources, MissingVideoFileIsAClearError) {
  auto s = make("/nonexistent/dir/video.avi");
  EXPECT_FALSE(s->open());
  EXPECT_STREQ(s->error(), "no such file");
}

TEST(FrameSources, CorruptVideoFileFailsCleanly) {
  const auto dir = test::scratch_dir("corruptvid");
  write_garbage(dir + "/bad.avi", 200000);
  write_garbage(dir + "/bad.mp4", 100);
  for (const char* name : {"/bad.avi", "/bad.mp4"}) {
    auto s = make(dir + name);
    if (!s->open()) {
      EXPECT_NE(s->error()[0], '\0');
      continue;
    }
    camera::Frame f;
    EXPECT_EQ(s->grab(f), GrabStatus::kError) << name;  // opened but nothing decodes
    EXPECT_NE(s->error()[0], '\0');
  }
}

TEST(FrameSources, VideoFileRoundTrip) {
  const auto dir = test::scratch_dir("video");
  const std::string path = dir + "/clip.avi";
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(64, 48), true);
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 5; ++i) {
      w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * i, 40 * i, 40 * i)));
    }
  }
  auto s = make(path);
  ASSERT_TRUE(s->open()) << s->error();
  camera::Frame f;
  for (int i = 1; i <= 5; ++i) {
    ASSERT_EQ(s->grab(f), GrabStatus::kFrame) << i;
    EXPECT_EQ(f.index, static_cast<std::uint64_t>(i));
    EXPECT_EQ(f.stamp_ns, (i - 1) * 40'000'000LL);  // from the file's 25 fps
    EXPECT_EQ(f.image.size(), cv::Size(64, 48));
    EXPECT_NEAR(cv::mean(f.image)[0], 40.0 * (i - 1), 3.0);
  }
  EXPECT_EQ(s->grab(f), GrabStatus::kEnd);
}

TEST(FrameSources, AbsentDeviceAndBrokenPipelineFailToOpenWithoutCrashing) {
  auto dev = make("/dev/video97");
  EXPECT_FALSE(dev->open());
  EXPECT_NE(dev->error()[0], '\0');
  camera::Frame f;
  EXPECT_EQ(dev->grab(f), GrabStatus::kError);  // grabbing a closed device is an error, not UB
  auto gst = make("gst:no_such_element_xyz ! appsink");
  EXPECT_FALSE(gst->open());
}

// A real GStreamer pipeline through OpenCV's CAP_GSTREAMER (needs gstreamer1.0-plugins-base,
// installed by toolchain/setup.sh): frames arrive with the live-source numbering and stamps.
TEST(FrameSources, GStreamerPipelineDeliversFrames) {
  auto s = make("gst:videotestsrc num-buffers=5 pattern=gradient ! video/x-raw,format=BGR,width=64,height=48 ! appsink");
  ASSERT_TRUE(s->open()) << s->error();
  EXPECT_TRUE(s->live());
  camera::Frame f;
  std::int64_t prev = 0;
  int frames = 0;
  for (int i = 0; i < 10; ++i) {
    const auto g = s->grab(f);
    if (g != GrabStatus::kFrame) {
      EXPECT_EQ(g, GrabStatus::kError);  // a live source that stops is "lost", reopened by the driver
      break;
    }
    ++frames;
    EXPECT_EQ(f.index, static_cast<std::uint64_t>(frames));
    EXPECT_EQ(f.image.size(), cv::Size(64, 48));
    EXPECT_EQ(f.image.type(), CV_8UC3);
    EXPECT_GE(f.stamp_ns, prev);
    prev = f.stamp_ns;
  }
  EXPECT_EQ(frames, 5);
}

TEST(FrameSources, SharedMemorySourceReadsFramesAndFlagsBadOnes) {
  const auto name = test::unique_name("shmsrc");
  driver_common::ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 2, 64 * 48 * 3), driver_common::ShmError::kOk);
  camera::SourceOptions opt;
  opt.poll_timeout_ns = 20'000'000;
  std::string err;
  auto s = camera::make_frame_source("shm:" + name, opt, err);
  ASSERT_TRUE(s->open()) << s->error();
  camera::Frame f;
  EXPECT_EQ(s->grab(f), GrabStatus::kNoFrame);  // nothing written: returns after the poll time
  cv::Mat img(48, 64, CV_8UC1, cv::Scalar(77));
  ASSERT_EQ(w.write({64, 48, driver_common::PixelFormat::kGray8, 555, 0}, img.data, img.total()),
            driver_common::ShmError::kOk);
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  EXPECT_EQ(f.stamp_ns, 555);
  EXPECT_EQ(f.index, 1U);
  EXPECT_EQ(f.image.type(), CV_8UC1);
  EXPECT_EQ(f.image.at<std::uint8_t>(47, 63), 77);
  EXPECT_EQ(s->grab(f), GrabStatus::kNoFrame);  // same frame is not delivered twice
  std::vector<std::uint16_t> depth(64 * 48, 1000);
  ASSERT_EQ(w.write({64, 48, driver_common::PixelFormat::kDepthMm, 556, 0}, depth.data(), depth.size() * 2),
            driver_common::ShmError::kOk);
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  EXPECT_TRUE(f.image.empty());  // a depth frame on the camera segment is a bad frame
  cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_EQ(w.write({64, 48, driver_common::PixelFormat::kBgr8, 557, 0}, bgr.data, bgr.total() * 3),
            driver_common::ShmError::kOk);
  ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
  ASSERT_EQ(f.image.type(), CV_8UC3);
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0)[2], 3);
  auto missing = make("shm:" + test::unique_name("absent"));
  EXPECT_FALSE(missing->open());
}

TEST(FrameSources, SyntheticSourceRendersTheScenesItIsGiven) {
  const auto cam = test::default_camera(160, 120);
  camera::SyntheticOptions opt;
  opt.real_time = false;
  opt.fps = 20.0;
  opt.start_stamp_ns = 1'000;
  auto s = camera::make_synthetic_source(
      cam,
      [](std::int64_t, std::uint64_t index, sim::Scene& scene) {
        scene.floor_colour = sim::grey(static_cast<std::uint8_t>(10 * index));
        return index <= 3;
      },
      opt);
  ASSERT_TRUE(s->open()) << s->error();
  camera::Frame f;
  for (std::uint64_t i = 1; i <= 3; ++i) {
    ASSERT_EQ(s->grab(f), GrabStatus::kFrame);
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.stamp_ns, 1'000 + static_cast<std::int64_t>(i - 1) * 50'000'000);
    EXPECT_EQ(f.image.at<std::uint8_t>(60, 80), 10 * i);
  }
  EXPECT_EQ(s->grab(f), GrabStatus::kEnd);
  auto nofn = camera::make_synthetic_source(cam, nullptr, opt);
  EXPECT_FALSE(nofn->open());
}

TEST(Calibration, DefaultIsThePaperPoseInAZUpWorld) {
  const auto c = camera::default_calibration(320, 240);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 275.0);
  EXPECT_DOUBLE_EQ(c.intrinsics.cx, 159.5);
  core::CameraModel m;
  ASSERT_TRUE(m.init(c.intrinsics, c.camera_from_world).ok());
  EXPECT_NEAR(m.center_world().z(), 1.8, 1e-12);  // 1.8 m above the floor, as eq. 3
  // Looking down: the principal point's ray points along -z.
  const auto ray = m.pixel_ray_world({c.intrinsics.cx, c.intrinsics.cy});
  ASSERT_TRUE(ray.has_value());
  EXPECT_NEAR(ray->z(), -1.0, 1e-12);
  // The paper's eq. 1-2 (undistorted, straight down) agree with the general back-projection.
  const auto hit = m.pixel_to_plane({200.0, 100.0}, 0.0);
  ASSERT_TRUE(hit.has_value());
  const auto xy = core::paper_pixel_to_plane(200.0, 100.0, c.intrinsics.cx, c.intrinsics.cy, c.intrinsics.fx,
                                             c.intrinsics.fy, 1.8);
  // Camera x_c = world y, y_c = world x (R of eq. 3 with the z flip).
  EXPECT_NEAR(hit->point_m.y - m.center_world().y(), xy.x(), 1e-9);
  EXPECT_NEAR(hit->point_m.x - m.center_world().x(), xy.y(), 1e-9);
}
