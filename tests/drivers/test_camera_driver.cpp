// The camera driver thread (drivers/camera): health, recovery and counting with real
// sources (synthetic renderer, shared memory written by another thread) and with scripted
// sources that fail the way devices do. SR-01: a lost, frozen, empty or stalled camera must
// show as unhealthy (the loop then stops the robot), and the driver keeps trying to recover.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <thread>

#include "camera_test_util.hpp"
#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/camera/synthetic_source.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/sim/camera_renderer.hpp"

using namespace cellguard;
using driver_common::DriverHealth;
using driver_common::DriverReason;
using driver_common::DriverStatus;

namespace {

constexpr int kW = 320;
constexpr int kH = 240;

// Thread-safe bounded sink (the app uses rt's SPSC ring; here a mutex is fine).
class TestSink final : public driver_common::RecordSink<core::ObstacleFrame> {
 public:
  explicit TestSink(std::size_t capacity = 100000) : capacity_(capacity) {}
  bool try_push(const core::ObstacleFrame& f) noexcept override {
    std::lock_guard<std::mutex> lk(m_);
    if (q_.size() >= capacity_) {
      return false;
    }
    q_.push_back(f);
    return true;
  }
  std::deque<core::ObstacleFrame> take() {
    std::lock_guard<std::mutex> lk(m_);
    return std::exchange(q_, {});
  }

 private:
  std::mutex m_;
  std::deque<core::ObstacleFrame> q_;
  std::size_t capacity_;
};

camera::CameraParams fast_params() {
  camera::CameraParams p;
  p.background_frames = 3;
  p.stall_timeout_ns = 100'000'000;
  p.reopen_backoff_min_ns = 5'000'000;
  p.reopen_backoff_max_ns = 40'000'000;
  return p;
}

template <class Pred>
bool wait_for(Pred pred, int timeout_ms = 5000) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(timeout_ms)) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A device as the driver sees it, with scripted failures. Everything it reads is under a
// mutex because the test thread changes the script while the driver thread grabs.
class ScriptedSource final : public camera::FrameSource {
 public:
  enum class Mode { kGood, kEmpty, kFrozen, kReadError, kNothing, kHalfDark };
  explicit ScriptedSource(const core::CameraModel& cam) {
    sim::CameraRenderOptions ro;
    ro.noise_sigma = 2.0;
    EXPECT_TRUE(renderer_.init(cam, ro).ok());
    scene_.floor_colour = sim::grey(90);
  }
  void set_mode(Mode m) {
    std::lock_guard<std::mutex> lk(m_);
    mode_ = m;
  }
  void set_open_failures(int n) {
    std::lock_guard<std::mutex> lk(m_);
    open_failures_ = n;
  }
  int opens() {
    std::lock_guard<std::mutex> lk(m_);
    return opens_;
  }
  bool open() override {
    std::lock_guard<std::mutex> lk(m_);
    ++opens_;
    if (open_failures_ > 0) {
      --open_failures_;
      set_error("scripted open failure");
      return false;
    }
    return true;
  }
  void close() override {}
  camera::GrabStatus grab(camera::Frame& out) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::lock_guard<std::mutex> lk(m_);
    out.stamp_ns = rt::monotonic_now_ns();
    out.index = ++index_;
    switch (mode_) {
      case Mode::kGood:
        renderer_.render(scene_, out.image);
        last_ = out.image.clone();
        return camera::GrabStatus::kFrame;
      case Mode::kEmpty:
        out.image.release();
        return camera::GrabStatus::kFrame;
      case Mode::kFrozen:
        if (last_.empty()) {
          renderer_.render(scene_, last_);
        }
        last_.copyTo(out.image);
        return camera::GrabStatus::kFrame;
      case Mode::kReadError:
        set_error("scripted read failure");
        return camera::GrabStatus::kError;
      case Mode::kNothing:
        return camera::GrabStatus::kNoFrame;
      case Mode::kHalfDark: {  // one of the lights off over the left half: no global gain explains it
        renderer_.render(scene_, out.image);
        cv::Mat left = out.image(cv::Rect(0, 0, out.image.cols / 2, out.image.rows));
        left.convertTo(left, -1, 0.5);
        return camera::GrabStatus::kFrame;
      }
    }
    return camera::GrabStatus::kError;
  }
  [[nodiscard]] bool live() const override { return true; }
  [[nodiscard]] const std::string& describe() const override { return name_; }

 private:
  std::mutex m_;
  Mode mode_{Mode::kGood};
  int open_failures_{0};
  int opens_{0};
  std::uint64_t index_{0};
  sim::CameraRenderer renderer_;
  sim::Scene scene_{};
  cv::Mat last_;
  std::string name_{"scripted"};
};

