#include "cellguard/hil/judge.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "cellguard/core/names.hpp"
#include "cellguard/hil/distance.hpp"
#include "cellguard/hil/world.hpp"
#include "cellguard/rt/names.hpp"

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
  // In view: a primitive of the hazard (its owner, and its part when one is named: a head is
  // in view when the head is, not the hand) inside the camera image.
  bool seen = false;
  const sim::Scene& sc = w.scene;
  auto owner_ok = [&](const PrimitiveTag& t) { return tag_wanted(s, t); };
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
  if (s.expect.onset == Expectations::Onset::kInView) return seen;
  // The danger-index trigger is the strategy's own (core views.cpp): a camera obstacle with the
  // person's joints in it, or a Kinect-only hazard (a tracked person near the robot that no
  // camera obstacle explains). So for a person the hazard is observable when the overhead camera
  // sees the part or the Kinect's skeleton stream carries the person (skeleton mode: present and
  // not kinect_hidden). A head outside the camera image but tracked by the Kinect is a hazard.
  if (!seen && s.kinect == KinectMode::kSkeleton && s.expect.hazard_part) {
    for (const PersonSpec& p : s.people) {
      if ((s.expect.hazard_of.empty() || p.name == s.expect.hazard_of) && present(p, ts) &&
          !(ts >= p.hidden_from_s && ts < p.hidden_until_s)) {
        seen = true;
      }
    }
  }
  if (!seen) return false;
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

const char* class_name(core::ObstacleClass c) noexcept { return core::enum_name(core::kObstacleClassNames, c); }

std::vector<std::string> reason_names(std::uint64_t r) {
  // The one table of reason-bit names (rt/names.hpp).
  std::vector<std::string> out;
  for (unsigned b = 0; b < 64; ++b) {
    if ((r & (1ULL << b)) == 0) continue;
    const char* n = rt::reason_bit_name(b);
    out.emplace_back(n[0] != '\0' ? n : "bit" + std::to_string(b));
  }
  return out;
}

