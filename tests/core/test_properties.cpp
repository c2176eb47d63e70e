// Properties over many seeded random cells (SR-03, SR-06, SR-10): every output finite and
// within limits; the speed towards a human never exceeds the SSM cap; non-human avoidance never
// leaves an approach towards a non-human obstacle within rho; a hold is a standstill.
#include <cellguard/core/supervisor.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "fixtures.hpp"

namespace {

using namespace cgtest;

struct RandomCell {
  ObstacleFrame cam{};
  SkeletonFrame sk{};
  RobotState robot{};
};

RandomCell random_cell(std::mt19937& rng, std::int64_t now) {
  std::uniform_real_distribution<double> pos(-1.5, 1.5);
  std::uniform_real_distribution<double> size(0.02, 0.5);
  std::uniform_real_distribution<double> z(0.4, 1.8);
  std::uniform_real_distribution<double> vel(-1.2, 1.2);
  std::uniform_int_distribution<int> n_obs(0, static_cast<int>(kMaxObstacles));
  std::uniform_int_distribution<int> n_per(0, static_cast<int>(kMaxPersons));
  std::bernoulli_distribution coin(0.6);
  RandomCell c;
  c.cam = camera_frame(now - 5 * kMs, 1);
  c.cam.count = static_cast<std::uint32_t>(n_obs(rng));
  for (std::uint32_t i = 0; i < c.cam.count; ++i) c.cam.obstacles[i] = obstacle_at(pos(rng), pos(rng), size(rng), size(rng));
  c.sk = skeleton_frame(now - 5 * kMs, 1);
  c.sk.count = static_cast<std::uint32_t>(n_per(rng));
  for (std::uint32_t k = 0; k < c.sk.count; ++k) {
    for (auto& j : c.sk.persons[k].joints) {
      if (coin(rng)) j = joint_at(pos(rng), pos(rng), z(rng));
    }
  }
  const Vec3 tcp{pos(rng), pos(rng), z(rng)};
  const Vec3 target{pos(rng), pos(rng), z(rng)};
  c.robot = robot_at(tcp, target, std::uniform_real_distribution<double>(0.0, 1.4)(rng), now, 1);
  c.robot.tcp_vel_mps = {vel(rng), vel(rng), vel(rng)};
  if (!coin(rng)) c.robot.flags = 0;  // path-following robot
  return c;
}

/// Planar distance from (x, y) to a box (the oracle's own: the gap along each axis).
double box_gap(const Box2& b, double x, double y) {
  return std::hypot(std::max({0.0, b.min_x - x, x - b.max_x}), std::max({0.0, b.min_y - y, y - b.max_y}));
}

/// SPEC §7 as core/README reads it for a person the Kinect sees in part: a hand it does not see
/// is within 0.85 m (planar) of that side's shoulder, elbow or wrist, 1.30 m of the head, neck,
/// torso or the other shoulder, 1.50 m of a hip; only when none of those is tracked, 1.70 m of
/// the other elbow, 2.15 m of the other wrist or hand, 2.05 m of a knee (ISO 13857's 850 mm arm
/// reach + 95th-percentile adult dimensions). The smallest gap from the blob to a joint minus its
/// reach, over both unseen hands (<= 0: the blob may be the hand; no unseen hand: +infinity).
double unseen_hand_excess(const Person& person, const Box2& box) {
  using J = JointId;
  double best = std::numeric_limits<double>::infinity();
  for (const bool right : {false, true}) {
    if (person.joints[static_cast<std::size_t>(right ? J::kHandRight : J::kHandLeft)].valid) continue;
    const J own[] = {right ? J::kShoulderRight : J::kShoulderLeft, right ? J::kElbowRight : J::kElbowLeft,
                     right ? J::kWristRight : J::kWristLeft};
    const std::pair<J, double> primary[] = {{own[0], 0.85}, {own[1], 0.85}, {own[2], 0.85},
                                            {right ? J::kShoulderLeft : J::kShoulderRight, 1.30},
                                            {J::kHead, 1.30}, {J::kNeck, 1.30}, {J::kTorso, 1.30},
                                            {J::kHipLeft, 1.50}, {J::kHipRight, 1.50}};
    const std::pair<J, double> fallback[] = {{right ? J::kElbowLeft : J::kElbowRight, 1.70},
                                             {right ? J::kWristLeft : J::kWristRight, 2.15},
                                             {right ? J::kHandLeft : J::kHandRight, 2.15},
                                             {J::kKneeLeft, 2.05}, {J::kKneeRight, 2.05}};
    bool any_primary = false;
    for (const auto& [j, reach] : primary) any_primary = any_primary || person.joints[static_cast<std::size_t>(j)].valid;
    const auto consider = [&](const auto& origins) {
      for (const auto& [j, reach] : origins) {
        const Joint& o = person.joints[static_cast<std::size_t>(j)];
        if (o.valid) best = std::min(best, box_gap(box, o.pos_m.x, o.pos_m.y) - reach);
      }
    };
    if (any_primary) {
      consider(primary);
    } else {
      consider(fallback);
    }
  }
  return best;
}

TEST(Properties, RandomCellsRespectEveryInvariant_SR03_SR06_SR10) {
  SupervisorParams p = test_params();
  p.recovery_holdoff_ns = 0;  // active on the first healthy tick
  std::mt19937 rng(20261213);
  int ssm_checked = 0;
  int avoid_checked = 0;
  int hand_checked = 0;
  // 5000 cells (3000 before the stopping model braked along the path: more of them now stop,
  // so more are drawn to judge as many moving commands).
  for (int iter = 0; iter < 5000; ++iter) {
    Supervisor s;
    ASSERT_TRUE(s.init(p).ok());
    const std::int64_t now = 5 * kSec;
    RandomCell c = random_cell(rng, now);
    TickInputs in;
    in.health = all_ok();
    in.camera = &c.cam;
    in.kinect = &c.sk;
    in.kinect_count = 1;
    in.robot = &c.robot;
    const TickOutputs o = s.step(in, now);
    const Eigen::Vector3d v = to_eigen(o.command.tcp_vel_mps);
    ASSERT_TRUE(v.allFinite()) << iter;
    ASSERT_TRUE(std::isfinite(o.command.speed_scale)) << iter;
    ASSERT_GE(o.command.speed_scale, 0.0);
    ASSERT_LE(o.command.speed_scale, 1.0);
    ASSERT_LE(v.norm(), p.limits.max_tcp_speed_mps + 1e-9) << iter;
    ASSERT_TRUE(std::isfinite(o.state.danger_index_mps) && std::isfinite(o.state.min_separation_m) &&
                std::isfinite(o.state.ssm_cap_mps));
    ASSERT_NE(o.state.mode, SafetyMode::kProtectiveStop) << iter;  // healthy inputs: no fault
    if (o.state.mode == SafetyMode::kHold || o.command.command == OverrideCommand::kStop) {
      EXPECT_EQ(v.norm(), 0.0) << iter;
    }
    const Eigen::Vector3d tcp = to_eigen(c.robot.tcp_pos_m);
    // SSM against every joint (fresh tracks: the constant ISO 13855 speed), the oracle written
    // here from the stop's kinematics: a TCP commanded at v (speed |v|, closing component v_c
    // towards the joint) keeps it for T_r, then brakes along its path to rest in |v| / a,
    // travelling v_c (T_r + |v| / (2a)) towards the joint while the human closes
    // v_h (T_r + |v| / a): the separation must leave C + Z_d + Z_r after that.
    const double decel = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
    const bool stopped = o.command.command == OverrideCommand::kStop;
    const Eigen::Vector3d v_applied = o.command.command == OverrideCommand::kFollowPath
                                          ? Eigen::Vector3d(o.command.speed_scale * to_eigen(c.robot.planned_vel_mps))
                                          : v;
    for (std::uint32_t k = 0; k < c.sk.count; ++k) {
      for (std::size_t jj = 0; jj < kMaxJoints; ++jj) {
        const Joint& j = c.sk.persons[k].joints[jj];
        if (!j.valid || stopped) continue;
        const Eigen::Vector3d d = to_eigen(j.pos_m) - tcp;
        if (d.norm() < 1e-6) continue;
        const BodyPart part = body_part_of(static_cast<JointId>(jj));
        const double r = part == BodyPart::kHead ? p.ssm.radius_head_m
                         : part == BodyPart::kArm ? p.ssm.radius_arm_m
                                                  : p.ssm.radius_body_m;
        const double sep = d.norm() - r;
        const double speed_cmd = v_applied.norm();
        if (speed_cmd <= 1e-9) continue;
        const double closing = v_applied.dot(d.normalized());
        const double t_stop = speed_cmd / decel;
        const double v_h = sep < p.ssm.v_h_near_distance_m ? p.ssm.v_h_near_mps : p.ssm.v_h_constant_mps;
        const double sp = v_h * (p.ssm.t_r_s + t_stop) + closing * (p.ssm.t_r_s + 0.5 * t_stop) + p.ssm.c_m +
                          p.ssm.z_d_m + p.ssm.z_r_m;
        EXPECT_GE(sep, sp - 1e-9) << iter << ": speed " << speed_cmd << " m/s, closing " << closing << " m/s at "
                                  << sep << " m";
        ++ssm_checked;
      }
    }
    // Non-human obstacles within rho: no approach towards their centre. A blob that may be an
    // unseen hand is a human of unknown speed instead: SSM against its footprint prism at the
    // constant speed (the frame's 5 ms age at that speed in Z_d).
    for (std::uint32_t i = 0; i < c.cam.count; ++i) {
      const Box2 box = footprint(c.cam.obstacles[i]);
      bool human = false;
      for (std::uint32_t k = 0; k < c.sk.count; ++k) {
        for (const auto& j : c.sk.persons[k].joints) {
          human = human || (j.valid && contains(grow(box, p.danger.classify_margin_m), {j.pos_m.x, j.pos_m.y}));
        }
      }
      // Within reach: the hand, judged by SSM. Beyond reach + the rule's margins (k sigma of a
      // new joint's position, the near speed over the frame's age; at most 0.3 m here): a thing.
      // In between the supervisor may take it either way, and neither check applies.
      double excess = std::numeric_limits<double>::infinity();
      for (std::uint32_t k = 0; k < c.sk.count && !human; ++k) {
        excess = std::min(excess, unseen_hand_excess(c.sk.persons[k], box));
      }
      const bool hand = excess <= 0.0;
      const bool band = excess > 0.0 && excess <= 0.3;
      const double speed_cmd = stopped ? 0.0 : v_applied.norm();
      if (hand && speed_cmd > 1e-9) {
        const Eigen::Vector2d q(std::clamp(tcp.x(), box.min_x, box.max_x), std::clamp(tcp.y(), box.min_y, box.max_y));
        const Eigen::Vector2d d = q - Eigen::Vector2d(tcp.x(), tcp.y());
        const double sep = d.norm();
        ASSERT_GT(sep, 0.0) << iter << ": moving inside an unseen hand's blob";
        const double closing = Eigen::Vector2d(v_applied.x(), v_applied.y()).dot(d / sep);
        const double v_h = sep < p.ssm.v_h_near_distance_m ? p.ssm.v_h_near_mps : p.ssm.v_h_constant_mps;
        const double t_stop = speed_cmd / decel;
        const double frame_age_s = static_cast<double>(now - c.cam.stamp_ns) * 1e-9;
        const double sp = v_h * (p.ssm.t_r_s + t_stop) + closing * (p.ssm.t_r_s + 0.5 * t_stop) + p.ssm.c_m +
                          p.ssm.z_d_m + v_h * frame_age_s + p.ssm.z_r_m;
        EXPECT_GE(sep, sp - 1e-9) << iter << ": unseen hand, speed " << speed_cmd << " m/s, closing " << closing
                                  << " m/s at " << sep << " m";
        ++hand_checked;
      }
      if (distance(box, {tcp.x(), tcp.y()}) > p.danger.rho_m) continue;
      if (human || hand || band) continue;
      const Eigen::Vector3d a(c.cam.obstacles[i].center_m.x - tcp.x(), c.cam.obstacles[i].center_m.y - tcp.y(), 0.0);
      if (a.norm() < 1e-9) continue;
      EXPECT_LE(v.dot(a.normalized()), 1e-7) << iter;
      ++avoid_checked;
    }
  }
  EXPECT_GT(ssm_checked, 300);
  EXPECT_GT(avoid_checked, 1000);
  EXPECT_GT(hand_checked, 30);  // 43 with this seed
}

TEST(Properties, RandomCorruptionAlwaysGivesAFiniteStop_SR01_SR10) {
  SupervisorParams p = test_params();
  p.recovery_holdoff_ns = 0;
  std::mt19937 rng(99);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e300, -1e300};
  for (int iter = 0; iter < 2000; ++iter) {
    Supervisor s;
    ASSERT_TRUE(s.init(p).ok());
    const std::int64_t now = 5 * kSec;
    RandomCell c = random_cell(rng, now);
    if (c.cam.count == 0) c.cam.count = 1;
    if (c.sk.count == 0) {
      c.sk.count = 1;
      c.sk.persons[0].joints[0] = joint_at(1, 1, 1);
    }
    // Overwrite one double somewhere in one record with a special value.
    const double bad = specials[std::uniform_int_distribution<int>(0, 4)(rng)];
    switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
      case 0: {
        Obstacle& o = c.cam.obstacles[std::uniform_int_distribution<std::uint32_t>(0, c.cam.count - 1)(rng)];
        double* f[] = {&o.center_m.x, &o.center_m.y, &o.center_m.z, &o.length_m, &o.width_m};
        *f[std::uniform_int_distribution<int>(0, 4)(rng)] = bad;
        break;
      }
      case 1: {
        for (auto& j : c.sk.persons[0].joints) {
          if (j.valid) {
            double* f[] = {&j.pos_m.x, &j.pos_m.y, &j.pos_m.z};
            *f[std::uniform_int_distribution<int>(0, 2)(rng)] = bad;
            break;
          }
        }
        break;
      }
      default: {
        double* f[] = {&c.robot.tcp_pos_m.x, &c.robot.tcp_vel_mps.y, &c.robot.planned_vel_mps.z, &c.robot.path_target_m.x,
                       &c.robot.path_start_m.y};
        *f[std::uniform_int_distribution<int>(0, 4)(rng)] = bad;
      }
    }
    TickInputs in;
    in.health = all_ok();
    in.camera = &c.cam;
    in.kinect = &c.sk;
    in.kinect_count = 1;
    in.robot = &c.robot;
    const TickOutputs o = s.step(in, now);
    ASSERT_EQ(o.state.mode, SafetyMode::kProtectiveStop) << iter;
    ASSERT_EQ(o.command.command, OverrideCommand::kStop);
    ASSERT_EQ(to_eigen(o.command.tcp_vel_mps).norm(), 0.0);
    ASSERT_EQ(o.command.speed_scale, 0.0);
  }
}

}  // namespace
