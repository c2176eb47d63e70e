// Safety supervisor (SPEC §5-§8): state machine, watchdog faults, strategies end to end in a
// closed loop with a kinematic robot, output validation. Each test names its SR-xx.
#include <cellguard/core/supervisor.hpp>
#include <gtest/gtest.h>

#include "cell_sim.hpp"

namespace {

using namespace cgtest;

constexpr std::size_t kHeadJ = static_cast<std::size_t>(JointId::kHead);
constexpr std::size_t kTorsoJ = static_cast<std::size_t>(JointId::kTorso);

double speed(const TickOutputs& o) { return to_eigen(o.command.tcp_vel_mps).norm(); }

// ---- start-up and state machine ----------------------------------------------------------------

TEST(Supervisor, UninitialisedSupervisorStops) {
  Supervisor s;
  const TickOutputs o = s.step(TickInputs{}, kSec);
  EXPECT_EQ(o.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_EQ(o.command.command, OverrideCommand::kStop);
  EXPECT_TRUE(bits(o.state.reasons, kReasonStartup));
}

TEST(Supervisor, RejectsInvalidParams) {
  Supervisor s;
  SupervisorParams p;
  p.danger.rho_m = -1.0;
  const Status st = s.init(p);
  EXPECT_FALSE(st.ok());
  EXPECT_STREQ(st.field, "danger.rho_m");
}

TEST(Supervisor, StopsUntilAllStreamsHealthyThenWaitsTheRecoveryHoldOff_SR01) {
  CellSim cell;
  // First tick: nothing received yet -> missing streams -> stop.
  cell.camera_on = false;
  const TickOutputs& first = cell.tick();
  EXPECT_EQ(first.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(first.state.reasons, stream_reason(StreamId::kCamera, StreamHealth::kMissing)));
  cell.camera_on = true;
  cell.last_frame_ns = -kSec;  // the next tick brings the first camera frame
  const std::int64_t healthy_from = cell.now_ns;
  const std::int64_t active = cell.run_until(kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
  ASSERT_GE(active, 0);
  EXPECT_GE(active - healthy_from, test_params().recovery_holdoff_ns);
  EXPECT_LE(active - healthy_from, test_params().recovery_holdoff_ns + 2 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kNormal);
  EXPECT_EQ(cell.out.command.command, OverrideCommand::kFollowPath);
  EXPECT_DOUBLE_EQ(cell.out.command.speed_scale, 1.0);
}

TEST(Supervisor, OutputsCarrySequenceAndSourceStamps) {
  CellSim cell;
  cell.start();
  const std::uint64_t s0 = cell.out.command.seq;
  cell.tick();
  EXPECT_EQ(cell.out.command.seq, s0 + 1);
  EXPECT_EQ(cell.out.state.seq, cell.out.command.seq);
  EXPECT_EQ(cell.out.command.source_stamp_ns, cell.cam_frame.stamp_ns);
  EXPECT_EQ(cell.out.state.stamp_ns, cell.now_ns - kMs);
}

// ---- watchdog faults (SR-01, SR-08) ------------------------------------------------------------

struct StaleCase {
  const char* name;
  StreamId stream;
};

class StaleStream : public ::testing::TestWithParam<StaleCase> {};

TEST_P(StaleStream, StopsWithinTimeoutPlusTwoPeriodsAndRecovers_SR01) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  cell.start();
  cell.run_for(200 * kMs);
  ASSERT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop);
  const StreamId s = GetParam().stream;
  std::int64_t last_stamp = 0;
  if (s == StreamId::kCamera) {
    cell.camera_on = false;
    last_stamp = cell.cam_frame.stamp_ns;
  } else if (s == StreamId::kKinect) {
    cell.kinect_on = false;
    last_stamp = cell.sk_frame.stamp_ns;
  } else {
    cell.robot_on = false;
    last_stamp = cell.robot.stamp_ns;
  }
  const std::int64_t stop = cell.run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode == SafetyMode::kProtectiveStop; });
  ASSERT_GE(stop, 0);
  const std::int64_t bound = last_stamp + p.streams[static_cast<std::size_t>(s)].max_age_ns + 2 * p.period_ns;
  EXPECT_LE(stop, bound) << "stopped " << static_cast<double>(stop - bound) / 1e6 << " ms late";
  EXPECT_TRUE(bits(cell.out.state.reasons, stream_reason(s, StreamHealth::kStale)));
  EXPECT_EQ(cell.out.command.command, OverrideCommand::kStop);
  EXPECT_EQ(speed(cell.out), 0.0);
  EXPECT_EQ(cell.out.command.speed_scale, 0.0);
  // Recovery needs fresh data for the hold-off time.
  cell.camera_on = cell.kinect_on = cell.robot_on = true;
  const std::int64_t back_from = cell.now_ns;
  const std::int64_t back = cell.run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
  ASSERT_GE(back, 0);
  EXPECT_GE(back - back_from, p.recovery_holdoff_ns);
}

