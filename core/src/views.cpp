// build_views(): what one decision tick sees (SPEC §4-§7).
#include <algorithm>
#include <cmath>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/ssm.hpp"
#include "cellguard/core/strategy.hpp"
#include "cellguard/core/time.hpp"
#include "decide.hpp"

namespace cellguard::core::detail {

namespace {

constexpr std::size_t ji(JointId j) noexcept { return static_cast<std::size_t>(j); }


double radius_of(BodyPart part, const SsmParams& s) noexcept {
  switch (part) {
    case BodyPart::kHead:
      return s.radius_head_m;
    case BodyPart::kArm:
      return s.radius_arm_m;
    case BodyPart::kBody:
      return s.radius_body_m;
  }
  return s.radius_body_m;
}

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

Eigen::Matrix3d to_matrix(const VelocityMap& m) noexcept {
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

/// A joint's share of a primitive: what the tracker knows of it at the tick time.
struct JointMotion {
  Eigen::Vector3d pos;
  Eigen::Vector3d vel;
  double pos_sigma;
  double vel_sigma;
  double unpredicted_s;
  double gated_offset_m;
  double gated_speed_mps;
  bool speed_known;
};

template <class MotionOf>
void body_primitives(std::uint32_t valid_mask, MotionOf motion_of, const SsmParams& s, HumanPrimitives& out) noexcept {
  out.count = 0;
  auto add = [&](const JointMotion& a, const JointMotion& b, double radius) noexcept {
    if (out.count >= out.items.size()) {
      return;  // cannot happen: at most 15 joints + 15 bones (capacity.hpp)
    }
    HumanPrimitive& h = out.items[out.count++];
    h.a = a.pos;
    h.b = b.pos;
    h.vel_a = a.vel;
    h.vel_b = b.vel;
    h.radius_m = radius;
    h.pos_sigma_m = std::max(a.pos_sigma, b.pos_sigma);
    h.vel_sigma_mps = std::max(a.vel_sigma, b.vel_sigma);
    h.unpredicted_s = std::max(a.unpredicted_s, b.unpredicted_s);
    h.gated_offset_m = std::max(a.gated_offset_m, b.gated_offset_m);
    h.gated_speed_mps = std::max(a.gated_speed_mps, b.gated_speed_mps);
    h.speed_known = a.speed_known && b.speed_known;
  };
  // Every tracked joint on its own (the points the tracker measured) ...
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    if ((valid_mask & (1U << j)) != 0U) {
      const JointMotion jm = motion_of(j);
      add(jm, jm, radius_of(body_part_of(static_cast<JointId>(j)), s));
    }
  }
  // ... and the body segments between them.
  for (const Bone& bone : kBones) {
    const std::uint32_t m = (1U << ji(bone.a)) | (1U << ji(bone.b));
    if ((valid_mask & m) == m) {
      add(motion_of(ji(bone.a)), motion_of(ji(bone.b)), radius_of(bone.part, s));
    }
  }
}

/// An upper bound of the spectral norm of m (the most a velocity map can magnify a speed):
/// sqrt of the largest Gershgorin row sum of m^T m, exact for diagonal maps (identity: 1).
double map_gain(const Eigen::Matrix3d& m) noexcept {
  const Eigen::Matrix3d g = m.transpose() * m;
  const double row = g.cwiseAbs().rowwise().sum().maxCoeff();
  return std::sqrt(std::max(row, 0.0)) * (1.0 + 1e-12);
}

/// A robot primitive every point of which moves as the TCP does (identity velocity maps).
void moves_as_tcp(RobotPrimitive& p, const Eigen::Vector3d& v_tcp) noexcept {
  p.vel_a = v_tcp;
  p.vel_b = v_tcp;
  p.map_a.setIdentity();
  p.map_b.setIdentity();
  p.map_gain_a = 1.0;
  p.map_gain_b = 1.0;
}

void robot_primitives(TickView& tv, const RobotState& r) noexcept {
  tv.robot_count = 0;
  const std::size_t n = std::min<std::size_t>(r.capsule_count, kMaxCapsules);
  const Eigen::Vector3d v_tcp = to_eigen(r.tcp_vel_mps);
  for (std::size_t i = 0; i < n; ++i) {
    const Capsule& c = r.capsules[i];
    RobotPrimitive& p = tv.robot[tv.robot_count++];
    p.a = to_eigen(c.a_m);
    p.b = to_eigen(c.b_m);
    p.radius_m = c.radius_m;
    if ((c.flags & kCapsuleMapsValid) != 0U) {
      p.vel_a = to_eigen(c.vel_a_mps);
      p.vel_b = to_eigen(c.vel_b_mps);
      p.map_a = to_matrix(c.map_a);
      p.map_b = to_matrix(c.map_b);
      p.map_gain_a = map_gain(p.map_a);
      p.map_gain_b = map_gain(p.map_b);
    } else {
      moves_as_tcp(p, v_tcp);  // no maps from the robot: every point of the link moves as the TCP does (README)
    }
  }
  if (tv.robot_count == 0) {
    RobotPrimitive& p = tv.robot[tv.robot_count++];
    p.a = tv.tcp;
    p.b = tv.tcp;
    p.radius_m = 0.0;
    moves_as_tcp(p, v_tcp);
  }
}

/// DI - k sigma_DI for one velocity estimate of a joint: sigma_DI^2 = u^T diag(var) u + the
/// robot's speed noise^2 (per-axis filters are independent).
struct LowerDi {
  double di_lo;
  double approach_mps;  ///< the joint's own speed towards the robot point (>= 0)
};
LowerDi lower_di(const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r, const Eigen::Vector3d& ph,
                 const Eigen::Vector3d& vh, const Vec3& var, const DangerParams& dp) noexcept {
  const double di = danger_index(p_r, v_r, ph, vh, true);
  const UnitResult u = unit(ph - p_r);
  const Eigen::Vector3d uu = u.ok ? u.u : Eigen::Vector3d::Zero();
  const double var_di = uu.x() * uu.x() * var.x + uu.y() * uu.y() * var.y + uu.z() * uu.z() * var.z +
                        dp.robot_speed_sigma_mps * dp.robot_speed_sigma_mps;
  const double sigma = std::isfinite(var_di) && var_di > 0.0 ? std::sqrt(var_di) : 0.0;
  return {di - dp.di_sigma_k * sigma, u.ok ? std::max(0.0, -vh.dot(uu)) : 0.0};
}

/// Persons of unknown speed (over the tracker's capacity, every joint below the confidence floor,
/// SPEC §7 "unknown is human"): body primitives with no velocity, the whole age unpredicted.
void unknown_persons(TickView& tv, const ViewInputs& in, const SupervisorParams& p, std::uint64_t& reasons) noexcept {
  tv.unknown_count = 0;
  for (const UnknownPerson& u : in.unknown) {
    const std::int64_t age = sat_sub_ns(tv.now_ns, u.stamp_ns);
    if (!u.used || u.valid_mask == 0U || age < 0 || age > p.tracker.joint_timeout_ns) {
      continue;
    }
    // No velocity is known: the whole age is unpredicted motion at the constant speed.
    body_primitives(
        u.valid_mask,
        [&](std::size_t j) noexcept {
          return JointMotion{to_eigen(u.pos_m[j]), Eigen::Vector3d::Zero(), p.tracker.meas_sigma_m, 0.0, ns_to_s(age),
                             0.0, 0.0, false};
        },
        p.ssm, tv.unknown[tv.unknown_count++]);
    reasons |= kReasonUnknownHuman;
  }
}

/// Kinect-only hazard: a person near the robot that no camera obstacle explains (fails human).
/// The camera's danger signal, on the Kinect's joints: a body surface (joint centre minus the
/// part's ssm radius, as the blob's edge is the surface) within rho of the TCP, and the person's
/// class the highest part within rho (head > arm > body, as for a blob), not the part of the
/// joint nearest the robot (a shoulder or elbow nearer than a head leaning in).
void kinect_only_hazards(TickView& tv, const SupervisorParams& p, std::uint64_t& reasons) noexcept {
  const DangerParams& dp = p.danger;
  for (PersonView& pv : tv.persons) {
    if (!pv.active || pv.danger) {
      continue;  // no person, or explained by a camera obstacle
    }
    std::size_t by = kMaxJoints;  // the joint that gives the class: highest part, then nearest
    ObstacleClass by_cls = ObstacleClass::kNone;
    double by_surface_m = kNoSeparation;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      if (!pv.joints[j].valid) {
        continue;
      }
      const BodyPart part = body_part_of(static_cast<JointId>(j));
      const double surface_m = (xy(pv.joints[j].pos_m) - tv.tcp2).norm() - radius_of(part, p.ssm);
      const ObstacleClass c = class_of(part);
      if (surface_m <= dp.rho_m && (c > by_cls || (c == by_cls && surface_m < by_surface_m))) {
        by = j;
        by_cls = c;
        by_surface_m = surface_m;
      }
    }
    if (by >= kMaxJoints) {
      continue;  // nothing within rho
    }
    pv.danger = true;
    pv.cls = by_cls;
    const Eigen::Vector3d pj = to_eigen(pv.joints[by].pos_m);
    pv.obstacle_center = pj;
    pv.obstacle_box = grow(Box2{pj.x(), pj.y(), pj.x(), pj.y()}, dp.classify_margin_m);
    if (!pv.seen_by_camera) {
      reasons |= kReasonHumanUnseenByCamera;
    }
  }
}

/// Unknown is human for a tracked person's unseen hand (SPEC §7 with SR-03, read for a Kinect that
/// sees a person only in part: the rest outside its view or hidden, while the overhead camera
/// sees the hand reaching in). A camera blob holding no joint, within reach of a person whose hand
/// on one side the Kinect does not see now, may be that hand: a human of unknown speed.
/// Reach (planar: the camera sees no heights) = how far the hand can be from a joint of the same
/// person, from adult dimensions at the 95th percentile, rounded up:
///   - the arm from its shoulder joint 0.85 m (ISO 13857 Table 4: the arm up to the shoulder
///     joint, safety distance 850 mm; ISO 13855's C = 850 mm for a reaching arm); the hand's own
///     elbow and wrist lie on that arm, and forearm + hand is shorter than 0.85 m, so 0.85 m from
///     them too;
///   - + 0.45 m (shoulder breadth; biacromial 0.43 m) from the head, neck, torso or other shoulder;
///   - + 0.65 m (trunk; hip to the opposite shoulder bent forward, 0.62 m) from a hip;
///   - fallback origins, used only when none of those is tracked: the other elbow 1.30 + 0.40 m
///     (upper arm), the other wrist or hand 1.30 + 0.85 m (arm span), a knee 1.50 + 0.55 m (thigh).
/// Each reach grows by the joint's own uncertainty: k sigma of its position and the constant near
/// speed over its unpredicted age and the camera frame's age (the blob is where the hand was then).
constexpr double kLimbReachM = 0.85;
constexpr double kShoulderBreadthM = 0.45;
constexpr double kTrunkM = 0.65;
constexpr double kUpperArmM = 0.40;
constexpr double kThighM = 0.55;
constexpr double kNoOrigin = -1.0;

struct HandReach {
  double primary_m{kNoOrigin};   ///< reach from this joint when it is a primary origin
  double fallback_m{kNoOrigin};  ///< reach when no primary origin is tracked
};

/// The planar reach of side `right`'s hand from joint j.
constexpr HandReach hand_reach_from(JointId j, bool right) noexcept {
  constexpr double kBody = kLimbReachM + kShoulderBreadthM;
  constexpr double kHip = kLimbReachM + kTrunkM;
  const bool own_side = right == (j == JointId::kShoulderRight || j == JointId::kElbowRight ||
                                  j == JointId::kWristRight || j == JointId::kHandRight);
  switch (j) {
    case JointId::kShoulderLeft:
    case JointId::kShoulderRight:
      return {own_side ? kLimbReachM : kBody, kNoOrigin};
    case JointId::kElbowLeft:
    case JointId::kElbowRight:
      return own_side ? HandReach{kLimbReachM, kNoOrigin} : HandReach{kNoOrigin, kBody + kUpperArmM};
    case JointId::kWristLeft:
    case JointId::kWristRight:
      return own_side ? HandReach{kLimbReachM, kNoOrigin} : HandReach{kNoOrigin, kBody + kLimbReachM};
    case JointId::kHandLeft:
    case JointId::kHandRight:
      return own_side ? HandReach{} : HandReach{kNoOrigin, kBody + kLimbReachM};
    case JointId::kHead:
    case JointId::kNeck:
    case JointId::kTorso:
      return {kBody, kNoOrigin};
    case JointId::kHipLeft:
    case JointId::kHipRight:
      return {kHip, kNoOrigin};
    case JointId::kKneeLeft:
    case JointId::kKneeRight:
      return {kNoOrigin, kHip + kThighM};
    case JointId::kCount:
      break;
  }
  return {};
}

/// Where the unseen hands of this tick's persons may be: for each person and unseen hand, the
/// joints the reach is measured from and each one's reach (margin included). Built once per tick.
struct PersonReach {
  std::array<std::uint32_t, 2> origins{};  ///< [left, right]: bit j, joint j is an origin for that unseen hand
  std::array<Eigen::Vector2d, kMaxJoints> at{};
  std::array<std::array<double, kMaxJoints>, 2> reach_m{};
};
struct UnseenHands {
  std::array<PersonReach, kMaxPersons + kMaxUnknownPersons> persons{};
  std::size_t count{0};
};

/// Adds a person whose joints `valid` are at `at_of(j)` with margins `margin_of(j)`, of whom the
/// Kinect sees the hands `hands_seen` (bit 0 left, bit 1 right); nothing when both are seen.
template <class AtOf, class MarginOf>
void add_person_reach(UnseenHands& out, std::uint32_t valid, std::uint32_t hands_seen, AtOf at_of,
                      MarginOf margin_of) noexcept {
  if (valid == 0U || hands_seen == 3U || out.count >= out.persons.size()) {
    return;
  }
  PersonReach& r = out.persons[out.count];
  r.origins = {};
  for (std::size_t side = 0; side < 2; ++side) {
    if ((hands_seen & (1U << side)) != 0U) {
      continue;  // that hand is seen: a blob holding no joint is not it
    }
    const bool right = side == 1;
    bool any_primary = false;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      any_primary = any_primary ||
                    ((valid & (1U << j)) != 0U && hand_reach_from(static_cast<JointId>(j), right).primary_m >= 0.0);
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      const HandReach h = hand_reach_from(static_cast<JointId>(j), right);
      const double reach = any_primary ? h.primary_m : h.fallback_m;
      if ((valid & (1U << j)) != 0U && reach >= 0.0) {
        r.origins[side] |= 1U << j;
        r.at[j] = at_of(j);
        r.reach_m[side][j] = reach + margin_of(j);
      }
    }
  }
  ++out.count;
}

