#pragma once
// The control loop's tick (SPEC §1, §8; SR-01, SR-07, SR-08, SR-11): drain the input rings,
// run the watchdogs, step core's Supervisor, hand the outputs to the publisher, the record log
// and the logger through rings, and time each stage. Runs on a LoopRunner thread; everything in
// tick() is real-time safe (no heap, no lock, no system call, no logger, no exception).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/channels.hpp"
#include "cellguard/rt/heartbeat.hpp"
#include "cellguard/rt/latest_value.hpp"
#include "cellguard/rt/loop_runner.hpp"
#include "cellguard/rt/params.hpp"
#include "cellguard/rt/watchdog.hpp"

namespace cellguard::rt {

/// Where the loop's inputs come from. A stream with no source is "disabled"; a required stream
/// (core's watchdog.<stream>.required) must have one. Camera and robot take either a ring
/// (newest record wins, older ones count as superseded) or a latest-value channel.
/// Heartbeats are optional; when given, silence or a failed/stopped state is a fault.
struct LoopInputs {
  CameraRing* camera{nullptr};
  CameraChannel* camera_latest{nullptr};
  SkeletonRing* kinect{nullptr};
  SkeletonRing* external{nullptr};
  RobotRing* robot{nullptr};
  RobotChannel* robot_latest{nullptr};
  const HeartbeatSource* camera_heartbeat{nullptr};
  const HeartbeatSource* kinect_heartbeat{nullptr};
  const HeartbeatSource* link_heartbeat{nullptr};      ///< robot-state receiver thread
  const HeartbeatSource* external_heartbeat{nullptr};  ///< external-tracker receiver thread
};

/// Wakes the publisher thread when the loop has pushed a TickOutputs, so the publisher sleeps
/// instead of polling the output ring. Called on the loop thread right after a successful push:
/// an implementation must be real-time safe (no heap, no lock, bounded; e.g. an atomic
/// increment and a FUTEX_WAKE). Implemented outside rt (the DDS link's doorbell).
class OutputNotifier {
 public:
  OutputNotifier() = default;
  OutputNotifier(const OutputNotifier&) = delete;
  OutputNotifier& operator=(const OutputNotifier&) = delete;
  virtual void outputs_ready() noexcept = 0;

 protected:
  ~OutputNotifier() = default;
};

/// Where the loop's outputs go. outputs is required; record, events and notify are optional.
struct LoopOutputs {
  OutputRing* outputs{nullptr};  ///< every tick's TickOutputs, for the publisher thread
  OutputNotifier* notify{nullptr};  ///< told after every successful push to outputs
  RecordRing* record{nullptr};   ///< record log entries (SR-11), for the record writer thread
  EventRing* events{nullptr};    ///< state changes and faults, for the logger thread
};

/// Per-stream input accounting (loop thread writes, snapshot via LoopStatus).
struct StreamCounters {
  std::uint64_t received{0};      ///< records taken off the ring / channel
  std::uint64_t consumed{0};      ///< records handed to core
  std::uint64_t superseded{0};    ///< newest-only streams: older records skipped for a newer one
  std::uint64_t skipped{0};       ///< skeleton backlog beyond kMaxSkeletonFramesPerTick, oldest dropped
  std::uint64_t duplicates{0};    ///< re-sent records withheld from core (frozen)
  std::uint64_t out_of_order{0};
  std::uint64_t stamp_stuck{0};
  std::uint64_t heartbeat_faults{0};  ///< ticks on which the producer's heartbeat was not alive
};

/// Snapshot of the loop, published every tick (LatestValue: wait-free for the loop).
struct LoopStatus {
  std::uint64_t tick{0};
  std::int64_t now_ns{0};
  core::SafetyMode mode{core::SafetyMode::kProtectiveStop};
  core::SupervisorState supervisor_state{core::SupervisorState::kStartup};
  std::uint8_t final_stop_requested{0};
  std::uint8_t final_stop_sent{0};
  std::uint32_t faults{0};  ///< InputHealth.faults of the last tick
  core::InputHealth health{};
  std::uint64_t reasons{0};
  core::SupervisorCounters supervisor{};
  std::array<StreamCounters, core::kStreamCount> streams{};
  std::uint64_t outputs_pushed{0};
  std::uint64_t record_ticks_recorded{0};
  std::uint64_t record_ticks_lost{0};  ///< ticks not recorded because the record ring was full
  std::uint64_t record_gaps{0};        ///< gaps marked (or pending) in the log
};

/// Ring drop counters, read from any thread (the rings' own atomics).
struct RingDrops {
  std::uint64_t camera{0};
  std::uint64_t kinect{0};
  std::uint64_t external{0};
  std::uint64_t robot{0};
  std::uint64_t outputs{0};
  std::uint64_t record{0};  ///< entries not recorded (see LoopStatus::record_ticks_lost)
  std::uint64_t events{0};
};

class ControlLoop final : public Tickable {
 public:
  ControlLoop() noexcept = default;

