#include "cellguard/core/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cellguard/core/geometry.hpp"

namespace cellguard::core {

namespace {

constexpr std::uint64_t kFaultReasons =
    0xFFFFULL /* stream faults */ | kReasonStreamNotReady | kReasonLoopOverrun | kReasonHeartbeat |
    kReasonAllocation | kReasonOperatorStop | kReasonStartup | kReasonClockFault;

constexpr std::size_t idx(StreamId s) noexcept { return static_cast<std::size_t>(s); }

Eigen::Vector2d xy(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y()}; }
Eigen::Vector2d xy(const Vec3& v) noexcept { return {v.x, v.y}; }

bool in_range(const Vec3& v, double lim) noexcept {
  return is_finite(v) && std::abs(v.x) <= lim && std::abs(v.y) <= lim && std::abs(v.z) <= lim;
}

bool speed_ok(const Vec3& v, double lim) noexcept { return is_finite(v) && to_eigen(v).norm() <= lim; }

bool obstacle_frame_ok(const ObstacleFrame& f, const LimitParams& l) noexcept {
  if (f.count > kMaxObstacles || !std::isfinite(f.threshold) || (f.flags & kObstacleFrameBad) != 0U) {
    return false;
  }
  for (std::size_t i = 0; i < f.count; ++i) {
    const Obstacle& o = f.obstacles[i];
    if (!in_range(o.center_m, l.max_position_m) || !std::isfinite(o.length_m) || !std::isfinite(o.width_m) ||
        o.length_m < 0.0 || o.width_m < 0.0 || o.length_m > 2.0 * l.max_position_m ||
        o.width_m > 2.0 * l.max_position_m) {
      return false;
    }
  }
  return true;
}

bool skeleton_frame_ok(const SkeletonFrame& f, const LimitParams& l) noexcept {
  if (f.count > kMaxPersons || (f.flags & kSkeletonFrameBad) != 0U) {
    return false;
  }
  for (std::size_t i = 0; i < f.count; ++i) {
    for (const Joint& j : f.persons[i].joints) {
      if (j.valid == 0) {
        continue;
      }
      if (!in_range(j.pos_m, l.max_position_m) || !std::isfinite(j.confidence) || j.confidence < 0.0F ||
          j.confidence > 1.0F) {
        return false;
      }
    }
  }
  return true;
}

bool robot_state_ok(const RobotState& r, const LimitParams& l) noexcept {
  if (!in_range(r.tcp_pos_m, l.max_position_m) || !in_range(r.path_start_m, l.max_position_m) ||
      !in_range(r.path_target_m, l.max_position_m) || !speed_ok(r.tcp_vel_mps, l.max_input_speed_mps) ||
      !speed_ok(r.planned_vel_mps, l.max_input_speed_mps) || r.capsule_count > kMaxCapsules) {
    return false;
  }
  for (std::size_t i = 0; i < r.capsule_count; ++i) {
    const Capsule& c = r.capsules[i];
    if (!in_range(c.a_m, l.max_position_m) || !in_range(c.b_m, l.max_position_m) || !std::isfinite(c.radius_m) ||
        c.radius_m < 0.0 || c.radius_m > l.max_position_m) {
      return false;
    }
  }
  return true;
}

/// Worse of two healths for a stream (Ok < NotReady < Missing < Stale < Frozen < Invalid).
int severity(StreamHealth h) noexcept {
  switch (h) {
    case StreamHealth::kOk:
    case StreamHealth::kDisabled:
      return 0;
    case StreamHealth::kNotReady:
      return 1;
    case StreamHealth::kMissing:
      return 2;
    case StreamHealth::kStale:
      return 3;
    case StreamHealth::kFrozen:
      return 4;
    case StreamHealth::kInvalid:
      return 5;
  }
  return 5;
}

StreamHealth worse(StreamHealth a, StreamHealth b) noexcept { return severity(a) >= severity(b) ? a : b; }

ObstacleClass class_of(BodyPart p) noexcept {
  switch (p) {
    case BodyPart::kHead:
      return ObstacleClass::kHumanHead;
    case BodyPart::kArm:
      return ObstacleClass::kHumanArm;
    case BodyPart::kBody:
      return ObstacleClass::kHumanBody;
  }
  return ObstacleClass::kHumanBody;
}

/// Per-person view of the tracker at the tick time.
struct PersonView {
  bool active{false};
  std::array<JointEstimate, kMaxJoints> joints{};
  std::size_t nearest{kMaxJoints};  ///< index of the joint nearest the robot
  Eigen::Vector3d p_r{Eigen::Vector3d::Zero()};  ///< robot point nearest that joint
  double separation_m{kNoSeparation};
  Eigen::Vector3d u{Eigen::Vector3d::UnitX()};  ///< unit robot -> nearest joint
  double planar_distance_m{kNoSeparation};    ///< nearest joint to the TCP in the plane
  double di_mps{0.0};           ///< DI on the measured TCP velocity: decides the strategies
  double intended_di_mps{0.0};  ///< DI on the robot's intended velocity V_r (diagnostics)
  bool danger{false};
  bool seen_by_camera{false};   ///< some camera obstacle contains one of its joints
  ObstacleClass cls{ObstacleClass::kNone};  ///< class of the obstacle nearest the robot
  Eigen::Vector3d obstacle_center{Eigen::Vector3d::Zero()};
  Box2 obstacle_box{};
};

struct ObstacleView {
  ObstacleClass cls{ObstacleClass::kNonHuman};
  std::size_t person{kMaxPersons};
  Box2 box{};
  double distance_m{kNoSeparation};  ///< planar distance footprint <-> TCP
};

/// Movement area (eq. 31): the corridor of the remaining path TCP -> target grown by margin
/// (which includes a disc of that radius around the TCP).
bool in_movement_area(const Eigen::Vector2d& q, const Eigen::Vector2d& tcp, const Eigen::Vector2d& target,
                      double margin) noexcept {
  return (q - closest_on_segment(tcp, target, q)).norm() <= margin;
}

/// Via point around box b from p to target t: the corner of b (grown by eps) that gives the
/// shortest clear two-leg path. Returns false when no corner works (e.g. target inside b).
bool plan_via(const Box2& b, const Eigen::Vector2d& p, const Eigen::Vector2d& t, Eigen::Vector2d& via) noexcept {
  constexpr double kEps = 1e-3;
  const Box2 inner = grow(b, -kEps);
  const Box2 outer = grow(b, kEps);
  const std::array<Eigen::Vector2d, 4> corners{Eigen::Vector2d(outer.min_x, outer.min_y),
                                               Eigen::Vector2d(outer.max_x, outer.min_y),
                                               Eigen::Vector2d(outer.max_x, outer.max_y),
                                               Eigen::Vector2d(outer.min_x, outer.max_y)};
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : corners) {
    if (segment_hits(inner, p, c) || segment_hits(inner, c, t)) {
      continue;
    }
    const double len = (c - p).norm() + (t - c).norm();
    if (len < best) {
      best = len;
      via = c;
    }
  }
  return std::isfinite(best);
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
  counters_ = {};
}

