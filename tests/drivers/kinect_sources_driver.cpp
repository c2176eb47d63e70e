// The Kinect driver thread (KinectDriver) over its sources: synthetic scenes, shared memory
// written by another party (the HIL rig), fakenect; health and recovery for every failure
// (SR-01: stalled, frozen, bad or lost input is reported unhealthy and recovered from), drops
// on a full sink, a bounded stop. Label "concurrent": runs under TSan too.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "cellguard/rt/clock.hpp"
#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/kinect/depth_renderer.hpp"
#include "cellguard/kinect/fakenect_dump.hpp"
#include "cellguard/kinect/freenect_source.hpp"
#include "cellguard/kinect/kinect_driver.hpp"
#include "cellguard/kinect/shm_depth_source.hpp"
#include "cellguard/kinect/synthetic_source.hpp"
#include "kinect_test_util.hpp"

namespace ck = cellguard::kinect;
namespace core = cellguard::core;
namespace dc = cellguard::driver_common;
namespace sim = cellguard::sim;
namespace ku = cellguard::test::kinect_util;
using namespace std::chrono_literals;

namespace {

// Collects records from the driver thread (a mutex is fine in a test sink).
class CollectSink final : public dc::RecordSink<core::SkeletonFrame> {
 public:
  explicit CollectSink(std::size_t capacity = 1000) : capacity_(capacity) {}
  bool try_push(const core::SkeletonFrame& r) noexcept override {
    const std::lock_guard<std::mutex> lock(m_);
    if (records_.size() >= capacity_) {
      return false;
    }
    records_.push_back(r);
    return true;
  }
  std::vector<core::SkeletonFrame> records() {
    const std::lock_guard<std::mutex> lock(m_);
    return records_;
  }
  std::size_t size() {
    const std::lock_guard<std::mutex> lock(m_);
    return records_.size();
  }

 private:
  std::mutex m_;
  std::vector<core::SkeletonFrame> records_;
  std::size_t capacity_;
};

template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

// A scene provider that serves n scenes of a person, then ends.
class CountedScenes final : public ck::SceneProvider {
 public:
  explicit CountedScenes(int n) : left_(n) { ku::add_person(scene_, 2.0, 0.0); }
  bool scene_at(std::int64_t /*stamp_ns*/, sim::Scene& out) override {
    if (left_.fetch_sub(1) <= 0) {
      return false;
    }
    out = scene_;
    return true;
  }

 private:
  sim::Scene scene_{};
  std::atomic<int> left_;
};

// A test source whose behaviour the test scripts: frames, silence, failures, frozen content.
class ScriptedSource final : public ck::DepthSource {
 public:
  enum class Mode { kFrames, kSilent, kFailRead, kFailOpen, kFrozen, kInvalid };
  explicit ScriptedSource(Mode m) : mode_(m) {
    ck::DepthRenderer r;
    EXPECT_TRUE(r.init(ku::cell_params()).ok());
    sim::Scene s;
    ku::add_person(s, 2.0, 0.0);
    frame_.resize(ck::kDepthPixels);
    r.render(s, 0, frame_.data());
  }
  bool open() override {
    opens_.fetch_add(1);
    if (mode_.load() == Mode::kFailOpen) {
      set_error("scripted open failure");
      return false;
    }
    return true;
  }
  ck::ReadStatus read(ck::DepthFrame& out, std::int64_t timeout_ns) override {
    const Mode m = mode_.load();
    if (m == Mode::kSilent) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(timeout_ns));
      return ck::ReadStatus::kNoFrame;
    }
    if (m == Mode::kFailRead) {
      set_error("scripted device loss");
      return ck::ReadStatus::kError;
    }
    std::this_thread::sleep_for(5ms);
    std::copy(frame_.begin(), frame_.end(), out.data());
    if (m == Mode::kInvalid) {
      std::fill(out.data(), out.data() + ck::kDepthPixels, ck::kRawNoDepth);
    }
    if (m == Mode::kFrames) {
      out.data()[n_ % 1000] ^= 1U;  // fresh noise
    }
    ++n_;
    out.width = 640;
    out.height = 480;
    out.oversize = false;
    out.format = ck::DepthFormat::kRaw11;
    out.seq = n_;
    out.stamp_ns = cellguard::rt::monotonic_now_ns();
    return ck::ReadStatus::kFrame;
  }
  void close() override { closes_.fetch_add(1); }
  bool live() const noexcept override { return true; }
  const char* name() const noexcept override { return "scripted"; }
  void set_mode(Mode m) { mode_.store(m); }
  int opens() const { return opens_.load(); }

 private:
  std::atomic<Mode> mode_;
  std::vector<std::uint16_t> frame_;
  std::uint64_t n_{0};
  std::atomic<int> opens_{0};
  std::atomic<int> closes_{0};
};

