#pragma once
// The Kinect driver (SPEC §4, §1): its own thread pulls depth frames from one DepthSource,
// turns each into a core::SkeletonFrame (SkeletonExtractor) and offers it to a RecordSink
// (rt's SPSC ring in the controller). It never blocks on the sink: a full sink is a counted
// drop. Health for the watchdogs goes through driver_common::DriverStatus:
//   kNotReady/kStarting     before the first frame;    kNotReady/kLearning  background learning
//   kOk                     a frame was analysed;      kUnhealthy/kBadFrame  wrong size
//   kUnhealthy/kInvalidData all-invalid depth;         kUnhealthy/kFrozenFrame identical frames
//   kUnhealthy/kStalled     no frame for stall_timeout (restart after restart_timeout, live;
//                           a recording fails after max(restart, max_index_gap + 1 s))
//   kUnhealthy/kOpenFailed  source would not open (retried every reopen_backoff)
//   kUnhealthy/kDeviceLost  the source failed (reopened, live sources)
//   kUnhealthy/kEndOfStream a recording ended;         kUnhealthy/kStopped  stop() called
// Flagged frames (bad, invalid, frozen) are pushed too, with count 0 and the flag set, so the
// loop sees the fault with the frame's own time stamp (SR-01). During background learning
// nothing is pushed: the stream stays "missing" and the robot stays stopped until it can see.
// Records carry the driver's own sequence number (1, 2, ... strictly increasing across
// reopens) and the capture time of the frame.
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/kinect/skeleton_extractor.hpp"

namespace cellguard::kinect {

/// What one step of the driver did.
enum class StepResult : std::uint8_t {
  kFrame = 0,     ///< a frame was read and a record produced (see last_record())
  kLearning = 1,  ///< a frame went into the background model (no record)
  kIdle = 2,      ///< no frame within the timeout
  kEnd = 3,       ///< the recording ended
  kFailed = 4,    ///< the source failed or would not open (see last_error())
};

class KinectDriver {
 public:
  KinectDriver() = default;
  KinectDriver(const KinectDriver&) = delete;
  KinectDriver& operator=(const KinectDriver&) = delete;
  ~KinectDriver();

  /// Validates p, takes the source and the sink (which must outlive the driver) and
  /// allocates every buffer. Errors: validate(p)'s, null source. Not real-time.
  [[nodiscard]] core::Status init(const KinectParams& p, std::unique_ptr<DepthSource> source,
                                  driver_common::RecordSink<core::SkeletonFrame>& sink);

  /// Starts the driver thread. false if not initialised or already running.
  bool start();
  /// Stops and joins the thread (bounded by the source's read slice, 50 ms), closes the source.
  void stop();
  [[nodiscard]] bool running() const noexcept { return running_.load(std::memory_order_acquire); }
  /// True once a recording has ended (or a non-live source failed): the thread has exited.
  [[nodiscard]] bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }

  /// One iteration without a thread (offline tools, tests): opens the source if needed, reads
  /// one frame within timeout_ns, analyses it and pushes the record. Not to be mixed with
  /// start(). Blocking up to the timeout; no heap after the source is open.
  StepResult step(std::int64_t timeout_ns);

  [[nodiscard]] const driver_common::DriverStatus& status() const noexcept { return status_; }
  /// Last record produced (step() users; not synchronised with a running thread).
  [[nodiscard]] const core::SkeletonFrame& last_record() const noexcept { return record_; }
  /// The frame behind last_record() (its source time, device stamp) — step() users only.
  [[nodiscard]] const DepthFrame& last_frame() const noexcept { return frame_; }
  [[nodiscard]] const SkeletonExtractor& extractor() const noexcept { return extractor_; }
  [[nodiscard]] const char* last_error() const noexcept { return error_; }
  [[nodiscard]] std::uint64_t bad_frames() const noexcept { return bad_frames_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t reopens() const noexcept { return reopens_.load(std::memory_order_relaxed); }

 private:
  void run();
  StepResult iterate(std::int64_t slice_ns);
  void fail(driver_common::DriverReason r, const char* what) noexcept;

  KinectParams p_{};
  std::unique_ptr<DepthSource> source_;
  driver_common::RecordSink<core::SkeletonFrame>* sink_{nullptr};
  SkeletonExtractor extractor_{};
  DepthFrame frame_{};
  core::SkeletonFrame record_{};
  driver_common::DriverStatus status_{};
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::atomic<std::uint64_t> bad_frames_{0};
  std::atomic<std::uint64_t> reopens_{0};
  bool ready_{false};
  bool open_{false};
  bool ever_opened_{false};
  std::uint64_t seq_{0};
  std::int64_t last_frame_ns_{0};
  std::int64_t next_open_ns_{0};
  char error_[1200]{};
};

}  // namespace cellguard::kinect