INSTANTIATE_TEST_SUITE_P(Streams, StaleStream,
                         ::testing::Values(StaleCase{"camera", StreamId::kCamera}, StaleCase{"kinect", StreamId::kKinect},
                                           StaleCase{"robot", StreamId::kRobot}),
                         [](const auto& tp) { return std::string(tp.param.name); });

TEST(Supervisor, WatchdogVerdictsFromRtStopTheRobot_SR01_SR08) {
  struct Case {
    std::function<void(InputHealth&)> edit;
    std::uint64_t reason;
  };
  const std::vector<Case> cases = {
      {[](InputHealth& h) { h.stream[0] = StreamHealth::kFrozen; }, stream_reason(StreamId::kCamera, StreamHealth::kFrozen)},
      {[](InputHealth& h) { h.stream[1] = StreamHealth::kStale; }, stream_reason(StreamId::kKinect, StreamHealth::kStale)},
      {[](InputHealth& h) { h.stream[2] = StreamHealth::kInvalid; }, stream_reason(StreamId::kRobot, StreamHealth::kInvalid)},
      {[](InputHealth& h) { h.stream[0] = StreamHealth::kNotReady; }, kReasonStreamNotReady},
      {[](InputHealth& h) { h.stream[1] = StreamHealth::kDisabled; }, stream_reason(StreamId::kKinect, StreamHealth::kInvalid)},
      {[](InputHealth& h) { h.faults = kFaultLoopOverrun; }, kReasonLoopOverrun},
      {[](InputHealth& h) { h.faults = kFaultCameraHeartbeat; }, kReasonHeartbeat},
      {[](InputHealth& h) { h.faults = kFaultAllocation; }, kReasonAllocation},
      {[](InputHealth& h) { h.faults = kFaultOperatorStop; }, kReasonOperatorStop},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CellSim cell;
    cell.start();
    cases[i].edit(cell.health);
    cell.tick();
    EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << "case " << i;
    EXPECT_TRUE(bits(cell.out.state.reasons, cases[i].reason)) << "case " << i;
    EXPECT_EQ(cell.sup.counters().protective_stops, 1U) << "case " << i;
  }
}

TEST(Supervisor, OptionalExternalStreamFaultDoesNotStop) {
  CellSim cell;
  cell.start();
  cell.health.stream[3] = StreamHealth::kStale;  // enabled but optional: data used while fresh
  cell.tick();
  EXPECT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop);
}