/// This tick's persons as the rule sees them: tracked persons, and persons of unknown speed
/// (whose hands count as unseen: their joints are not measurements the tracker took).
void unseen_hands(UnseenHands& out, const TickView& tv, const ViewInputs& in, const SupervisorParams& p) noexcept {
  out.count = 0;
  const double v_h = p.ssm.v_h_near_mps;
  const double max_prediction_s = ns_to_s(p.tracker.max_prediction_ns);
  // A hand is seen when it was measured within the Kinect stream's own max age; a hand the
  // tracker only predicts (coasting until joint_timeout) is not seen.
  const std::int64_t seen_within_ns = p.streams[static_cast<std::size_t>(StreamId::kKinect)].max_age_ns;
  for (const PersonView& pv : tv.persons) {
    if (!pv.active) {
      continue;
    }
    std::uint32_t valid = 0;
    std::uint32_t seen = 0;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      valid |= pv.joints[j].valid ? 1U << j : 0U;
    }
    for (const auto& [hand, bit] : {std::pair{JointId::kHandLeft, 1U}, std::pair{JointId::kHandRight, 2U}}) {
      const JointEstimate& e = pv.joints[ji(hand)];
      seen |= e.valid && e.age_ns <= seen_within_ns ? bit : 0U;
    }
    add_person_reach(
        out, valid, seen, [&](std::size_t j) noexcept { return xy(pv.joints[j].pos_m); },
        [&](std::size_t j) noexcept {
          const JointEstimate& e = pv.joints[j];
          return p.ssm.k_sigma * e.pos_sigma_m +
                 v_h * (std::max(0.0, ns_to_s(e.age_ns) - max_prediction_s) + tv.camera_age_s);
        });
  }
  for (const UnknownPerson& u : in.unknown) {
    const std::int64_t age = sat_sub_ns(tv.now_ns, u.stamp_ns);
    if (!u.used || age < 0 || age > p.tracker.joint_timeout_ns) {
      continue;
    }
    const double margin = p.ssm.k_sigma * p.tracker.meas_sigma_m + v_h * (ns_to_s(age) + tv.camera_age_s);
    add_person_reach(
        out, u.valid_mask, 0U, [&](std::size_t j) noexcept { return xy(u.pos_m[j]); },
        [&](std::size_t) noexcept { return margin; });
  }
}