void Supervisor::ingest_skeletons(const SkeletonFrame* frames, std::size_t count, StreamMemory& mem,
                                  std::uint64_t& reasons) noexcept {
  if (frames == nullptr) {
    return;
  }
  if (count > kMaxSkeletonFramesPerTick) {
    counters_.capacity_exceeded += count - kMaxSkeletonFramesPerTick;
    reasons |= kReasonCapacity;
    count = kMaxSkeletonFramesPerTick;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const SkeletonFrame& f = frames[i];
    const bool order_ok = !mem.seen || (f.seq > mem.last_seq && f.stamp_ns >= mem.last_stamp_ns);
    if (!order_ok || !skeleton_frame_ok(f, params_.limits) || f.stamp_ns > last_now_ns_ + params_.future_tolerance_ns) {
      mem.content_invalid = true;
      ++counters_.invalid_records;
      continue;
    }
    mem.content_invalid = false;
    mem.frozen = (f.flags & kSkeletonFrozen) != 0U;
    mem.not_ready = (f.flags & kSkeletonLearning) != 0U;
    mem.seen = true;
    mem.last_seq = f.seq;
    mem.last_stamp_ns = f.stamp_ns;
    if ((f.flags & kSkeletonTruncated) != 0U) {
      reasons |= kReasonCapacity;
      ++counters_.capacity_exceeded;
    }
    const IngestResult r = tracker_.ingest(f);
    counters_.gated_measurements += r.gated;
    counters_.capacity_exceeded += r.capacity;
    if (r.gated > 0) {
      reasons |= kReasonGateRejected;
    }
    if (r.capacity > 0) {
      reasons |= kReasonCapacity;
    }
  }
}