namespace {

/// Collisions and separations (TCP ball against every primitive of the scene at every robot
/// period) and the ground-truth hazard onset.
struct Contacts {
  std::optional<std::int64_t> onset_ns;
  const RobotSample* last{nullptr};  // the last robot sample of the scenario
};
/// A robot point slower than this is at standstill (the SSM monitor's own "moving" threshold).
constexpr double kRestSpeedMps = 1e-3;

Contacts judge_contacts(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, JudgeResult& r) {
  Contacts c;
  bool in_contact = false;
  bool episode_collided = false;  // this contact episode already counted as a collision
  const double tool_r = s.robot.tool_radius_m;
  const RobotSample* prev = nullptr;
  for (const RobotSample& rs : tl.robot) {
    // The TCP's speed from the applied motion: the logged velocity and the step from the last
    // sample, whichever is larger (a robot that moved between two samples was not at rest).
    double speed = rs.vel_mps.norm();
    if (prev != nullptr && rs.t_ns > prev->t_ns) {
      speed = std::max(speed, (rs.pos_m - prev->pos_m).norm() / (static_cast<double>(rs.t_ns - prev->t_ns) * 1e-9));
    }
    prev = &rs;
    if (rs.t_ns < tl.t0_ns || rs.t_ns > tl.end_ns) continue;
    c.last = &rs;
    r.max_speed_mps = std::max(r.max_speed_mps, rs.vel_mps.norm());
    const double ts = tl.scenario_s(rs.t_ns);
    const WorldFrame w = world_at(s, ts);
    const Nearest all = nearest(w, rs.pos_m, OwnerFilter::kAll, cfg.floor_z_m);
    if (!all.found) {
      in_contact = false;
      episode_collided = false;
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
    if (!contact) {
      episode_collided = false;
    } else {
      // One contact episode: a contact at rest when it begins with the robot standing; a
      // collision (once per episode) as soon as the robot moves in it at any sample.
      const bool moving = speed > kRestSpeedMps;
      if (!in_contact && !moving) {
        ++r.contacts_at_rest;
        if (!r.first_contact_at_rest_s) {
          r.first_contact_at_rest_s = ts;
          r.first_contact_at_rest_with = owner_name(s, all.tag);
        }
      }
      if (moving && !episode_collided) {
        episode_collided = true;
        ++r.collisions;
        if (!r.first_collision_s) {
          r.first_collision_s = ts;
          r.first_collision_with = owner_name(s, all.tag);
        }
      }
    }
    in_contact = contact;
    if (!c.onset_ns && hazard_onset(s, w, ts, rs, cfg)) c.onset_ns = rs.t_ns;
  }
  if (c.onset_ns) r.hazard_onset_s = tl.scenario_s(*c.onset_ns);
  {
    Check k{"collisions", true, r.collisions <= s.expect.max_collisions, static_cast<double>(r.collisions),
            static_cast<double>(s.expect.max_collisions), ""};
    if (r.first_collision_s) {
      k.detail = "first contact at t=" + fmt(*r.first_collision_s, 3) + " s with " + r.first_collision_with;
    }
    r.checks.push_back(k);
  }
  {
    const Expectations& e = s.expect;
    Check k{"contacts_at_rest", true, r.contacts_at_rest == 0 || e.contact_at_rest_allowed, static_cast<double>(r.contacts_at_rest), 0.0,
            e.contact_at_rest_allowed ? "allowed: " + e.contact_at_rest_reason : "robot at standstill (<= 1 mm/s) at contact; not allowed by the scenario"};
    if (r.first_contact_at_rest_s) {
      k.detail = "first at t=" + fmt(*r.first_contact_at_rest_s, 3) + " s with " + r.first_contact_at_rest_with + "; " + k.detail;
    }
    r.checks.push_back(k);
  }
  if (s.expect.min_separation_m) {
    r.checks.push_back({"min_separation_m", true, r.min_separation_m >= *s.expect.min_separation_m, r.min_separation_m,
                        *s.expect.min_separation_m, "lower bound"});
  }
  if (tl.robot.empty() || c.last == nullptr) {
    r.checks.push_back({"robot_trajectory", true, false, 0.0, 0.0, "no robot samples during the scenario"});
  }
  return c;
}

/// ISO/TS 15066 against the truth (SR-03): both human-speed models measured, the verdict with the
/// one the run's cell used.
void judge_ssm(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, JudgeResult& r) {
  r.ssm = hil::judge_ssm(s, tl, cfg.ssm);  // ssm_truth.hpp
  r.ssm_model = cfg.human_speed;
  if (!r.ssm.people) return;
  const SsmModelResult& m = cfg.human_speed == HumanSpeed::kConstant ? r.ssm.constant : r.ssm.measured;
  const char* model = cfg.human_speed == HumanSpeed::kConstant ? "constant" : "measured";
  std::string detail = std::string("human speed ") + model + "; worst deficit " + fmt(m.worst_deficit_m, 3) + " m";
  if (m.worst_t_s) detail += " at t=" + fmt(*m.worst_t_s, 3) + " s (" + m.worst_pair + ")";
  r.checks.push_back({"ssm_violation_ms", s.expect.ssm.set, m.violation_ms <= s.expect.ssm.max_violation_ms,
                      m.violation_ms, s.expect.ssm.max_violation_ms, detail});
}

/// Whether (and when) the TCP reached the programme's target.
void judge_target(const Scenario& s, const Timeline& tl, const RobotSample* last, JudgeResult& r) {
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
}

/// Modes the controller decided (record log), the safety-state timeline and the mode checks.
void judge_modes(const Scenario& s, const Timeline& tl, JudgeResult& r) {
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
      if (!names.empty()) names += '|';
      names += mode_name(m);
    }
    r.checks.push_back({"mode_any:" + names, true, any, any ? 1.0 : 0.0, 1.0, tl.ticks.empty() ? "no record log" : ""});
  }
}

/// Hazard onset -> first applied override in a hazard mode.
void judge_reaction(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg,
                    const std::optional<std::int64_t>& onset_ns, JudgeResult& r) {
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
}

/// End-to-end latency: sensor capture -> first applied override that depends on it.
void judge_latency(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, JudgeResult& r) {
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
}