struct ScriptedRig {
  core::CameraModel cam{test::default_camera(kW, kH)};
  TestSink sink;
  DriverStatus status;
  camera::CameraDriver driver;
  ScriptedSource* src{nullptr};
  explicit ScriptedRig(camera::CameraParams p = fast_params()) {
    auto s = std::make_unique<ScriptedSource>(cam);
    src = s.get();
    const auto st = driver.init(p, cam, std::move(s), sink, status);
    EXPECT_TRUE(st.ok()) << st.field << ": " << st.reason;
  }
  bool wait_health(DriverHealth h, DriverReason r, int ms = 5000) {
    return wait_for([&] { return status.health() == h && status.reason() == r; }, ms);
  }
};

}  // namespace

TEST(CameraDriver, SyntheticCameraLearnsThenReportsObstaclesInOrder_SR01) {
  const auto cam = test::default_camera(kW, kH);
  camera::SyntheticOptions so;
  so.fps = 200.0;
  so.render.noise_sigma = 2.0;
  const auto below = test::below_camera(cam);
  auto src = camera::make_synthetic_source(
      cam,
      [below](std::int64_t, std::uint64_t index, sim::Scene& s) {
        s.floor_colour = sim::grey(90);
        if (index > 10) {  // something arrives after the background is learned
          s.add(sim::Sphere{{below.x + 0.1, below.y, 0.11}, 0.11, sim::grey(200)});  // a ball on the floor
        }
        return true;
      },
      so);
  TestSink sink;
  DriverStatus status;
  camera::CameraDriver driver;
  ASSERT_TRUE(driver.init(fast_params(), cam, std::move(src), sink, status).ok());
  EXPECT_EQ(status.health(), DriverHealth::kNotReady);
  ASSERT_TRUE(driver.start());
  EXPECT_FALSE(driver.start());  // already running
  ASSERT_TRUE(wait_for([&] { return status.frames() >= 20; }));
  driver.stop();
  EXPECT_EQ(status.reason(), DriverReason::kStopped);
  const auto recs = sink.take();
  ASSERT_GE(recs.size(), 20U);
  std::uint64_t prev_seq = 0;
  std::int64_t prev_stamp = 0;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    EXPECT_GT(recs[i].seq, prev_seq);
    EXPECT_GT(recs[i].stamp_ns, prev_stamp);  // capture stamps, monotonic
    prev_seq = recs[i].seq;
    prev_stamp = recs[i].stamp_ns;
    if (i < 3) {
      EXPECT_NE(recs[i].flags & core::kObstacleLearning, 0U);
    }
  }
  EXPECT_EQ(recs.back().count, 1U);
  EXPECT_NEAR(recs.back().obstacles[0].center_m.x, below.x + 0.1, 0.05);
  EXPECT_EQ(status.drops(), 0U);
  EXPECT_GT(status.heartbeat_ns(), 0);
}

TEST(CameraDriver, FullSinkCountsDropsAndNeverBlocks) {
  const auto cam = test::default_camera(kW, kH);
  camera::SyntheticOptions so;
  so.fps = 300.0;
  so.render.noise_sigma = 2.0;
  auto src = camera::make_synthetic_source(cam, [](std::int64_t, std::uint64_t, sim::Scene&) { return true; }, so);
  TestSink sink(5);
  DriverStatus status;
  camera::CameraDriver driver;
  ASSERT_TRUE(driver.init(fast_params(), cam, std::move(src), sink, status).ok());
  ASSERT_TRUE(driver.start());
  ASSERT_TRUE(wait_for([&] { return status.frames() >= 30; }));
  driver.stop();
  const auto snap = status.snapshot();
  EXPECT_EQ(snap.drops, snap.frames - 5);
  EXPECT_EQ(sink.take().size(), 5U);
}

TEST(CameraDriver, EmptyFramesMakeItUnhealthyAndItReopens_SR01) {
  ScriptedRig rig;
  ASSERT_TRUE(rig.driver.start());
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.src->set_mode(ScriptedSource::Mode::kEmpty);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kUnhealthy, DriverReason::kEmptyFrame));
  ASSERT_TRUE(wait_for([&] { return rig.src->opens() >= 3; }));  // keeps trying to recover
  rig.src->set_mode(ScriptedSource::Mode::kGood);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.driver.stop();
  EXPECT_GE(rig.status.recoveries(), 1U);
  EXPECT_GT(rig.status.errors(), 0U);
  for (const auto& r : rig.sink.take()) {
    if (r.count == 0 && (r.flags & core::kObstacleFrameBad) != 0U) {
      EXPECT_EQ(r.threshold, 0.0);
    }
  }
}

