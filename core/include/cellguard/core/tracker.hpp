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
  /// The head's slow "trigger" filter (tracker.trigger_sigma_accel_mps2), same measurements;
  /// maintained for the head joint only (SR-04's noise-gated trigger).
  std::array<AxisState, 3> slow{};
  /// Innovation consistency: running mean of the normalised innovation squared per axis (1 when
  /// the measurement noise is as configured; larger when it is worse, e.g. the depth path).
  double nis{1.0};
  double nis_slow{1.0};
  std::int64_t last_update_ns{0};    ///< capture time of the last accepted measurement
  std::int64_t init_ns{0};           ///< capture time of the (re-)initialisation: velocity unknown before
  std::uint32_t consecutive_rejects{0};
  /// Measurements accepted since the joint first appeared (saturating; a restart keeps it, as it
  /// keeps nis): the innovations have shown the joint's real noise once there are enough of them.
  std::uint32_t accepted{0};
  /// Running fraction of the joint's measurements the gate rejected (weight 1/16), and its value
  /// when the current streak of rejections began: how often this joint's source produces outliers.
  double reject_rate{0.0};
  double reject_rate_before{0.0};
  /// The newest stored gated measurement's fraction beyond the gate along its innovation
  /// (1 - sqrt(gate / its normalised distance)): how much of its displacement noise cannot explain.
  double reject_excess{0.0};
  /// The two newest gated measurements before the current one ([1] the newest) and their capture
  /// times, valid while consecutive_rejects counts them: with the one that triggers the restart
  /// they show whether the joint really moves, and how fast (a fast limb, not an outlier).
  std::array<Vec3, 2> reject_pos_m{};
  std::array<std::int64_t, 2> reject_ns{};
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
  double vel_sigma_mps{0.0};  ///< sqrt of the largest predicted axis velocity variance
  /// Per-axis velocity variance, inflated by the innovation consistency (x max(1, NIS)): the
  /// uncertainty the head trigger gates DI on.
  Vec3 vel_var_m2ps2{};
  /// Head only: the slow trigger filter's velocity and its (inflated) per-axis variance.
  bool slow_valid{false};
  Vec3 slow_vel_mps{};
  Vec3 slow_vel_var_m2ps2{};
  std::int64_t age_ns{0};     ///< query time - last measurement (>= 0)
  std::int64_t since_init_ns{0};  ///< query time - (re-)initialisation of the joint (>= 0)
  /// While the joint's newest measurement is gated and may be a real motion: the distance from
  /// the filter's prediction (to that measurement's time) to it, else 0 (tracker.cpp, "Gated
  /// measurements"). The gate cannot tell a fast limb from an outlier; SSM holds the robot to both
  /// (ssm_monitor: Z_d + this), and the speed that displacement took since the last accepted
  /// measurement (the measured model's speed of the joint is at least that).
  double gated_offset_m{0.0};
  double gated_speed_mps{0.0};
};

/// What one ingest() did.
struct IngestResult {
  std::uint32_t measurements{0};   ///< joint measurements accepted
  std::uint32_t gated{0};          ///< rejected by the innovation gate
  std::uint32_t reinitialised{0};  ///< joints restarted (gap too long or repeated rejects)
  std::uint32_t capacity{0};       ///< persons that found no free track
  std::uint32_t invalid{0};        ///< joints with non-finite or out-of-range values (skipped)
  std::uint32_t stale{0};          ///< measurements not newer than the joint's last (skipped)
  std::uint32_t untracked_mask{0};  ///< bit i: frame person i found no free track (capacity)
  std::uint32_t unmeasurable_mask{0};  ///< bit i: frame person i new, every joint below the confidence floor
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
  /// age_ns reports the full time since the measurement (beyond the capped horizon too).
  [[nodiscard]] JointEstimate estimate(std::size_t person, JointId j, std::int64_t now_ns) const noexcept;

  [[nodiscard]] const PersonTrack& track(std::size_t i) const noexcept { return tracks_[i]; }
  [[nodiscard]] std::size_t active_count() const noexcept;
  static constexpr std::size_t capacity() noexcept { return kMaxPersons; }

 private:
  void init_joint(JointTrack& jt, const Vec3& z, std::int64_t stamp_ns) noexcept;
  /// The restart after reinit_after_rejects consecutive gated measurements: at rest (the paper's
  /// start), or moving at the velocity of the last three of them when they show a significant,
  /// straight, steady motion (tracker.cpp, "Restart after gated measurements").
  void reinit_after_gating(JointTrack& jt, const Vec3& z, std::int64_t stamp_ns) noexcept;
  [[nodiscard]] double association_cost(const PersonTrack& t, const Person& p, std::int64_t stamp_ns) const noexcept;
  [[nodiscard]] bool joint_measurement_ok(const Joint& j) const noexcept;
  void update_person(PersonTrack& t, const Person& p, std::int64_t stamp_ns, IngestResult& r) noexcept;

  TrackerParams p_{};
  TrackerParams slow_p_{};  // p_ with the trigger filter's white-acceleration sigma
  LimitParams limits_{};
  double r_m2_{0.0004};
  std::array<PersonTrack, kMaxPersons> tracks_{};
  std::uint32_t next_track_id_{1};
};

}  // namespace cellguard::core
