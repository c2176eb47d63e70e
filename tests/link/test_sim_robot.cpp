// The simulated kinematic robot used by the HIL: program following, scaling, velocity tracking,
// braking, acceleration limits, the reported intent (planned_vel_mps) and its validation.
#include <gtest/gtest.h>

#include <cmath>

#include "cellguard/robot/sim_robot.hpp"

namespace cellguard::robot {
namespace {

constexpr std::int64_t kPeriodNs = 2'000'000;

double norm(const core::Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

SimParams line_params() {
  SimParams p;
  p.start_m = {0.0, 0.0, 0.4};
  p.target_m = {1.0, 0.0, 0.4};
  p.nominal_speed_mps = 0.5;
  p.accel_mps2 = 1.0;
  p.stop_decel_mps2 = 2.0;
  p.repeat = false;
  return p;
}

AppliedCommand follow(double scale) {
  AppliedCommand c;
  c.protective_stop = false;
  c.command = core::OverrideCommand::kFollowPath;
  c.speed_scale = scale;
  c.seq = 1;
  return c;
}

core::RobotState run(SimRobot& r, const AppliedCommand& c, std::int64_t& t, double seconds) {
  core::RobotState s;
  const auto n = static_cast<int>(seconds * 1e9 / kPeriodNs);
  for (int i = 0; i < n; ++i) {
    s = r.step(c, t);
    t += kPeriodNs;
  }
  return s;
}

TEST(SimRobot, FollowsProgramAtScaledSpeedAndReportsUnscaledIntent) {
  SimRobot r(line_params());
  std::int64_t t = 1'000'000'000;
  const core::RobotState s = run(r, follow(0.5), t, 1.0);
  EXPECT_NEAR(s.tcp_vel_mps.x, 0.25, 1e-9);  // 0.5 nominal x 0.5 scale, reached after 0.25 s
  EXPECT_NEAR(s.tcp_vel_mps.y, 0.0, 1e-12);
  EXPECT_NEAR(s.planned_vel_mps.x, 0.5, 1e-9);  // intent is unscaled
  EXPECT_EQ(s.path_target_m.x, 1.0);
  EXPECT_NE(s.flags & core::kRobotVelocityCapable, 0U);
  EXPECT_EQ(s.flags & core::kRobotStopped, 0U);
  EXPECT_EQ(s.applied_override_seq, 1U);
}

TEST(SimRobot, AccelerationLimitIsRespectedEveryStep) {
  SimRobot r(line_params());
  std::int64_t t = 0;
  core::Vec3 prev{};
  for (int i = 0; i < 300; ++i) {
    const core::RobotState s = r.step(follow(1.0), t);
    const core::Vec3 dv{s.tcp_vel_mps.x - prev.x, s.tcp_vel_mps.y - prev.y, s.tcp_vel_mps.z - prev.z};
    if (i > 0) {
      EXPECT_LE(norm(dv), 1.0 * 2e-3 + 1e-12) << "step " << i;
    }
    prev = s.tcp_vel_mps;
    t += kPeriodNs;
  }
}

TEST(SimRobot, ProtectiveStopBrakesAtTheStopDeceleration) {
  SimRobot r(line_params());
  std::int64_t t = 0;
  run(r, follow(1.0), t, 0.6);  // at 0.5 m/s
  ASSERT_NEAR(r.velocity().x, 0.5, 1e-9);
  AppliedCommand stop;  // protective_stop = true by default
  core::RobotState s = run(r, stop, t, 0.25);  // 0.5 m/s / 2 m/s^2 = 0.25 s
  EXPECT_NEAR(norm(s.tcp_vel_mps), 0.0, 1e-9);
  EXPECT_NE(s.flags & core::kRobotStopped, 0U);
  EXPECT_GT(norm(s.planned_vel_mps), 0.0) << "the program still wants to move";
}

TEST(SimRobot, VelocityCommandIsTrackedAndNotWhenIncapable) {
  AppliedCommand v;
  v.protective_stop = false;
  v.command = core::OverrideCommand::kVelocity;
  v.tcp_vel_mps = {0.0, 0.2, 0.0};
  v.speed_scale = 0.3;
  {
    SimRobot r(line_params());
    std::int64_t t = 0;
    const core::RobotState s = run(r, v, t, 0.5);
    EXPECT_NEAR(s.tcp_vel_mps.y, 0.2, 1e-9);
    EXPECT_NEAR(s.tcp_vel_mps.x, 0.0, 1e-9);
  }
  {
    SimParams p = line_params();
    p.velocity_capable = false;  // a speed-ratio-only robot uses speed_scale on its program
    SimRobot r(p);
    std::int64_t t = 0;
    const core::RobotState s = run(r, v, t, 0.5);
    EXPECT_NEAR(s.tcp_vel_mps.x, 0.15, 1e-9);
    EXPECT_NEAR(s.tcp_vel_mps.y, 0.0, 1e-9);
    EXPECT_EQ(s.flags & core::kRobotVelocityCapable, 0U);
  }
}

TEST(SimRobot, ArrivesAtTargetAndShuttlesWhenRepeating) {
  SimParams p = line_params();
  p.repeat = true;
  p.dwell_ns = 100'000'000;
  SimRobot r(p);
  std::int64_t t = 0;
  core::RobotState s;
  int steps = 0;
  do {  // 1 m at 0.5 m/s plus the ramps: about 2.5 s
    s = r.step(follow(1.0), t);
    t += kPeriodNs;
  } while ((s.flags & core::kRobotAtTarget) == 0U && ++steps < 2000);
  ASSERT_NE(s.flags & core::kRobotAtTarget, 0U) << "never arrived";
  EXPECT_EQ(s.tcp_pos_m.x, 1.0);
  EXPECT_EQ(norm(s.tcp_vel_mps), 0.0);
  EXPECT_EQ(norm(s.planned_vel_mps), 0.0);
  EXPECT_GT(steps * 2e-3, 2.2);
  EXPECT_LT(steps * 2e-3, 2.8);
  // After the dwell the program heads back to the start.
  s = run(r, follow(1.0), t, 0.3);
  EXPECT_EQ(s.path_target_m.x, 0.0);
  EXPECT_LT(s.tcp_vel_mps.x, 0.0);
}

TEST(SimRobot, DecelerationNearTargetIsInThePlan) {
  SimRobot r(line_params());
  std::int64_t t = 0;
  run(r, follow(1.0), t, 1.8);  // ~0.775 m travelled: inside the 0.125 m braking zone? not yet
  const double d = 1.0 - r.position().x;
  const double planned = norm(r.planned_velocity());
  EXPECT_LE(planned, std::sqrt(2.0 * 1.0 * d) + 1e-9);
  EXPECT_LE(planned, 0.5 + 1e-12);
}

TEST(SimRobot, ParamsValidation) {
  RobotInterfaceParams p;
  EXPECT_TRUE(validate(p).ok());
  p.sim.target_m = p.sim.start_m;
  EXPECT_STREQ(validate(p).field, "robot_interface.sim.target_m");
  p = RobotInterfaceParams{};
  p.sim.nominal_speed_mps = 2.0;
  EXPECT_STREQ(validate(p).field, "robot_interface.sim.nominal_speed_mps");
  p = RobotInterfaceParams{};
  p.sim.start_m.x = std::nan("");
  EXPECT_STREQ(validate(p).field, "robot_interface.sim.start_m");
  p = RobotInterfaceParams{};
  p.period_ns = 0;
  EXPECT_STREQ(validate(p).field, "robot_interface.period_ms");
}

}  // namespace
}  // namespace cellguard::robot