TEST(CameraDriver, LostDeviceIsReopenedWithBackoffUntilItComesBack_SR01) {
  ScriptedRig rig;
  ASSERT_TRUE(rig.driver.start());
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.src->set_open_failures(4);
  rig.src->set_mode(ScriptedSource::Mode::kReadError);
  ASSERT_TRUE(wait_for([&] {
    const auto r = rig.status.reason();
    return rig.status.health() == DriverHealth::kUnhealthy &&
           (r == DriverReason::kDeviceLost || r == DriverReason::kOpenFailed);
  }));
  ASSERT_TRUE(rig.wait_health(DriverHealth::kUnhealthy, DriverReason::kOpenFailed));
  const auto t0 = std::chrono::steady_clock::now();
  rig.src->set_mode(ScriptedSource::Mode::kGood);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  const auto waited = std::chrono::steady_clock::now() - t0;
  rig.driver.stop();
  // 4 failed opens with backoff 5, 10, 20, 40 ms (capped): at least ~35 ms before success.
  EXPECT_GE(std::chrono::duration_cast<std::chrono::milliseconds>(waited).count(), 30);
  EXPECT_GE(rig.src->opens(), 6);
  EXPECT_GE(rig.status.recoveries(), 1U);
}

TEST(CameraDriver, FrozenFramesMakeItUnhealthy_SR01) {
  ScriptedRig rig;
  ASSERT_TRUE(rig.driver.start());
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  const int opens_before = rig.src->opens();
  rig.src->set_mode(ScriptedSource::Mode::kFrozen);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kUnhealthy, DriverReason::kFrozenFrame));
  ASSERT_TRUE(wait_for([&] { return rig.src->opens() > opens_before; }));  // a live source is reopened
  rig.src->set_mode(ScriptedSource::Mode::kGood);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.driver.stop();
  bool saw_frozen_flag = false;
  for (const auto& r : rig.sink.take()) {
    saw_frozen_flag = saw_frozen_flag || (r.flags & core::kObstacleFrozen) != 0U;
  }
  EXPECT_TRUE(saw_frozen_flag);  // the records themselves carry the flag to the loop
}

TEST(CameraDriver, NoFramesForTheStallTimeoutIsUnhealthy_SR01) {
  ScriptedRig rig;
  ASSERT_TRUE(rig.driver.start());
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.src->set_mode(ScriptedSource::Mode::kNothing);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kUnhealthy, DriverReason::kStalled));
  rig.src->set_mode(ScriptedSource::Mode::kGood);
  ASSERT_TRUE(rig.wait_health(DriverHealth::kOk, DriverReason::kNone));
  rig.driver.stop();
}

