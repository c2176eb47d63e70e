#pragma once
// Person and joint tracking: one Kalman filter per joint per axis, persons associated across
// frames, innovation gating, track lifetime and latency-compensated prediction (SPEC §5).
// Fixed capacity (kMaxPersons x kMaxJoints); real-time safe.
#include <array>
#include <cstdint>

#include "cellguard/core/kalman.hpp"
#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"

namespace cellguard::core {

struct JointTrack {
  std::array<AxisState, 3> axis{};   ///< filtered state at last_update_ns (x, y, z axes)
  std::int64_t last_update_ns{0};    ///< capture time of the last accepted measurement
  std::uint32_t consecutive_rejects{0};
  bool active{false};
};

struct PersonTrack {
  bool active{false};
  std::uint32_t track_id{0};     ///< tracker-assigned, unique per run
  std::uint32_t source_id{0};    ///< id the source gave the person (0 = none)
  std::int64_t created_ns{0};
  std::int64_t last_update_ns{0};
  std::array<JointTrack, kMaxJoints> joints{};
};

/// A joint's state predicted to a query time (the loop's tick), without touching the filter.
struct JointEstimate {
  bool valid{false};
  Vec3 pos_m{};
  Vec3 vel_mps{};
  double pos_sigma_m{0.0};  ///< sqrt of the largest predicted axis position variance
};

/// What one ingest() did.
struct IngestResult {
  std::uint32_t measurements{0};   ///< joint measurements accepted
  std::uint32_t gated{0};          ///< rejected by the innovation gate
  std::uint32_t reinitialised{0};  ///< joints restarted (gap too long or repeated rejects)
  std::uint32_t capacity{0};       ///< persons that found no free track
  std::uint32_t invalid{0};        ///< joints with non-finite or out-of-range values (skipped)
  std::uint32_t stale{0};          ///< measurements not newer than the joint's last (skipped)
};

class PersonTracker {
 public:
  void configure(const TrackerParams& p, const LimitParams& limits) noexcept;
  void reset() noexcept;

  /// Feeds one skeleton frame (capture time frame.stamp_ns). Persons are matched to tracks by
  /// the source id when given, else by mean joint distance within association_gate_m.
  IngestResult ingest(const SkeletonFrame& frame) noexcept;

  /// Bit i set: track i has gone unmeasured for longer than track_timeout_ns at now_ns.
  [[nodiscard]] std::uint32_t expiring(std::int64_t now_ns) const noexcept;
  /// Drops the tracks in mask (bits as expiring()).
  void drop(std::uint32_t mask) noexcept;

  /// Joint predicted to now_ns (latency compensation; horizon capped at max_prediction_ns).
  /// Invalid when the joint is inactive or unmeasured for longer than joint_timeout_ns.
  [[nodiscard]] JointEstimate estimate(std::size_t person, JointId j, std::int64_t now_ns) const noexcept;

  [[nodiscard]] const PersonTrack& track(std::size_t i) const noexcept { return tracks_[i]; }
  [[nodiscard]] std::size_t active_count() const noexcept;
  static constexpr std::size_t capacity() noexcept { return kMaxPersons; }

 private:
  void init_joint(JointTrack& jt, const Vec3& z, std::int64_t stamp_ns) noexcept;
  [[nodiscard]] double association_cost(const PersonTrack& t, const Person& p, std::int64_t stamp_ns) const noexcept;
  [[nodiscard]] bool joint_measurement_ok(const Joint& j) const noexcept;
  void update_person(PersonTrack& t, const Person& p, std::int64_t stamp_ns, IngestResult& r) noexcept;

  TrackerParams p_{};
  LimitParams limits_{};
  double r_m2_{0.0004};
  std::array<PersonTrack, kMaxPersons> tracks_{};
  std::uint32_t next_track_id_{1};
};

}  // namespace cellguard::core
