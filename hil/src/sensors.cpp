#include "cellguard/hil/sensors.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <random>

#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/hil/world.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/writer.hpp"
#include "cellguard/kinect/depth_renderer.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/sim/camera_renderer.hpp"

namespace cellguard::hil {

namespace {

constexpr std::int64_t kLateNs = 5'000'000;
constexpr std::int64_t kMaxSleepNs = 20'000'000;  // wake at least this often to notice stop()

/// SCHED_FIFO at prio for the calling thread, or back to SCHED_OTHER for 0. Best effort.
void set_fifo(int prio) noexcept {
  if (prio <= 0) {
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    return;
  }
  sched_param sp{};
  sp.sched_priority = prio;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Feeder
// ---------------------------------------------------------------------------------------------

Feeder::Feeder(const Scenario& s, const WorldClock& clock, StreamSel stream, double fps)
    : scenario_(s), clock_(clock), period_ns_(static_cast<std::int64_t>(1e9 / fps)), faults_(s, stream) {}

Feeder::~Feeder() { stop(); }

bool Feeder::start(std::string& error) {
  if (!open(error)) return false;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  return true;
}

void Feeder::stop() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
    close();
  }
}

void Feeder::run() {
  std::int64_t next = rt::monotonic_now_ns() + period_ns_;
  std::int64_t last_good = 0;
  std::deque<std::int64_t> held_due;
  while (!stop_.load(std::memory_order_relaxed)) {
    const std::int64_t tc = next;
    const double ts = clock_.scenario_s(tc);
    const std::int64_t p0 = rt::monotonic_now_ns();
    prepare(ts, tc);
    const std::int64_t prep = rt::monotonic_now_ns() - p0;
    if (prep > stats_.max_render_ns.load(std::memory_order_relaxed)) stats_.max_render_ns.store(prep);
    set_fifo(rt_priority_);
    // Sleep to the capture instant, delivering delayed frames that fall due on the way.
    for (;;) {
      std::int64_t wake = tc;
      if (!held_due.empty() && held_due.front() < wake) wake = held_due.front();
      wake = std::min(wake, rt::monotonic_now_ns() + kMaxSleepNs);
      rt::sleep_until_ns(wake);
      if (stop_.load(std::memory_order_relaxed)) return;
      const std::int64_t now = rt::monotonic_now_ns();
      if (!held_due.empty() && held_due.front() <= now) {
        held_due.pop_front();
        if (deliver_held()) stats_.frames.fetch_add(1);
        continue;
      }
      if (now >= tc) break;
    }
    const FrameAction action = faults_.frame(ts, rt::monotonic_now_ns(), last_good);
    if (action.drop_held) {
      held_due.clear();
      discard_held();
    }
    bool ok = true;
    switch (action.kind) {
      case FrameAction::Kind::kDeliver:
        ok = deliver(tc);
        if (ok) last_good = tc;
        stats_.frames.fetch_add(1);
        break;
      case FrameAction::Kind::kDrop:
        break;
      case FrameAction::Kind::kFreeze:
        ok = deliver_frozen(tc);
        stats_.frames.fetch_add(1);
        break;
      case FrameAction::Kind::kCorrupt:
        ok = deliver_corrupt(tc);
        stats_.frames.fetch_add(1);
        break;
      case FrameAction::Kind::kDelay:
        hold(tc);
        held_due.push_back(tc + static_cast<std::int64_t>(action.delay_ms * 1e6));
        break;
    }
    if (!ok) stats_.errors.fetch_add(1);
    if (rt::monotonic_now_ns() - tc > kLateNs) stats_.late.fetch_add(1);
    set_fifo(0);
    next += period_ns_;
    const std::int64_t after = rt::monotonic_now_ns();
    while (next <= after) next += period_ns_;  // a stall skips frames, it does not bunch them
  }
}

}  // namespace cellguard::hil

// ---------------------------------------------------------------------------------------------
// Camera
// ---------------------------------------------------------------------------------------------

namespace cellguard::hil {

namespace {

class CameraFeeder final : public Feeder {
 public:
  CameraFeeder(const Scenario& s, const WorldClock& clock, const core::CameraModel& cam, std::string shm,
               double noise_sigma)
      : Feeder(s, clock, StreamSel::kCamera, 30.0), cam_(cam), shm_(std::move(shm)), noise_(noise_sigma) {}
  ~CameraFeeder() override { stop(); }

