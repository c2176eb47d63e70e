// Global vision on real data nobody here made: CDnet 2014 baseline/highway (frames 1-900),
// scored as CDnet scores (only ground-truth pixels 0 and 255, inside ROI.bmp, frames of
// temporalROI.txt), side by side with OpenCV's MOG2 on the same frames in the same run.
//
// The sequence has cars from its first frame, and the paper's background is the mean of N
// frames (eq. 4). We keep the mean, and choose its frames: N = 100 frames taken every 4th of
// frames 1-400 (skip 0, stride 4), i.e. spread over 13 s of traffic so each passing car is a
// small share of the mean at any pixel, all before the scored range (470-900). This choice
// does not depend on any window of the sequence being empty (a 30-frame window just before
// the scored range, 440-469, holds traffic and scores F 0.64; see ParameterSweep).
// Pipeline: pyramid_levels 0 (the frames are only 320x240), fixed threshold 25, 3x3 opening,
// min area 30 px. Measured here: precision 0.985, recall 0.761, F 0.859 with the background upkeep
// (learned once, before issue 15: 0.897 / 0.724 / 0.802; MOG2 defaults: F 0.64).
// Floors asserted: F >= 0.75, precision >= 0.85, recall >= 0.68, and better than MOG2's F in
// the same run: ~0.05 under the measurement, so a regression (threshold, opening, mask
// scaling, background averaging) fails while harmless changes pass. The default policy, Otsu
// with floor, is also run and printed (no floor asserted): on dense traffic Otsu's split lands
// between car brightness levels and recall drops to ~0.48; see drivers/camera/README.md.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/background_segm.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "camera_test_util.hpp"
#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/frame_source.hpp"

using namespace cellguard;

namespace {

struct Score {
  double tp{0};
  double fp{0};
  double fn{0};
  double tn{0};
  void add(const cv::Mat& fg, const cv::Mat& gt, const cv::Mat& roi) {
    for (int y = 0; y < gt.rows; ++y) {
      const auto* g = gt.ptr<std::uint8_t>(y);
      const auto* f = fg.ptr<std::uint8_t>(y);
      const auto* r = roi.ptr<std::uint8_t>(y);
      for (int x = 0; x < gt.cols; ++x) {
        if (r[x] == 0 || (g[x] != 0 && g[x] != 255)) {
          continue;
        }
        const bool pos = f[x] == 255;
        if (g[x] == 255) {
          (pos ? tp : fn) += 1;
        } else {
          (pos ? fp : tn) += 1;
        }
      }
    }
  }
  [[nodiscard]] double precision() const { return tp / (tp + fp); }
  [[nodiscard]] double recall() const { return tp / (tp + fn); }
  [[nodiscard]] double f() const { return 2 * precision() * recall() / (precision() + recall()); }
};

std::string data_dir() {
  const char* d = std::getenv("CELLGUARD_SHARED_DATA");
  return d != nullptr ? std::string(d) + "/cdnet-highway" : std::string();
}

struct RunResult {
  Score ours;
  Score mog2;
  int frames{0};
  int scored{0};
  int blind{0};  // frames flagged kObstacleLearning after learning (lighting unknown: a stop)
  driver_common::DriverReason end_reason{driver_common::DriverReason::kNone};
};

// Runs the real driver code (image-sequence source -> CameraDriver::step -> final mask) over
// the whole sequence and scores every frame of the temporal ROI; MOG2 on the same frames.
void run_sequence(const std::string& dir, const camera::CameraParams& p, const cv::Mat& roi, int first, int last,
                  bool with_mog2, RunResult& res) {
  std::string err;
  auto src = camera::make_frame_source(dir + "/input/in%06d.jpg", {}, err);
  ASSERT_NE(src, nullptr) << err;
  const auto calib = camera::default_calibration(roi.cols, roi.rows);
  core::CameraModel cam;
  ASSERT_TRUE(cam.init(calib.intrinsics, calib.camera_from_world).ok());
  struct Sink final : driver_common::RecordSink<core::ObstacleFrame> {
    bool try_push(const core::ObstacleFrame&) noexcept override { return true; }
  } sink;
  driver_common::DriverStatus status;
  camera::CameraDriver driver;
  ASSERT_TRUE(driver.init(p, cam, std::move(src), sink, status).ok());
  auto mog2 = cv::createBackgroundSubtractorMOG2();  // OpenCV defaults: history 500, var 16, shadows
  cv::Mat mask;
  cv::Mat mog_mask;
  for (;;) {
    const auto r = driver.step();
    if (r == camera::StepResult::kEnded) {
      break;
    }
    if (r != camera::StepResult::kProcessed) {
      continue;
    }
    const auto& frame = driver.last_frame();
    ASSERT_FALSE(frame.image.empty()) << frame.index;
    ASSERT_EQ(driver.last_record().flags & core::kObstacleFrameBad, 0U) << frame.index;
    ++res.frames;
    EXPECT_EQ(frame.index, static_cast<std::uint64_t>(res.frames));  // input numbering from 1
    driver.pipeline().final_mask(mask);
    if (with_mog2) {
      mog2->apply(frame.image, mog_mask);
    }
    const int n = static_cast<int>(frame.index);
    if (n < first || n > last) {
      continue;
    }
    ASSERT_FALSE(driver.pipeline().learning());
    if ((driver.last_record().flags & core::kObstacleLearning) != 0U) {
      ++res.blind;
    }
    char name[64];
    std::snprintf(name, sizeof(name), "/groundtruth/gt%06d.png", n);
    const cv::Mat gt = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gt.empty()) << name;
    ASSERT_EQ(gt.size(), mask.size());
    res.ours.add(mask, gt, roi);
    if (with_mog2) {
      res.mog2.add(mog_mask, gt, roi);  // MOG2: 255 foreground, 127 shadow (= not foreground), 0
    }
    ++res.scored;
  }
  res.end_reason = status.reason();
}

