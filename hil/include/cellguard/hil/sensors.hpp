#pragma once
// The rig's synthetic sensors, each on its own thread at 30 Hz on absolute deadlines:
//   CameraFeeder   renders the scripted scene through the calibrated camera model into the
//                  camera's shared-memory segment, stamped with the capture instant;
//   DepthFeeder    renders Kinect-like depth frames into the Kinect's segment (depth mode);
//   SkeletonFeeder publishes noisy skeleton records on the external-skeleton topic.
// A frame shows the scene at its capture instant and is rendered ahead of it, so the stamp is
// the capture time and the write happens at that time (render time is not latency). Before
// scenario time 0 the feeders show the empty cell (the camera learns its background from it).
// Sensor faults of the scenario (drop, freeze, delay, corrupt; faults.hpp decides which
// applies when and records it) are applied by the feeder of the stream, with the capture stamp
// of the last good frame before them (the reference of the SR-01 bound). Not real-time code.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "cellguard/core/camera_model.hpp"
#include "cellguard/hil/faults.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/timeline.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/link/participant.hpp"

namespace cellguard::hil {

/// Scenario time base shared by the rig's threads: 0 until the scenario starts.
class WorldClock {
 public:
  void start_at(std::int64_t t0_ns) noexcept { t0_ns_.store(t0_ns, std::memory_order_release); }
  [[nodiscard]] std::int64_t t0_ns() const noexcept { return t0_ns_.load(std::memory_order_acquire); }
  /// Scenario time of a CLOCK_MONOTONIC instant; negative before the start (or before t0 is known).
  [[nodiscard]] double scenario_s(std::int64_t t_ns) const noexcept {
    const std::int64_t t0 = t0_ns();
    return t0 == 0 ? -1.0 : static_cast<double>(t_ns - t0) * 1e-9;
  }

 private:
  std::atomic<std::int64_t> t0_ns_{0};
};

struct FeederStats {
  std::atomic<std::uint64_t> frames{0};        ///< frames written / published
  std::atomic<std::uint64_t> late{0};          ///< writes more than 5 ms after their capture instant
  std::atomic<std::uint64_t> errors{0};        ///< write failures
  std::atomic<std::int64_t> max_render_ns{0};  ///< slowest frame preparation
};

/// Common thread shell of the feeders: an absolute 30 Hz schedule and the fault windows.
class Feeder {
 public:
  Feeder(const Scenario& s, const WorldClock& clock, StreamSel stream, double fps);
  Feeder(const Feeder&) = delete;
  Feeder& operator=(const Feeder&) = delete;
  virtual ~Feeder();

  /// Deliver frames at SCHED_FIFO priority (0 = normal scheduling): a sensor is hardware with
  /// its own clock, so on a loaded machine the rig should not be the one that stalls. Frames
  /// are still prepared at normal priority. Best effort. Call before start().
  void set_delivery_priority(int fifo_priority) noexcept { rt_priority_ = fifo_priority; }
  /// Starts the thread. false with a reason when the feeder could not be prepared.
  bool start(std::string& error);
  void stop();
  [[nodiscard]] const FeederStats& stats() const noexcept { return stats_; }
  /// Faults of this feeder's stream as injected so far.
  [[nodiscard]] std::vector<InjectedFault> faults() const { return faults_.injected(); }

 protected:
  /// Prepares the frame showing scenario time t_s (t_s < 0: empty cell). Feeder thread.
  virtual void prepare(double t_s, std::int64_t capture_ns) = 0;
  /// Delivers the prepared frame with its capture stamp (normal operation).
  virtual bool deliver(std::int64_t capture_ns) = 0;
  /// Delivers the previous frame again (freeze: same content / same sequence).
  virtual bool deliver_frozen(std::int64_t capture_ns) = 0;
  /// Delivers a corrupt frame.
  virtual bool deliver_corrupt(std::int64_t capture_ns) = 0;
  /// Keeps the prepared frame for delivery later (delay); returns a handle for deliver_held().
  virtual void hold(std::int64_t capture_ns) = 0;
  /// Delivers the oldest held frame (with its original stamp); false when none.
  virtual bool deliver_held() = 0;
  /// Forgets every held frame.
  virtual void discard_held() = 0;
  virtual bool open(std::string& error) = 0;
  virtual void close() = 0;

  const Scenario& scenario_;
  const WorldClock& clock_;

 private:
  void run();

  std::int64_t period_ns_;
  SensorFaults faults_;
  FeederStats stats_;
  std::atomic<bool> stop_{false};
  int rt_priority_{0};
  std::thread thread_;
};

/// Overhead camera frames into shared memory (grey, noise so no two frames are identical).
std::unique_ptr<Feeder> make_camera_feeder(const Scenario& s, const WorldClock& clock, const core::CameraModel& cam,
                                           const std::string& shm_name, double noise_sigma);

/// Skeleton records on the external-skeleton topic. Joints outside the Kinect's field of
/// view (intrinsics, extrinsics of the cell) are not reported. capture_of() maps a published
/// sequence number to its capture stamp (the receiver re-stamps with its receive time).
class SkeletonFeeder;
std::unique_ptr<Feeder> make_skeleton_feeder(const Scenario& s, const WorldClock& clock,
                                             const kinect::KinectParams& kinect, link::Participant& participant,
                                             SkeletonFeeder** handle);
/// Capture stamp of a published skeleton frame (0 when unknown). Thread-safe.
std::int64_t skeleton_capture_of(const SkeletonFeeder* f, std::uint64_t seq);

/// Depth frames into shared memory (depth mode). nullptr with a reason when this build has
/// no synthetic depth renderer.
std::unique_ptr<Feeder> make_depth_feeder(const Scenario& s, const WorldClock& clock,
                                          const kinect::KinectParams& kinect, const std::string& shm_name,
                                          std::string& error);

}  // namespace cellguard::hil