ck::KinectParams fast_params() {
  ck::KinectParams p = ku::cell_params();
  p.source.stall_timeout_ns = 100'000'000;
  p.source.restart_timeout_ns = 300'000'000;
  p.source.reopen_backoff_ns = 50'000'000;
  p.source.start_timeout_ns = 10'000'000;
  return p;
}

}  // namespace

TEST(KinectDriver, SyntheticSceneToRecords) {
  CountedScenes scenes(6);
  const ck::KinectParams p = ku::cell_params();
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(p, std::make_unique<ck::SyntheticDepthSource>(p, scenes, false, 1'000'000'000), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.finished(); }, 20s));
  d.stop();
  const auto recs = sink.records();
  ASSERT_EQ(recs.size(), 6U);
  for (std::size_t i = 0; i < recs.size(); ++i) {
    EXPECT_EQ(recs[i].seq, i + 1);
    EXPECT_EQ(recs[i].stamp_ns, 1'000'000'000 + static_cast<std::int64_t>(i) * p.synthetic.period_ns);
    EXPECT_EQ(recs[i].count, 1U);
    EXPECT_EQ(recs[i].flags, 0U);
  }
  EXPECT_EQ(d.status().frames(), 6U);
  EXPECT_EQ(d.status().reason(), dc::DriverReason::kStopped);
}

TEST(KinectDriver, Sr01StallIsReportedAndRecovered) {
  auto src = std::make_unique<ScriptedSource>(ScriptedSource::Mode::kFrames);
  ScriptedSource* s = src.get();
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(fast_params(), std::move(src), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.status().health() == dc::DriverHealth::kOk; }, 5s));
  s->set_mode(ScriptedSource::Mode::kSilent);
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kStalled; }, 5s));
  EXPECT_EQ(d.status().health(), dc::DriverHealth::kUnhealthy);
  ASSERT_TRUE(wait_for([&] { return s->opens() >= 2; }, 5s)) << "reopened after the restart timeout";
  s->set_mode(ScriptedSource::Mode::kFrames);
  ASSERT_TRUE(wait_for([&] { return d.status().health() == dc::DriverHealth::kOk; }, 5s));
  EXPECT_GE(d.status().recoveries(), 1U);
  // The heartbeat went on while the source was silent.
  EXPECT_FALSE(d.status().heartbeat_stale(cellguard::rt::monotonic_now_ns(), 200'000'000));
  d.stop();
  const auto recs = sink.records();
  for (std::size_t i = 1; i < recs.size(); ++i) {
    ASSERT_EQ(recs[i].seq, recs[i - 1].seq + 1) << "strictly increasing across reopens";
  }
}

TEST(KinectDriver, Sr01DeviceLossAndOpenFailuresAreRetried) {
  auto src = std::make_unique<ScriptedSource>(ScriptedSource::Mode::kFailOpen);
  ScriptedSource* s = src.get();
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(fast_params(), std::move(src), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return s->opens() >= 3; }, 5s)) << "retried with back-off";
  EXPECT_EQ(d.status().reason(), dc::DriverReason::kOpenFailed);
  s->set_mode(ScriptedSource::Mode::kFrames);
  ASSERT_TRUE(wait_for([&] { return d.status().health() == dc::DriverHealth::kOk; }, 5s));
  s->set_mode(ScriptedSource::Mode::kFailRead);
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kDeviceLost; }, 5s));
  s->set_mode(ScriptedSource::Mode::kFrames);
  ASSERT_TRUE(wait_for([&] { return d.status().health() == dc::DriverHealth::kOk; }, 5s));
  EXPECT_GE(d.status().errors(), 3U);
  d.stop();
}

TEST(KinectDriver, Sr01FrozenAndInvalidFramesArePushedFlagged) {
  auto src = std::make_unique<ScriptedSource>(ScriptedSource::Mode::kFrozen);
  ScriptedSource* s = src.get();
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(fast_params(), std::move(src), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kFrozenFrame; }, 5s));
  s->set_mode(ScriptedSource::Mode::kInvalid);
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kInvalidData; }, 5s));
  d.stop();
  bool frozen = false;
  bool bad = false;
  for (const auto& r : sink.records()) {
    frozen = frozen || (r.flags & core::kSkeletonFrozen) != 0;
    bad = bad || (r.flags & core::kSkeletonFrameBad) != 0;
    if (r.flags != 0) {
      EXPECT_EQ(r.count, 0U);
    }
  }
  EXPECT_TRUE(frozen);
  EXPECT_TRUE(bad);
  EXPECT_GT(d.bad_frames(), 0U);
}

