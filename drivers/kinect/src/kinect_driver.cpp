#include "cellguard/kinect/kinect_driver.hpp"

#include <algorithm>
#include <cstdio>

#include "cellguard/rt/clock.hpp"

namespace cellguard::kinect {

namespace dc = driver_common;

namespace {
constexpr std::int64_t kSliceNs = 50'000'000;  // read slice: heartbeat and stop latency
}

KinectDriver::~KinectDriver() { stop(); }

core::Status KinectDriver::init(const KinectParams& p, std::unique_ptr<DepthSource> source,
                                dc::RecordSink<core::SkeletonFrame>& sink) {
  ready_ = false;
  if (!source) {
    return core::Status::error(core::StatusCode::kInconsistent, "kinect.source.kind", "no depth source");
  }
  const core::Status s = extractor_.init(p);
  if (!s.ok()) {
    return s;
  }
  p_ = p;
  source_ = std::move(source);
  sink_ = &sink;
  seq_ = 0;
  open_ = false;
  ever_opened_ = false;
  next_open_ns_ = 0;
  finished_.store(false, std::memory_order_release);
  status_.set_health(dc::DriverHealth::kNotReady, dc::DriverReason::kStarting);
  ready_ = true;
  return core::Status::success();
}

bool KinectDriver::start() {
  if (!ready_ || running_.load(std::memory_order_acquire) || thread_.joinable()) {
    return false;
  }
  stop_.store(false, std::memory_order_release);
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
  return true;
}

void KinectDriver::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) {
    thread_.join();
  }
  running_.store(false, std::memory_order_release);
  if (source_ && open_) {
    source_->close();
    open_ = false;
  }
  if (ready_) {
    status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kStopped);
  }
}

void KinectDriver::run() {
  while (!stop_.load(std::memory_order_acquire)) {
    const StepResult r = iterate(kSliceNs);
    if (r == StepResult::kEnd || finished_.load(std::memory_order_acquire)) {
      break;
    }
  }
  if (source_ && open_) {
    source_->close();
    open_ = false;
  }
  running_.store(false, std::memory_order_release);
}

StepResult KinectDriver::step(std::int64_t timeout_ns) { return ready_ ? iterate(timeout_ns) : StepResult::kFailed; }

void KinectDriver::fail(dc::DriverReason r, const char* what) noexcept {
  std::snprintf(error_, sizeof error_, "%s: %s", source_->name(), what);
  status_.set_health(dc::DriverHealth::kUnhealthy, r);
  status_.add_error();
}

StepResult KinectDriver::iterate(std::int64_t slice_ns) {
  std::int64_t now = rt::monotonic_now_ns();
  status_.beat(now);
  if (!open_) {
    if (now < next_open_ns_) {
      rt::sleep_until_ns(std::min(next_open_ns_, now + slice_ns));
      return StepResult::kIdle;
    }
    if (!source_->open()) {
      fail(dc::DriverReason::kOpenFailed, source_->error());
      next_open_ns_ = rt::monotonic_now_ns() + p_.source.reopen_backoff_ns;
      if (!source_->live()) {
        finished_.store(true, std::memory_order_release);  // a bad recording stays bad
      }
      return StepResult::kFailed;
    }
    open_ = true;
    if (ever_opened_) {
      reopens_.fetch_add(1, std::memory_order_relaxed);
      status_.add_recovery();
    }
    ever_opened_ = true;
    last_frame_ns_ = rt::monotonic_now_ns();
    if (seq_ == 0) {
      status_.set_health(dc::DriverHealth::kNotReady, dc::DriverReason::kStarting);
    }
  }
  const ReadStatus rs = source_->read(frame_, slice_ns);
  now = rt::monotonic_now_ns();
  status_.beat(now);
  switch (rs) {
    case ReadStatus::kFrame:
      break;
    case ReadStatus::kNoFrame: {
      const std::int64_t quiet = now - last_frame_ns_;
      const std::int64_t first = seq_ == 0 ? p_.source.start_timeout_ns : 0;
      if (quiet > p_.source.stall_timeout_ns + first) {
        std::snprintf(error_, sizeof error_, "%s: no frame for %lld ms", source_->name(),
                      static_cast<long long>(quiet / 1'000'000));
        status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kStalled);
      }
      // A recording may legitimately pause as long as its index allows (max_index_gap_ms).
      const std::int64_t give_up = source_->live() ? p_.source.restart_timeout_ns
                                                   : std::max(p_.source.restart_timeout_ns,
                                                              p_.source.max_index_gap_ns + 1'000'000'000);
      if (quiet > give_up + first) {
        // A live device that went quiet is reopened; a recording that stalls is an error.
        source_->close();
        open_ = false;
        status_.add_error();
        if (!source_->live()) {
          finished_.store(true, std::memory_order_release);
          return StepResult::kFailed;
        }
        next_open_ns_ = now;
      }
      return StepResult::kIdle;
    }
    case ReadStatus::kEnd:
      std::snprintf(error_, sizeof error_, "%s: end of recording", source_->name());
      status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kEndOfStream);
      finished_.store(true, std::memory_order_release);
      return StepResult::kEnd;
    case ReadStatus::kError:
      fail(dc::DriverReason::kDeviceLost, source_->error());
      source_->close();
      open_ = false;
      next_open_ns_ = now + p_.source.reopen_backoff_ns;
      if (!source_->live()) {
        finished_.store(true, std::memory_order_release);
      }
      return StepResult::kFailed;
  }

  last_frame_ns_ = now;
  const FrameVerdict v = extractor_.process(frame_, record_);
  record_.seq = ++seq_;
  if (v == FrameVerdict::kLearning) {
    // Pushed with kSkeletonLearning and no persons, so the loop sees a live but blind sensor
    // (not-ready) rather than a missing one.
    status_.set_health(dc::DriverHealth::kNotReady, dc::DriverReason::kLearning);
    if (!sink_->try_push(record_)) {
      status_.add_drop();
    }
    return StepResult::kLearning;
  }
  status_.add_frame();
  switch (v) {
    case FrameVerdict::kOk:
      status_.set_health(dc::DriverHealth::kOk, dc::DriverReason::kNone);
      break;
    case FrameVerdict::kBadSize:
      bad_frames_.fetch_add(1, std::memory_order_relaxed);
      status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kBadFrame);
      break;
    case FrameVerdict::kInvalid:
      bad_frames_.fetch_add(1, std::memory_order_relaxed);
      status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kInvalidData);
      break;
    case FrameVerdict::kFrozen:
      bad_frames_.fetch_add(1, std::memory_order_relaxed);
      status_.set_health(dc::DriverHealth::kUnhealthy, dc::DriverReason::kFrozenFrame);
      break;
    case FrameVerdict::kLearning:
      break;
  }
  if (!sink_->try_push(record_)) {
    status_.add_drop();
  }
  return StepResult::kFrame;
}

}  // namespace cellguard::kinect
