#pragma once
// The one place where core records and wire samples are mapped onto each other (SPEC §9).
// to_wire() is total. from_wire() validates while it maps: a sample with a non-finite number,
// a value out of range, an unknown enum code or a count over capacity is rejected with the
// reason, and the caller counts it (a bad DDS sample is never a crash or a silent wrong answer).
// All functions are allocation-free and noexcept (real-time safe), though they run on link
// threads, not on the control loop.
#include <cstdint>

#include "cellguard/core/records.hpp"
#include "cellguard/link/wire.hpp"

namespace cellguard::link {

/// Why a received sample was rejected.
enum class RxError : std::uint8_t {
  kNone = 0,
  kNonFinite,     ///< NaN or Inf somewhere in the sample
  kOutOfRange,    ///< position, speed or ratio beyond its limit
  kBadCode,       ///< enum code not defined
  kCapacity,      ///< count larger than the fixed capacity
  kInconsistent,  ///< fields that contradict each other
  kSequence,      ///< sequence number not increasing (or zero)
  kNoClock,       ///< a peer's stamp that cannot be dated here (no clock estimate of its host yet)
  kCount,
};
inline constexpr std::size_t kRxErrorCount = static_cast<std::size_t>(RxError::kCount);

/// Short name of a rejection reason, e.g. "non_finite" (static storage).
[[nodiscard]] const char* to_string(RxError e) noexcept;

/// The supervisor's reason for a receiver's rejection (core::InvalidReason, same meaning).
[[nodiscard]] constexpr core::InvalidReason invalid_reason_of(RxError e) noexcept {
  switch (e) {
    case RxError::kNone: return core::InvalidReason::kNone;
    case RxError::kNonFinite: return core::InvalidReason::kNonFinite;
    case RxError::kOutOfRange: return core::InvalidReason::kOutOfRange;
    case RxError::kBadCode: return core::InvalidReason::kBadCode;
    case RxError::kCapacity: return core::InvalidReason::kCapacity;
    case RxError::kInconsistent: return core::InvalidReason::kInconsistent;
    case RxError::kSequence: return core::InvalidReason::kSequence;
    case RxError::kNoClock: return core::InvalidReason::kStamp;
    case RxError::kCount: break;
  }
  return core::InvalidReason::kBadCode;
}

/// Plausibility limits for received sensor and robot samples (core's LimitParams).
struct InputLimits {
  double max_position_m{10.0};      ///< |coordinate| beyond this is invalid
  double max_speed_mps{10.0};       ///< |velocity| beyond this is invalid
  /// true: every peer stamps with this host's CLOCK_MONOTONIC (same host, or PTP-disciplined
  /// clocks), so receivers keep the capture stamps and a stream that arrives late but steadily
  /// is seen as stale (link.shared_clock). false: records are stamped on receipt.
  bool peer_clock_shared{false};
};

/// Limits the robot interface applies to an override (SR-10).
struct OverrideLimits {
  double max_tcp_speed_mps{1.0};    ///< |tcp_vel_mps| beyond this is invalid
};

void to_wire(const core::SafetyState& in, wire::SafetyState& out) noexcept;
void to_wire(const core::VelocityOverride& in, wire::VelocityOverride& out) noexcept;
void to_wire(const core::RobotState& in, wire::RobotState& out) noexcept;
void to_wire(const core::ObstacleFrame& in, wire::ObstacleFrame& out) noexcept;
void to_wire(const core::SkeletonFrame& in, wire::SkeletonFrame& out) noexcept;

/// Override as the robot interface accepts it: finite; |tcp_vel_mps| <= max; speed_scale in
/// [0, 1]; known command and mode codes; a protective-stop mode must carry kStop.
[[nodiscard]] RxError from_wire(const wire::VelocityOverride& in, const OverrideLimits& lim,
                                core::VelocityOverride& out) noexcept;
/// Robot state: finite; positions within max_position_m; velocities within max_speed_mps;
/// capsule_count <= kMaxCapsules with radii in [0, max_position_m], end velocities within
/// max_speed_mps, velocity-map entries finite within +-100; stop deceleration in [0, 1000] m/s^2; unit orientation
/// quaternion (|q| within 1e-3 of 1). out.stamp_ns is the wire (robot host) stamp; the
/// receiver replaces it with the local receive time.
[[nodiscard]] RxError from_wire(const wire::RobotState& in, const InputLimits& lim,
                                core::RobotState& out) noexcept;
/// Obstacle frame: finite; count <= kMaxObstacles; centres within max_position_m; extents in
/// [0, max_position_m]; non-negative pixel sizes.
[[nodiscard]] RxError from_wire(const wire::ObstacleFrame& in, const InputLimits& lim,
                                core::ObstacleFrame& out) noexcept;
/// Skeleton frame: finite; count <= kMaxPersons; valid joints within max_position_m;
/// confidence in [0, 1].
[[nodiscard]] RxError from_wire(const wire::SkeletonFrame& in, const InputLimits& lim,
                                core::SkeletonFrame& out) noexcept;
/// Safety state (monitors, tests): known codes, finite numbers.
[[nodiscard]] RxError from_wire(const wire::SafetyState& in, core::SafetyState& out) noexcept;

/// Sequence guard of one received stream: accepts strictly increasing, non-zero sequence
/// numbers. A rejected number becomes the new baseline, so a restarted peer (counting from 1
/// again) is rejected once and then accepted, while a replayed old sample is always caught.
class SequenceGuard {
 public:
  /// kNone when seq continues the stream, kSequence otherwise. Real-time safe.
  [[nodiscard]] RxError accept(std::uint64_t seq) noexcept {
    const bool ok = seq != 0 && (!have_ || seq > last_);
    have_ = true;
    last_ = seq;
    return ok ? RxError::kNone : RxError::kSequence;
  }
  [[nodiscard]] std::uint64_t last() const noexcept { return last_; }

 private:
  std::uint64_t last_{0};
  bool have_{false};
};

/// Local stamp of received records when the peer's clock is not ours (link.shared_clock false):
/// the loop's watchdogs age records on this host's clock, so records are stamped on receipt, but
/// only while the peer's own capture stamp advances. A peer that re-sends old data under new
/// sequence numbers (a robot interface repeating its last cached state, a sensor node repeating
/// a frame) keeps the previous local stamp: the watchdog sees the stamp stuck (frozen), then the
/// age grow (stale). Local stamps are strictly increasing (two samples taken in one batch never
/// look stuck). reset() after a peer restart (its sequence restarted): a new remote baseline.
class RemoteStamper {
 public:
  /// The local stamp for a record the peer stamped remote_ns, received at rx_ns. Real-time safe.
  [[nodiscard]] std::int64_t stamp(std::int64_t remote_ns, std::int64_t rx_ns) noexcept {
    if (!have_ || remote_ns > last_remote_) {
      last_local_ = have_ && rx_ns <= last_local_ ? last_local_ + 1 : rx_ns;
      last_remote_ = remote_ns;
      have_ = true;
    }
    return last_local_;
  }
  void reset() noexcept { have_ = false; }

 private:
  std::int64_t last_remote_{0};
  std::int64_t last_local_{0};
  bool have_{false};
};

}  // namespace cellguard::link