TEST(Supervisor, DriverFlagsFrozenAndLearningStop_SR01) {
  CellSim cell;
  cell.start();
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) { f.flags |= kObstacleFrozen; };
  cell.run_for(40 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(cell.out.state.reasons, stream_reason(StreamId::kCamera, StreamHealth::kFrozen)));
  CellSim learning;
  learning.camera_scene = [](ObstacleFrame& f, std::int64_t) { f.flags |= kObstacleLearning; };
  learning.run_for(500 * kMs);
  EXPECT_EQ(learning.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(learning.out.state.reasons, kReasonStreamNotReady));
  CellSim kinect_learning;
  kinect_learning.kinect_scene = [](SkeletonFrame& f, std::int64_t) { f.flags |= kSkeletonLearning; };
  kinect_learning.run_for(500 * kMs);
  EXPECT_EQ(kinect_learning.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(kinect_learning.out.state.reasons, kReasonStreamNotReady));
  CellSim bad_sk;
  bad_sk.start();
  bad_sk.kinect_scene = [](SkeletonFrame& f, std::int64_t) { f.flags |= kSkeletonFrameBad; };
  bad_sk.run_for(40 * kMs);
  EXPECT_EQ(bad_sk.out.state.mode, SafetyMode::kProtectiveStop);
}

// ---- bad input (NaN/Inf anywhere, order, time) --------------------------------------------------

TEST(Supervisor, NonFiniteOrOutOfRangeInputsStop_SR01) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::function<void(TickInputs&, CellSim&)>> edits = {
      [&](TickInputs& in, CellSim& c) { c.robot.tcp_pos_m.x = nan; in.robot = &c.robot; },
      [&](TickInputs& in, CellSim& c) { c.robot.tcp_vel_mps.y = inf; in.robot = &c.robot; },
      [&](TickInputs& in, CellSim& c) { c.robot.planned_vel_mps.z = nan; in.robot = &c.robot; },
      [&](TickInputs& in, CellSim& c) { c.robot.path_target_m.x = 1e9; in.robot = &c.robot; },
      [&](TickInputs& in, CellSim& c) { c.robot.capsule_count = 99; in.robot = &c.robot; },
      [&](TickInputs& in, CellSim& c) {
        c.robot.capsule_count = 1;
        c.robot.capsules[0].radius_m = nan;
        in.robot = &c.robot;
      },
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = 1;
        c.cam_frame.obstacles[0] = obstacle_at(nan, 0, 0.1, 0.1);
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = 1;
        c.cam_frame.obstacles[0] = obstacle_at(1, 0, -0.1, 0.1);  // negative size
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = kMaxObstacles + 1;  // corrupted count
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.threshold = nan;
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = 1;
        c.sk_frame.persons[0] = person_at(2.0, 2.0);
        c.sk_frame.persons[0].joints[kHeadJ].pos_m.z = inf;
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      },
      [&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = 1;
        c.sk_frame.persons[0] = person_at(2.0, 2.0);
        c.sk_frame.persons[0].joints[kHeadJ].confidence = std::numeric_limits<float>::quiet_NaN();
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      },
      [&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = kMaxPersons + 2;
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      },
      // sequence going backwards / repeated
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq);
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.robot = c.plant.state(c.now_ns);
        c.robot.seq -= 2;
        in.robot = &c.robot;
      },
      // capture time going backwards, or far in the future
      [&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.cam_frame.stamp_ns - 50 * kMs, c.cam_seq + 1);
        in.camera = &c.cam_frame;
      },
      [&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns + 50 * kMs, c.sk_seq + 1);
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      },
  };
  for (std::size_t i = 0; i < edits.size(); ++i) {
    CellSim cell;
    cell.start();
    cell.run_for(5 * kMs);
    cell.tamper = [&, i](TickInputs& in) { edits[i](in, cell); };
    cell.tick();
    cell.tamper = nullptr;
    EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << "edit " << i;
    EXPECT_NE(cell.out.state.reasons & 0xFFFFULL, 0U) << "edit " << i;
    EXPECT_GE(cell.sup.counters().invalid_records, 1U) << "edit " << i;
    EXPECT_TRUE(is_finite(cell.out.command.tcp_vel_mps)) << "edit " << i;
    // A valid record afterwards clears the stream; the recovery hold-off then applies.
    cell.run_for(50 * kMs);
    cell.run_until(kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
    EXPECT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop) << "edit " << i << " never recovered";
  }
}

