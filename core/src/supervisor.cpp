#include "cellguard/core/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/ssm.hpp"
#include "cellguard/core/time.hpp"
#include "decide.hpp"

namespace cellguard::core {

namespace {

constexpr std::uint64_t kFaultReasons =
    0xFFFFULL /* stream faults */ | kReasonStreamNotReady | kReasonLoopOverrun | kReasonHeartbeat |
    kReasonAllocation | kReasonOperatorStop | kReasonStartup | kReasonClockFault | kReasonRobotStopDecel;

constexpr std::size_t idx(StreamId s) noexcept { return static_cast<std::size_t>(s); }

/// Content of a vector: finite and within lim per coordinate.
InvalidReason position_check(const Vec3& v, double lim) noexcept {
  if (!is_finite(v)) {
    return InvalidReason::kNonFinite;
  }
  return std::abs(v.x) <= lim && std::abs(v.y) <= lim && std::abs(v.z) <= lim ? InvalidReason::kNone
                                                                             : InvalidReason::kOutOfRange;
}

InvalidReason speed_check(const Vec3& v, double lim) noexcept {
  if (!is_finite(v)) {
    return InvalidReason::kNonFinite;
  }
  return to_eigen(v).norm() <= lim ? InvalidReason::kNone : InvalidReason::kOutOfRange;
}

InvalidReason number_check(double x, double lo, double hi) noexcept {
  if (!std::isfinite(x)) {
    return InvalidReason::kNonFinite;
  }
  return x >= lo && x <= hi ? InvalidReason::kNone : InvalidReason::kOutOfRange;
}

/// Velocity-map entries: finite and bounded (a link point cannot move 100x faster than the TCP).
InvalidReason map_check(const VelocityMap& m) noexcept {
  for (const double x : m) {
    if (const InvalidReason r = number_check(x, -100.0, 100.0); r != InvalidReason::kNone) {
      return r;
    }
  }
  return InvalidReason::kNone;
}

/// The first reason that is not kNone (short-circuits: write the cheapest checks first).
#define CG_FIRST(expr)                                        \
  do {                                                        \
    if (const InvalidReason r_ = (expr); r_ != InvalidReason::kNone) { \
      return r_;                                              \
    }                                                         \
  } while (false)

InvalidReason obstacle_frame_check(const ObstacleFrame& f, const LimitParams& l) noexcept {
  if (f.count > kMaxObstacles) {
    return InvalidReason::kCapacity;
  }
  if ((f.flags & kObstacleFrameBad) != 0U) {
    return InvalidReason::kSourceFlagged;
  }
  CG_FIRST(number_check(f.threshold, -1e300, 1e300));
  for (std::size_t i = 0; i < f.count; ++i) {
    const Obstacle& o = f.obstacles[i];
    CG_FIRST(position_check(o.center_m, l.max_position_m));
    CG_FIRST(number_check(o.length_m, 0.0, 2.0 * l.max_position_m));
    CG_FIRST(number_check(o.width_m, 0.0, 2.0 * l.max_position_m));
  }
  return InvalidReason::kNone;
}

InvalidReason skeleton_frame_check(const SkeletonFrame& f, const LimitParams& l) noexcept {
  if (f.count > kMaxPersons) {
    return InvalidReason::kCapacity;
  }
  if ((f.flags & kSkeletonFrameBad) != 0U) {
    return InvalidReason::kSourceFlagged;
  }
  for (std::size_t i = 0; i < f.count; ++i) {
    for (const Joint& j : f.persons[i].joints) {
      if (j.valid == 0) {
        continue;
      }
      CG_FIRST(position_check(j.pos_m, l.max_position_m));
      CG_FIRST(number_check(j.confidence, 0.0, 1.0));
    }
  }
  return InvalidReason::kNone;
}

InvalidReason robot_state_check(const RobotState& r, const LimitParams& l) noexcept {
  if (r.capsule_count > kMaxCapsules) {
    return InvalidReason::kCapacity;
  }
  CG_FIRST(position_check(r.tcp_pos_m, l.max_position_m));
  CG_FIRST(position_check(r.path_start_m, l.max_position_m));
  CG_FIRST(position_check(r.path_target_m, l.max_position_m));
  CG_FIRST(speed_check(r.tcp_vel_mps, l.max_input_speed_mps));
  CG_FIRST(speed_check(r.planned_vel_mps, l.max_input_speed_mps));
  CG_FIRST(number_check(r.stop_decel_mps2, 0.0, 1e300));
  for (std::size_t i = 0; i < r.capsule_count; ++i) {
    const Capsule& c = r.capsules[i];
    CG_FIRST(position_check(c.a_m, l.max_position_m));
    CG_FIRST(position_check(c.b_m, l.max_position_m));
    CG_FIRST(number_check(c.radius_m, 0.0, l.max_position_m));
    if ((c.flags & kCapsuleMapsValid) != 0U) {
      CG_FIRST(speed_check(c.vel_a_mps, l.max_input_speed_mps));
      CG_FIRST(speed_check(c.vel_b_mps, l.max_input_speed_mps));
      CG_FIRST(map_check(c.map_a));
      CG_FIRST(map_check(c.map_b));
    }
  }
  return InvalidReason::kNone;
}

#undef CG_FIRST

/// Capture stamp of a record as core accepts it (SPEC §8, issue 9): a plausible monotonic time
/// (> 0), not ahead of the tick by more than the tolerance, not older than the stream's max age.
enum class StampVerdict : std::uint8_t { kOk, kInvalid, kTooOld };

/// Why a record that passed its content checks still cannot be used: its order against the
/// stream's newest (sequence, then stamp) or an implausible stamp; kNone when it can.
InvalidReason order_check(std::uint64_t seq, std::int64_t stamp_ns, bool seen, std::uint64_t last_seq,
                          std::int64_t last_stamp_ns, StampVerdict sv) noexcept {
  if (seen && !(seq > last_seq)) {
    return InvalidReason::kSequence;
  }
  if ((seen && stamp_ns < last_stamp_ns) || sv == StampVerdict::kInvalid) {
    return InvalidReason::kStamp;
  }
  return InvalidReason::kNone;
}
StampVerdict check_stamp(std::int64_t stamp_ns, std::int64_t now_ns, std::int64_t future_tolerance_ns,
                         std::int64_t max_age_ns) noexcept {
  if (stamp_ns <= 0 || stamp_ns > sat_add_ns(now_ns, future_tolerance_ns)) {
    return StampVerdict::kInvalid;
  }
  if (sat_sub_ns(now_ns, stamp_ns) > max_age_ns) {
    return StampVerdict::kTooOld;
  }
  return StampVerdict::kOk;
}

}  // namespace

Status Supervisor::init(const SupervisorParams& params) noexcept {
  const Status s = validate(params);
  if (!s.ok()) {
    initialised_ = false;
    return s;
  }
  params_ = params;
  tracker_.configure(params_.tracker, params_.limits);
  initialised_ = true;
  reset();
  return Status::success();
}

void Supervisor::reset() noexcept {
  state_ = SupervisorState::kStartup;
  last_now_ns_ = 0;
  have_now_ = false;
  recovery_since_ns_ = 0;
  tick_seq_ = 0;
  override_seq_ = 0;
  streams_ = {};
  camera_ = {};
  robot_ = {};
  tracker_.reset();
  strategy_memory_ = {};
  unknown_ = {};
  counters_ = {};
  last_invalid_reason_ = InvalidReason::kNone;
}

void Supervisor::mark_invalid(StreamId stream, InvalidReason reason) noexcept {
  const std::size_t r = static_cast<std::size_t>(reason) < kInvalidReasonCount ? static_cast<std::size_t>(reason)
                                                                               : static_cast<std::size_t>(InvalidReason::kBadCode);
  streams_[idx(stream)].content_invalid = true;
  ++counters_.invalid_records;
  ++counters_.invalid_by_reason[idx(stream)][r];
  last_invalid_reason_ = static_cast<InvalidReason>(r);
}

void Supervisor::keep_unknown(const Person& person, std::int64_t stamp_ns) noexcept {
  UnknownPerson u;
  u.used = true;
  u.source_id = person.id;
  u.stamp_ns = stamp_ns;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    const Joint& jt = person.joints[j];
    if (jt.valid != 0 && position_check(jt.pos_m, params_.limits.max_position_m) == InvalidReason::kNone) {
      u.valid_mask |= 1U << j;
      u.pos_m[j] = jt.pos_m;
    }
  }
  if (u.valid_mask == 0U) {
    return;
  }
  // The same source id again replaces its entry; else a free or the oldest entry.
  std::size_t slot = 0;
  for (std::size_t i = 0; i < unknown_.size(); ++i) {
    if (unknown_[i].used && person.id != 0 && unknown_[i].source_id == person.id) {
      slot = i;
      break;
    }
    if (!unknown_[i].used || unknown_[i].stamp_ns < unknown_[slot].stamp_ns) {
      slot = i;
    }
  }
  unknown_[slot] = u;
  ++counters_.unknown_persons;
}