/// Whether a blob no person's joint explains may be an unseen hand.
bool is_unseen_hand(const UnseenHands& hands, const Box2& box) noexcept {
  for (std::size_t k = 0; k < hands.count; ++k) {
    const PersonReach& r = hands.persons[k];
    for (std::size_t side = 0; side < 2; ++side) {
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        if ((r.origins[side] & (1U << j)) != 0U && distance(box, r.at[j]) <= r.reach_m[side][j]) {
          return true;
        }
      }
    }
  }
  return false;
}

/// Camera obstacles, classified by the joints inside them (SPEC §4); a blob no joint explains is a
/// human of unknown speed when a person is lost or over capacity, or when it may be an unseen hand.
void camera_obstacles(TickView& tv, const ViewInputs& in, const SupervisorParams& p, const StrategyMemory& mem,
                      std::uint64_t& reasons) noexcept {
  const DangerParams& dp = p.danger;
  tv.obstacle_count = std::min<std::size_t>(in.camera.count, kMaxObstacles);
  tv.min_obstacle_distance_m = kNoSeparation;
  tv.any_obstacle_in_rho = false;
  tv.camera_age_s = std::max(0.0, ns_to_s(sat_sub_ns(tv.now_ns, in.camera_stamp_ns)));
  tv.camera_seq = in.camera.seq;
  const bool blobs_unknown = mem.lost_in_zone || mem.unknown_blobs_until_ns >= tv.now_ns;
  UnseenHands hands;
  if (tv.obstacle_count > 0 && !blobs_unknown) {
    unseen_hands(hands, tv, in, p);
  }
  for (std::size_t i = 0; i < tv.obstacle_count; ++i) {
    ObstacleView& ov = tv.obstacles[i];
    ov = ObstacleView{};
    ov.box = footprint(in.camera.obstacles[i]);
    ov.center = xy(in.camera.obstacles[i].center_m);
    ov.distance_m = distance(ov.box, tv.tcp2);
    tv.min_obstacle_distance_m = std::min(tv.min_obstacle_distance_m, ov.distance_m);
    tv.any_obstacle_in_rho = tv.any_obstacle_in_rho || ov.distance_m <= dp.rho_m;
    const Box2 grown = grow(ov.box, dp.classify_margin_m);
    for (std::size_t k = 0; k < kMaxPersons; ++k) {
      PersonView& pv = tv.persons[k];
      if (!pv.active) {
        continue;
      }
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        if (!pv.joints[j].valid || !contains(grown, xy(pv.joints[j].pos_m))) {
          continue;
        }
        const ObstacleClass c = class_of(body_part_of(static_cast<JointId>(j)));
        if (ov.cls == ObstacleClass::kNonHuman || c > ov.cls) {
          ov.cls = c;  // head > arm > body when several joints fall inside
          ov.person = k;
        }
        pv.seen_by_camera = true;
      }
    }
    if (ov.person == kMaxPersons && blobs_unknown) {
      // Unknown is human (SPEC §7): a person the Kinect lost or could not take is still there.
      ov.cls = ObstacleClass::kHumanBody;
      ov.unknown_human = true;
      reasons |= kReasonUnknownHuman;
    } else if (ov.person == kMaxPersons && is_unseen_hand(hands, ov.box)) {
      ov.cls = ObstacleClass::kHumanArm;
      ov.unknown_human = true;
      reasons |= kReasonUnknownHuman;
    }
    if (ov.person < kMaxPersons && ov.distance_m <= dp.rho_m) {
      PersonView& pv = tv.persons[ov.person];
      // The danger signal of global vision; the person's class is the highest within rho.
      if (!pv.danger || ov.cls > pv.cls) {
        pv.danger = true;
        pv.cls = ov.cls;
        pv.obstacle_center = to_eigen(in.camera.obstacles[i].center_m);
        pv.obstacle_box = ov.box;
      }
    }
  }

}

