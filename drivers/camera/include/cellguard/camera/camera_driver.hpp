#pragma once
// The camera driver (SPEC §1, §3): owns a FrameSource and a VisionPipeline, runs them on its
// own thread, pushes one core::ObstacleFrame per grabbed frame into a RecordSink (full sink ->
// drop counted, never waits) and keeps a DriverStatus current.
//
// Health (DriverStatus):
//   not ready / starting           before the first open
//   not ready / learning           background of N frames being built
//   ok                             valid frames being processed
//   unhealthy / open failed        source cannot be opened: retried with exponential backoff
//   unhealthy / device lost        a read failed: closed, reopened with backoff (live sources)
//   unhealthy / empty frame        empty image; after empty_frames in a row: reopen
//   unhealthy / bad frame          wrong size or type
//   unhealthy / frozen frame       frozen_frames identical frames in a row: reopen (live)
//   unhealthy / stalled            no new frame for stall_timeout: reopen (live)
//   unhealthy / processing error   a blob could not be mapped to the working plane
//   unhealthy / end of stream      a recording ended (final)
// A return to ok after any unhealthy state counts one recovery. The background is learned
// once, at start: a reopened camera keeps it (the camera is fixed; re-learning with a person
// in view would hide that person).
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "cellguard/camera/frame_source.hpp"
#include "cellguard/camera/params.hpp"
#include "cellguard/camera/vision_pipeline.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"

namespace cellguard::camera {

enum class StepResult : std::uint8_t {
  kProcessed = 0,  ///< a frame was processed and offered to the sink
  kIdle = 1,       ///< nothing to do now (no new frame, or waiting to reopen)
  kEnded = 2,      ///< the recording ended, or a non-live source failed for good
};

class CameraDriver {
 public:
  CameraDriver() = default;
  CameraDriver(const CameraDriver&) = delete;
  CameraDriver& operator=(const CameraDriver&) = delete;
  ~CameraDriver();

  /// Validates params, prepares the pipeline for the camera's calibrated image size and takes
  /// the source. sink and status must outlive the driver. Not real-time.
  [[nodiscard]] core::Status init(const CameraParams& params, const core::CameraModel& camera,
                                  std::unique_ptr<FrameSource> source,
                                  driver_common::RecordSink<core::ObstacleFrame>& sink,
                                  driver_common::DriverStatus& status);

  /// Starts the driver thread (normal priority). false if not initialised or already running.
  bool start();
  /// Asks the thread to stop and joins it (waits at most for one blocking grab).
  void stop();
  [[nodiscard]] bool running() const noexcept { return thread_.joinable(); }

  /// One iteration: open if due, grab, process, push, update status. The thread calls this
  /// in a loop; offline tools and tests may call it directly (never both at once).
  StepResult step();
  /// Sleeps until the next step can do something (reopen time) or at most 10 ms.
  void wait_idle() const;

  [[nodiscard]] const Frame& last_frame() const noexcept { return frame_; }
  [[nodiscard]] const core::ObstacleFrame& last_record() const noexcept { return record_; }
  [[nodiscard]] VisionPipeline& pipeline() noexcept { return pipeline_; }
  [[nodiscard]] FrameSource* source() noexcept { return source_.get(); }
  /// Source open attempts so far (tests observe the backoff).
  [[nodiscard]] std::uint64_t open_attempts() const noexcept { return open_attempts_.load(std::memory_order_relaxed); }

 private:
  void fault(driver_common::DriverReason reason, bool reopen, std::int64_t now_ns);
  void schedule_reopen(std::int64_t now_ns);
  void healthy(driver_common::DriverHealth h, driver_common::DriverReason r);
  void run();

  CameraParams params_{};
  VisionPipeline pipeline_;
  std::unique_ptr<FrameSource> source_;
  driver_common::RecordSink<core::ObstacleFrame>* sink_{nullptr};
  driver_common::DriverStatus* status_{nullptr};
  bool initialised_{false};

  enum class State : std::uint8_t { kClosed, kOpen, kEnded };
  State state_{State::kClosed};
  std::int64_t next_open_ns_{0};
  std::int64_t backoff_ns_{0};
  std::int64_t last_frame_ns_{0};
  std::uint32_t empty_run_{0};
  bool faulted_{false};  // an unhealthy state since the last ok frame: next ok is a recovery
  std::atomic<std::uint64_t> open_attempts_{0};

  Frame frame_{};
  core::ObstacleFrame record_{};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellguard::camera