void Supervisor::ingest_skeletons(const SkeletonFrame* frames, std::size_t count, StreamId stream,
                                  std::uint64_t& reasons) noexcept {
  if (frames == nullptr) {
    return;
  }
  StreamMemory& mem = streams_[idx(stream)];
  const std::int64_t max_age_ns = params_.streams[idx(stream)].max_age_ns;
  if (count > kMaxSkeletonFramesPerTick) {
    counters_.capacity_exceeded += count - kMaxSkeletonFramesPerTick;
    reasons |= kReasonCapacity;
    count = kMaxSkeletonFramesPerTick;
  }
  // An invalid record keeps the stream invalid for this tick even when a good one follows it in
  // the same tick (a sender that writes a bad sample and then a good one at once): the stop and
  // its recovery hold-off must not depend on how the records were batched (SR-01).
  bool invalid_this_tick = false;
  for (std::size_t i = 0; i < count; ++i) {
    const SkeletonFrame& f = frames[i];
    if (is_rejected(f.flags)) {
      mark_invalid(stream, rejected_reason(f.flags));  // its source rejected it (issue 15)
      invalid_this_tick = true;
      continue;
    }
    const StampVerdict sv = check_stamp(f.stamp_ns, last_now_ns_, params_.future_tolerance_ns, max_age_ns);
    InvalidReason bad = skeleton_frame_check(f, params_.limits);
    if (bad == InvalidReason::kNone) {
      bad = order_check(f.seq, f.stamp_ns, mem.seen, mem.last_seq, mem.last_stamp_ns, sv);
    }
    if (bad != InvalidReason::kNone) {
      mark_invalid(stream, bad);
      invalid_this_tick = true;
      continue;
    }
    if (sv == StampVerdict::kTooOld) {
      ++counters_.stale_records;  // arrived later than the stream's max age: not a measurement
      reasons |= kReasonStaleRecord;
      continue;
    }
    mem.content_invalid = invalid_this_tick;
    mem.frozen = (f.flags & kSkeletonFrozen) != 0U;
    mem.not_ready = (f.flags & kSkeletonLearning) != 0U;
    mem.seen = true;
    mem.last_seq = f.seq;
    mem.last_stamp_ns = f.stamp_ns;
    const std::int64_t unknown_until = sat_add_ns(f.stamp_ns, params_.tracker.track_timeout_ns);
    if ((f.flags & kSkeletonTruncated) != 0U) {
      // More persons than the record holds: the ones left out are still there (SPEC §7).
      reasons |= kReasonCapacity | kReasonUnknownHuman;
      ++counters_.capacity_exceeded;
      strategy_memory_.unknown_blobs_until_ns = std::max(strategy_memory_.unknown_blobs_until_ns, unknown_until);
    }
    const IngestResult r = tracker_.ingest(f);
    counters_.gated_measurements += r.gated;
    counters_.capacity_exceeded += r.capacity;
    if (r.gated > 0) {
      reasons |= kReasonGateRejected;
    }
    if (r.capacity > 0) {
      reasons |= kReasonCapacity;
      strategy_memory_.unknown_blobs_until_ns = std::max(strategy_memory_.unknown_blobs_until_ns, unknown_until);
    }
    const std::uint32_t unknown = r.untracked_mask | r.unmeasurable_mask;
    for (std::size_t k = 0; k < kMaxPersons && k < f.count; ++k) {
      if ((unknown & (1U << k)) != 0U) {
        keep_unknown(f.persons[k], f.stamp_ns);
        reasons |= kReasonUnknownHuman;
      }
    }
  }
}

