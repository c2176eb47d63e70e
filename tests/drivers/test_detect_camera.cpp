// `cellguard detect --camera` end to end: the real executable on real frames (CDnet highway)
// and on rendered frames with known ground truth; output format, one line per input frame in
// order, masks named by the input numbering; bad input -> stderr + non-zero exit, never a
// crash or a hang (SR-01 bad input; SR-09 invalid arguments).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "camera_test_util.hpp"
#include "cellguard/sim/camera_renderer.hpp"

using namespace cellguard;
using nlohmann::json;

namespace {

struct DetectRun {
  int exit_code{-1};
  std::vector<std::string> lines;
  std::string err;
};

DetectRun run_detect(const std::string& args, const std::string& scratch) {
  DetectRun r;
  const std::string err_file = scratch + "/stderr.txt";
  const std::string cmd = std::string("timeout 120 '") + CELLGUARD_EXE + "' detect " + args + " 2>'" + err_file + "'";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    return r;
  }
  std::string cur;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) {
    cur += buf;
    if (!cur.empty() && cur.back() == '\n') {
      cur.pop_back();
      r.lines.push_back(cur);
      cur.clear();
    }
  }
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

std::string cdnet() {
  const char* d = std::getenv("CELLGUARD_SHARED_DATA");
  return d != nullptr ? std::string(d) + "/cdnet-highway" : std::string();
}

void expect_line_format(const json& j) {
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.size(), 4U) << j.dump();  // exactly seq, stamp_ns, threshold, obstacles
  ASSERT_TRUE(j.contains("seq") && j["seq"].is_number_unsigned());
  ASSERT_TRUE(j.contains("stamp_ns") && j["stamp_ns"].is_number_integer());
  ASSERT_TRUE(j.contains("threshold") && j["threshold"].is_number());
  ASSERT_TRUE(j.contains("obstacles") && j["obstacles"].is_array());
  for (const auto& o : j["obstacles"]) {
    ASSERT_EQ(o.size(), 3U);
    for (const char* k : {"x", "y", "w", "h"}) {
      ASSERT_TRUE(o["px"][k].is_number_integer()) << k;
    }
    for (const char* k : {"x", "y", "L", "W"}) {
      ASSERT_TRUE(o["world"][k].is_number()) << k;
    }
    ASSERT_TRUE(o["area_px"].is_number_integer());
  }
}

}  // namespace