TEST(Supervisor, TimeGoingBackwardsIsAFault) {
  CellSim cell;
  cell.start();
  TickInputs in;
  in.health = all_ok();
  const TickOutputs o = cell.sup.step(in, cell.now_ns - 5 * kMs);
  EXPECT_EQ(o.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(o.state.reasons, kReasonClockFault));
  EXPECT_EQ(cell.sup.counters().clock_faults, 1U);
}

TEST(Supervisor, TooManySkeletonFramesInOneTickAreCounted) {
  CellSim cell;
  cell.start();
  std::array<SkeletonFrame, kMaxSkeletonFramesPerTick + 3> frames{};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i] = skeleton_frame(cell.now_ns - 20 * kMs + static_cast<std::int64_t>(i) * kMs, cell.sk_seq + 1 + i);
  }
  cell.sk_seq += frames.size();
  cell.tamper = [&](TickInputs& in) {
    in.kinect = frames.data();
    in.kinect_count = frames.size();
  };
  cell.tick();
  EXPECT_GE(cell.sup.counters().capacity_exceeded, 3U);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonCapacity));
}

// ---- SR-10: output validation and limits -------------------------------------------------------

TEST(Supervisor, RobotProgrammeFasterThanTheLimitIsClamped_SR10) {
  SupervisorParams p = test_params();
  p.limits.max_tcp_speed_mps = 0.25;
  CellSim cell(p);
  cell.plant.speed = 0.9;
  cell.start();
  cell.run_for(100 * kMs, [&](const TickOutputs& o) {
    EXPECT_LE(speed(o), 0.25 + 1e-12);
    EXPECT_LE(o.command.speed_scale, 1.0);
  });
  // Put an obstacle in so the velocity command path (not follow-path) is exercised too.
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.9, 0.3, 0.1, 0.1);
  };
  cell.run_for(300 * kMs, [&](const TickOutputs& o) { EXPECT_LE(speed(o), 0.25 + 1e-12); });
}

TEST(Supervisor, PathFollowingRobotGetsOnlyASafeSpeedRatio) {
  CellSim cell;
  cell.start();
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) {
      cell.robot.flags &= ~kRobotVelocityCapable;
    }
  };
  // Obstacle straight ahead: a ratio cannot bend the path, so it pauses (scale 0).
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.7, 0.0, 0.2, 0.2);
  };
  cell.run_for(100 * kMs);
  EXPECT_EQ(cell.out.command.command, OverrideCommand::kFollowPath);
  EXPECT_EQ(cell.out.command.speed_scale, 0.0);
  EXPECT_EQ(speed(cell.out), 0.0);
}

// ---- SR-06: non-human obstacle -----------------------------------------------------------------

TEST(Supervisor, NonHumanInPathApproachRemovedNeverEntered_SR06) {
  CellSim cell;
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.6, 0.12, 0.2, 0.2);  // umbrella just beside the path
  };
  cell.start();
  const Eigen::Vector2d centre(0.6, 0.12);
  double min_centre_dist = 1e9;
  bool avoided = false;
  cell.run_for(4 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector2d tcp(cell.plant.pos.x(), cell.plant.pos.y());
    const Box2 box = footprint(obstacle_at(0.6, 0.12, 0.2, 0.2));
    EXPECT_GT(distance(box, tcp), 0.0) << "TCP entered the obstacle";
    min_centre_dist = std::min(min_centre_dist, (centre - tcp).norm());
    if (o.state.mode == SafetyMode::kAvoidObstacle) {
      avoided = true;
      EXPECT_EQ(o.state.dominant_class, ObstacleClass::kNonHuman);
      const Eigen::Vector2d a = (centre - tcp).normalized();
      // approach component towards the obstacle centre removed (eq. 28)
      EXPECT_LE(o.command.tcp_vel_mps.x * a.x() + o.command.tcp_vel_mps.y * a.y(), 1e-9);
    }
  });
  EXPECT_TRUE(avoided);
  // Within rho from the first tick: the TCP never got closer to the centre than at the start.
  EXPECT_GE(min_centre_dist, centre.norm() - 1e-3);
}