  /// Validates both parameter sets and the wiring, initialises core's Supervisor and the
  /// watchdogs. Returns the first problem (field = YAML key path, or "wiring.<what>"). Not RT.
  [[nodiscard]] core::Status init(const core::SupervisorParams& supervisor_params, const LoopParams& loop_params,
                                  const LoopInputs& inputs, const LoopOutputs& outputs) noexcept;

  /// One tick (LoopRunner calls it). Real-time safe.
  void tick(TickContext& ctx) noexcept override;

  /// Asks for the final stop (kFaultOperatorStop): from the next tick on, every output is a
  /// protective stop. Any thread. The app then waits for final_stop_sent() before stopping.
  void request_final_stop() noexcept;
  /// True once a stop override carrying the operator-stop reason is in the output ring. Any thread.
  [[nodiscard]] bool final_stop_sent() const noexcept { return final_stop_sent_.load(std::memory_order_acquire); }

  /// Newest status snapshot, from any non-loop thread (readers share a mutex; the loop never
  /// takes it). Returns false before the first tick. Not RT.
  bool read_status(LoopStatus& out) noexcept;

  /// Drop counters of every ring the loop uses. Any thread.
  [[nodiscard]] RingDrops ring_drops() const noexcept;

  /// Record-log totals for the End entry: valid once the loop thread has stopped.
  [[nodiscard]] record::EndEntry record_totals() const noexcept;

  [[nodiscard]] const core::Supervisor& supervisor() const noexcept { return supervisor_; }
  [[nodiscard]] const LoopParams& loop_params() const noexcept { return loop_params_; }
  [[nodiscard]] const LoopInputs& inputs() const noexcept { return in_; }
  [[nodiscard]] const LoopOutputs& outputs() const noexcept { return out_; }

 private:
  std::size_t read_skeletons(SkeletonRing* ring, std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick>& buf,
                             core::StreamId s, std::int64_t now_ns) noexcept;
  void check_heartbeat_of(const HeartbeatSource* hb, core::StreamId s, std::int64_t now_ns, std::uint64_t tick,
                          core::InputHealth& health) noexcept;
  void record_tick(const core::TickInputs& in, const TickContext& ctx, const core::TickOutputs& out) noexcept;
  void emit(const LoopEvent& e) noexcept;
  void emit_changes(const TickContext& ctx, const core::InputHealth& health, const core::TickOutputs& out) noexcept;

  core::Supervisor supervisor_{};
  LoopParams loop_params_{};
  LoopInputs in_{};
  LoopOutputs out_{};
  bool initialised_{false};

  std::array<StreamWatchdog, core::kStreamCount> watchdogs_{};
  std::array<HeartbeatVerdict, core::kStreamCount> heartbeat_verdicts_{};

  // Receive buffers: the records handed to core this tick.
  core::ObstacleFrame camera_{};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> kinect_{};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> external_{};
  core::RobotState robot_{};
  // A source's rejection marker found among the records drained this tick: handed to core in
  // place of the newest (which the watchdog still observed), so no rejection is superseded.
  // (A LatestValue channel keeps only the newest value: a marker there can be overwritten.)
  core::ObstacleFrame camera_rejected_{};
  core::RobotState robot_rejected_{};
  template <class R>
  static bool is_rejected_record(const R& r) noexcept {
    return core::is_rejected(r.flags);
  }

  // Change detection for the log.
  bool started_{false};
  std::int64_t first_tick_ns_{0};
  core::SafetyMode prev_mode_{core::SafetyMode::kProtectiveStop};
  core::SupervisorState prev_sup_state_{core::SupervisorState::kStartup};
  std::array<core::StreamHealth, core::kStreamCount> prev_health_{};
  std::uint32_t prev_faults_{0};
  bool output_dropping_{false};

  // Record-log gap bookkeeping (loop thread; read after it stopped).
  bool gap_pending_{false};
  record::GapEntry gap_{};

  LoopStatus status_{};
  LatestValue<LoopStatus> status_channel_{};
  std::mutex status_mutex_;     // readers only
  LoopStatus status_read_{};    // guarded by status_mutex_
  bool status_valid_{false};    // guarded by status_mutex_
  std::atomic<bool> final_stop_requested_{false};
  std::atomic<bool> final_stop_sent_{false};
  bool final_stop_logged_{false};
};

/// Shutdown helper for the app: requests the final stop, waits (polling, not RT) until it is in
/// the output ring or timeout_ns passed, then stops the runner. Returns final_stop_sent().
bool stop_with_final_stop(LoopRunner& runner, ControlLoop& loop, std::int64_t timeout_ns) noexcept;

}  // namespace cellguard::rt