camera::CameraParams chosen_params() {
  camera::CameraParams p;
  p.pyramid_levels = 0;
  p.background_frames = 100;
  p.background_skip = 0;
  p.background_stride = 4;
  p.threshold_policy = camera::ThresholdPolicy::kFixed;
  p.fixed_threshold = 25.0;
  p.morph_kernel_px = 3;
  p.morph_iterations = 1;
  p.min_area_px = 30;
  return p;
}

}  // namespace

TEST(CdnetHighway, MeanBackgroundPipelineVsMog2) {
  const std::string dir = data_dir();
  if (dir.empty() || !std::ifstream(dir + "/temporalROI.txt")) {
    FAIL() << "CDnet highway data not found under $CELLGUARD_SHARED_DATA (a data test must not pass without its data) (" << dir << ")";
  }
  int first = 0;
  int last = 0;
  {
    std::ifstream t(dir + "/temporalROI.txt");
    ASSERT_TRUE(t >> first >> last);
    ASSERT_GE(first, 1);
    ASSERT_GE(last, first);
  }
  const cv::Mat roi = cv::imread(dir + "/ROI.bmp", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(roi.empty());

  const camera::CameraParams p = chosen_params();
  ASSERT_TRUE(p.validate().ok());
  RunResult res;
  run_sequence(dir, p, roi, first, last, true, res);
  if (HasFatalFailure()) {
    return;
  }
  const Score& ours = res.ours;
  const Score& theirs = res.mog2;
  const int scored = res.scored;
  EXPECT_EQ(res.end_reason, driver_common::DriverReason::kEndOfStream);
  EXPECT_EQ(res.frames, last);  // every input frame processed
  EXPECT_EQ(scored, last - first + 1);
  std::printf("CDnet baseline/highway, frames %d-%d, %d scored frames\n", first, last, scored);
  std::printf("  %-34s precision %.4f  recall %.4f  F %.4f\n", "cellguard (mean N=100/4, fixed 25)",
              ours.precision(), ours.recall(), ours.f());
  std::printf("  %-34s precision %.4f  recall %.4f  F %.4f\n", "OpenCV MOG2 (defaults)", theirs.precision(),
              theirs.recall(), theirs.f());
  RecordProperty("cellguard_f", std::to_string(ours.f()));
  RecordProperty("mog2_f", std::to_string(theirs.f()));
  EXPECT_GE(ours.precision(), 0.85);
  EXPECT_GE(ours.recall(), 0.68);
  EXPECT_GE(ours.f(), 0.75);
  EXPECT_GT(ours.f(), theirs.f());

  auto po = p;
  po.threshold_policy = camera::ThresholdPolicy::kOtsu;
  po.otsu_floor = 25.0;
  RunResult otsu;
  run_sequence(dir, po, roi, first, last, false, otsu);
  std::printf("  %-34s precision %.4f  recall %.4f  F %.4f\n", "cellguard, otsu>=25 (default policy)",
              otsu.ours.precision(), otsu.ours.recall(), otsu.ours.f());
  EXPECT_EQ(otsu.scored, scored);
}


// The acceptance (issue 15 item 3): `cellguard detect --camera` without --config runs
// CameraParams{} with the default calibration scaled to the input; no tuning for this sequence.
// Before issue 15's upkeep (learned once, Otsu >= 25, no ceiling): P 0.943, R 0.394, F 0.555
// against MOG2's 0.642 (reproduce: camera.background.update_rate 0, camera.lighting.compensate
// false, camera.threshold.otsu_ceiling 254). Measured with the shipped defaults: P 0.932,
// R 0.624, F 0.748. The defaults must beat MOG2 with its defaults, side by side in this run, and
// no frame of this sequence (no lighting change in it) may be blind.
TEST(CdnetHighway, ShippedDefaultsBeatMog2) {
  const std::string dir = data_dir();
  if (dir.empty() || !std::ifstream(dir + "/temporalROI.txt")) {
    FAIL() << "CDnet highway data not found under $CELLGUARD_SHARED_DATA (" << dir << ")";
  }
  int first = 0;
  int last = 0;
  {
    std::ifstream t(dir + "/temporalROI.txt");
    ASSERT_TRUE(t >> first >> last);
  }
  const cv::Mat roi = cv::imread(dir + "/ROI.bmp", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(roi.empty());
  const camera::CameraParams p{};
  ASSERT_TRUE(p.validate().ok());
  RunResult res;
  run_sequence(dir, p, roi, first, last, true, res);
  if (HasFatalFailure()) {
    return;
  }
  std::printf("CDnet baseline/highway, frames %d-%d, shipped defaults (no --config)\n", first, last);
  std::printf("  %-34s precision %.4f  recall %.4f  F %.4f  blind frames %d\n", "cellguard defaults",
              res.ours.precision(), res.ours.recall(), res.ours.f(), res.blind);
  std::printf("  %-34s precision %.4f  recall %.4f  F %.4f\n", "OpenCV MOG2 (defaults)", res.mog2.precision(),
              res.mog2.recall(), res.mog2.f());
  RecordProperty("defaults_f", std::to_string(res.ours.f()));
  RecordProperty("mog2_f", std::to_string(res.mog2.f()));
  EXPECT_EQ(res.scored, last - first + 1);
  EXPECT_EQ(res.blind, 0);
  EXPECT_GT(res.ours.f(), res.mog2.f());
}