TEST(Supervisor, NonHumanInsideEscapeDistanceRetreats_SR06) {
  CellSim cell;
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.12, 0.0, 0.1, 0.1);  // edge 0.07 m ahead of the TCP
  };
  cell.start();
  cell.tick();
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kAvoidObstacle);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonObstacleEscape));
  EXPECT_LT(cell.out.command.tcp_vel_mps.x, 0.0);  // along -a
  EXPECT_NEAR(cell.out.command.tcp_vel_mps.y, 0.0, 1e-12);
  // The plant backs off until outside the escape distance, then holds the approach at zero.
  cell.run_for(2 * kSec);
  EXPECT_LT(cell.plant.pos.x(), 0.07 - 0.1 + 1e-3);
  EXPECT_LE(cell.out.command.tcp_vel_mps.x, 1e-9);
}

// ---- SR-04: head ---------------------------------------------------------------------------------

/// A person whose every joint is at TCP height around (x, y), a head blob for the camera.
void head_scene(CellSim& cell, std::function<Eigen::Vector2d(std::int64_t)> where) {
  cell.kinect_scene = [where](SkeletonFrame& f, std::int64_t t) {
    const Eigen::Vector2d p = where(t);
    f.count = 1;
    f.persons[0] = person_at(p.x(), p.y());
    f.persons[0].joints[kTorsoJ] = joint_at(p.x(), p.y(), 1.2);
  };
  cell.camera_scene = [where](ObstacleFrame& f, std::int64_t t) {
    const Eigen::Vector2d p = where(t);
    f.count = 1;
    f.obstacles[0] = obstacle_at(p.x(), p.y(), 0.25, 0.25);
  };
}

TEST(Supervisor, HeadApproachingWithDiAboveFRetreats_SR04) {
  SupervisorParams p = test_params();
  p.strategy.head_v0_mps = 0.5;  // visible retreat for a 1 m/s head (default 2/rho: near-stop)
  CellSim cell(p);
  cell.start();
  cell.run_for(300 * kMs);  // robot up to speed along +x
  ASSERT_GT(cell.plant.vel.x(), 0.4);
  const std::int64_t t0 = cell.now_ns;
  const double x0 = cell.plant.pos.x() + 0.75;
  head_scene(cell, [t0, x0](std::int64_t t) { return Eigen::Vector2d(x0 - 1.0 * static_cast<double>(t - t0) * 1e-9, 0.0); });
  const std::int64_t retreat = cell.run_until(500 * kMs, [](const TickOutputs& o) { return o.state.mode == SafetyMode::kHeadRetreat; });
  ASSERT_GE(retreat, 0);
  EXPECT_GT(cell.out.state.danger_index_mps, p.danger.f_head_mps);
  EXPECT_EQ(cell.out.state.dominant_class, ObstacleClass::kHumanHead);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonHeadDanger));
  // The head's Kalman velocity converges within a few frames; the retreat speed follows it.
  const std::int64_t back = cell.run_until(300 * kMs, [](const TickOutputs& o) { return o.command.tcp_vel_mps.x < -0.05; });
  EXPECT_GE(back, 0) << "never moved back along -r";
}

TEST(Supervisor, HeadInMovementAreaHoldsThenResumesAfterHoldOff_SR04) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  Eigen::Vector2d head(0.6, 0.1);
  head_scene(cell, [&head](std::int64_t) { return head; });
  cell.start();
  cell.run_for(100 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonHeadInArea));
  EXPECT_EQ(speed(cell.out), 0.0);
  EXPECT_LE(cell.out.state.danger_index_mps, p.danger.f_head_mps);  // standing robot: DI <= F
  // The head leaves the area; the robot resumes only after the hold-off.
  head = {0.6, 3.0};
  const std::int64_t left = cell.now_ns;
  const std::int64_t resumed = cell.run_until(3 * kSec, [](const TickOutputs& o) { return o.state.mode == SafetyMode::kNormal; });
  ASSERT_GE(resumed, 0);
  // the head's last camera frame in the area may still arrive one frame period after `left`
  EXPECT_GE(resumed - left, p.strategy.hold_off_ns);
  EXPECT_LE(resumed - left, p.strategy.hold_off_ns + 2 * cell.frame_period_ns + p.tracker.track_timeout_ns);
  cell.run_for(200 * kMs);
  EXPECT_GT(cell.plant.vel.x(), 0.3);
}