TEST(KinectDriver, FullSinkCountsDropsAndNeverBlocks) {
  auto src = std::make_unique<ScriptedSource>(ScriptedSource::Mode::kFrames);
  CollectSink sink(3);
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(fast_params(), std::move(src), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.status().drops() >= 5; }, 10s));
  const auto t0 = std::chrono::steady_clock::now();
  d.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_EQ(sink.size(), 3U);
}

TEST(KinectDriver, LearningPushesFlaggedEmptyFramesAndReportsNotReady) {
  ck::KinectParams p = ku::cell_params();
  p.background.mode = ck::BackgroundMode::kLearn;
  p.background.learn_frames = 4;
  CountedScenes scenes(6);
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(p, std::make_unique<ck::SyntheticDepthSource>(p, scenes, false), sink).ok());
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(d.step(1'000'000'000), ck::StepResult::kLearning);
    EXPECT_EQ(d.status().health(), dc::DriverHealth::kNotReady);
    EXPECT_EQ(d.status().reason(), dc::DriverReason::kLearning);
  }
  ASSERT_EQ(sink.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NE(sink.records()[i].flags & cellguard::core::kSkeletonLearning, 0U) << i;
    EXPECT_EQ(sink.records()[i].count, 0U) << i;
    EXPECT_EQ(sink.records()[i].seq, i + 1) << i;
  }
  EXPECT_EQ(d.step(1'000'000'000), ck::StepResult::kFrame);
  EXPECT_EQ(d.status().health(), dc::DriverHealth::kOk);
  ASSERT_EQ(sink.size(), 5U);
  EXPECT_EQ(sink.records()[4].seq, 5U);
  EXPECT_EQ(sink.records()[4].flags & cellguard::core::kSkeletonLearning, 0U);
}

// Shared memory written by another party (the HIL rig's renderer).
TEST(ShmDepthSource, ReadsFramesTheRigWrites) {
  const std::string name = "cgkin_shm_" + std::to_string(::getpid());
  dc::ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 4, ck::kDepthFrameBytes * 2), dc::ShmError::kOk);
  ck::SourceParams sp;
  sp.kind = ck::SourceKind::kShm;
  sp.shm_name = name;
  ck::ShmDepthSource src(sp);
  ASSERT_TRUE(src.open()) << src.error();
  ck::DepthFrame f;
  EXPECT_EQ(src.read(f, 20'000'000), ck::ReadStatus::kNoFrame) << "nothing written yet";
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(ku::cell_params()).ok());
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  r.render(s, 0, raw.data());
  dc::FrameInfo info{640, 480, dc::PixelFormat::kDepth11, 777, 0};
  ASSERT_EQ(w.write(info, raw.data(), ck::kDepthFrameBytes), dc::ShmError::kOk);
  ASSERT_EQ(src.read(f, 1'000'000'000), ck::ReadStatus::kFrame);
  EXPECT_EQ(f.stamp_ns, 777);
  EXPECT_EQ(f.format, ck::DepthFormat::kRaw11);
  EXPECT_EQ(std::memcmp(f.data(), raw.data(), ck::kDepthFrameBytes), 0);
  EXPECT_EQ(src.read(f, 20'000'000), ck::ReadStatus::kNoFrame) << "the same frame is not read twice";
  // Millimetre frames are accepted too.
  std::vector<std::uint16_t> mm(ck::kDepthPixels, 1500);
  info.format = dc::PixelFormat::kDepthMm;
  ASSERT_EQ(w.write(info, mm.data(), ck::kDepthFrameBytes), dc::ShmError::kOk);
  ASSERT_EQ(src.read(f, 1'000'000'000), ck::ReadStatus::kFrame);
  EXPECT_EQ(f.format, ck::DepthFormat::kMm);
  // A grey image or a 320x240 depth frame is handed on flagged; the pipeline marks it bad.
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(ku::cell_params()).ok());
  core::SkeletonFrame out;
  std::vector<std::uint8_t> grey(640 * 480, 100);
  info.format = dc::PixelFormat::kGray8;
  ASSERT_EQ(w.write(info, grey.data(), grey.size()), dc::ShmError::kOk);
  ASSERT_EQ(src.read(f, 1'000'000'000), ck::ReadStatus::kFrame);
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kBadSize);
  info = {320, 240, dc::PixelFormat::kDepth11, 900, 0};
  ASSERT_EQ(w.write(info, raw.data(), 320 * 240 * 2), dc::ShmError::kOk);
  ASSERT_EQ(src.read(f, 1'000'000'000), ck::ReadStatus::kFrame);
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kBadSize);
  EXPECT_NE(out.flags & core::kSkeletonFrameBad, 0U);
  src.close();
  w.close(true);
  ck::ShmDepthSource gone(sp);
  EXPECT_FALSE(gone.open());
  EXPECT_NE(std::string(gone.error()).find(name), std::string::npos) << gone.error();
}

TEST(ShmDepthSource, DriverSeesAWriterThatStops) {
  const std::string name = "cgkin_shm2_" + std::to_string(::getpid());
  dc::ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 4, ck::kDepthFrameBytes), dc::ShmError::kOk);
  ck::KinectParams p = fast_params();
  p.source.kind = ck::SourceKind::kShm;
  p.source.shm_name = name;
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(p, std::make_unique<ck::ShmDepthSource>(p.source), sink).ok());
  ASSERT_TRUE(d.start());
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(p).ok());
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  for (std::uint64_t k = 0; k < 5; ++k) {
    r.render(s, k, raw.data());
    const dc::FrameInfo info{640, 480, dc::PixelFormat::kDepth11, cellguard::rt::monotonic_now_ns(), 0};
    ASSERT_EQ(w.write(info, raw.data(), ck::kDepthFrameBytes), dc::ShmError::kOk);
    std::this_thread::sleep_for(40ms);
  }
  ASSERT_TRUE(wait_for([&] { return sink.size() >= 3; }, 5s));
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kStalled; }, 5s));
  d.stop();
  for (const auto& rec : sink.records()) {
    EXPECT_EQ(rec.count, 1U);
  }
  w.close(true);
}

