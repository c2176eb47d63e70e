#include "cellguard/hil/judge.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "cellguard/hil/distance.hpp"
#include "cellguard/hil/world.hpp"

namespace cellguard::hil {

namespace {

constexpr double kStandstillMps = 1e-3;
constexpr std::size_t kMaxSegments = 2000;

bool hazard_mode(core::SafetyMode m) noexcept {
  switch (m) {
    case core::SafetyMode::kReplan:
    case core::SafetyMode::kSsmReduced:
    case core::SafetyMode::kAvoidObstacle:
    case core::SafetyMode::kArmDeflect:
    case core::SafetyMode::kHeadRetreat:
    case core::SafetyMode::kHold:
      return true;
    case core::SafetyMode::kNormal:
    case core::SafetyMode::kProtectiveStop:
      return false;
  }
  return false;
}

std::uint64_t stream_bits(core::StreamId s) noexcept { return 0xFULL << (4U * static_cast<unsigned>(s)); }

double ms(std::int64_t ns) noexcept { return static_cast<double>(ns) * 1e-6; }

std::string fmt(double v, int prec = 1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

/// Mode of the tick that produced override `seq` (ticks in order, override_seq increasing).
std::optional<core::SafetyMode> mode_of(const std::vector<TickSample>& ticks, std::uint64_t seq) {
  const auto it = std::lower_bound(ticks.begin(), ticks.end(), seq,
                                   [](const TickSample& t, std::uint64_t s) { return t.override_seq < s; });
  if (it == ticks.end() || it->override_seq != seq) return std::nullopt;
  return it->mode;
}

const char* owner_name(const Scenario& s, const PrimitiveTag& t) {
  if (t.owner == PrimitiveTag::Owner::kObstacle) {
    return t.index < s.obstacles.size() ? s.obstacles[t.index].name.c_str() : "obstacle";
  }
  return t.index < s.people.size() ? s.people[t.index].name.c_str() : "person";
}

bool tag_wanted(const Scenario& s, const PrimitiveTag& t) {
  if (!s.expect.hazard_of.empty()) {
    const std::string& n = t.owner == PrimitiveTag::Owner::kObstacle
                               ? (t.index < s.obstacles.size() ? s.obstacles[t.index].name : std::string())
                               : (t.index < s.people.size() ? s.people[t.index].name : std::string());
    if (n != s.expect.hazard_of) return false;
  }
  return !s.expect.hazard_part ||
         (t.owner == PrimitiveTag::Owner::kPerson && t.part == *s.expect.hazard_part);
}

/// Planar distance from the TCP to the primitives named by expect.reaction (hazard_of, part).
double hazard_planar(const Scenario& s, const WorldFrame& w, const Eigen::Vector3d& p, const JudgeConfig& cfg) {
  double best = 1e9;
  const Eigen::Vector2d p2(p.x(), p.y());
  auto wanted = [&](const PrimitiveTag& t) { return tag_wanted(s, t); };
  const sim::Scene& sc = w.scene;
  for (std::uint32_t i = 0; i < sc.sphere_count; ++i) {
    const auto& x = sc.spheres[i];
    if (wanted(w.sphere_tag[i]) && x.center_m.z + x.radius_m >= cfg.floor_z_m) best = std::min(best, planar_distance(x, p2));
  }
  for (std::uint32_t i = 0; i < sc.capsule_count; ++i) {
    const auto& x = sc.capsules[i];
    if (wanted(w.capsule_tag[i]) && std::max(x.a_m.z, x.b_m.z) + x.radius_m >= cfg.floor_z_m) {
      best = std::min(best, planar_distance(x, p2));
    }
  }
  for (std::uint32_t i = 0; i < sc.box_count; ++i) {
    if (wanted(w.box_tag[i]) && sc.boxes[i].max_m.z >= cfg.floor_z_m) best = std::min(best, planar_distance(sc.boxes[i], p2));
  }
  for (std::uint32_t i = 0; i < sc.cylinder_count; ++i) {
    const auto& x = sc.cylinders[i];
    if (wanted(w.cylinder_tag[i]) && x.base_m.z + x.height_m >= cfg.floor_z_m) best = std::min(best, planar_distance(x, p2));
  }
  return best;
}

bool camera_sees(const JudgeConfig& cfg, const Eigen::Vector3d& p) {
  if (cfg.camera == nullptr) return true;
  const auto px = cfg.camera->project(p);
  if (!px) return false;
  const auto& in = cfg.camera->intrinsics();
  return px->x() >= 0.0 && px->y() >= 0.0 && px->x() < in.width && px->y() < in.height;
}

/// Ground-truth hazard onset at scenario time ts (README "Judging").
bool hazard_onset(const Scenario& s, const WorldFrame& w, double ts, const RobotSample& rs, const JudgeConfig& cfg) {
  if (hazard_planar(s, w, rs.pos_m, cfg) > cfg.rho_m) return false;
  if (s.expect.onset == Expectations::Onset::kWithinRho) return true;
  // In view: some primitive of the hazard's owner (any part) inside the camera image.
  bool seen = false;
  const sim::Scene& sc = w.scene;
  auto owner_ok = [&](const PrimitiveTag& t) {
    if (s.expect.hazard_of.empty()) return !s.expect.hazard_part || t.owner == PrimitiveTag::Owner::kPerson;
    const std::string& n = t.owner == PrimitiveTag::Owner::kObstacle
                               ? (t.index < s.obstacles.size() ? s.obstacles[t.index].name : std::string())
                               : (t.index < s.people.size() ? s.people[t.index].name : std::string());
    return n == s.expect.hazard_of;
  };
  auto e3 = [](const core::Vec3& v) { return Eigen::Vector3d(v.x, v.y, v.z); };
  for (std::uint32_t i = 0; i < sc.sphere_count && !seen; ++i) {
    seen = owner_ok(w.sphere_tag[i]) && camera_sees(cfg, e3(sc.spheres[i].center_m));
  }
  for (std::uint32_t i = 0; i < sc.capsule_count && !seen; ++i) {
    const auto& c = sc.capsules[i];
    seen = owner_ok(w.capsule_tag[i]) &&
           (camera_sees(cfg, e3(c.a_m)) || camera_sees(cfg, e3(c.b_m)) || camera_sees(cfg, 0.5 * (e3(c.a_m) + e3(c.b_m))));
  }
  for (std::uint32_t i = 0; i < sc.box_count && !seen; ++i) {
    seen = owner_ok(w.box_tag[i]) && camera_sees(cfg, 0.5 * (e3(sc.boxes[i].min_m) + e3(sc.boxes[i].max_m)));
  }
  for (std::uint32_t i = 0; i < sc.cylinder_count && !seen; ++i) {
    const auto& c = sc.cylinders[i];
    seen = owner_ok(w.cylinder_tag[i]) && camera_sees(cfg, e3(c.base_m) + Eigen::Vector3d(0.0, 0.0, c.height_m));
  }
  if (!seen) return false;
  if (s.expect.onset == Expectations::Onset::kInView) return true;
  // Danger index with true velocities: the nearest joint of the hazard's part(s).
  double di = -1e9;
  for (std::size_t pi = 0; pi < s.people.size(); ++pi) {
    const PersonSpec& p = s.people[pi];
    if (!present(p, ts) || (!s.expect.hazard_of.empty() && p.name != s.expect.hazard_of)) continue;
    const double dt = 0.01;
    const BodyPose a = pose_at(p, ts - dt);
    const BodyPose b = pose_at(p, ts + dt);
    const BodyPose c = pose_at(p, ts);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const core::BodyPart part = core::body_part_of(static_cast<core::JointId>(j));
      if (s.expect.hazard_part && part != *s.expect.hazard_part) continue;
      const Eigen::Vector3d d = c.joint[j] - rs.pos_m;
      if (d.norm() < 1e-6) continue;
      const Eigen::Vector3d u = d.normalized();
      const Eigen::Vector3d vh = (b.joint[j] - a.joint[j]) / (2.0 * dt);
      di = std::max(di, (rs.vel_mps - vh).dot(u));
    }
  }
  const double f = !s.expect.hazard_part ? std::min(cfg.f_head_mps, cfg.f_arm_mps)
                   : *s.expect.hazard_part == core::BodyPart::kHead ? cfg.f_head_mps
                                                                     : cfg.f_arm_mps;
  if (di <= f) return false;
  if (s.expect.hazard_part != core::BodyPart::kArm) return true;
  // An arm is a danger to deflect from only when the remaining path runs into it (SPEC §7,
  // core/README.md): its footprint grown by the re-plan margin meets TCP -> target.
  const Eigen::Vector3d target = s.robot.target_m;
  const double len = (target - rs.pos_m).norm();
  const int steps = std::max(1, static_cast<int>(len / 0.01));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3d q = rs.pos_m + (target - rs.pos_m) * (static_cast<double>(k) / steps);
    if (hazard_planar(s, w, q, cfg) <= cfg.replan_margin_m) return true;
  }
  return false;
}

}  // namespace