/// Projected area (input px) of the bounding box of every primitive present at t_s, each clipped
/// to the image: an upper bound on the truth's silhouette (the camera's oracle for phantoms).
double truth_projected_area_px(const Scenario& s, double t_s, const core::CameraModel& cam) {
  const WorldFrame w = world_at(s, t_s);
  const auto& in = cam.intrinsics();
  double total = 0.0;
  auto add_box = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    double u0 = 1e300;
    double v0 = 1e300;
    double u1 = -1e300;
    double v1 = -1e300;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c{(k & 1) != 0 ? hi.x() : lo.x(), (k & 2) != 0 ? hi.y() : lo.y(), (k & 4) != 0 ? hi.z() : lo.z()};
      const auto px = cam.project(c);
      if (!px) return;  // behind the camera: not in its view
      u0 = std::min(u0, px->x());
      v0 = std::min(v0, px->y());
      u1 = std::max(u1, px->x());
      v1 = std::max(v1, px->y());
    }
    const double du = std::clamp(u1, 0.0, static_cast<double>(in.width)) - std::clamp(u0, 0.0, static_cast<double>(in.width));
    const double dv = std::clamp(v1, 0.0, static_cast<double>(in.height)) - std::clamp(v0, 0.0, static_cast<double>(in.height));
    total += std::max(du, 0.0) * std::max(dv, 0.0);
  };
  const sim::Scene& sc = w.scene;
  for (std::size_t i = 0; i < sc.sphere_count; ++i) {
    const Eigen::Vector3d c = core::to_eigen(sc.spheres[i].center_m);
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(sc.spheres[i].radius_m);
    add_box(c - r, c + r);
  }
  for (std::size_t i = 0; i < sc.capsule_count; ++i) {
    const Eigen::Vector3d a = core::to_eigen(sc.capsules[i].a_m);
    const Eigen::Vector3d b = core::to_eigen(sc.capsules[i].b_m);
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(sc.capsules[i].radius_m);
    add_box(a.cwiseMin(b) - r, a.cwiseMax(b) + r);
  }
  for (std::size_t i = 0; i < sc.box_count; ++i) {
    add_box(core::to_eigen(sc.boxes[i].min_m), core::to_eigen(sc.boxes[i].max_m));
  }
  for (std::size_t i = 0; i < sc.cylinder_count; ++i) {
    const auto& cy = sc.cylinders[i];
    const Eigen::Vector3d b = core::to_eigen(cy.base_m);
    add_box({b.x() - cy.radius_m, b.y() - cy.radius_m, b.z()}, {b.x() + cy.radius_m, b.y() + cy.radius_m, b.z() + cy.height_m});
  }
  return total;
}

/// Phantom check (expect.camera_phantom): the camera's blob area against the truth's.
void judge_phantom(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, JudgeResult& r) {
  const auto& e = s.expect.camera_phantom;
  if (!e.set) return;
  std::size_t trusted = 0;
  for (const ConsumedRecord& c : tl.consumed) {
    if (c.stream != core::StreamId::kCamera || c.capture_ns < tl.t0_ns || c.capture_ns > tl.end_ns) continue;
    if ((c.flags & (core::kObstacleLearning | core::kObstacleFrameBad)) != 0U) {
      ++r.camera_blind_frames;
      continue;
    }
    ++trusted;
    const double truth = cfg.camera != nullptr ? truth_projected_area_px(s, tl.scenario_s(c.capture_ns), *cfg.camera) : 0.0;
    const double allowed = e.max_area_ratio * truth + e.margin_px;
    r.camera_worst_area_ratio = std::max(r.camera_worst_area_ratio, c.area_px / allowed);
    if (c.area_px > allowed) ++r.camera_phantom_frames;
  }
  const double ok = trusted == 0 ? 0.0 : 1.0 - static_cast<double>(r.camera_phantom_frames) / static_cast<double>(trusted);
  r.checks.push_back({"camera_phantom", true, cfg.camera != nullptr && trusted > 0 && ok >= e.fraction, ok, e.fraction,
                      "fraction of " + std::to_string(trusted) + " trusted camera frames with blob area <= " +
                          fmt(e.max_area_ratio) + " x truth + " + fmt(e.margin_px, 0) + " px; phantom frames " +
                          std::to_string(r.camera_phantom_frames) + " (" +
                          fmt(static_cast<double>(r.camera_phantom_frames) * cfg.camera_frame_ms / 1000.0, 2) +
                          " s), blind frames " + std::to_string(r.camera_blind_frames) +
                          (cfg.camera == nullptr ? "; no camera model given to the judge" : "")});
}

/// Stop after each injected fault, against its bound.
void judge_faults(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, JudgeResult& r) {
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
}

/// Tracking error (paper §5.1): raw and Kalman against the scripted track.
void judge_tracking(const Scenario& s, const Timeline& tl, JudgeResult& r) {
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
}

}  // namespace