/// Danger index per person (SPEC §6), and the head trigger's lower bounds for a person in danger.
void danger_indices(TickView& tv, const ViewInputs& in, const SupervisorParams& p) noexcept {
  const DangerParams& dp = p.danger;
  // DI on the measured TCP velocity is the real closing speed: a robot that already retreats or
  // stands still is not closing in (retreat -> hold, eq. 31). DI on the intended V_r says what
  // releasing the robot would do; it decides when a hold may end (no retreat/resume chatter).
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    PersonView& pv = tv.persons[k];
    if (!pv.active || pv.nearest >= kMaxJoints) {
      continue;
    }
    const Eigen::Vector3d ph = to_eigen(pv.joints[pv.nearest].pos_m);
    const Eigen::Vector3d vh = to_eigen(pv.joints[pv.nearest].vel_mps);
    pv.di_mps = danger_index(pv.p_r, tv.v_meas, ph, vh, pv.danger);
    pv.intended_di_mps = danger_index(pv.p_r, tv.v_r, ph, vh, pv.danger);
    if (!pv.danger) {
      continue;
    }
    // The head trigger on the head joint (the nearest joint when the head is not tracked): the
    // larger lower bound of the fast and the slow filter, so a fast lunge and a slow, sustained
    // lean-in both trigger, velocity noise does not (SR-04).
    const JointEstimate& head = pv.joints[ji(JointId::kHead)];
    const JointEstimate& hj = head.valid ? head : pv.joints[pv.nearest];
    const Eigen::Vector3d hp = to_eigen(hj.pos_m);
    const Eigen::Vector3d hpr = head.valid ? nearest_robot_point(in.robot, hp).point : pv.p_r;
    LowerDi meas = lower_di(hpr, tv.v_meas, hp, to_eigen(hj.vel_mps), hj.vel_var_m2ps2, dp);
    LowerDi intended = lower_di(hpr, tv.v_r, hp, to_eigen(hj.vel_mps), hj.vel_var_m2ps2, dp);
    if (hj.slow_valid) {
      const LowerDi ms = lower_di(hpr, tv.v_meas, hp, to_eigen(hj.slow_vel_mps), hj.slow_vel_var_m2ps2, dp);
      const LowerDi is = lower_di(hpr, tv.v_r, hp, to_eigen(hj.slow_vel_mps), hj.slow_vel_var_m2ps2, dp);
      meas = ms.di_lo > meas.di_lo ? ms : meas;
      intended = is.di_lo > intended.di_lo ? is : intended;
    }
    pv.head_di_lo_mps = meas.di_lo;
    pv.head_intended_di_lo_mps = intended.di_lo;
    pv.head_approach_mps = meas.approach_mps;
  }
}

}  // namespace