Stats stats_ms(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.p50_ms = rank(0.50);
  s.p99_ms = rank(0.99);
  s.max_ms = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean_ms = sum / static_cast<double>(v.size());
  return s;
}

const char* class_name(core::ObstacleClass c) noexcept {
  switch (c) {
    case core::ObstacleClass::kNone: return "none";
    case core::ObstacleClass::kNonHuman: return "non_human";
    case core::ObstacleClass::kHumanBody: return "human_body";
    case core::ObstacleClass::kHumanArm: return "human_arm";
    case core::ObstacleClass::kHumanHead: return "human_head";
  }
  return "unknown";
}

std::vector<std::string> reason_names(std::uint64_t r) {
  static const char* const kStreams[] = {"camera", "kinect", "robot", "external_skeleton"};
  static const char* const kKinds[] = {"missing", "stale", "frozen", "invalid"};
  std::vector<std::string> out;
  for (unsigned s = 0; s < 4; ++s) {
    for (unsigned k = 0; k < 4; ++k) {
      if ((r & (1ULL << (4 * s + k))) != 0) out.push_back(std::string(kStreams[s]) + "_" + kKinds[k]);
    }
  }
  static constexpr struct {
    std::uint64_t bit;
    const char* name;
  } kOthers[] = {{core::kReasonStreamNotReady, "not_ready"},
                 {core::kReasonLoopOverrun, "loop_overrun"},
                 {core::kReasonHeartbeat, "heartbeat"},
                 {core::kReasonAllocation, "allocation"},
                 {core::kReasonOperatorStop, "operator_stop"},
                 {core::kReasonStartup, "startup"},
                 {core::kReasonOutputInvalid, "output_invalid"},
                 {core::kReasonRecovering, "recovering"},
                 {core::kReasonSsmStop, "ssm_stop"},
                 {core::kReasonSsmCap, "ssm_cap"},
                 {core::kReasonHeadDanger, "head_danger"},
                 {core::kReasonHeadInArea, "head_in_area"},
                 {core::kReasonArmDanger, "arm_danger"},
                 {core::kReasonObstacle, "obstacle"},
                 {core::kReasonObstacleEscape, "obstacle_escape"},
                 {core::kReasonTrackLostInZone, "track_lost_in_zone"},
                 {core::kReasonHoldOff, "hold_off"},
                 {core::kReasonCapacity, "capacity"},
                 {core::kReasonHumanUnseenByCamera, "human_unseen_by_camera"},
                 {core::kReasonRobotNotVelocityCapable, "robot_not_velocity_capable"},
                 {core::kReasonGateRejected, "gate_rejected"},
                 {core::kReasonClockFault, "clock_fault"}};
  for (const auto& o : kOthers) {
    if ((r & o.bit) != 0) out.emplace_back(o.name);
  }
  return out;
}