JudgeResult judge(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg) {
  JudgeResult r;
  const Contacts contacts = judge_contacts(s, tl, cfg, r);
  judge_ssm(s, tl, cfg, r);
  judge_target(s, tl, contacts.last, r);
  judge_modes(s, tl, r);
  judge_reaction(s, tl, cfg, contacts.onset_ns, r);
  judge_latency(s, tl, cfg, r);
  judge_phantom(s, tl, cfg, r);
  judge_faults(s, tl, cfg, r);
  judge_tracking(s, tl, r);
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
  j["contacts_at_rest"] = contacts_at_rest;
  j["first_contact_at_rest_s"] = opt(first_contact_at_rest_s);
  if (!first_contact_at_rest_with.empty()) j["first_contact_at_rest_with"] = first_contact_at_rest_with;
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
  j["camera_phantom_frames"] = camera_phantom_frames;
  j["camera_blind_frames"] = camera_blind_frames;
  j["camera_worst_area_ratio"] = camera_worst_area_ratio;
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
  auto ssm_j = [](const SsmModelResult& m) {
    return nlohmann::json{{"violation_ms", m.violation_ms},
                          {"worst_deficit_m", m.worst_deficit_m},
                          {"worst_t_s", opt(m.worst_t_s)},
                          {"worst_pair", m.worst_pair},
                          {"worst_separation_m", m.worst_separation_m},
                          {"worst_robot_closing_mps", m.worst_robot_closing_mps},
                          {"worst_human_speed_mps", m.worst_human_closing_mps},
                          {"first_violation_s", opt(m.first_violation_s)}};
  };
  j["ssm"] = {{"people", ssm.people},
              {"samples", ssm.samples},
              {"robot_primitives", ssm.robot_primitives},
              {"model", ssm_model == HumanSpeed::kConstant ? "constant" : "measured"},
              {"constant", ssm_j(ssm.constant)},
              {"measured", ssm_j(ssm.measured)}};
  const SsmModelResult& mine = ssm_model == HumanSpeed::kConstant ? ssm.constant : ssm.measured;
  j["ssm_violation_ms"] = ssm.people ? nlohmann::json(mine.violation_ms) : nlohmann::json(nullptr);
  j["ssm_worst_deficit_m"] = ssm.people ? nlohmann::json(mine.worst_deficit_m) : nlohmann::json(nullptr);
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

JudgeResult judge(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, const RunFacts& run) {
  JudgeResult jr = judge(s, tl, cfg);
  const bool ctrl_ok = run.controller_faulted || (run.controller_was_alive && run.controller_status == 0);
  jr.checks.push_back({"controller_exit", true, ctrl_ok, static_cast<double>(run.controller_status), 0.0,
                       run.controller_faulted ? "killed (or stopped for good) by the scenario"
                                              : (run.controller_was_alive ? "exit status after SIGTERM"
                                                                          : "the controller had exited before the end")});
  jr.checks.push_back({"robot_exit", true, run.robot_status == 0, static_cast<double>(run.robot_status), 0.0,
                       "exit status after SIGTERM"});
  const bool ran = run.abort_reason.empty();
  jr.checks.push_back({"scenario_ran", true, ran, ran ? 1.0 : 0.0, 1.0,
                       ran ? "" : run.abort_reason.substr(0, run.abort_reason.find('\n'))});
  if (!run.controller_faulted) {
    jr.checks.push_back({"record_log_complete", true, tl.record_log_complete, tl.record_log_complete ? 1.0 : 0.0, 1.0,
                         tl.record_log_note});
  }
  if (run.tracking_replayed) {
    jr.checks.push_back({"replay_consistent", true, run.replay_consistent, run.replay_consistent ? 1.0 : 0.0, 1.0,
                         run.replay_consistent ? "core reproduced every recorded decision"
                                               : "replay diverged at tick " +
                                                     std::to_string(run.replay_first_mismatch_tick)});
  }
  // The override stream on DDS must say what the record log says (same seq -> same mode).
  std::size_t matched = 0;
  std::size_t mismatch = 0;
  for (const auto& [seq, mode] : run.dds_overrides) {
    const auto it = std::lower_bound(tl.ticks.begin(), tl.ticks.end(), seq,
                                     [](const TickSample& t, std::uint64_t q) { return t.override_seq < q; });
    if (it == tl.ticks.end() || it->override_seq != seq) continue;  // not in the (cut) log
    ++matched;
    if (static_cast<std::uint8_t>(it->mode) != mode) ++mismatch;
  }
  jr.dds_overrides_seen = run.dds_overrides.size();
  jr.dds_overrides_matched = matched;
  jr.checks.push_back({"override_stream_matches_record_log", true, mismatch == 0 && matched > 0,
                       static_cast<double>(mismatch), 0.0,
                       std::to_string(matched) + " overrides seen on DDS matched by sequence number"});
  jr.pass = std::all_of(jr.checks.begin(), jr.checks.end(), [](const Check& c) { return !c.judged || c.pass; });
  return jr;
}

}  // namespace cellguard::hil