std::uint64_t Supervisor::check_streams(const TickInputs& in, std::int64_t now_ns) noexcept {
  std::uint64_t reasons = 0;

  // Camera: keep the newest valid frame.
  if (in.camera != nullptr) {
    StreamMemory& mem = streams_[idx(StreamId::kCamera)];
    const ObstacleFrame& f = *in.camera;
    const StampVerdict sv = check_stamp(f.stamp_ns, now_ns, params_.future_tolerance_ns,
                                        params_.streams[idx(StreamId::kCamera)].max_age_ns);
    InvalidReason bad = is_rejected(f.flags) ? rejected_reason(f.flags) : obstacle_frame_check(f, params_.limits);
    if (bad == InvalidReason::kNone) {
      bad = order_check(f.seq, f.stamp_ns, mem.seen, mem.last_seq, mem.last_stamp_ns, sv);
    }
    if (bad != InvalidReason::kNone) {
      mark_invalid(StreamId::kCamera, bad);
    } else if (sv == StampVerdict::kTooOld) {
      ++counters_.stale_records;  // arrived later than the stream's max age: ignored
      reasons |= kReasonStaleRecord;
    } else {
      mem = {f.stamp_ns, f.seq, true, false, (f.flags & kObstacleFrozen) != 0U, (f.flags & kObstacleLearning) != 0U};
      camera_ = f;
      if ((f.flags & kObstacleTruncated) != 0U) {
        reasons |= kReasonCapacity;
        counters_.capacity_exceeded += std::max<std::uint32_t>(f.dropped, 1U);
      }
    }
  }
  // Robot state.
  if (in.robot != nullptr) {
    StreamMemory& mem = streams_[idx(StreamId::kRobot)];
    const RobotState& r = *in.robot;
    const StampVerdict sv = check_stamp(r.stamp_ns, now_ns, params_.future_tolerance_ns,
                                        params_.streams[idx(StreamId::kRobot)].max_age_ns);
    InvalidReason bad = is_rejected(r.flags) ? rejected_reason(r.flags) : robot_state_check(r, params_.limits);
    if (bad == InvalidReason::kNone) {
      bad = order_check(r.seq, r.stamp_ns, mem.seen, mem.last_seq, mem.last_stamp_ns, sv);
    }
    if (bad != InvalidReason::kNone) {
      mark_invalid(StreamId::kRobot, bad);
    } else if (sv == StampVerdict::kTooOld) {
      ++counters_.stale_records;
      reasons |= kReasonStaleRecord;
    } else {
      mem = {r.stamp_ns, r.seq, true, false, false, false};
      robot_ = r;
    }
  }
  // Skeletons: every new frame is a measurement for the filters.
  ingest_skeletons(in.kinect, in.kinect_count, StreamId::kKinect, reasons);
  if (in.health.stream[idx(StreamId::kExternalSkeleton)] != StreamHealth::kDisabled) {
    ingest_skeletons(in.external, in.external_count, StreamId::kExternalSkeleton, reasons);
  }
  // The robot's guaranteed braking must cover what SSM assumes (convention 2).
  if (streams_[idx(StreamId::kRobot)].seen && robot_.stop_decel_mps2 > 0.0 &&
      robot_.stop_decel_mps2 < params_.ssm.a_stop_mps2) {
    reasons |= kReasonRobotStopDecel;
  }

  // Health per stream: the worse of the watchdogs' verdict and the supervisor's own checks.
  bool any_not_ready = false;
  for (std::size_t s = 0; s < kStreamCount; ++s) {
    const StreamParams& sp = params_.streams[s];
    StreamHealth h = in.health.stream[s];
    if (!sp.required && h == StreamHealth::kDisabled) {
      continue;
    }
    const StreamMemory& mem = streams_[s];
    StreamHealth own = StreamHealth::kOk;
    if (mem.content_invalid) {
      own = StreamHealth::kInvalid;
    } else if (!mem.seen) {
      own = StreamHealth::kMissing;
    } else if (sat_sub_ns(now_ns, mem.last_stamp_ns) > sp.max_age_ns) {
      own = StreamHealth::kStale;
    } else if (mem.frozen) {
      own = StreamHealth::kFrozen;
    } else if (mem.not_ready) {
      own = StreamHealth::kNotReady;
    }
    if (h == StreamHealth::kDisabled) {
      h = StreamHealth::kInvalid;  // a required stream cannot be disabled
    }
    h = worse(h, own);
    if (!sp.required) {
      continue;  // optional stream: its data is used while fresh, its faults do not stop
    }
    reasons |= stream_reason(static_cast<StreamId>(s), h);
    any_not_ready = any_not_ready || h == StreamHealth::kNotReady;
  }
  if (any_not_ready) {
    reasons |= kReasonStreamNotReady;
  }
  const std::uint32_t f = in.health.faults;
  if ((f & kFaultLoopOverrun) != 0U) reasons |= kReasonLoopOverrun;
  if ((f & (kFaultCameraHeartbeat | kFaultKinectHeartbeat | kFaultLinkHeartbeat)) != 0U) reasons |= kReasonHeartbeat;
  if ((f & kFaultAllocation) != 0U) reasons |= kReasonAllocation;
  if ((f & kFaultOperatorStop) != 0U) reasons |= kReasonOperatorStop;
  if ((f & kFaultStartup) != 0U) reasons |= kReasonStartup;
  return reasons;
}