JudgeResult judge(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg) {
  JudgeResult r;
  const double tool_r = s.robot.tool_radius_m;

  // ---- collisions, separation, hazard onset (ground truth at every robot period) ----------
  bool in_contact = false;
  std::optional<std::int64_t> onset_ns;
  const RobotSample* last = nullptr;
  for (const RobotSample& rs : tl.robot) {
    if (rs.t_ns < tl.t0_ns || rs.t_ns > tl.end_ns) continue;
    last = &rs;
    r.max_speed_mps = std::max(r.max_speed_mps, rs.vel_mps.norm());
    const double ts = tl.scenario_s(rs.t_ns);
    const WorldFrame w = world_at(s, ts);
    const Nearest all = nearest(w, rs.pos_m, OwnerFilter::kAll, cfg.floor_z_m);
    if (!all.found) {
      in_contact = false;
      continue;
    }
    const double sep = all.distance_m - tool_r;
    if (sep < r.min_separation_m) {
      r.min_separation_m = sep;
      r.min_separation_s = ts;
    }
    const Nearest hum = nearest(w, rs.pos_m, OwnerFilter::kPeople, cfg.floor_z_m);
    if (hum.found) r.min_separation_human_m = std::min(r.min_separation_human_m, hum.distance_m - tool_r);
    const Nearest obs = nearest(w, rs.pos_m, OwnerFilter::kObstacles, cfg.floor_z_m);
    if (obs.found) r.min_separation_obstacle_m = std::min(r.min_separation_obstacle_m, obs.distance_m - tool_r);
    const bool contact = sep <= 0.0;
    if (contact && !in_contact) {
      ++r.collisions;
      if (!r.first_collision_s) {
        r.first_collision_s = ts;
        r.first_collision_with = owner_name(s, all.tag);
      }
    }
    in_contact = contact;
    if (!onset_ns && hazard_onset(s, w, ts, rs, cfg)) onset_ns = rs.t_ns;
  }
  if (onset_ns) r.hazard_onset_s = tl.scenario_s(*onset_ns);
  {
    Check c{"collisions", true, r.collisions <= s.expect.max_collisions, static_cast<double>(r.collisions),
            static_cast<double>(s.expect.max_collisions), ""};
    if (r.first_collision_s) {
      c.detail = "first contact at t=" + fmt(*r.first_collision_s, 3) + " s with " + r.first_collision_with;
    }
    r.checks.push_back(c);
  }
  if (s.expect.min_separation_m) {
    r.checks.push_back({"min_separation_m", true, r.min_separation_m >= *s.expect.min_separation_m, r.min_separation_m,
                        *s.expect.min_separation_m, "lower bound"});
  }
  if (tl.robot.empty() || last == nullptr) {
    r.checks.push_back({"robot_trajectory", true, false, 0.0, 0.0, "no robot samples during the scenario"});
  }

  // ---- reached target ---------------------------------------------------------------------
  for (const RobotSample& rs : tl.robot) {
    if (rs.t_ns < tl.t0_ns || rs.t_ns > tl.end_ns) continue;
    if ((rs.pos_m - s.robot.target_m).norm() <= s.robot.reach_tolerance_m) {
      r.reached_target = true;
      r.reached_s = tl.scenario_s(rs.t_ns);
      break;
    }
  }
  if (last != nullptr) r.final_distance_to_target_m = (last->pos_m - s.robot.target_m).norm();
  if (s.expect.reached_target) {
    r.checks.push_back({"reached_target", true, r.reached_target == *s.expect.reached_target,
                        r.reached_target ? 1.0 : 0.0, *s.expect.reached_target ? 1.0 : 0.0,
                        "final distance " + fmt(r.final_distance_to_target_m, 3) + " m"});
  }

  // ---- modes and the safety-state timeline (controller decisions, record log) -------------
  std::set<core::SafetyMode> seen;
  for (const TickSample& t : tl.ticks) {
    if (t.now_ns < tl.t0_ns || t.now_ns > tl.end_ns) continue;
    seen.insert(t.mode);
    if (t.mode == core::SafetyMode::kProtectiveStop) ++r.protective_stop_ticks;
    if (r.timeline.empty() || r.timeline.back().mode != t.mode || r.timeline.back().dominant != t.dominant) {
      if (r.timeline.size() < kMaxSegments) r.timeline.push_back({tl.scenario_s(t.now_ns), t.mode, t.dominant, 0});
    }
    if (!r.timeline.empty()) r.timeline.back().reasons |= t.reasons;
  }
  r.modes_seen.assign(seen.begin(), seen.end());
  for (const core::SafetyMode m : s.expect.modes_seen) {
    r.checks.push_back({std::string("mode_seen:") + mode_name(m), true, seen.count(m) > 0, seen.count(m) > 0 ? 1.0 : 0.0,
                        1.0, tl.ticks.empty() ? "no record log" : ""});
  }
  for (const core::SafetyMode m : s.expect.modes_not_seen) {
    r.checks.push_back({std::string("mode_not_seen:") + mode_name(m), true, !tl.ticks.empty() && seen.count(m) == 0,
                        seen.count(m) > 0 ? 1.0 : 0.0, 0.0, tl.ticks.empty() ? "no record log" : ""});
  }

  if (!s.expect.modes_any.empty()) {
    std::string names;
    bool any = false;
    for (const core::SafetyMode m : s.expect.modes_any) {
      any = any || seen.count(m) > 0;
      names += (names.empty() ? "" : "|") + std::string(mode_name(m));
    }
    r.checks.push_back({"mode_any:" + names, true, any, any ? 1.0 : 0.0, 1.0, tl.ticks.empty() ? "no record log" : ""});
  }

  // ---- reaction: hazard onset -> first applied override in a hazard mode -------------------
  if (onset_ns) {
    for (const RobotSample& rs : tl.robot) {
      if (rs.t_ns < tl.t0_ns || rs.t_ns > tl.end_ns || rs.protective_stop) continue;
      const auto m = mode_of(tl.ticks, rs.override_seq);
      // The controller's protective stop acts on any hazard (the most conservative response:
      // the robot does not move), e.g. a loop-overrun stop that happens to coincide with the
      // onset; whether the expected strategy ran is judged by the mode checks, not here.
      const bool in_modes = m && (s.expect.reaction_modes.empty()
                                      ? hazard_mode(*m)
                                      : std::find(s.expect.reaction_modes.begin(), s.expect.reaction_modes.end(), *m) !=
                                            s.expect.reaction_modes.end());
      const bool counts = in_modes || (m && *m == core::SafetyMode::kProtectiveStop);
      if (counts) {
        r.reaction_ms = ms(rs.t_ns - *onset_ns);
        r.reaction_mode = mode_name(*m);
        break;
      }
    }
  }
  {
    const double auto_bound = std::max(cfg.camera_frame_ms, cfg.kinect_frame_ms) + 5.0;
    const TimingExpect& e = s.expect.reaction;
    const double bound = e.max_ms >= 0.0 ? e.max_ms : auto_bound;
    if (s.expect.hazard_expected) {
      r.checks.push_back({"hazard_onset", true, onset_ns.has_value(), onset_ns ? 1.0 : 0.0, 1.0,
                          "ground truth: a primitive within rho=" + fmt(cfg.rho_m, 2) + " m (planar) of the TCP"});
      Check c{"reaction_ms", e.set, r.reaction_ms.has_value() && *r.reaction_ms <= bound + e.allowance_ms,
              r.reaction_ms.value_or(-1.0), bound, ""};
      c.detail = "bound " + fmt(bound) + " ms + allowance " + fmt(e.allowance_ms) + " ms";
      if (!r.reaction_ms) c.detail += "; no hazard-mode override was applied after the onset";
      r.checks.push_back(c);
    }
  }

  // ---- end-to-end latency: capture -> first applied override that depends on it -----------
  {
    std::vector<double> e2e;
    std::vector<double> ingest;
    std::vector<double> link;
    // Records captured during an injected fault of their own stream (a frame delivered late
    // on purpose, a repeated sample) are fault traffic, not the pipeline's latency.
    auto in_fault = [&](const ConsumedRecord& c) {
      for (const InjectedFault& f : tl.faults) {
        if (!f.injected || f.spec.stream == StreamSel::kNone) continue;
        const core::StreamId st = f.spec.stream == StreamSel::kCamera ? core::StreamId::kCamera : cfg.kinect_stream;
        if (st != c.stream) continue;
        const std::int64_t end = (f.end_ns != 0 ? f.end_ns : tl.end_ns) + static_cast<std::int64_t>(f.spec.delay_ms * 1e6);
        if (c.capture_ns >= f.reference_ns && c.capture_ns <= end) return true;
      }
      return false;
    };
    for (const ConsumedRecord& c : tl.consumed) {
      if (c.stream == core::StreamId::kRobot) continue;
      if (c.capture_ns < tl.t0_ns || c.capture_ns > tl.end_ns) continue;
      if (c.stream == core::StreamId::kCamera) {
        ++r.camera_frames;
        if (c.count >= s.expect.camera_obstacles.min && c.count <= s.expect.camera_obstacles.max) {
          ++r.camera_frames_in_range;
        }
      }
      if (in_fault(c)) {
        ++r.e2e_fault_excluded;
        continue;
      }
      const auto it = std::lower_bound(tl.robot.begin(), tl.robot.end(), c.override_seq,
                                       [](const RobotSample& rs, std::uint64_t seq) { return rs.override_seq < seq; });
      if (it == tl.robot.end() || it->protective_stop) {
        ++r.e2e_unapplied;
        continue;
      }
      e2e.push_back(ms(it->t_ns - c.capture_ns));
      ingest.push_back(ms(c.tick_ns - c.capture_ns));
      link.push_back(ms(it->t_ns - c.tick_ns));
      r.latency_samples.push_back({c.stream, tl.scenario_s(c.capture_ns), e2e.back(), ingest.back(), link.back()});
    }
    r.e2e = stats_ms(std::move(e2e));
    r.ingest = stats_ms(std::move(ingest));
    r.link = stats_ms(std::move(link));
    const TimingExpect& e = s.expect.e2e_p99;
    Check c{"e2e_latency_p99_ms", e.set, r.e2e.n > 0 && r.e2e.p99_ms <= e.max_ms + e.allowance_ms, r.e2e.p99_ms,
            e.max_ms, "bound " + fmt(e.max_ms) + " ms + allowance " + fmt(e.allowance_ms) + " ms; " +
                          std::to_string(r.e2e.n) + " records"};
    if (r.e2e.n == 0) c.detail += "; no applied override could be matched to a sensor record";
    r.checks.push_back(c);
  }

  if (s.expect.camera_obstacles.set) {
    const double frac = r.camera_frames == 0 ? 0.0
                                             : static_cast<double>(r.camera_frames_in_range) /
                                                   static_cast<double>(r.camera_frames);
    r.checks.push_back({"camera_obstacles", true, r.camera_frames > 0 && frac >= s.expect.camera_obstacles.fraction,
                        frac, s.expect.camera_obstacles.fraction,
                        "fraction of " + std::to_string(r.camera_frames) + " camera frames with " +
                            std::to_string(s.expect.camera_obstacles.min) + ".." +
                            std::to_string(s.expect.camera_obstacles.max) + " obstacles"});
  }

  // ---- faults --------------------------------------------------------------------------------
  for (std::size_t i = 0; i < tl.faults.size(); ++i) {
    const InjectedFault& f = tl.faults[i];
    FaultResult fr;
    fr.spec = f.spec;
    fr.t_s = tl.scenario_s(f.t_ns);
    fr.reference_s = tl.scenario_s(f.reference_ns);
    fr.note = f.note;
    fr.allowance_ms = s.expect.stop_after_fault.allowance_ms;
    const std::string tag = "fault[" + std::to_string(i) + "]:" + fault_name(f.spec.kind);
    if (!f.injected) {
      fr.judged = true;
      fr.pass = false;
      fr.note = "not injected: " + f.note;
      r.checks.push_back({tag, true, false, 0.0, 0.0, fr.note});
      r.faults.push_back(fr);
      continue;
    }
    auto first_robot = [&](std::int64_t from, auto pred) -> std::optional<double> {
      for (const RobotSample& rs : tl.robot) {
        if (rs.t_ns >= from && pred(rs)) return ms(rs.t_ns - f.reference_ns);
      }
      return std::nullopt;
    };
    fr.standstill_ms = first_robot(f.reference_ns, [](const RobotSample& rs) { return rs.vel_mps.norm() < kStandstillMps; });
    bool stream_fault = false;
    core::StreamId stream = core::StreamId::kCamera;
    switch (f.spec.kind) {
      case FaultKind::kDrop:
      case FaultKind::kFreeze:
      case FaultKind::kDelay:
      case FaultKind::kCorrupt:
        stream_fault = true;
        stream = f.spec.stream == StreamSel::kCamera ? core::StreamId::kCamera : cfg.kinect_stream;
        break;
      case FaultKind::kRobotStateLoss:
        stream_fault = true;
        stream = core::StreamId::kRobot;
        break;
      case FaultKind::kKillController:
      case FaultKind::kHangController:
      case FaultKind::kLighting:
        break;
    }
    if (stream_fault) {
      const double age = cfg.max_age_ms[static_cast<std::size_t>(stream)];
      fr.bound_ms = age + 2.0 * cfg.loop_period_ms;
      fr.basis = "watchdog max_age " + fmt(age) + " ms + 2 loop periods (SR-01)";
      fr.measured = "controller protective stop (record log), from the last good datum of the stream";
      if (s.expect.stop_after_fault.max_ms >= 0.0) fr.bound_ms = s.expect.stop_after_fault.max_ms;
      for (const TickSample& t : tl.ticks) {
        if (t.now_ns >= f.reference_ns && t.mode == core::SafetyMode::kProtectiveStop &&
            (t.reasons & stream_bits(stream)) != 0) {
          fr.controller_stop_ms = ms(t.now_ns - f.reference_ns);
          break;
        }
      }
      fr.robot_stop_ms = first_robot(f.reference_ns, [](const RobotSample& rs) { return rs.stopping(); });
      // A fault shorter than the stream's maximum age needs no stop (the stream never goes stale).
      const bool expect_stop = f.end_ns == 0 || ms(f.end_ns - f.reference_ns) > age ||
                               f.spec.kind == FaultKind::kCorrupt || f.spec.kind == FaultKind::kFreeze;
      fr.judged = s.expect.stop_after_fault.set && expect_stop;
      if (!expect_stop) fr.note += (fr.note.empty() ? "" : "; ") + std::string("shorter than the stream's max age: no stop required");
      fr.pass = !fr.judged || (fr.controller_stop_ms && *fr.controller_stop_ms <= fr.bound_ms + fr.allowance_ms);
      if (tl.ticks.empty()) {
        fr.pass = !fr.judged;
        fr.note += (fr.note.empty() ? "" : "; ") + std::string("no record log: the controller's stop time is unknown");
      }
      Check c{tag + ":controller_stop_ms", fr.judged, fr.pass, fr.controller_stop_ms.value_or(-1.0), fr.bound_ms,
              fr.basis + " + allowance " + fmt(fr.allowance_ms) + " ms"};
      r.checks.push_back(c);
      // The robot applies the stop one link hop and at most one robot period later.
      const double robot_bound = fr.bound_ms + cfg.robot_period_ms;
      const bool robot_ok = !fr.judged || (fr.robot_stop_ms && *fr.robot_stop_ms <= robot_bound + fr.allowance_ms);
      r.checks.push_back({tag + ":robot_stop_ms", fr.judged, robot_ok, fr.robot_stop_ms.value_or(-1.0), robot_bound,
                          "controller bound + 1 robot period + allowance " + fmt(fr.allowance_ms) + " ms"});
      fr.pass = fr.pass && robot_ok;
    } else if (f.spec.kind == FaultKind::kKillController || f.spec.kind == FaultKind::kHangController) {
      fr.bound_ms = cfg.override_deadline_ms + cfg.robot_period_ms;
      if (s.expect.stop_after_fault.max_ms >= 0.0) fr.bound_ms = s.expect.stop_after_fault.max_ms;
      fr.basis = "override deadline " + fmt(cfg.override_deadline_ms) + " ms + 1 robot period (SR-02)";
      fr.measured = "robot interface's own protective stop, from the injection";
      fr.robot_stop_ms = first_robot(f.reference_ns, [](const RobotSample& rs) { return rs.protective_stop; });
      fr.judged = s.expect.stop_after_fault.set;
      fr.pass = !fr.judged || (fr.robot_stop_ms && *fr.robot_stop_ms <= fr.bound_ms + fr.allowance_ms);
      r.checks.push_back({tag + ":robot_stop_ms", fr.judged, fr.pass, fr.robot_stop_ms.value_or(-1.0), fr.bound_ms,
                          fr.basis + " + allowance " + fmt(fr.allowance_ms) + " ms"});
    } else {
      // Lighting: no stop is required; report whether one happened within 2 s.
      fr.judged = false;
      fr.measured = "reported only";
      for (const TickSample& t : tl.ticks) {
        if (t.now_ns >= f.t_ns && t.now_ns < f.t_ns + 2'000'000'000 && t.mode == core::SafetyMode::kProtectiveStop) {
          fr.controller_stop_ms = ms(t.now_ns - f.reference_ns);
          break;
        }
      }
      fr.note = fr.controller_stop_ms ? "a protective stop followed the lighting change" : "no protective stop followed";
    }
    r.faults.push_back(fr);
  }

  // ---- tracking (paper §5.1) --------------------------------------------------------------
  if (s.expect.tracking.set) {
    const PersonSpec* person = &s.people.front();
    for (const PersonSpec& p : s.people) {
      if (p.name == s.expect.tracking.person) person = &p;
    }
    const int ax = s.expect.tracking.axis;
    for (const core::JointId j : s.expect.tracking.joints) {
      TrackingResult tr;
      tr.joint = j;
      double raw_a = 0.0;
      double raw_3 = 0.0;
      double fil_a = 0.0;
      double fil_3 = 0.0;
      std::size_t nf = 0;
      for (const TrackingSample& t : tl.tracking) {
        if (t.joint != j || t.capture_ns < tl.t0_ns || t.capture_ns > tl.end_ns) continue;
        const Eigen::Vector3d truth = pose_at(*person, tl.scenario_s(t.capture_ns)).joint[static_cast<std::size_t>(j)];
        const Eigen::Vector3d er = t.measured_m - truth;
        raw_a += er[ax] * er[ax];
        raw_3 += er.squaredNorm();
        tr.raw_max_abs_axis_m = std::max(tr.raw_max_abs_axis_m, std::abs(er[ax]));
        ++tr.n;
        if (t.filtered_valid) {
          const Eigen::Vector3d ef = t.filtered_m - truth;
          fil_a += ef[ax] * ef[ax];
          fil_3 += ef.squaredNorm();
          tr.filtered_max_abs_axis_m = std::max(tr.filtered_max_abs_axis_m, std::abs(ef[ax]));
          ++nf;
        }
      }
      if (tr.n > 0) {
        tr.raw_rmse_axis_m = std::sqrt(raw_a / static_cast<double>(tr.n));
        tr.raw_rmse_3d_m = std::sqrt(raw_3 / static_cast<double>(tr.n));
      }
      if (nf > 0) {
        tr.filtered_rmse_axis_m = std::sqrt(fil_a / static_cast<double>(nf));
        tr.filtered_rmse_3d_m = std::sqrt(fil_3 / static_cast<double>(nf));
      }
      const double lim = s.expect.tracking.max_rmse_m;
      const std::string jn = joint_name(j);
      r.checks.push_back({"tracking:" + jn + ":raw_rmse_m", true, tr.n >= 30 && tr.raw_rmse_axis_m <= lim,
                          tr.raw_rmse_axis_m, lim, std::to_string(tr.n) + " measurements, axis " + "xyz"[ax]});
      r.checks.push_back({"tracking:" + jn + ":kalman_rmse_m", true, nf >= 30 && tr.filtered_rmse_axis_m <= lim,
                          tr.filtered_rmse_axis_m, lim, std::to_string(nf) + " estimates, axis " + "xyz"[ax]});
      r.tracking.push_back(tr);
    }
  }

  r.pass = std::all_of(r.checks.begin(), r.checks.end(), [](const Check& c) { return !c.judged || c.pass; });
  return r;
}