 protected:
  bool open(std::string& error) override {
    sim::CameraRenderOptions o;
    o.colour = false;
    o.noise_sigma = noise_;
    o.noise_seed = scenario_.seed;
    if (const core::Status st = renderer_.init(cam_, o); !st.ok()) {
      error = std::string("camera renderer: ") + st.field + ": " + st.reason;
      return false;
    }
    w_ = static_cast<std::uint32_t>(renderer_.width());
    h_ = static_cast<std::uint32_t>(renderer_.height());
    const std::uint64_t bytes = driver_common::frame_bytes(w_, h_, driver_common::PixelFormat::kGray8);
    if (const auto e = writer_.create(shm_.c_str(), 4, bytes); e != driver_common::ShmError::kOk) {
      error = "camera shm " + shm_ + ": " + driver_common::to_string(e);
      return false;
    }
    prev_ = cv::Mat(static_cast<int>(h_), static_cast<int>(w_), CV_8UC1, cv::Scalar(0));
    corrupt_ = cv::Mat(static_cast<int>(h_ / 2), static_cast<int>(w_ / 2), CV_8UC1);
    cv::randu(corrupt_, 0, 255);
    return true;
  }
  void close() override { writer_.close(true); }

  void prepare(double t_s, std::int64_t /*capture_ns*/) override {
    const WorldFrame w = world_at(scenario_, t_s);
    renderer_.render(w.scene, img_);
  }
  bool write(const cv::Mat& m, std::int64_t stamp) {
    driver_common::FrameInfo info;
    info.width = static_cast<std::uint32_t>(m.cols);
    info.height = static_cast<std::uint32_t>(m.rows);
    info.format = driver_common::PixelFormat::kGray8;
    info.stamp_ns = stamp;
    const cv::Mat c = m.isContinuous() ? m : m.clone();
    return writer_.write(info, c.data, static_cast<std::uint64_t>(c.total())) == driver_common::ShmError::kOk;
  }
  bool deliver(std::int64_t capture_ns) override {
    const bool ok = write(img_, capture_ns);
    img_.copyTo(prev_);
    return ok;
  }
  bool deliver_frozen(std::int64_t capture_ns) override { return write(prev_, capture_ns); }
  bool deliver_corrupt(std::int64_t capture_ns) override { return write(corrupt_, capture_ns); }
  void hold(std::int64_t capture_ns) override { held_.push_back({img_.clone(), capture_ns}); }
  bool deliver_held() override {
    if (held_.empty()) return false;
    const bool ok = write(held_.front().img, held_.front().stamp);
    held_.front().img.copyTo(prev_);
    held_.pop_front();
    return ok;
  }
  void discard_held() override { held_.clear(); }