TEST(DetectCamera, CdnetFramesOneLinePerFrameAndMasksByInputNumber) {
  const std::string dir = cdnet();
  if (dir.empty() || !std::ifstream(dir + "/input/in000001.jpg")) {
    FAIL() << "CDnet highway data not found under $CELLGUARD_SHARED_DATA: a data test must not pass without its data";
  }
  // A 40-frame excerpt (frames 1-40) through symlinks, to keep the test short.
  const auto scratch = test::scratch_dir("detect_cdnet");
  ASSERT_EQ(std::system(("mkdir -p '" + scratch + "/in' '" + scratch + "/masks'").c_str()), 0);
  for (int n = 1; n <= 40; ++n) {
    char name[32];
    std::snprintf(name, sizeof(name), "/in%06d.jpg", n);
    ASSERT_EQ(std::system(("ln -s '" + dir + "/input" + name + "' '" + scratch + "/in" + name + "'").c_str()), 0);
  }
  const DetectRun r = run_detect("--camera '" + scratch + "/in/in%06d.jpg' --masks-out '" + scratch + "/masks'", scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 40U) << r.err;
  std::uint64_t prev_seq = 0;
  std::int64_t prev_stamp = -1;
  int with_obstacles = 0;
  for (std::size_t i = 0; i < r.lines.size(); ++i) {
    const json j = json::parse(r.lines[i]);
    expect_line_format(j);
    EXPECT_GT(j["seq"].get<std::uint64_t>(), prev_seq);
    EXPECT_GT(j["stamp_ns"].get<std::int64_t>(), prev_stamp);
    prev_seq = j["seq"];
    prev_stamp = j["stamp_ns"];
    if (i < 30) {  // default N = 30: learning, threshold 0, nothing reported
      EXPECT_EQ(j["threshold"].get<double>(), 0.0) << i;
      EXPECT_TRUE(j["obstacles"].empty()) << i;
    } else {
      EXPECT_GE(j["threshold"].get<double>(), 25.0) << i;  // Otsu with its default floor
      with_obstacles += j["obstacles"].empty() ? 0 : 1;
    }
  }
  EXPECT_GT(with_obstacles, 0);  // cars pass in frames 31-40
  for (int n = 1; n <= 40; ++n) {
    char name[32];
    std::snprintf(name, sizeof(name), "/mask%06d.png", n);
    const cv::Mat m = cv::imread(scratch + "/masks" + name, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << name;
    EXPECT_EQ(m.size(), cv::Size(320, 240));
    EXPECT_EQ(m.type(), CV_8UC1);
    EXPECT_EQ(cv::countNonZero((m != 0) & (m != 255)), 0) << name;
    if (n <= 30) {
      EXPECT_EQ(cv::countNonZero(m), 0) << name;
    }
  }
  EXPECT_FALSE(std::ifstream(scratch + "/masks/mask000000.png").good());
  EXPECT_FALSE(std::ifstream(scratch + "/masks/mask000041.png").good());
}

// Rendered frames with the documented default calibration: detect's world coordinates must
// land on the object (the default calibration is scaled to the frame size).
TEST(DetectCamera, RenderedFramesGiveTheObjectsWorldPosition) {
  const auto scratch = test::scratch_dir("detect_synth");
  const auto cam = test::default_camera(640, 480);
  sim::CameraRenderer r;
  sim::CameraRenderOptions ro;
  ro.noise_sigma = 2.0;
  ASSERT_TRUE(r.init(cam, ro).ok());
  const auto b = test::below_camera(cam);
  const double cx = b.x - 0.2;
  const double cy = b.y + 0.35;
  cv::Mat img;
  for (int n = 1; n <= 35; ++n) {
    auto scene = test::empty_scene(90);
    if (n > 30) {
      scene.add(sim::Box{{cx - 0.1, cy - 0.15, 0.0}, {cx + 0.1, cy + 0.15, 0.005}, sim::grey(210)});
    }
    r.render(scene, img);
    char name[32];
    std::snprintf(name, sizeof(name), "/f%04d.png", n);
    ASSERT_TRUE(cv::imwrite(scratch + name, img));
  }
  const DetectRun run = run_detect("--camera '" + scratch + "/f%04d.png'", scratch);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_EQ(run.lines.size(), 35U);
  for (std::size_t i = 30; i < 35; ++i) {
    const json j = json::parse(run.lines[i]);
    ASSERT_EQ(j["obstacles"].size(), 1U) << run.lines[i];
    const auto& w = j["obstacles"][0]["world"];
    EXPECT_NEAR(w["x"].get<double>(), cx, 0.015);
    EXPECT_NEAR(w["y"].get<double>(), cy, 0.015);
    EXPECT_NEAR(w["L"].get<double>(), 0.2, 0.02);
    EXPECT_NEAR(w["W"].get<double>(), 0.3, 0.02);
  }
}

TEST(DetectCamera, BadInputIsAnErrorOnStderrWithNonZeroExit) {
  const auto scratch = test::scratch_dir("detect_bad");
  // Image pattern matching nothing.
  DetectRun r = run_detect("--camera '" + scratch + "/none%06d.jpg'", scratch);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.lines.empty());
  EXPECT_NE(r.err.find("matches no file"), std::string::npos) << r.err;
  // Missing video.
  r = run_detect("--camera '" + scratch + "/missing.avi'", scratch);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  // Corrupt video.
  {
    std::ofstream f(scratch + "/bad.avi", std::ios::binary);
    for (int i = 0; i < 100000; ++i) {
      f.put(static_cast<char>((i * 37) & 0xFF));
    }
  }
  r = run_detect("--camera '" + scratch + "/bad.avi'", scratch);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.lines.empty());
  EXPECT_FALSE(r.err.empty());
  // Unsafe pattern.
  r = run_detect("--camera '" + scratch + "/x%s.jpg'", scratch);
  EXPECT_EQ(r.exit_code, 2);
  // Neither or both sources.
  r = run_detect("", scratch);
  EXPECT_EQ(r.exit_code, 2);
  r = run_detect("--camera a.avi --kinect-dump d", scratch);
  EXPECT_EQ(r.exit_code, 2);
  // A corrupt image in the middle: the frames before it are printed, then an error.
  for (int n = 1; n <= 3; ++n) {
    char name[32];
    std::snprintf(name, sizeof(name), "/s%02d.png", n);
    if (n == 3) {
      std::ofstream(scratch + name) << "not a png";
    } else {
      ASSERT_TRUE(cv::imwrite(scratch + name, cv::Mat(48, 64, CV_8UC1, cv::Scalar(n))));
    }
  }
  r = run_detect("--camera '" + scratch + "/s%02d.png'", scratch);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.lines.size(), 2U);
  EXPECT_NE(r.err.find("frame 3"), std::string::npos) << r.err;
  // A frame of another size in the middle.
  ASSERT_TRUE(cv::imwrite(scratch + "/s03.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(3))));
  r = run_detect("--camera '" + scratch + "/s%02d.png'", scratch);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.lines.size(), 2U);
  EXPECT_NE(r.err.find("bad frame"), std::string::npos) << r.err;
}