// The HIL writer is another thread here; it stops writing (dies) and a new one starts.
TEST(CameraDriver, SharedMemoryWriterDiesAndRestarts_SR01) {
  const auto cam = test::default_camera(kW, kH);
  const auto name = test::unique_name("drvshm");
  std::atomic<bool> writing{true};
  std::atomic<bool> quit{false};
  auto writer_fn = [&] {
    driver_common::ShmFrameWriter w;
    if (w.create(name.c_str(), 4, kW * kH) != driver_common::ShmError::kOk) {
      return;
    }
    sim::CameraRenderer r;
    sim::CameraRenderOptions ro;
    ro.noise_sigma = 2.0;
    if (!r.init(cam, ro).ok()) {
      return;
    }
    sim::Scene s;
    cv::Mat img;
    while (writing.load() && !quit.load()) {
      r.render(s, img);
      (void)w.write({kW, kH, driver_common::PixelFormat::kGray8, rt::monotonic_now_ns(), 0}, img.data,
                    img.total());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    w.close(false);  // dies without cleaning up the name
  };
  std::thread writer(writer_fn);
  camera::SourceOptions so;
  so.poll_timeout_ns = 20'000'000;
  std::string err;
  auto src = camera::make_frame_source("shm:" + name, so, err);
  ASSERT_NE(src, nullptr) << err;
  TestSink sink;
  DriverStatus status;
  camera::CameraDriver driver;
  ASSERT_TRUE(driver.init(fast_params(), cam, std::move(src), sink, status).ok());
  ASSERT_TRUE(driver.start());
  EXPECT_TRUE(wait_for([&] { return status.health() == DriverHealth::kOk; }));
  writing = false;
  writer.join();
  EXPECT_TRUE(wait_for([&] {
    return status.health() == DriverHealth::kUnhealthy && status.reason() == DriverReason::kStalled;
  }));
  writing = true;
  std::thread writer2(writer_fn);
  EXPECT_TRUE(wait_for([&] { return status.health() == DriverHealth::kOk; }));
  EXPECT_GE(status.recoveries(), 1U);
  const auto t0 = std::chrono::steady_clock::now();
  driver.stop();  // prompt even though the source polls
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  quit = true;
  writer2.join();
  driver_common::ShmFrameWriter cleanup;
  (void)cleanup.create(name.c_str(), 1, 1);
}

TEST(CameraDriver, RecordingEndIsFinalAndMissingRecordingNeverOpens) {
  const auto cam = test::default_camera(kW, kH);
  camera::SyntheticOptions so;
  so.real_time = false;
  so.render.noise_sigma = 2.0;
  auto src = camera::make_synthetic_source(cam, [](std::int64_t, std::uint64_t i, sim::Scene&) { return i <= 5; }, so);
  TestSink sink;
  DriverStatus status;
  camera::CameraDriver driver;
  ASSERT_TRUE(driver.init(fast_params(), cam, std::move(src), sink, status).ok());
  int processed = 0;
  for (int i = 0; i < 100; ++i) {
    const auto r = driver.step();
    if (r == camera::StepResult::kEnded) {
      break;
    }
    processed += r == camera::StepResult::kProcessed ? 1 : 0;
  }
  EXPECT_EQ(processed, 5);
  EXPECT_EQ(driver.step(), camera::StepResult::kEnded);
  EXPECT_EQ(status.reason(), DriverReason::kEndOfStream);
  EXPECT_EQ(status.health(), DriverHealth::kUnhealthy);

  std::string err;
  auto missing = camera::make_frame_source("/nonexistent/clip.avi", {}, err);
  DriverStatus st2;
  camera::CameraDriver d2;
  ASSERT_TRUE(d2.init(fast_params(), cam, std::move(missing), sink, st2).ok());
  EXPECT_EQ(d2.step(), camera::StepResult::kEnded);  // a recording that does not open is final
  EXPECT_EQ(st2.reason(), DriverReason::kOpenFailed);
  EXPECT_EQ(d2.open_attempts(), 1U);
}

TEST(CameraDriver, InitRejectsMissingSourceAndBadParams_SR09) {
  const auto cam = test::default_camera(kW, kH);
  TestSink sink;
  DriverStatus status;
  camera::CameraDriver driver;
  EXPECT_FALSE(driver.init(fast_params(), cam, nullptr, sink, status).ok());
  auto p = fast_params();
  p.reopen_backoff_max_ns = 1;
  std::string err;
  EXPECT_FALSE(driver.init(p, cam, camera::make_frame_source("shm:x", {}, err), sink, status).ok());
  EXPECT_FALSE(driver.start());
  EXPECT_EQ(driver.step(), camera::StepResult::kEnded);
}

TEST(CameraDriver, UnexplainedLightingChangeIsNotReadyAndFlaggedThenRecovers_SR01) {
  ScriptedRig rig;
  for (int i = 0; i < 6; ++i) rig.driver.step();  // open + learning (3 frames) + a good frame
  ASSERT_FALSE(rig.driver.pipeline().learning());
  EXPECT_EQ(rig.status.health(), DriverHealth::kOk);
  rig.src->set_mode(ScriptedSource::Mode::kHalfDark);
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(rig.driver.step(), camera::StepResult::kProcessed);
    EXPECT_EQ(rig.status.health(), DriverHealth::kNotReady) << i;
    EXPECT_EQ(rig.status.reason(), DriverReason::kLightingUnknown) << i;
    EXPECT_NE(rig.driver.last_record().flags & core::kObstacleLearning, 0U) << i;  // blind: the loop stops
  }
  EXPECT_STREQ(driver_common::to_string(DriverReason::kLightingUnknown), "lighting change not explained by a gain");
  rig.src->set_mode(ScriptedSource::Mode::kGood);
  ASSERT_EQ(rig.driver.step(), camera::StepResult::kProcessed);
  EXPECT_EQ(rig.status.health(), DriverHealth::kOk);
  EXPECT_EQ(rig.driver.last_record().flags, core::kObstacleFlagNone);
}