 private:
  struct Held {
    cv::Mat img;
    std::int64_t stamp;
  };
  core::CameraModel cam_;
  std::string shm_;
  double noise_;
  sim::CameraRenderer renderer_;
  driver_common::ShmFrameWriter writer_;
  std::uint32_t w_{0};
  std::uint32_t h_{0};
  cv::Mat img_;
  cv::Mat prev_;
  cv::Mat corrupt_;
  std::deque<Held> held_;
};

}  // namespace

std::unique_ptr<Feeder> make_camera_feeder(const Scenario& s, const WorldClock& clock, const core::CameraModel& cam,
                                           const std::string& shm_name, double noise_sigma) {
  return std::make_unique<CameraFeeder>(s, clock, cam, shm_name, noise_sigma);
}

// ---------------------------------------------------------------------------------------------
// Skeletons on DDS (the "external tracker" path)
// ---------------------------------------------------------------------------------------------

class SkeletonFeeder final : public Feeder {
 public:
  SkeletonFeeder(const Scenario& s, const WorldClock& clock, const kinect::KinectParams& k, link::Participant& p)
      : Feeder(s, clock, StreamSel::kKinect, 30.0), participant_(p), rng_(s.seed * 7919U + 17U) {
    Eigen::Matrix4d wk;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) wk(r, c) = k.extrinsics.world_from_kinect[static_cast<std::size_t>(r * 4 + c)];
    }
    kinect_from_world_ = wk.inverse();
    intr_ = k.intrinsics;
    min_depth_m_ = std::max(0.5, k.depth_model.min_depth_m);
    max_depth_m_ = std::min(4.5, k.depth_model.max_depth_m);
  }
  ~SkeletonFeeder() override { stop(); }

  std::int64_t capture_of(std::uint64_t seq) const {
    const std::lock_guard<std::mutex> lock(map_mu_);
    const auto it = capture_.find(seq);
    return it == capture_.end() ? 0 : it->second;
  }

 protected:
  bool open(std::string& error) override {
    try {
      link::wire::SkeletonFrame proto{};
      writer_ = link::RegisteredWriter(participant_, link::Topic::kExternalSkeletons, &proto);
    } catch (const std::exception& e) {
      error = std::string("skeleton writer: ") + e.what();
      return false;
    }
    return true;
  }
  void close() override {}

  [[nodiscard]] bool visible(const Eigen::Vector3d& p_w) const {
    const Eigen::Vector4d k = kinect_from_world_ * Eigen::Vector4d(p_w.x(), p_w.y(), p_w.z(), 1.0);
    if (!(k.z() >= min_depth_m_ && k.z() <= max_depth_m_)) return false;
    const double u = intr_.fx_px * k.x() / k.z() + intr_.cx_px;
    const double v = intr_.fy_px * k.y() / k.z() + intr_.cy_px;
    return u >= 0.0 && v >= 0.0 && u < static_cast<double>(intr_.width_px) && v < static_cast<double>(intr_.height_px);
  }

  void prepare(double t_s, std::int64_t /*capture_ns*/) override {
    frame_ = core::SkeletonFrame{};
    if (t_s < 0.0) return;
    std::normal_distribution<double> noise(0.0, scenario_.skeleton_noise.sigma_m);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (const PersonSpec& p : scenario_.people) {
      if (!present(p, t_s) || (t_s >= p.hidden_from_s && t_s < p.hidden_until_s)) continue;
      if (frame_.count >= core::kMaxPersons) {
        // A tracker reports what its record holds and says that it left people out.
        bool seen = false;
        const BodyPose pose = pose_at(p, t_s);
        for (std::size_t j = 0; j < kJointCount && !seen; ++j) seen = visible(pose.joint[j]);
        if (seen) frame_.flags |= core::kSkeletonTruncated;
        continue;
      }
      const BodyPose pose = pose_at(p, t_s);
      core::Person& out = frame_.persons[frame_.count];
      out.id = p.id;
      bool any = false;
      for (std::size_t j = 0; j < kJointCount; ++j) {
        const Eigen::Vector3d& pj = pose.joint[j];
        core::Joint& jt = out.joints[j];
        if (!visible(pj) || u01(rng_) < scenario_.skeleton_noise.dropout) continue;
        jt.pos_m = {pj.x() + noise(rng_), pj.y() + noise(rng_), pj.z() + noise(rng_)};
        jt.confidence = static_cast<float>(scenario_.skeleton_noise.confidence);
        jt.valid = 1;
        any = true;
      }
      if (any) ++frame_.count;
    }
  }
  bool publish(core::SkeletonFrame f, std::int64_t stamp, std::uint64_t seq) {
    f.stamp_ns = stamp;
    f.seq = seq;
    link::to_wire(f, last_wire_);
    {
      const std::lock_guard<std::mutex> lock(map_mu_);
      capture_[seq] = stamp;
    }
    return writer_.write(&last_wire_) >= 0;
  }
  bool deliver(std::int64_t capture_ns) override { return publish(frame_, capture_ns, ++seq_); }
  bool deliver_frozen(std::int64_t /*capture_ns*/) override {
    // The same sample again: same sequence number (the receiver's sequence check catches it).
    return writer_.write(&last_wire_) >= 0;
  }
  bool deliver_corrupt(std::int64_t capture_ns) override {
    core::SkeletonFrame f = frame_;
    if (f.count == 0) f.count = 1;
    f.persons[0].joints[0].valid = 1;
    f.persons[0].joints[0].pos_m.x = std::numeric_limits<double>::quiet_NaN();
    return publish(f, capture_ns, ++seq_);
  }
  void hold(std::int64_t capture_ns) override {
    core::SkeletonFrame f = frame_;
    f.stamp_ns = capture_ns;
    f.seq = ++seq_;
    held_.push_back(f);
  }
  bool deliver_held() override {
    if (held_.empty()) return false;
    const core::SkeletonFrame f = held_.front();
    held_.pop_front();
    return publish(f, f.stamp_ns, f.seq);
  }
  void discard_held() override { held_.clear(); }

 private:
  link::Participant& participant_;
  link::RegisteredWriter writer_;
  Eigen::Matrix4d kinect_from_world_{Eigen::Matrix4d::Identity()};
  kinect::IntrinsicsParams intr_{};
  double min_depth_m_{0.5};
  double max_depth_m_{4.5};
  std::mt19937_64 rng_;
  core::SkeletonFrame frame_{};
  link::wire::SkeletonFrame last_wire_{};
  std::uint64_t seq_{0};
  std::deque<core::SkeletonFrame> held_;
  mutable std::mutex map_mu_;
  std::unordered_map<std::uint64_t, std::int64_t> capture_;
};