std::uint64_t Supervisor::check_streams(const TickInputs& in, std::int64_t now_ns) noexcept {
  std::uint64_t reasons = 0;

  // Camera: keep the newest valid frame.
  if (in.camera != nullptr) {
    StreamMemory& mem = streams_[idx(StreamId::kCamera)];
    const ObstacleFrame& f = *in.camera;
    const bool order_ok = !mem.seen || (f.seq > mem.last_seq && f.stamp_ns >= mem.last_stamp_ns);
    if (!order_ok || !obstacle_frame_ok(f, params_.limits) || f.stamp_ns > now_ns + params_.future_tolerance_ns) {
      mem.content_invalid = true;
      ++counters_.invalid_records;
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
    const bool order_ok = !mem.seen || (r.seq > mem.last_seq && r.stamp_ns >= mem.last_stamp_ns);
    if (!order_ok || !robot_state_ok(r, params_.limits) || r.stamp_ns > now_ns + params_.future_tolerance_ns) {
      mem.content_invalid = true;
      ++counters_.invalid_records;
    } else {
      mem = {r.stamp_ns, r.seq, true, false, false, false};
      robot_ = r;
    }
  }
  // Skeletons: every new frame is a measurement for the filters.
  ingest_skeletons(in.kinect, in.kinect_count, streams_[idx(StreamId::kKinect)], reasons);
  if (in.health.stream[idx(StreamId::kExternalSkeleton)] != StreamHealth::kDisabled) {
    ingest_skeletons(in.external, in.external_count, streams_[idx(StreamId::kExternalSkeleton)], reasons);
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
    } else if (now_ns - mem.last_stamp_ns > sp.max_age_ns) {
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

  // Tracks that time out: a person lost while inside the danger zone keeps the robot held.
  const std::uint32_t expiring = tracker_.expiring(now_ns);
  if (expiring != 0U) {
    const Eigen::Vector2d tcp = xy(robot_.tcp_pos_m);
    for (std::size_t k = 0; k < kMaxPersons; ++k) {
      if ((expiring & (1U << k)) == 0U) {
        continue;
      }
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        const JointTrack& jt = tracker_.track(k).joints[j];
        if (jt.active && (Eigen::Vector2d(jt.axis[0].x, jt.axis[1].x) - tcp).norm() <= params_.danger.rho_m) {
          strategy_memory_.lost_in_zone = true;
        }
      }
    }
    tracker_.drop(expiring);
  }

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
    if (now_ns - recovery_since_ns_ < params_.recovery_holdoff_ns) {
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

TickOutputs Supervisor::decide(std::int64_t now_ns, std::uint64_t reasons) noexcept {
  const DangerParams& dp = params_.danger;
  const StrategyParams& sp = params_.strategy;
  StrategyMemory& mem = strategy_memory_;
  TickOutputs out;

  const Eigen::Vector3d tcp = to_eigen(robot_.tcp_pos_m);
  const Eigen::Vector2d tcp2 = xy(tcp);
  const Eigen::Vector3d v_meas = to_eigen(robot_.tcp_vel_mps);
  const Eigen::Vector3d target = to_eigen(robot_.path_target_m);
  const Eigen::Vector2d target2 = xy(target);
  const bool velocity_capable = (robot_.flags & kRobotVelocityCapable) != 0U;

  // V_r: the robot's intended velocity, clamped to the speed limit (SR-10).
  Eigen::Vector3d v_plan = to_eigen(robot_.planned_vel_mps);
  const double plan_speed = std::min(v_plan.norm(), params_.limits.max_tcp_speed_mps);
  if (v_plan.norm() > plan_speed) {
    v_plan *= plan_speed / v_plan.norm();
  }

  // ---- arm re-plan bookkeeping (SR-05), before V_r is formed ---------------------------------
  if (mem.arm_phase != ArmPhase::kIdle && ((mem.replan_target - target).norm() > 1e-6 || !(plan_speed > 0.0))) {
    mem.arm_phase = ArmPhase::kIdle;  // the robot's programme changed target or finished
  }
  if (mem.arm_phase == ArmPhase::kReplanning) {
    if (now_ns - mem.arm_since_ns > sp.replan_timeout_ns || !velocity_capable) {
      mem.arm_phase = ArmPhase::kIdle;
    } else if ((xy(mem.via_point) - tcp2).norm() <= sp.replan_reach_m) {
      // Direct path clear again -> back to the programme; else the next corner (or give up).
      Eigen::Vector2d next;
      if (segment_hits(mem.arm_box, tcp2, target2) && plan_via(mem.arm_box, tcp2, target2, next)) {
        mem.via_point = {next.x(), next.y(), tcp.z()};
      } else {
        mem.arm_phase = ArmPhase::kIdle;
      }
    }
  }
  const bool replanning = mem.arm_phase == ArmPhase::kReplanning;
  Eigen::Vector3d v_r = v_plan;
  Eigen::Vector2d leg_end = target2;  // end of the path segment the robot is on now
  if (replanning) {
    const UnitResult d = unit(Eigen::Vector3d(mem.via_point.x() - tcp.x(), mem.via_point.y() - tcp.y(), 0.0));
    if (d.ok) {
      v_r = plan_speed * d.u;
    }
    leg_end = xy(mem.via_point);
  }

  // ---- persons at the tick time (latency-compensated) ----------------------------------------
  std::array<PersonView, kMaxPersons> persons{};
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    PersonView& pv = persons[k];
    if (!tracker_.track(k).active) {
      continue;
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      pv.joints[j] = tracker_.estimate(k, static_cast<JointId>(j), now_ns);
      if (!pv.joints[j].valid) {
        continue;
      }
      pv.active = true;
      const Eigen::Vector3d pj = to_eigen(pv.joints[j].pos_m);
      const RobotPoint rp = nearest_robot_point(robot_, pj);
      if (rp.distance_m < pv.separation_m) {
        pv.separation_m = rp.distance_m;
        pv.nearest = j;
        pv.p_r = rp.point;
      }
      pv.planar_distance_m = std::min(pv.planar_distance_m, (xy(pj) - tcp2).norm());
    }
    if (pv.nearest < kMaxJoints) {
      const Eigen::Vector3d ph = to_eigen(pv.joints[pv.nearest].pos_m);
      const UnitResult u = unit(ph - pv.p_r);
      const UnitResult ur = unit(v_r);
      pv.u = u.ok ? u.u : (ur.ok ? ur.u : Eigen::Vector3d::UnitX());
    }
  }

  // ---- camera obstacles: classify by the joints inside them (SPEC §4) ------------------------
  std::array<ObstacleView, kMaxObstacles> obstacles{};
  const std::size_t n_obs = std::min<std::size_t>(camera_.count, kMaxObstacles);
  double min_obstacle_distance = kNoSeparation;
  bool any_obstacle_in_rho = false;
  for (std::size_t i = 0; i < n_obs; ++i) {
    ObstacleView& ov = obstacles[i];
    ov.box = footprint(camera_.obstacles[i]);
    ov.distance_m = distance(ov.box, tcp2);
    min_obstacle_distance = std::min(min_obstacle_distance, ov.distance_m);
    any_obstacle_in_rho = any_obstacle_in_rho || ov.distance_m <= dp.rho_m;
    const Box2 grown = grow(ov.box, dp.classify_margin_m);
    for (std::size_t k = 0; k < kMaxPersons; ++k) {
      if (!persons[k].active) {
        continue;
      }
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        if (!persons[k].joints[j].valid || !contains(grown, xy(persons[k].joints[j].pos_m))) {
          continue;
        }
        const ObstacleClass c = class_of(body_part_of(static_cast<JointId>(j)));
        if (ov.cls == ObstacleClass::kNonHuman || c > ov.cls) {
          ov.cls = c;  // head > arm > body when several joints fall inside
          ov.person = k;
        }
        persons[k].seen_by_camera = true;
      }
    }
    if (ov.person < kMaxPersons && ov.distance_m <= dp.rho_m) {
      PersonView& pv = persons[ov.person];
      // The danger signal of global vision; the person's class is the highest within rho.
      if (!pv.danger || ov.cls > pv.cls) {
        pv.danger = true;
        pv.cls = ov.cls;
        pv.obstacle_center = to_eigen(camera_.obstacles[i].center_m);
        pv.obstacle_box = ov.box;
      }
    }
  }

  // Kinect-only hazard: a person near the robot that no camera obstacle explains (fails human).
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    PersonView& pv = persons[k];
    if (!pv.active || pv.danger || pv.nearest >= kMaxJoints || pv.planar_distance_m > dp.rho_m) {
      continue;
    }
    pv.danger = true;
    pv.cls = class_of(body_part_of(static_cast<JointId>(pv.nearest)));
    const Eigen::Vector3d pj = to_eigen(pv.joints[pv.nearest].pos_m);
    pv.obstacle_center = pj;
    pv.obstacle_box = grow(Box2{pj.x(), pj.y(), pj.x(), pj.y()}, dp.classify_margin_m);
    if (!pv.seen_by_camera) {
      reasons |= kReasonHumanUnseenByCamera;
    }
  }

  // ---- danger index per person (SPEC §6) and SSM caps (SR-03) --------------------------------
  // DI on the measured TCP velocity is the real closing speed: a robot that already retreats or
  // stands still is not closing in (retreat -> hold, eq. 31). DI on the intended V_r says what
  // releasing the robot would do; it decides when a hold may end (no retreat/resume chatter).
  double di_max = 0.0;
  double intended_max = 0.0;
  double min_sep = kNoSeparation;
  double ssm_cap_nearest = params_.limits.max_tcp_speed_mps;
  ConstraintSet constraints;
  bool ssm_stop = false;
  const double stop_distance = params_.ssm.c_m + params_.ssm.z_d_m + params_.ssm.z_r_m;
  std::array<VelocityConstraint, kMaxPersons> human_caps{};
  std::size_t n_caps = 0;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    PersonView& pv = persons[k];
    if (!pv.active || pv.nearest >= kMaxJoints) {
      continue;
    }
    const Eigen::Vector3d ph = to_eigen(pv.joints[pv.nearest].pos_m);
    const Eigen::Vector3d vh = to_eigen(pv.joints[pv.nearest].vel_mps);
    pv.di_mps = danger_index(pv.p_r, v_meas, ph, vh, pv.danger);
    pv.intended_di_mps = danger_index(pv.p_r, v_r, ph, vh, pv.danger);
    di_max = std::max(di_max, pv.di_mps);
    intended_max = std::max(intended_max, pv.intended_di_mps);
    const double v_h_approach = std::max(0.0, -vh.dot(pv.u));
    const double cap = ssm_speed_cap(pv.separation_m, v_h_approach, params_.ssm);
    human_caps[n_caps++] = {pv.u, cap};
    if (pv.separation_m < min_sep) {
      min_sep = pv.separation_m;
      ssm_cap_nearest = cap;
    }
    ssm_stop = ssm_stop || pv.separation_m < stop_distance;
  }

  // ---- candidates by priority (SPEC §7) ------------------------------------------------------
  SafetyMode mode = SafetyMode::kNormal;
  ObstacleClass dominant = ObstacleClass::kNone;
  Eigen::Vector3d v = v_r;

  // Non-human within rho: approaching component removed (eq. 24-28, as a constraint, so it also
  // binds every other strategy); inside the escape distance: retreat along -a (exp. 5.2.1).
  const double escape_limit = sp.escape_distance_m + (mem.escaping ? sp.escape_hysteresis_m : 0.0);
  double escape_dist = std::numeric_limits<double>::infinity();
  Eigen::Vector3d escape_a = Eigen::Vector3d::Zero();
  bool avoid_active = false;
  for (std::size_t i = 0; i < n_obs; ++i) {
    const ObstacleView& ov = obstacles[i];
    if (ov.cls != ObstacleClass::kNonHuman || ov.distance_m > dp.rho_m) {
      continue;
    }
    const UnitResult a = unit(
        Eigen::Vector3d(camera_.obstacles[i].center_m.x - tcp.x(), camera_.obstacles[i].center_m.y - tcp.y(), 0.0));
    if (!a.ok) {
      escape_dist = 0.0;  // TCP above the obstacle centre: no direction to escape along; stop
      escape_a.setZero();
      continue;
    }
    if (!constraints.add(a.u, 0.0)) {
      reasons |= kReasonCapacity;
    }
    avoid_active = avoid_active || v_r.dot(a.u) > 0.0;
    if (ov.distance_m <= escape_limit && ov.distance_m < escape_dist) {
      escape_dist = ov.distance_m;
      escape_a = a.u;
    }
  }
  mem.escaping = std::isfinite(escape_dist);
  if (mem.escaping) {
    mode = SafetyMode::kAvoidObstacle;
    dominant = ObstacleClass::kNonHuman;
    reasons |= kReasonObstacle | kReasonObstacleEscape;
    v = -std::max(v_r.norm() * sp.escape_speed_ratio, sp.escape_min_speed_mps) * escape_a;
  } else if (avoid_active) {
    mode = SafetyMode::kAvoidObstacle;
    dominant = ObstacleClass::kNonHuman;
    reasons |= kReasonObstacle;
  }

  // Arm (SR-05): DI > F_h with the remaining path running into the arm's box -> deflect (with a
  // minimum dwell), then, once outside the box, re-plan via its corners to the original target.
  std::size_t arm_k = kMaxPersons;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    const PersonView& pv = persons[k];
    if (!pv.danger || pv.cls != ObstacleClass::kHumanArm || !(pv.di_mps > dp.f_arm_mps) ||
        !segment_hits(grow(pv.obstacle_box, sp.replan_margin_m), tcp2, leg_end)) {
      continue;
    }
    if (arm_k == kMaxPersons || pv.di_mps > persons[arm_k].di_mps) {
      arm_k = k;
    }
  }
  if (arm_k < kMaxPersons) {
    if (mem.arm_phase != ArmPhase::kDeflecting) {
      mem.arm_phase = ArmPhase::kDeflecting;
      mem.arm_since_ns = now_ns;
      mem.replan_target = target;
    }
    mem.arm_box = grow(persons[arm_k].obstacle_box, sp.replan_margin_m);
  }
  if (mem.arm_phase == ArmPhase::kDeflecting) {
    const Eigen::Vector2d c = arm_k < kMaxPersons
                                  ? xy(persons[arm_k].obstacle_center)
                                  : Eigen::Vector2d((mem.arm_box.min_x + mem.arm_box.max_x) / 2.0,
                                                    (mem.arm_box.min_y + mem.arm_box.max_y) / 2.0);
    const double di = arm_k < kMaxPersons ? std::max(persons[arm_k].di_mps, dp.f_arm_mps) : dp.f_arm_mps;
    v = arm_deflect(v_plan, Eigen::Vector3d(c.x() - tcp.x(), c.y() - tcp.y(), 0.0), di, dp.f_arm_mps, sp.arm_c);
    mode = SafetyMode::kArmDeflect;
    dominant = ObstacleClass::kHumanArm;
    reasons |= kReasonArmDanger;
    // Leaving the deflection takes effect from the next tick.
    if (now_ns - mem.arm_since_ns >= sp.arm_deflect_min_ns && !contains(mem.arm_box, tcp2)) {
      Eigen::Vector2d via;
      if (!segment_hits(mem.arm_box, tcp2, target2)) {
        mem.arm_phase = ArmPhase::kIdle;
      } else if (velocity_capable && plan_via(mem.arm_box, tcp2, target2, via)) {
        mem.arm_phase = ArmPhase::kReplanning;
        mem.arm_since_ns = now_ns;
        mem.via_point = {via.x(), via.y(), tcp.z()};
      }
    }
  }

  // Head (SR-04): DI > F -> retreat (minimum dwell); head in the movement area, or a head that the
  // robot's intended motion would close in on faster than F, -> hold until clear + hold-off.
  std::size_t head_k = kMaxPersons;
  bool head_in_area = false;
  bool head_blocking = false;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    const PersonView& pv = persons[k];
    if (!pv.active) {
      continue;
    }
    const JointEstimate& head = pv.joints[static_cast<std::size_t>(JointId::kHead)];
    if (head.valid && in_movement_area(xy(head.pos_m), tcp2, leg_end, sp.movement_area_margin_m)) {
      head_in_area = true;
    }
    if (!pv.danger || pv.cls != ObstacleClass::kHumanHead) {
      continue;
    }
    head_blocking = head_blocking || pv.intended_di_mps > dp.f_head_mps * dp.di_exit_ratio;
    const bool dwell = mem.retreating && now_ns - mem.retreat_since_ns < sp.head_retreat_min_ns;
    if ((pv.di_mps > dp.f_head_mps || dwell) && (head_k == kMaxPersons || pv.di_mps > persons[head_k].di_mps)) {
      head_k = k;
    }
  }
  for (std::size_t i = 0; i < n_obs; ++i) {
    if (obstacles[i].cls == ObstacleClass::kHumanHead &&
        in_movement_area(xy(camera_.obstacles[i].center_m), tcp2, leg_end, sp.movement_area_margin_m)) {
      head_in_area = true;
    }
  }
  if (head_k < kMaxPersons) {
    const PersonView& pv = persons[head_k];
    const JointEstimate& head = pv.joints[static_cast<std::size_t>(JointId::kHead)];
    const Eigen::Vector3d hp = head.valid ? to_eigen(head.pos_m) : to_eigen(pv.joints[pv.nearest].pos_m);
    const Eigen::Vector3d hv = head.valid ? to_eigen(head.vel_mps) : to_eigen(pv.joints[pv.nearest].vel_mps);
    const UnitResult uh = unit(hp - tcp);
    const double v_h = uh.ok ? std::max(0.0, -hv.dot(uh.u)) : 0.0;
    const double v0 = sp.head_v0_mps > 0.0 ? sp.head_v0_mps : 2.0 / dp.rho_m;
    if (!mem.retreating) {
      mem.retreat_since_ns = now_ns;
    }
    mem.retreating = true;
    v = head_retreat(v_plan, uh.ok ? uh.u : pv.u, head_retreat_scale(v_h, v0, sp.head_k_shape));
    mode = SafetyMode::kHeadRetreat;
    dominant = ObstacleClass::kHumanHead;
    reasons |= kReasonHeadDanger;
  } else {
    mem.retreating = false;
  }

  // Hold latches (eq. 31): head in the area or blocking; person lost in the danger zone.
  if (head_in_area || head_blocking) {
    mem.hold_latched = true;
    mem.area_clear_since_ns = -1;
  }
  if (mem.lost_in_zone && any_obstacle_in_rho) {
    mem.area_clear_since_ns = -1;  // the camera still shows something in the zone
  }
  bool hold = false;
  if (mem.hold_latched || mem.lost_in_zone) {
    const bool clear = !head_in_area && !head_blocking && !(mem.lost_in_zone && any_obstacle_in_rho);
    if (!clear) {
      hold = true;
    } else {
      if (mem.area_clear_since_ns < 0) {
        mem.area_clear_since_ns = now_ns;
      }
      if (now_ns - mem.area_clear_since_ns >= sp.hold_off_ns) {
        mem.hold_latched = false;
        mem.lost_in_zone = false;
        mem.area_clear_since_ns = -1;
      } else {
        hold = true;
        reasons |= kReasonHoldOff;
      }
    }
    if (head_in_area) {
      reasons |= kReasonHeadInArea;
    }
    if (head_blocking) {
      reasons |= kReasonHeadDanger;
    }
    if (mem.lost_in_zone) {
      reasons |= kReasonTrackLostInZone;
    }
  }
  if (ssm_stop) {
    reasons |= kReasonSsmStop;
  }
  if ((hold && mode != SafetyMode::kHeadRetreat) || ssm_stop) {
    // separation below C + Z_d + Z_r outranks even the retreat: stand still (SPEC §7)
    mode = SafetyMode::kHold;
    v = Eigen::Vector3d::Zero();
    if (dominant == ObstacleClass::kNone || dominant == ObstacleClass::kNonHuman) {
      dominant = head_in_area || head_blocking ? ObstacleClass::kHumanHead : ObstacleClass::kHumanBody;
    }
  }

  // ---- constraints: no approach to non-human obstacles, SSM cap towards every human ---------
  bool ssm_active = false;
  for (std::size_t i = 0; i < n_caps; ++i) {
    ssm_active = ssm_active || v.dot(human_caps[i].n) > human_caps[i].limit;
    if (!constraints.add(human_caps[i].n, human_caps[i].limit)) {
      reasons |= kReasonCapacity;
    }
  }
  if (!enforce_constraints(v, constraints)) {
    v = Eigen::Vector3d::Zero();  // V = 0 satisfies every constraint (all limits >= 0)
    if (mode < SafetyMode::kHold) {
      mode = SafetyMode::kHold;
    }
  }
  if (ssm_active) {
    reasons |= kReasonSsmCap;
    if (mode < SafetyMode::kSsmReduced) {
      mode = SafetyMode::kSsmReduced;
      dominant = ObstacleClass::kHumanBody;
    }
  }
  if (mode == SafetyMode::kNormal && replanning) {
    mode = SafetyMode::kReplan;
    dominant = ObstacleClass::kHumanArm;
  }

  // ---- the override -------------------------------------------------------------------------
  // Speed ratio for path-following robots: safe for the robot's own path direction; a ratio
  // cannot deflect, retreat or go around, so those modes pause the path instead.
  double scale = speed_scale_for(v_plan, constraints);
  if (mode >= SafetyMode::kArmDeflect || mem.escaping || mode == SafetyMode::kHold ||
      (mem.arm_phase != ArmPhase::kIdle && segment_hits(mem.arm_box, tcp2, target2))) {
    scale = 0.0;
  }
  VelocityOverride& cmd = out.command;
  if (!velocity_capable || mode == SafetyMode::kNormal) {
    if (!velocity_capable && mode >= SafetyMode::kAvoidObstacle) {
      reasons |= kReasonRobotNotVelocityCapable;
    }
    cmd.command = OverrideCommand::kFollowPath;
    v = scale * v_plan;
  } else {
    cmd.command = OverrideCommand::kVelocity;
  }
  cmd.tcp_vel_mps = from_eigen(v);
  cmd.speed_scale = scale;

  SafetyState& st = out.state;
  st.mode = mode;
  st.dominant_class = dominant;
  st.reasons = reasons;
  st.danger_index_mps = di_max;
  st.intended_danger_index_mps = intended_max;
  st.min_separation_m = min_sep;
  st.min_obstacle_distance_m = min_obstacle_distance;
  st.ssm_cap_mps = min_sep < kNoSeparation ? ssm_cap_nearest : params_.limits.max_tcp_speed_mps;
  st.obstacle_count = static_cast<std::uint32_t>(n_obs);
  st.replanning = mem.arm_phase == ArmPhase::kReplanning ? 1 : 0;
  st.via_point_m = from_eigen(mem.via_point);
  return out;
}

}  // namespace cellguard::core
