#pragma once
// Input watchdogs of the control loop (SPEC §8, SR-01): per stream maximum age on the local
// monotonic clock, frozen detection (sequence or capture time not advancing), ordering, and
// driver heartbeats. Their verdict is the InputHealth half of the supervisor's inputs.
// Pure state machines of (record, now_ns): no clock, no allocation; tested in simulated time.
#include <cstdint>

#include "cellguard/core/records.hpp"
#include "cellguard/rt/heartbeat.hpp"

namespace cellguard::rt {

struct StreamWatchdogConfig {
  bool enabled{false};              ///< a producer is connected to this stream
  std::int64_t max_age_ns{100'000'000};  ///< newest capture stamp older than this -> kStale
  std::int64_t future_tolerance_ns{5'000'000};  ///< stamps further ahead of now -> kInvalid
};

/// What the watchdog made of one received record.
enum class RecordVerdict : std::uint8_t {
  kFresh = 0,       ///< sequence and capture time advanced: hand it to the supervisor
  kDuplicate = 1,   ///< same sequence and stamp as the previous record: not new data (frozen)
  kStampStuck = 2,  ///< sequence advanced, capture time did not (frozen source): dropped
  kOutOfOrder = 3,  ///< sequence or capture time went backwards, or the stamp is not a
                    ///< plausible time (<= 0, beyond now + tolerance): invalid, dropped
};

struct StreamWatchdogCounters {
  std::uint64_t received{0};
  std::uint64_t duplicates{0};
  std::uint64_t stamp_stuck{0};
  std::uint64_t out_of_order{0};
  std::uint64_t bad_stamp{0};  ///< stamps <= 0 or beyond now + future tolerance (never adopted)
};

class StreamWatchdog {
 public:
  /// Sets the limits and forgets everything seen. Not for the tick path.
  void configure(const StreamWatchdogConfig& c) noexcept;

  /// Feeds one received record (in arrival order) at the tick time now_ns. Real-time safe.
  RecordVerdict observe(std::uint64_t seq, std::int64_t stamp_ns, std::int64_t now_ns) noexcept;

  /// Health at now_ns: kDisabled, kMissing (nothing yet), kInvalid (order broken or stamp in
  /// the future), kStale (too old), kFrozen (not advancing), else kOk. Real-time safe.
  [[nodiscard]] core::StreamHealth evaluate(std::int64_t now_ns) const noexcept;

  [[nodiscard]] const StreamWatchdogCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] bool enabled() const noexcept { return cfg_.enabled; }
  [[nodiscard]] std::int64_t last_stamp_ns() const noexcept { return last_stamp_ns_; }
  [[nodiscard]] std::uint64_t last_seq() const noexcept { return last_seq_; }

 private:
  StreamWatchdogConfig cfg_{};
  bool seen_{false};
  bool frozen_{false};
  bool out_of_order_{false};
  bool bad_stamp_{false};
  std::uint64_t last_seq_{0};
  std::int64_t last_stamp_ns_{0};
  StreamWatchdogCounters counters_{};
};

/// Heartbeat verdict of one producer thread at now_ns. A thread that never beat is given
/// timeout_ns from grace_start_ns (the loop's first tick) to start. Real-time safe.
enum class HeartbeatVerdict : std::uint8_t { kAlive = 0, kSilent = 1, kFailed = 2, kStopped = 3 };
[[nodiscard]] HeartbeatVerdict check_heartbeat(const HeartbeatSample& s, std::int64_t now_ns,
                                               std::int64_t timeout_ns, std::int64_t grace_start_ns) noexcept;

}  // namespace cellguard::rt