// The fakenect path in the driver thread: every frame of the dump, then the end of stream.
TEST(KinectDriver, FakenectDumpPlaysToTheEnd) {
  const std::string dir = ku::scratch_dir("drv_dump");
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(ku::cell_params()).ok());
  ck::FakenectWriter wr;
  std::string err;
  ASSERT_TRUE(wr.open(dir, false, err)) << err;
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  for (int k = 0; k < 5; ++k) {
    r.render(s, static_cast<std::uint64_t>(k), raw.data());
    ASSERT_TRUE(wr.add_depth(1.0 + k / 30.0, static_cast<std::uint32_t>(k + 1), raw.data(), err)) << err;
  }
  ASSERT_TRUE(wr.finish(err)) << err;
  ck::KinectParams p = ku::cell_params();
  p.source.kind = ck::SourceKind::kFakenect;
  p.source.fakenect_dump = dir;
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(p, std::make_unique<ck::FreenectSource>(p.source), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.finished(); }, 30s));
  EXPECT_EQ(d.status().reason(), dc::DriverReason::kEndOfStream);
  d.stop();
  const auto recs = sink.records();
  ASSERT_EQ(recs.size(), 5U);
  for (const auto& rec : recs) {
    EXPECT_EQ(rec.count, 1U);
  }
}

// A recording may pause as long as its index says (up to max_index_gap_ms): stalled, then on
// again, not a failure -- while a live device that is quiet that long is restarted.
TEST(KinectDriver, RecordingPauseWithinItsIndexIsNotAFailure) {
  const std::string dir = ku::scratch_dir("drv_pause");
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(ku::cell_params()).ok());
  ck::FakenectWriter wr;
  std::string err;
  ASSERT_TRUE(wr.open(dir, false, err)) << err;
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  for (int k = 0; k < 2; ++k) {
    r.render(s, static_cast<std::uint64_t>(k), raw.data());
    ASSERT_TRUE(wr.add_depth(1.0 + 1.5 * k, static_cast<std::uint32_t>(k + 1), raw.data(), err)) << err;
  }
  ASSERT_TRUE(wr.finish(err)) << err;
  ck::KinectParams p = fast_params();  // restart after 0.3 s for a live source
  p.source.kind = ck::SourceKind::kFakenect;
  p.source.fakenect_dump = dir;
  p.source.start_timeout_ns = 10'000'000'000;
  p.source.max_index_gap_ns = 2'000'000'000;
  CollectSink sink;
  ck::KinectDriver d;
  ASSERT_TRUE(d.init(p, std::make_unique<ck::FreenectSource>(p.source), sink).ok());
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(wait_for([&] { return d.status().reason() == dc::DriverReason::kStalled; }, 10s)) << "the pause";
  ASSERT_TRUE(wait_for([&] { return d.finished(); }, 20s));
  EXPECT_EQ(d.status().reason(), dc::DriverReason::kEndOfStream) << d.last_error();
  d.stop();
  EXPECT_EQ(sink.size(), 2U);
}