TickOutputs Supervisor::make_stop(std::int64_t now_ns, std::uint64_t reasons) noexcept {
  TickOutputs out;
  out.state.stamp_ns = now_ns;
  out.state.mode = SafetyMode::kProtectiveStop;
  out.state.reasons = reasons;
  out.command.command = OverrideCommand::kStop;
  out.command.mode = SafetyMode::kProtectiveStop;
  out.command.tcp_vel_mps = {};
  out.command.speed_scale = 0.0;
  return out;
}

void Supervisor::finish(TickOutputs& out, std::int64_t now_ns) noexcept {
  // SR-10: every override leaving the supervisor is finite and within limits, else a stop.
  VelocityOverride& c = out.command;
  const double speed = to_eigen(c.tcp_vel_mps).norm();
  const bool ok = is_finite(c.tcp_vel_mps) && std::isfinite(c.speed_scale) && c.speed_scale >= 0.0 &&
                  c.speed_scale <= 1.0 && speed <= params_.limits.max_tcp_speed_mps * (1.0 + 1e-9);
  if (!ok) {
    ++counters_.output_rejected;
    c.tcp_vel_mps = {};
    c.speed_scale = 0.0;
    c.command = OverrideCommand::kStop;
    c.mode = SafetyMode::kProtectiveStop;
    out.state.mode = SafetyMode::kProtectiveStop;
    out.state.reasons |= kReasonOutputInvalid;
  }
  if (c.command == OverrideCommand::kStop && out.state.mode == SafetyMode::kProtectiveStop) {
    c.tcp_vel_mps = {};
    c.speed_scale = 0.0;
  }
  out.state.stamp_ns = now_ns;
  out.state.seq = ++tick_seq_;
  out.state.invalid_reason = static_cast<std::uint8_t>(last_invalid_reason_);
  out.state.person_count = static_cast<std::uint32_t>(tracker_.active_count());
  out.state.gated_total = static_cast<std::uint32_t>(std::min<std::uint64_t>(counters_.gated_measurements, 0xFFFFFFFFULL));
  const std::int64_t cam = streams_[idx(StreamId::kCamera)].seen ? streams_[idx(StreamId::kCamera)].last_stamp_ns : 0;
  const std::int64_t kin = streams_[idx(StreamId::kKinect)].seen ? streams_[idx(StreamId::kKinect)].last_stamp_ns : 0;
  const std::int64_t ext =
      streams_[idx(StreamId::kExternalSkeleton)].seen ? streams_[idx(StreamId::kExternalSkeleton)].last_stamp_ns : 0;
  out.state.newest_input_stamp_ns = std::max({cam, kin, ext});
  c.stamp_ns = now_ns;
  c.seq = ++override_seq_;
  c.mode = out.state.mode;
  c.source_stamp_ns = out.state.newest_input_stamp_ns;
}

