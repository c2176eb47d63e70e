#pragma once
// Reads the controller's record log (rt/record_format.hpp) for the judge: every tick's
// decision, every sensor record consumed with the override it fed, and — by re-running core's
// Supervisor on the recorded inputs, exactly as the controller ran it (SR-11) — the Kalman
// estimates of chosen joints at each measurement (paper §5.1). Tolerates a log cut short (a
// controller killed with -9): everything before the cut is used and the cut is reported.
// Not real-time code.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cellguard/core/params.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

struct TrackingRequest {
  core::StreamId stream{core::StreamId::kExternalSkeleton};  ///< skeleton stream to evaluate
  std::vector<core::JointId> joints;
  /// Ground-truth position of a joint at a capture time: picks the person in each frame and
  /// the track in the tracker.
  std::function<Eigen::Vector3d(core::JointId, std::int64_t capture_ns)> truth;
  /// Maps a recorded skeleton frame (seq, stamp) to its true capture time (the DDS receiver
  /// re-stamps frames with the local receive time). Empty: the recorded stamp.
  std::function<std::int64_t(std::uint64_t seq, std::int64_t stamp_ns)> capture_of;
};

struct RecordLogData {
  bool opened{false};
  std::uint32_t version{0};    ///< record log format version (rt/record_format.hpp)
  bool complete{false};        ///< an End entry closed the log
  std::string message;         ///< why reading stopped early (empty when complete)
  std::uint64_t ticks_read{0};
  bool replay_consistent{true};  ///< core reproduced the recorded decisions
  std::uint64_t replay_first_mismatch_tick{0};
  core::SupervisorParams params{};
  std::vector<TickSample> ticks;
  std::vector<ConsumedRecord> consumed;
  std::vector<TrackingSample> tracking;
};

/// Reads (and, when tracking is given, replays) a record log. capture_of maps consumed
/// records' stamps as in TrackingRequest (applies to external-skeleton records; may be empty).
[[nodiscard]] RecordLogData read_record_log(
    const std::string& path, const TrackingRequest* tracking = nullptr,
    const std::function<std::int64_t(std::uint64_t, std::int64_t)>& external_capture_of = {});

}  // namespace cellguard::hil