void build_views(TickView& tv, const ViewInputs& in, const SupervisorParams& p, const StrategyMemory& mem,
                 std::uint64_t& reasons) noexcept {
  const std::int64_t now_ns = tv.now_ns;
  tv.a_stop_mps2 = ssm_deceleration(p.ssm, p.limits, in.robot.stop_decel_mps2);
  robot_primitives(tv, in.robot);

  // ---- persons at the tick time (latency-compensated) ----------------------------------------
  const double max_prediction_s = ns_to_s(p.tracker.max_prediction_ns);
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    PersonView& pv = tv.persons[k];
    pv = PersonView{};
    if (!in.tracker.track(k).active) {
      continue;
    }
    std::uint32_t valid = 0;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      pv.joints[j] = in.tracker.estimate(k, static_cast<JointId>(j), now_ns);
      if (!pv.joints[j].valid) {
        continue;
      }
      valid |= 1U << j;
      pv.active = true;
      const Eigen::Vector3d pj = to_eigen(pv.joints[j].pos_m);
      const RobotPoint rp = nearest_robot_point(in.robot, pj);
      if (rp.distance_m < pv.separation_m) {
        pv.separation_m = rp.distance_m;
        pv.nearest = j;
        pv.p_r = rp.point;
      }
    }
    if (pv.nearest < kMaxJoints) {
      const Eigen::Vector3d ph = to_eigen(pv.joints[pv.nearest].pos_m);
      const UnitResult u = unit(ph - pv.p_r);
      const UnitResult ur = unit(tv.v_r);
      pv.u = u.ok ? u.u : (ur.ok ? ur.u : Eigen::Vector3d::UnitX());
    }
    body_primitives(
        valid,
        [&](std::size_t j) noexcept {
          const JointEstimate& e = pv.joints[j];
          return JointMotion{to_eigen(e.pos_m),
                             to_eigen(e.vel_mps),
                             e.pos_sigma_m,
                             e.vel_sigma_mps,
                             std::max(0.0, ns_to_s(e.age_ns) - max_prediction_s),
                             e.gated_offset_m,
                             e.gated_speed_mps,
                             e.since_init_ns >= p.ssm.new_track_ns};
        },
        p.ssm, pv.body);
  }

  unknown_persons(tv, in, p, reasons);

  camera_obstacles(tv, in, p, mem, reasons);

  kinect_only_hazards(tv, p, reasons);

  danger_indices(tv, in, p);
}

}  // namespace cellguard::core::detail