TickOutputs Supervisor::step(const TickInputs& in, std::int64_t now_ns) noexcept {
  ++counters_.ticks;
  if (!initialised_) {
    TickOutputs out = make_stop(now_ns, kReasonStartup);
    finish(out, now_ns);
    return out;
  }
  std::uint64_t reasons = 0;
  if (have_now_ && now_ns < last_now_ns_) {
    ++counters_.clock_faults;
    reasons |= kReasonClockFault;
    now_ns = last_now_ns_;  // never let time run backwards inside the state
  }
  have_now_ = true;
  last_now_ns_ = now_ns;

  reasons |= check_streams(in, now_ns);

  // Persons lost near the robot keep it held (SPEC §5, §7 "Unknown is human").
  watch_lost_persons(now_ns);

  // ---- top-level state machine --------------------------------------------------------------
  const bool fault = (reasons & kFaultReasons) != 0U;
  if (fault) {
    if (state_ != SupervisorState::kFault) {
      ++counters_.protective_stops;
    }
    state_ = SupervisorState::kFault;
    strategy_memory_.arm_phase = ArmPhase::kIdle;  // a fault ends any deflection or re-plan
    TickOutputs out = make_stop(now_ns, reasons);
    finish(out, now_ns);
    return out;
  }
  if (state_ == SupervisorState::kFault || state_ == SupervisorState::kStartup) {
    state_ = SupervisorState::kRecovering;
    recovery_since_ns_ = now_ns;
  }
  if (state_ == SupervisorState::kRecovering) {
    if (sat_sub_ns(now_ns, recovery_since_ns_) < params_.recovery_holdoff_ns) {
      TickOutputs out = make_stop(now_ns, reasons | kReasonRecovering);
      finish(out, now_ns);
      return out;
    }
    state_ = SupervisorState::kActive;
  }

  TickOutputs out = decide(now_ns, reasons);
  finish(out, now_ns);
  return out;
}