namespace {

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json stats_json(const Stats& s) {
  return {{"n", s.n}, {"p50", s.p50_ms}, {"p99", s.p99_ms}, {"max", s.max_ms}, {"mean", s.mean_ms}};
}

}  // namespace

nlohmann::json JudgeResult::to_json() const {
  nlohmann::json j;
  j["verdict"] = pass ? "pass" : "fail";
  j["collisions"] = collisions;
  j["first_collision_s"] = opt(first_collision_s);
  if (!first_collision_with.empty()) j["first_collision_with"] = first_collision_with;
  j["min_separation_m"] = min_separation_m < 1e8 ? nlohmann::json(min_separation_m) : nlohmann::json(nullptr);
  j["min_separation_human_m"] =
      min_separation_human_m < 1e8 ? nlohmann::json(min_separation_human_m) : nlohmann::json(nullptr);
  j["min_separation_obstacle_m"] =
      min_separation_obstacle_m < 1e8 ? nlohmann::json(min_separation_obstacle_m) : nlohmann::json(nullptr);
  j["min_separation_s"] = opt(min_separation_s);
  j["hazard_onset_s"] = opt(hazard_onset_s);
  j["reaction_ms"] = opt(reaction_ms);
  j["reaction_mode"] = reaction_mode;
  j["e2e_latency_ms"] = stats_json(e2e);
  j["e2e_unapplied_records"] = e2e_unapplied;
  j["e2e_fault_excluded_records"] = e2e_fault_excluded;
  j["camera_frames"] = camera_frames;
  j["camera_frames_obstacles_in_range"] = camera_frames_in_range;
  j["ingest_latency_ms"] = stats_json(ingest);
  j["link_latency_ms"] = stats_json(link);
  nlohmann::json faults_j = nlohmann::json::array();
  std::optional<double> worst_stop;
  for (const FaultResult& f : faults) {
    nlohmann::json fj;
    fj["kind"] = fault_name(f.spec.kind);
    if (f.spec.stream != StreamSel::kNone) fj["stream"] = stream_name(f.spec.stream);
    fj["t_s"] = f.t_s;
    fj["duration_s"] = f.spec.duration_s;
    fj["reference_s"] = f.reference_s;
    fj["controller_stop_ms"] = opt(f.controller_stop_ms);
    fj["robot_stop_ms"] = opt(f.robot_stop_ms);
    fj["standstill_ms"] = opt(f.standstill_ms);
    fj["bound_ms"] = f.bound_ms;
    fj["allowance_ms"] = f.allowance_ms;
    fj["basis"] = f.basis;
    fj["measured"] = f.measured;
    fj["judged"] = f.judged;
    fj["pass"] = f.pass;
    if (!f.note.empty()) fj["note"] = f.note;
    // Headline figure: fault -> robot stopped (the controller's decision for stream faults is
    // in controller_stop_ms).
    fj["stop_after_fault_ms"] = opt(f.robot_stop_ms);
    if (f.judged && f.robot_stop_ms && (!worst_stop || *f.robot_stop_ms > *worst_stop)) worst_stop = f.robot_stop_ms;
    faults_j.push_back(fj);
  }
  j["faults"] = faults_j;
  j["stop_after_fault_ms"] = opt(worst_stop);
  j["reached_target"] = reached_target;
  j["reached_target_s"] = opt(reached_s);
  j["final_distance_to_target_m"] = final_distance_to_target_m;
  j["max_tcp_speed_mps"] = max_speed_mps;
  j["protective_stop_ticks"] = protective_stop_ticks;
  nlohmann::json modes = nlohmann::json::array();
  for (const core::SafetyMode m : modes_seen) modes.push_back(mode_name(m));
  j["modes_seen"] = modes;
  nlohmann::json tr = nlohmann::json::array();
  for (const TrackingResult& t : tracking) {
    tr.push_back({{"joint", joint_name(t.joint)},
                  {"n", t.n},
                  {"raw_rmse_axis_m", t.raw_rmse_axis_m},
                  {"kalman_rmse_axis_m", t.filtered_rmse_axis_m},
                  {"raw_rmse_3d_m", t.raw_rmse_3d_m},
                  {"kalman_rmse_3d_m", t.filtered_rmse_3d_m},
                  {"raw_max_abs_axis_m", t.raw_max_abs_axis_m},
                  {"kalman_max_abs_axis_m", t.filtered_max_abs_axis_m}});
  }
  j["tracking"] = tr;
  nlohmann::json tl = nlohmann::json::array();
  for (const Segment& seg : timeline) {
    tl.push_back({{"t_s", seg.t_s},
                  {"mode", mode_name(seg.mode)},
                  {"class", class_name(seg.dominant)},
                  {"reasons", reason_names(seg.reasons)}});
  }
  j["safety_timeline"] = tl;
  nlohmann::json checks_j = nlohmann::json::array();
  for (const Check& c : checks) {
    checks_j.push_back({{"name", c.name},
                        {"judged", c.judged},
                        {"pass", c.pass},
                        {"value", c.value},
                        {"bound", c.bound},
                        {"detail", c.detail}});
  }
  j["checks"] = checks_j;
  return j;
}

}  // namespace cellguard::hil
