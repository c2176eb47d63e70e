#include "cellguard/camera/camera_driver.hpp"

#include <algorithm>
#include <opencv2/core.hpp>

#include "cellguard/rt/clock.hpp"

namespace cellguard::camera {

namespace {
using driver_common::DriverHealth;
using driver_common::DriverReason;
using rt::monotonic_now_ns;
constexpr std::int64_t kIdleSliceNs = 10'000'000;
}  // namespace

CameraDriver::~CameraDriver() { stop(); }

core::Status CameraDriver::init(const CameraParams& params, const core::CameraModel& camera,
                                std::unique_ptr<FrameSource> source,
                                driver_common::RecordSink<core::ObstacleFrame>& sink,
                                driver_common::DriverStatus& status) {
  stop();
  initialised_ = false;
  if (!source) {
    return core::Status::error(core::StatusCode::kInconsistent, "camera.source", "no frame source");
  }
  const core::Status st = pipeline_.init(params, camera);
  if (!st.ok()) {
    return st;
  }
  params_ = params;
  source_ = std::move(source);
  sink_ = &sink;
  status_ = &status;
  state_ = State::kClosed;
  next_open_ns_ = 0;
  backoff_ns_ = params.reopen_backoff_min_ns;
  empty_run_ = 0;
  faulted_ = false;
  status_->set_health(DriverHealth::kNotReady, DriverReason::kStarting);
  status_->beat(monotonic_now_ns());
  initialised_ = true;
  return core::Status::success();
}

void CameraDriver::healthy(DriverHealth h, DriverReason r) {
  if (h == DriverHealth::kOk && faulted_) {
    status_->add_recovery();
    faulted_ = false;
  }
  if (h == DriverHealth::kOk) {
    backoff_ns_ = params_.reopen_backoff_min_ns;
  }
  status_->set_health(h, r);
}

void CameraDriver::schedule_reopen(std::int64_t now_ns) {
  source_->close();
  state_ = State::kClosed;
  next_open_ns_ = now_ns + backoff_ns_;
  backoff_ns_ = std::min(backoff_ns_ * 2, params_.reopen_backoff_max_ns);
}

void CameraDriver::fault(DriverReason reason, bool reopen, std::int64_t now_ns) {
  faulted_ = true;
  status_->set_health(DriverHealth::kUnhealthy, reason);
  if (reopen) {
    if (source_->live()) {
      schedule_reopen(now_ns);
    } else {
      source_->close();
      state_ = State::kEnded;  // a recording does not come back by reopening it
    }
  }
}

StepResult CameraDriver::step() {
  if (!initialised_) {
    return StepResult::kEnded;
  }
  std::int64_t now = monotonic_now_ns();
  status_->beat(now);
  switch (state_) {
    case State::kEnded:
      return StepResult::kEnded;
    case State::kClosed: {
      if (now < next_open_ns_) {
        return StepResult::kIdle;
      }
      open_attempts_.fetch_add(1, std::memory_order_relaxed);
      if (!source_->open()) {
        status_->add_error();
        fault(DriverReason::kOpenFailed, false, now);
        if (!source_->live()) {
          state_ = State::kEnded;
          return StepResult::kEnded;
        }
        schedule_reopen(now);
        return StepResult::kIdle;
      }
      state_ = State::kOpen;
      last_frame_ns_ = monotonic_now_ns();
      empty_run_ = 0;
      if (!faulted_) {
        status_->set_health(DriverHealth::kNotReady,
                            pipeline_.learning() ? DriverReason::kLearning : DriverReason::kStarting);
      }
      return StepResult::kIdle;
    }
    case State::kOpen:
      break;
  }

  const GrabStatus g = source_->grab(frame_);
  now = monotonic_now_ns();
  status_->beat(now);
  switch (g) {
    case GrabStatus::kNoFrame:
      if (now - last_frame_ns_ > params_.stall_timeout_ns) {
        status_->add_error();
        fault(DriverReason::kStalled, true, now);
        last_frame_ns_ = now;  // a recording that stalls stays open; count once per timeout
      }
      return state_ == State::kEnded ? StepResult::kEnded : StepResult::kIdle;
    case GrabStatus::kEnd:
      faulted_ = true;
      status_->set_health(DriverHealth::kUnhealthy, DriverReason::kEndOfStream);
      source_->close();
      state_ = State::kEnded;
      return StepResult::kEnded;
    case GrabStatus::kError:
      status_->add_error();
      fault(DriverReason::kDeviceLost, true, now);
      return state_ == State::kEnded ? StepResult::kEnded : StepResult::kIdle;
    case GrabStatus::kFrame:
      break;
  }

  last_frame_ns_ = now;
  const ProcessResult r = pipeline_.process(frame_.image, frame_.stamp_ns, record_);
  status_->add_frame();
  if (!sink_->try_push(record_)) {
    status_->add_drop();
  }

  if (r.empty) {
    ++empty_run_;
    status_->add_error();
    fault(DriverReason::kEmptyFrame, empty_run_ >= params_.empty_frames_limit, now);
    if (empty_run_ >= params_.empty_frames_limit) {
      empty_run_ = 0;
    }
    return StepResult::kProcessed;
  }
  empty_run_ = 0;
  if ((r.flags & core::kObstacleFrameBad) != 0U) {
    status_->add_error();
    fault(r.world_failed ? DriverReason::kProcessingError : DriverReason::kBadFrame, false, now);
    return StepResult::kProcessed;
  }
  if (r.identical_run >= params_.frozen_frames_limit) {
    status_->add_error();
    fault(DriverReason::kFrozenFrame, r.identical_run == params_.frozen_frames_limit && source_->live(), now);
    return StepResult::kProcessed;
  }
  if ((r.flags & core::kObstacleFrozen) != 0U) {
    // A single repeat below the limit: not yet unhealthy, but not a recovery either.
    return StepResult::kProcessed;
  }
  if ((r.flags & core::kObstacleLearning) != 0U) {
    // Blind either way: the background is being learned, or the scene changed globally in a
    // way no lighting gain explains (SR-01: the supervisor stops on a not-ready camera).
    healthy(DriverHealth::kNotReady, r.lighting_unknown ? DriverReason::kLightingUnknown : DriverReason::kLearning);
    return StepResult::kProcessed;
  }
  healthy(DriverHealth::kOk, DriverReason::kNone);
  return StepResult::kProcessed;
}

void CameraDriver::wait_idle() const {
  const std::int64_t now = monotonic_now_ns();
  std::int64_t until = now + kIdleSliceNs;
  if (state_ == State::kClosed && next_open_ns_ > now) {
    until = std::min(until, next_open_ns_);
  }
  rt::sleep_until_ns(until);
}

void CameraDriver::run() {
  while (!stop_.load(std::memory_order_acquire)) {
    const StepResult r = step();
    if (r != StepResult::kProcessed) {
      wait_idle();
    }
  }
  if (state_ == State::kOpen) {
    source_->close();
  }
  state_ = State::kClosed;
  status_->set_health(DriverHealth::kUnhealthy, DriverReason::kStopped);
}

bool CameraDriver::start() {
  if (!initialised_ || thread_.joinable()) {
    return false;
  }
  stop_.store(false, std::memory_order_release);
  // One thread: OpenCV's parallel_for pool would spread each frame over every CPU (including
  // the control loop's) and make the driver's timing depend on the machine's load. The measured
  // pipeline takes about 0.5 ms of a 33 ms frame period on one thread (bench-vision).
  cv::setNumThreads(1);
  thread_ = std::thread([this] { run(); });
  return true;
}

void CameraDriver::stop() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
}

}  // namespace cellguard::camera