void Supervisor::watch_lost_persons(std::int64_t now_ns) noexcept {
  // The zone a lost person may still threaten: rho plus the separation a robot at full speed
  // needs from a person walking at the constant speed.
  const SsmParams& s = params_.ssm;
  const SsmTerms terms{ssm_deceleration(s, params_.limits, robot_.stop_decel_mps2), s.t_r_s, s.c_m + s.z_d_m + s.z_r_m};
  const double zone_m =
      params_.danger.rho_m + ssm_protective_distance(s.v_h_near_mps, params_.limits.max_tcp_speed_mps, terms);
  const std::uint32_t expiring = tracker_.expiring(now_ns);
  std::uint32_t seen = 0;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    const PersonTrack& t = tracker_.track(k);
    if (!t.active) {
      continue;
    }
    bool any_valid = false;
    for (std::size_t j = 0; j < kMaxJoints && !any_valid; ++j) {
      any_valid = tracker_.estimate(k, static_cast<JointId>(j), now_ns).valid;
    }
    if (any_valid && (expiring & (1U << k)) == 0U) {
      seen |= 1U << k;
      continue;
    }
    // Its last joint timed out (or the whole track expired): was it near the robot?
    if ((strategy_memory_.persons_seen_mask & (1U << k)) == 0U) {
      continue;  // lost earlier (its last joint timed out before) and already judged then
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      const JointTrack& jt = t.joints[j];
      if (!jt.active) {
        continue;
      }
      const Eigen::Vector3d last(jt.axis[0].x, jt.axis[1].x, jt.axis[2].x);
      if (nearest_robot_point(robot_, last).distance_m <= zone_m) {
        if (!strategy_memory_.lost_in_zone) {
          ++counters_.lost_in_zone;
        }
        strategy_memory_.lost_in_zone = true;
        strategy_memory_.area_clear_since_ns = -1;
        break;
      }
    }
  }
  strategy_memory_.persons_seen_mask = seen;
  if (expiring != 0U) {
    tracker_.drop(expiring);
  }
}

TickOutputs Supervisor::decide(std::int64_t now_ns, std::uint64_t reasons) noexcept {
  StrategyMemory& mem = strategy_memory_;
  TickView& tv = view_;
  detail::plan_leg(tv, robot_, params_, mem, now_ns);
  const detail::ViewInputs vin{robot_, camera_, streams_[idx(StreamId::kCamera)].last_stamp_ns, tracker_, unknown_};
  detail::build_views(tv, vin, params_, mem, reasons);
  constraints_.clear();
  // Strategies, each on its own (SPEC §7); non-human avoidance adds its "no approach"
  // constraints, SSM its caps, and arbitration lets every constraint bind the winner.
  const detail::Proposal non_human = detail::propose_non_human(tv, params_, mem, constraints_);
  const detail::Proposal arm = detail::propose_arm(tv, params_, mem);
  const detail::Proposal head = detail::propose_head(tv, params_, mem);
  const detail::HoldProposal hold = detail::propose_hold(tv, params_, mem);
  // SSM needs the winning proposal's direction (its motion across each pair's uncertain u).
  const detail::Selection proposed = detail::select(tv, non_human, arm, head, hold);
  const detail::SsmSummary ssm = detail::build_ssm(tv, params_, proposed.v, constraints_);
  return detail::arbitrate(tv, params_, mem, non_human, arm, head, hold, ssm, constraints_, reasons);
}

}  // namespace cellguard::core