TEST(Supervisor, HeadReturningDuringHoldOffRestartsIt_SR04) {
  CellSim cell;
  Eigen::Vector2d head(0.5, 0.0);
  head_scene(cell, [&head](std::int64_t) { return head; });
  cell.start();
  cell.run_for(100 * kMs);
  ASSERT_EQ(cell.out.state.mode, SafetyMode::kHold);
  head = {0.5, 3.0};
  cell.run_for(600 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonHoldOff));
  head = {0.5, 0.05};
  cell.run_for(100 * kMs);
  head = {0.5, 3.0};
  cell.run_for(700 * kMs);  // 700 ms < hold-off since the head left the second time
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
}

// ---- SR-05: arm -------------------------------------------------------------------------------

TEST(Supervisor, ArmWithDiAboveFhDeflectsThenReplansToTheTarget_SR05) {
  CellSim cell;
  cell.plant.target = {1.4, 0.0, 1.2};
  // Person off to the side (head outside rho of the path), arm reaching into the path.
  const double ax = 0.75;
  cell.kinect_scene = [ax](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    Person& p = f.persons[0];
    p = Person{};
    p.joints[kHeadJ] = joint_at(ax, 1.25, 1.6);
    p.joints[static_cast<std::size_t>(JointId::kShoulderRight)] = joint_at(ax, 1.0, 1.4);
    p.joints[static_cast<std::size_t>(JointId::kElbowRight)] = joint_at(ax, 0.55, 1.25);
    p.joints[static_cast<std::size_t>(JointId::kHandRight)] = joint_at(ax, 0.08, 1.2);
  };
  const Obstacle arm = obstacle_at(ax, 0.5, 0.12, 0.9);  // y in [0.05, 0.95]
  cell.camera_scene = [arm, ax](ObstacleFrame& f, std::int64_t) {
    f.count = 2;
    f.obstacles[0] = arm;
    f.obstacles[1] = obstacle_at(ax, 1.25, 0.25, 0.25);  // the head's blob
  };
  cell.start();
  bool deflected = false;
  bool replanned = false;
  double max_speed = 0.0;
  const Box2 arm_box = footprint(arm);
  const std::int64_t reached = cell.run_until(15 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector2d tcp(cell.plant.pos.x(), cell.plant.pos.y());
    EXPECT_FALSE(contains(arm_box, tcp)) << "TCP entered the arm's footprint";
    deflected = deflected || o.state.mode == SafetyMode::kArmDeflect;
    replanned = replanned || o.state.mode == SafetyMode::kReplan;
    max_speed = std::max(max_speed, speed(o));
    return (cell.plant.pos - cell.plant.target).norm() < 0.01;
  });
  EXPECT_TRUE(deflected);
  EXPECT_TRUE(replanned);
  EXPECT_GE(reached, 0) << "never reached the original target; at " << cell.plant.pos.transpose();
  EXPECT_LE(max_speed, test_params().limits.max_tcp_speed_mps);
}

// ---- SR-03: SSM --------------------------------------------------------------------------------

