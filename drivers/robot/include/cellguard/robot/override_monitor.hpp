#pragma once
// The robot interface's safety logic (SR-02, SR-10), free of DDS and threads so every
// transition is unit-tested: it watches the override stream and decides, per control period,
// what the robot is allowed to do.
//
// States: kStopped (protective stop: no override yet, or a fault) -> kResuming (valid overrides
// without a gap) -> kRunning (the newest valid override is applied) -> kStopped on any of:
//   - the applied override older than the deadline: its age counts from the earliest local time
//     it can have been made (the controller's stamp converted with the clock estimate, never
//     later than its receipt), so a delayed link is caught as surely as a dead controller
//     (SR-15); checked on the local clock every period, even if DDS said nothing,
//   - an override already older than the deadline when it arrives ("override_late"), or one
//     whose age cannot be bounded because there is no clock estimate yet ("clock_unknown"),
//   - DDS requested-deadline-missed or liveliness-lost status,
//   - an invalid sample: non-finite, over the limits, unknown codes, sequence not increasing.
// kResuming -> kRunning only after valid overrides for resume_holdoff_ns. Any fault restarts
// the hold-off. Thread-safe: the receiver thread feeds samples and faults, the control thread
// calls tick(); one short mutex section each, no allocation.
#include <array>
#include <climits>
#include <cstdint>
#include <mutex>

#include "cellguard/link/mapping.hpp"
#include "cellguard/robot/adapter.hpp"

namespace cellguard::robot {

enum class StopReason : std::uint8_t {
  kNone = 0,
  kNoOverride,       ///< "no_override": none received yet (start-up)
  kTimeout,          ///< "override_timeout": local clock saw no valid override within the deadline
  kDeadlineMissed,   ///< "deadline_missed": DDS requested-deadline-missed status
  kLivelinessLost,   ///< "liveliness_lost": DDS liveliness lost (writer dead or hung)
  kNonFinite,        ///< "invalid_non_finite"
  kOutOfRange,       ///< "invalid_out_of_range": over the robot's speed limit, scale outside [0, 1]
  kBadCode,          ///< "invalid_code"
  kInconsistent,     ///< "invalid_inconsistent"
  kSequence,         ///< "sequence_backwards": sequence number not increasing
  kShutdown,         ///< "shutdown": the robot interface is stopping
  kSecondWriter,     ///< "second_writer": more than one override writer matched (WriterPin)
  kLate,             ///< "override_late": older than the deadline on arrival (delayed link)
  kNoClock,          ///< "clock_unknown": no estimate of the controller's clock to age it by
};
/// Reason name as printed in the JSON event lines (static storage).
[[nodiscard]] const char* to_string(StopReason r) noexcept;

enum class MonitorState : std::uint8_t { kStopped = 0, kResuming = 1, kRunning = 2 };

struct MonitorParams {
  std::int64_t deadline_ns{20'000'000};         ///< link.override_deadline_ms
  std::int64_t resume_holdoff_ns{200'000'000};  ///< robot_interface.resume_holdoff_ms
  link::OverrideLimits limits{};                ///< robot_interface.max_tcp_speed_mps
};

/// One state change, for the JSON event log.
struct MonitorEvent {
  enum class Kind : std::uint8_t { kProtectiveStop, kResume } kind{Kind::kProtectiveStop};
  StopReason reason{StopReason::kNone};
  std::int64_t t_ns{0};
  std::uint64_t seq{0};  ///< newest override seq seen at that moment
};

struct MonitorCounters {
  std::uint64_t accepted{0};
  std::uint64_t rejected{0};
  std::uint64_t protective_stops{0};
  std::uint64_t resumes{0};
  std::uint64_t events_dropped{0};
};

inline constexpr std::size_t kMaxPendingEvents = 64;

class OverrideMonitor {
 public:
  explicit OverrideMonitor(const MonitorParams& p) noexcept : p_(p) {}

  /// Marks an override whose making time cannot be bounded (no clock estimate).
  static constexpr std::int64_t kUnknownMadeNs = INT64_MIN;

  /// A received sample at local time rx_ns, made no earlier than made_ns (local clock: the
  /// controller's stamp converted at its earliest, see link::earliest_local_ns; kUnknownMadeNs
  /// when it cannot be bounded): validated, sequence-checked, aged, then either stored as the
  /// newest valid override or turned into a protective stop. Receiver thread. RT-safe.
  void on_sample(const link::wire::VelocityOverride& sample, std::int64_t rx_ns, std::int64_t made_ns) noexcept;
  /// Same, for a peer on this host's clock that stamps on sending: made at its receipt at the
  /// latest (the unit tests' and same-process users' form).
  void on_sample(const link::wire::VelocityOverride& sample, std::int64_t rx_ns) noexcept {
    on_sample(sample, rx_ns, rx_ns);
  }
  /// A fault reported by DDS (deadline missed, liveliness lost) or by the process (shutdown).
  void on_fault(StopReason reason, std::int64_t now_ns) noexcept;
  /// More than one override writer is matched (true) or no longer (false). While true the robot
  /// is held in a protective stop ("second_writer") whatever the samples say; afterwards it
  /// resumes only after resume_holdoff_ns of valid overrides received after the conflict ended.
  void on_writer_conflict(bool conflict, std::int64_t now_ns) noexcept;
  /// The command to apply at now_ns; also enforces the local deadline and the hold-off.
  /// Control thread. RT-safe.
  [[nodiscard]] AppliedCommand tick(std::int64_t now_ns) noexcept;
  /// Takes the oldest pending event; false when none.
  bool pop_event(MonitorEvent& out) noexcept;

  [[nodiscard]] MonitorState state() const noexcept;
  [[nodiscard]] StopReason last_stop_reason() const noexcept;
  [[nodiscard]] MonitorCounters counters() const noexcept;

 private:
  void stop_locked(StopReason r, std::int64_t t_ns) noexcept;
  void push_locked(const MonitorEvent& e) noexcept;

  MonitorParams p_;
  mutable std::mutex mu_;
  MonitorState state_{MonitorState::kStopped};
  StopReason reason_{StopReason::kNoOverride};
  link::SequenceGuard seq_;
  core::VelocityOverride latest_{};
  std::int64_t latest_rx_ns_{0};
  std::int64_t latest_made_ns_{0};
  bool have_latest_{false};
  bool writer_conflict_{false};
  std::int64_t resuming_since_ns_{0};
  std::array<MonitorEvent, kMaxPendingEvents> events_{};
  std::size_t ev_head_{0};
  std::size_t ev_count_{0};
  MonitorCounters counters_{};
};

}  // namespace cellguard::robot
