// Properties over many seeded random cells (SR-03, SR-06, SR-10): every output finite and
// within limits; the speed towards a human never exceeds the SSM cap; non-human avoidance never
// leaves an approach towards a non-human obstacle within rho; a hold is a standstill.
#include <cellguard/core/supervisor.hpp>
#include <gtest/gtest.h>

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

TEST(Properties, RandomCellsRespectEveryInvariant_SR03_SR06_SR10) {
  SupervisorParams p = test_params();
  p.recovery_holdoff_ns = 0;  // active on the first healthy tick
  std::mt19937 rng(20261213);
  int ssm_checked = 0;
  int avoid_checked = 0;
  for (int iter = 0; iter < 3000; ++iter) {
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
    // SSM: towards each person's nearest joint (fresh tracks: v_h = 0).
    for (std::uint32_t k = 0; k < c.sk.count; ++k) {
      double best = 1e9;
      Eigen::Vector3d nearest = Eigen::Vector3d::Zero();
      for (const auto& j : c.sk.persons[k].joints) {
        if (j.valid && (to_eigen(j.pos_m) - tcp).norm() < best) {
          best = (to_eigen(j.pos_m) - tcp).norm();
          nearest = to_eigen(j.pos_m);
        }
      }
      if (best > 1e8 || best < 1e-6) continue;
      const Eigen::Vector3d u = (nearest - tcp) / best;
      EXPECT_LE(v.dot(u), ssm_speed_cap(best, 0.0, p.ssm) + 1e-7) << iter;
      ++ssm_checked;
    }
    // Non-human obstacles within rho: no approach towards their centre.
    for (std::uint32_t i = 0; i < c.cam.count; ++i) {
      const Box2 box = footprint(c.cam.obstacles[i]);
      if (distance(box, {tcp.x(), tcp.y()}) > p.danger.rho_m) continue;
      bool human = false;
      for (std::uint32_t k = 0; k < c.sk.count; ++k) {
        for (const auto& j : c.sk.persons[k].joints) {
          human = human || (j.valid && contains(grow(box, p.danger.classify_margin_m), {j.pos_m.x, j.pos_m.y}));
        }
      }
      if (human) continue;
      const Eigen::Vector3d a(c.cam.obstacles[i].center_m.x - tcp.x(), c.cam.obstacles[i].center_m.y - tcp.y(), 0.0);
      if (a.norm() < 1e-9) continue;
      EXPECT_LE(v.dot(a.normalized()), 1e-7) << iter;
      ++avoid_checked;
    }
  }
  EXPECT_GT(ssm_checked, 1000);
  EXPECT_GT(avoid_checked, 1000);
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