std::unique_ptr<Feeder> make_skeleton_feeder(const Scenario& s, const WorldClock& clock,
                                             const kinect::KinectParams& kinect, link::Participant& participant,
                                             SkeletonFeeder** handle) {
  auto f = std::make_unique<SkeletonFeeder>(s, clock, kinect, participant);
  if (handle != nullptr) *handle = f.get();
  return f;
}

std::int64_t skeleton_capture_of(const SkeletonFeeder* f, std::uint64_t seq) {
  return f == nullptr ? 0 : f->capture_of(seq);
}

// ---------------------------------------------------------------------------------------------
// Depth (Kinect path through the real skeleton extractor)
// ---------------------------------------------------------------------------------------------

namespace {

/// Kinect-like raw 11-bit depth frames of the scripted scene (drivers/kinect DepthRenderer:
/// Nguyen et al. axial noise, lateral noise, projector shadow, drop-outs, quantisation).
class DepthFeeder final : public Feeder {
 public:
  DepthFeeder(const Scenario& s, const WorldClock& clock, const kinect::KinectParams& k, std::string shm)
      : Feeder(s, clock, StreamSel::kKinect, 30.0), params_(k), shm_(std::move(shm)) {
    params_.synthetic.seed = s.seed * 104729U + 3U;
  }
  ~DepthFeeder() override { stop(); }

 protected:
  bool open(std::string& error) override {
    if (const core::Status st = renderer_.init(params_); !st.ok()) {
      error = std::string("depth renderer: ") + st.field + ": " + st.reason;
      return false;
    }
    frame_.assign(kinect::kDepthPixels, kinect::kRawNoDepth);
    prev_.assign(kinect::kDepthPixels, kinect::kRawNoDepth);
    invalid_.assign(kinect::kDepthPixels, kinect::kRawNoDepth);  // all "no depth": a covered lens
    if (const auto e = writer_.create(shm_.c_str(), 4, kinect::kDepthFrameBytes); e != driver_common::ShmError::kOk) {
      error = "kinect shm " + shm_ + ": " + driver_common::to_string(e);
      return false;
    }
    return true;
  }
  void close() override { writer_.close(true); }

  void prepare(double t_s, std::int64_t /*capture_ns*/) override {
    const WorldFrame w = world_at(scenario_, t_s);
    renderer_.render(w.scene, ++index_, frame_.data());
  }
  bool write(const std::vector<std::uint16_t>& f, std::int64_t stamp) {
    driver_common::FrameInfo info;
    info.width = kinect::kDepthWidth;
    info.height = kinect::kDepthHeight;
    info.format = driver_common::PixelFormat::kDepth11;
    info.stamp_ns = stamp;
    return writer_.write(info, f.data(), kinect::kDepthFrameBytes) == driver_common::ShmError::kOk;
  }
  bool deliver(std::int64_t capture_ns) override {
    prev_ = frame_;
    return write(frame_, capture_ns);
  }
  bool deliver_frozen(std::int64_t capture_ns) override { return write(prev_, capture_ns); }
  bool deliver_corrupt(std::int64_t capture_ns) override { return write(invalid_, capture_ns); }
  void hold(std::int64_t capture_ns) override { held_.push_back({frame_, capture_ns}); }
  bool deliver_held() override {
    if (held_.empty()) return false;
    const bool ok = write(held_.front().frame, held_.front().stamp);
    prev_ = held_.front().frame;
    held_.pop_front();
    return ok;
  }
  void discard_held() override { held_.clear(); }

 private:
  struct Held {
    std::vector<std::uint16_t> frame;
    std::int64_t stamp;
  };
  kinect::KinectParams params_;
  std::string shm_;
  kinect::DepthRenderer renderer_;
  driver_common::ShmFrameWriter writer_;
  std::vector<std::uint16_t> frame_;
  std::vector<std::uint16_t> prev_;
  std::vector<std::uint16_t> invalid_;
  std::deque<Held> held_;
  std::uint64_t index_{0};
};

}  // namespace

std::unique_ptr<Feeder> make_depth_feeder(const Scenario& s, const WorldClock& clock,
                                          const kinect::KinectParams& kinect, const std::string& shm_name,
                                          std::string& /*error*/) {
  return std::make_unique<DepthFeeder>(s, clock, kinect, shm_name);
}


}  // namespace cellguard::hil