TEST(Supervisor, SpeedTowardsAHumanNeverExceedsTheSsmCap_SR03) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  // A person beside the path (no camera blob near: the Kinect-only case fails towards human).
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[kTorsoJ] = joint_at(1.1, 0.05, 1.2);  // just beyond the target
  };
  cell.start();
  bool capped = false;
  cell.run_for(3 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector3d tcp = to_eigen(cell.robot.tcp_pos_m);
    const Eigen::Vector3d human(1.1, 0.05, 1.2);
    const Eigen::Vector3d u = (human - tcp).normalized();
    const double towards = to_eigen(o.command.tcp_vel_mps).dot(u);
    const double cap = ssm_speed_cap((human - tcp).norm(), 0.0, p.ssm);
    EXPECT_GE((human - tcp).norm(), p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m - 1e-3);
    EXPECT_LE(towards, cap + 1e-9);
    capped = capped || o.state.mode == SafetyMode::kSsmReduced;
  });
  EXPECT_TRUE(capped);
}

TEST(Supervisor, SeparationBelowCPlusZStops_SR03) {
  CellSim cell;
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[kTorsoJ] = joint_at(0.1, 0.0, 1.2);  // 0.1 m < C + Z_d + Z_r = 0.17
  };
  cell.start();
  cell.tick();
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonSsmStop));
  EXPECT_EQ(speed(cell.out), 0.0);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonHumanUnseenByCamera));
}

TEST(Supervisor, PersonLostInDangerZoneHoldsUntilCameraClear) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  bool person = true;
  bool blob = true;
  cell.kinect_scene = [&person](SkeletonFrame& f, std::int64_t) {
    if (!person) return;
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[kTorsoJ] = joint_at(0.6, 0.5, 1.2);
  };
  cell.camera_scene = [&blob](ObstacleFrame& f, std::int64_t) {
    if (!blob) return;
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.6, 0.5, 0.3, 0.3);
  };
  cell.start();
  cell.run_for(100 * kMs);
  person = false;  // the Kinect loses the person; the camera still sees the blob
  cell.run_for(p.tracker.track_timeout_ns + 100 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonTrackLostInZone));
  cell.run_for(2 * kSec);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);  // still held: the zone is not clear
  blob = false;
  const std::int64_t clear = cell.now_ns;
  const std::int64_t resumed = cell.run_until(3 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kHold; });
  ASSERT_GE(resumed, 0);
  EXPECT_GE(resumed - clear, p.strategy.hold_off_ns);
}

// ---- priorities and determinism ----------------------------------------------------------------

TEST(Supervisor, HeadOutranksArmOutranksObstacle) {
  CellSim cell;
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = person_at(0.45, 0.1);
    f.persons[0].joints[kTorsoJ] = joint_at(0.45, 0.1, 1.2);
    f.persons[0].joints[static_cast<std::size_t>(JointId::kHandLeft)] = joint_at(0.3, -0.2, 1.2);
  };
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 3;
    f.obstacles[0] = obstacle_at(0.45, 0.1, 0.25, 0.25);  // head blob
    f.obstacles[1] = obstacle_at(0.3, -0.2, 0.1, 0.1);    // hand blob
    f.obstacles[2] = obstacle_at(0.5, -0.6, 0.2, 0.2);    // a box
  };
  cell.start();
  cell.tick();
  // The head is in the movement area and the standing robot has DI <= F: hold wins.
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  EXPECT_EQ(speed(cell.out), 0.0);
}

TEST(Supervisor, SameInputsGiveBitIdenticalOutputs_SR11) {
  auto run = [](std::vector<TickOutputs>& outs) {
    CellSim cell;
    cell.kinect_scene = [](SkeletonFrame& f, std::int64_t t) {
      f.count = 1;
      const double x = 1.2 - 0.5 * static_cast<double>(t % (4 * kSec)) * 1e-9;
      f.persons[0] = person_at(x, 0.3);
    };
    cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
      f.count = 1;
      f.obstacles[0] = obstacle_at(0.7, -0.3, 0.2, 0.2);
    };
    cell.run_for(3 * kSec, [&](const TickOutputs& o) { outs.push_back(o); });
  };
  std::vector<TickOutputs> a;
  std::vector<TickOutputs> b;
  run(a);
  run(b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(TickOutputs)), 0);
}

}  // namespace
