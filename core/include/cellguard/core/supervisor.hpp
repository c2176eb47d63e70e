#pragma once
// The safety supervisor: one step per control-loop tick, from the newest inputs to the safety
// state and the velocity override (SPEC §5-§8). Pure: time is the now_ns argument, no clock,
// no I/O, no heap, no exceptions. Deterministic: the same init() and the same sequence of
// step() calls give bit-identical outputs (SR-11).
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/core/strategy.hpp"
#include "cellguard/core/tick_view.hpp"
#include "cellguard/core/tracker.hpp"

namespace cellguard::core {

/// What one tick hands the supervisor. Pointers are to records that arrived since the previous
/// tick (nullptr / count 0 when nothing new); the supervisor keeps its own copy of the newest.
struct TickInputs {
  const ObstacleFrame* camera{nullptr};      ///< newest overhead-camera frame, if any new
  const SkeletonFrame* kinect{nullptr};      ///< new built-in skeleton frames, arrival order
  std::size_t kinect_count{0};
  const SkeletonFrame* external{nullptr};    ///< new external-tracker skeleton frames
  std::size_t external_count{0};
  const RobotState* robot{nullptr};          ///< newest robot state, if any new
  InputHealth health{};                      ///< rt watchdogs' verdict (SR-01)
};

struct TickOutputs {
  SafetyState state{};
  VelocityOverride command{};
};

/// Monotonic counters for diagnostics and the timing/evidence report.
struct SupervisorCounters {
  std::uint64_t ticks{0};
  std::uint64_t protective_stops{0};       ///< transitions into protective stop
  std::uint64_t invalid_records{0};        ///< records rejected by content checks (here or by their source)
  /// The same, per stream (StreamId) and reason (InvalidReason): the diagnostics' counts.
  std::array<std::array<std::uint64_t, kInvalidReasonCount>, kStreamCount> invalid_by_reason{};
  std::uint64_t capacity_exceeded{0};      ///< persons/obstacles/frames beyond capacity
  std::uint64_t gated_measurements{0};     ///< Kalman innovation-gate rejections
  std::uint64_t output_rejected{0};        ///< overrides replaced by a stop (SR-10)
  std::uint64_t clock_faults{0};           ///< now_ns going backwards
  std::uint64_t stale_records{0};          ///< records older than their stream's max age on arrival (ignored)
  std::uint64_t unknown_persons{0};        ///< persons taken as humans of unknown speed (SPEC §7)
  std::uint64_t lost_in_zone{0};           ///< persons lost near the robot (hold latched)
};

/// Top-level supervisor state (explicit state machine, STYLE 10).
enum class SupervisorState : std::uint8_t {
  kStartup = 0,      ///< no step yet, or required inputs never all healthy
  kFault = 1,        ///< protective stop: a fault is present
  kRecovering = 2,   ///< faults cleared, waiting recovery_holdoff_ns with a stop output
  kActive = 3,       ///< strategies decide the override
};

class Supervisor {
 public:
  Supervisor() = default;

  /// Validates and stores the parameters and resets all state. Not real-time.
  [[nodiscard]] Status init(const SupervisorParams& params) noexcept;

  /// Forgets all tracks, latches and stored inputs; keeps the parameters.
  void reset() noexcept;

  /// One control-loop tick at time now_ns (CLOCK_MONOTONIC ns). Real-time safe: bounded time,
  /// no allocation, no blocking. Any invalid input yields a protective stop with its reason.
  [[nodiscard]] TickOutputs step(const TickInputs& in, std::int64_t now_ns) noexcept;

  [[nodiscard]] const SupervisorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] SupervisorState state() const noexcept { return state_; }
  [[nodiscard]] const SupervisorParams& params() const noexcept { return params_; }
  [[nodiscard]] const PersonTracker& tracker() const noexcept { return tracker_; }

 private:
  struct StreamMemory {
    std::int64_t last_stamp_ns{0};
    std::uint64_t last_seq{0};
    bool seen{false};
    bool content_invalid{false};  ///< newest record failed its content checks
    bool frozen{false};           ///< newest record flagged frozen by its driver
    bool not_ready{false};        ///< newest record says the sensor cannot see yet
  };

  std::uint64_t check_streams(const TickInputs& in, std::int64_t now_ns) noexcept;
  void ingest_skeletons(const SkeletonFrame* frames, std::size_t count, StreamId stream, std::uint64_t& reasons) noexcept;
  /// The stream's newest record failed its content checks (or its source rejected it): the
  /// stream is invalid until a good record arrives (SR-01). Counted per stream and reason.
  void mark_invalid(StreamId stream, InvalidReason reason) noexcept;
  void keep_unknown(const Person& person, std::int64_t stamp_ns) noexcept;
  void watch_lost_persons(std::int64_t now_ns) noexcept;
  TickOutputs decide(std::int64_t now_ns, std::uint64_t reasons) noexcept;
  TickOutputs make_stop(std::int64_t now_ns, std::uint64_t reasons) noexcept;
  void finish(TickOutputs& out, std::int64_t now_ns) noexcept;

  SupervisorParams params_{};
  std::int64_t last_now_ns_{0};
  std::int64_t recovery_since_ns_{0};
  std::uint64_t tick_seq_{0};
  std::uint64_t override_seq_{0};

  std::array<StreamMemory, kStreamCount> streams_{};
  ObstacleFrame camera_{};
  RobotState robot_{};
  PersonTracker tracker_{};
  StrategyMemory strategy_memory_{};
  std::array<UnknownPerson, kMaxUnknownPersons> unknown_{};
  SupervisorCounters counters_{};
  // Per-tick scratch, members so the loop thread's stack stays small (tick_view.hpp).
  TickView view_{};
  ConstraintSet constraints_{};
  // The small members last (no padding between the large ones).
  SupervisorState state_{SupervisorState::kStartup};
  InvalidReason last_invalid_reason_{InvalidReason::kNone};
  bool initialised_{false};
  bool have_now_{false};
};

}  // namespace cellguard::core
