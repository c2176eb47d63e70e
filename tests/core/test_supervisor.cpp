// Safety supervisor (SPEC §5-§8): state machine, watchdog faults, strategies end to end in a
// closed loop with a kinematic robot, output validation. Each test names its SR-xx.
#include <cellguard/core/supervisor.hpp>
#include <gtest/gtest.h>

#include <array>
#include <limits>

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
  struct Edit {
    std::function<void(TickInputs&, CellSim&)> apply;
    StreamId stream;
    InvalidReason reason;
  };
  const StreamId R = StreamId::kRobot;
  const StreamId C = StreamId::kCamera;
  const StreamId K = StreamId::kKinect;
  using IR = InvalidReason;
  std::vector<Edit> edits = {
      {[&](TickInputs& in, CellSim& c) { c.robot.tcp_pos_m.x = nan; in.robot = &c.robot; }, R, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) { c.robot.tcp_vel_mps.y = inf; in.robot = &c.robot; }, R, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) { c.robot.planned_vel_mps.z = nan; in.robot = &c.robot; }, R, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) { c.robot.path_target_m.x = 1e9; in.robot = &c.robot; }, R, IR::kOutOfRange},
      {[&](TickInputs& in, CellSim& c) { c.robot.capsule_count = 99; in.robot = &c.robot; }, R, IR::kCapacity},
      {[&](TickInputs& in, CellSim& c) {
        c.robot.capsule_count = 1;
        c.robot.capsules[0].radius_m = nan;
        in.robot = &c.robot;
      }, R, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = 1;
        c.cam_frame.obstacles[0] = obstacle_at(nan, 0, 0.1, 0.1);
        in.camera = &c.cam_frame;
      }, C, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = 1;
        c.cam_frame.obstacles[0] = obstacle_at(1, 0, -0.1, 0.1);  // negative size
        in.camera = &c.cam_frame;
      }, C, IR::kOutOfRange},
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.count = kMaxObstacles + 1;  // corrupted count
        in.camera = &c.cam_frame;
      }, C, IR::kCapacity},
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq + 1);
        c.cam_frame.threshold = nan;
        in.camera = &c.cam_frame;
      }, C, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = 1;
        c.sk_frame.persons[0] = person_at(2.0, 2.0);
        c.sk_frame.persons[0].joints[kHeadJ].pos_m.z = inf;
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      }, K, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = 1;
        c.sk_frame.persons[0] = person_at(2.0, 2.0);
        c.sk_frame.persons[0].joints[kHeadJ].confidence = std::numeric_limits<float>::quiet_NaN();
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      }, K, IR::kNonFinite},
      {[&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns - 5 * kMs, c.sk_seq + 1);
        c.sk_frame.count = kMaxPersons + 2;
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      }, K, IR::kCapacity},
      // sequence going backwards / repeated
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.now_ns - 5 * kMs, c.cam_seq);
        in.camera = &c.cam_frame;
      }, C, IR::kSequence},
      {[&](TickInputs& in, CellSim& c) {
        c.robot = c.plant.state(c.now_ns);
        c.robot.seq -= 2;
        in.robot = &c.robot;
      }, R, IR::kSequence},
      // capture time going backwards, or far in the future
      {[&](TickInputs& in, CellSim& c) {
        c.cam_frame = camera_frame(c.cam_frame.stamp_ns - 50 * kMs, c.cam_seq + 1);
        in.camera = &c.cam_frame;
      }, C, IR::kStamp},
      {[&](TickInputs& in, CellSim& c) {
        c.sk_frame = skeleton_frame(c.now_ns + 50 * kMs, c.sk_seq + 1);
        in.kinect = &c.sk_frame;
        in.kinect_count = 1;
      }, K, IR::kStamp},
  };
  for (std::size_t i = 0; i < edits.size(); ++i) {
    CellSim cell;
    cell.start();
    cell.run_for(5 * kMs);
    cell.tamper = [&, i](TickInputs& in) { edits[i].apply(in, cell); };
    cell.tick();
    cell.tamper = nullptr;
    EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << "edit " << i;
    EXPECT_NE(cell.out.state.reasons & stream_reason(edits[i].stream, StreamHealth::kInvalid), 0U) << "edit " << i;
    EXPECT_GE(cell.sup.counters().invalid_records, 1U) << "edit " << i;
    // Counted under its stream and reason; the newest reason is in the safety state.
    EXPECT_EQ(cell.sup.counters().invalid_by_reason[static_cast<std::size_t>(edits[i].stream)]
                                                   [static_cast<std::size_t>(edits[i].reason)], 1U)
        << "edit " << i << " expected " << to_string(edits[i].reason);
    EXPECT_EQ(cell.out.state.invalid_reason, static_cast<std::uint8_t>(edits[i].reason)) << "edit " << i;
    EXPECT_TRUE(is_finite(cell.out.command.tcp_vel_mps)) << "edit " << i;
    // A valid record afterwards clears the stream; the recovery hold-off then applies.
    cell.run_for(50 * kMs);
    cell.run_until(kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
    EXPECT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop) << "edit " << i << " never recovered";
  }
}


TEST(Supervisor, SourceRejectionMarkersStopOnTheSameTickPerStreamAndReason_SR01) {
  // A record its source (DDS receiver, driver) rejected reaches core as a marker
  // (core::rejection_marker): every stream, every reason, stops on the tick it arrives, is
  // counted under its stream and reason, and the stream recovers with the hold-off once good
  // records follow (issue 15).
  for (std::size_t s = 0; s < kStreamCount; ++s) {
    for (std::size_t r = 1; r < kInvalidReasonCount; ++r) {
      const auto stream = static_cast<StreamId>(s);
      const auto reason = static_cast<InvalidReason>(r);
      SupervisorParams p = test_params();
      const bool external = stream == StreamId::kExternalSkeleton;
      p.streams[static_cast<std::size_t>(StreamId::kExternalSkeleton)].required = external;
      CellSim cell(p);
      cell.health = all_ok(external);
      SkeletonFrame ext{};
      std::uint64_t ext_seq = 0;
      bool inject = false;
      ObstacleFrame cam_marker{};
      SkeletonFrame sk_marker{};
      RobotState rob_marker{};
      cell.tamper = [&](TickInputs& in) {
        if (external && in.kinect != nullptr) {  // the external tracker mirrors the Kinect's frames
          ext = *in.kinect;
          ext.seq = ++ext_seq;
          in.external = &ext;
          in.external_count = 1;
        }
        if (!inject) return;
        inject = false;
        const std::int64_t rx = cell.now_ns - kMs;
        switch (stream) {
          case StreamId::kCamera:
            cam_marker = rejection_marker<ObstacleFrame>(reason, rx);
            in.camera = &cam_marker;
            break;
          case StreamId::kKinect:
            sk_marker = rejection_marker<SkeletonFrame>(reason, rx);
            in.kinect = &sk_marker;
            in.kinect_count = 1;
            break;
          case StreamId::kRobot:
            rob_marker = rejection_marker<RobotState>(reason, rx);
            in.robot = &rob_marker;
            break;
          case StreamId::kExternalSkeleton:
            sk_marker = rejection_marker<SkeletonFrame>(reason, rx);
            in.external = &sk_marker;
            in.external_count = 1;
            break;
          case StreamId::kCount:
            break;
        }
      };
      cell.start();
      cell.run_for(50 * kMs);
      ASSERT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop) << to_string(reason);
      inject = true;
      cell.tick();
      const std::string what = std::string("stream ") + std::to_string(s) + " " + to_string(reason);
      EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << what;
      EXPECT_NE(cell.out.state.reasons & stream_reason(stream, StreamHealth::kInvalid), 0U) << what;
      EXPECT_EQ(cell.out.state.invalid_reason, static_cast<std::uint8_t>(reason)) << what;
      EXPECT_EQ(cell.sup.counters().invalid_by_reason[s][r], 1U) << what;
      EXPECT_EQ(cell.sup.counters().invalid_records, 1U) << what;
      // Good records follow: recovery after the hold-off, not before.
      const std::int64_t t_bad = cell.now_ns;
      const std::int64_t back =
          cell.run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
      ASSERT_GE(back, 0) << what << " never recovered";
      EXPECT_GE(back - t_bad, p.recovery_holdoff_ns) << what;
    }
  }
}

TEST(Supervisor, ARejectedSkeletonFollowedByAGoodOneInTheSameTickStillStops_SR01) {
  // A sender that writes a bad sample and then a good one at once: both reach core in one tick,
  // the good one last. The stream is invalid for that tick all the same (stop, then the recovery
  // hold-off); before this was fixed the good record cleared it and nothing stopped (issue 15,
  // found by tests/link/test_invalid_input_processes).
  for (const StreamId stream : {StreamId::kKinect, StreamId::kExternalSkeleton}) {
    for (const bool marker : {true, false}) {  // a source's marker, or a record core rejects itself
      SupervisorParams p = test_params();
      const bool external = stream == StreamId::kExternalSkeleton;
      p.streams[static_cast<std::size_t>(StreamId::kExternalSkeleton)].required = external;
      CellSim cell(p);
      cell.health = all_ok(external);
      std::array<SkeletonFrame, 2> pair{};
      SkeletonFrame ext{};
      std::uint64_t ext_seq = 0;
      bool inject = false;
      bool injected = false;
      cell.tamper = [&](TickInputs& in) {
        if (in.kinect == nullptr) return;
        SkeletonFrame good = *in.kinect;
        if (external) {
          ext = good;
          ext.seq = ++ext_seq;
          good = ext;
          in.external = &ext;
          in.external_count = 1;
        }
        if (!inject) return;
        inject = false;
        injected = true;
        if (marker) {
          pair[0] = rejection_marker<SkeletonFrame>(InvalidReason::kNonFinite, cell.now_ns - kMs);
        } else {
          pair[0] = good;  // rejected on its content, so its sequence number is not taken
          pair[0].count = 1;
          pair[0].persons[0].joints[0].valid = 1;
          pair[0].persons[0].joints[0].pos_m.x = std::numeric_limits<double>::quiet_NaN();
        }
        pair[1] = good;
        if (external) {
          in.external = pair.data();
          in.external_count = 2;
        } else {
          in.kinect = pair.data();
          in.kinect_count = 2;
        }
      };
      cell.start();
      cell.run_for(50 * kMs);
      ASSERT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop);
      inject = true;
      const std::string what = std::string(external ? "external" : "kinect") + (marker ? " marker" : " own check");
      const std::int64_t t0 = cell.now_ns;
      while (!injected && cell.now_ns < t0 + 100 * kMs) cell.tick();
      ASSERT_TRUE(injected) << what;
      EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << what;
      EXPECT_NE(cell.out.state.reasons & stream_reason(stream, StreamHealth::kInvalid), 0U) << what;
      EXPECT_EQ(cell.sup.counters().invalid_by_reason[static_cast<std::size_t>(stream)]
                                                     [static_cast<std::size_t>(InvalidReason::kNonFinite)],
                1U)
          << what;
      const std::int64_t t_bad = cell.now_ns;
      const std::int64_t back =
          cell.run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
      ASSERT_GE(back, 0) << what << " never recovered";
      EXPECT_GE(back - t_bad, p.recovery_holdoff_ns) << what;
    }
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
  p.ssm.t_s_s = 0.25 / p.ssm.a_stop_mps2;
  CellSim cell(p);
  cell.plant.speed = 0.9;  // the robot's own programme runs at 0.9 m/s
  cell.start();
  // The robot executes the override (the plant applies speed_scale to its own programme): its
  // real speed must be the limit, not 0.9 m/s, and not a stop either.
  double fastest = 0.0;
  cell.run_for(300 * kMs, [&](const TickOutputs& o) {
    EXPECT_LE(speed(o), 0.25 + 1e-12);
    EXPECT_LE(o.command.speed_scale, 1.0);
    EXPECT_LE(cell.plant.vel.norm(), 0.25 + 1e-9) << "the robot moves faster than the limit";
    fastest = std::max(fastest, cell.plant.vel.norm());
  });
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kNormal);
  EXPECT_NEAR(fastest, 0.25, 1e-9) << "clamped to a stop instead of the limit";
  EXPECT_NEAR(cell.out.command.speed_scale, 0.25 / 0.9, 1e-9);
  // Put an obstacle in so the velocity command path (not follow-path) is exercised too.
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.9, 0.3, 0.1, 0.1);
  };
  bool velocity_path = false;
  cell.run_for(300 * kMs, [&](const TickOutputs& o) {
    EXPECT_LE(speed(o), 0.25 + 1e-12);
    EXPECT_LE(cell.plant.vel.norm(), 0.25 + 1e-9);
    velocity_path = velocity_path || o.command.command == OverrideCommand::kVelocity;
  });
  EXPECT_TRUE(velocity_path);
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

/// The oracle of SR-03 for the head scenes, written from the kinematics (not core's cap): the
/// robot's applied velocity against the person's torso (the point nearest the TCP: every
/// other joint of head_scene is at least 0.2 m off the TCP's height), the robot braking along
/// its path at a, the human closing at ISO 13855's constant speed (1.6 m/s, 2.0 below 0.5 m)
/// or, for a cell with the measured model, at its true speed v_h_true:
/// separation - S_p, S_p = v_h (T_r + |v|/a) + v_c (T_r + |v|/(2a)) + C + Z_d + Z_r.
/// 1e9 while the robot stands.
double head_scene_sp_margin(const SupervisorParams& p, const Plant& plant, const Eigen::Vector2d& torso_xy, double v_h_true) {
  const double v = plant.vel.norm();
  if (v <= 1e-3) return 1e9;
  const Eigen::Vector3d d = Eigen::Vector3d(torso_xy.x(), torso_xy.y(), 1.2) - plant.pos;
  const double sep = d.norm() - p.ssm.radius_body_m;
  const double v_c = plant.vel.dot(d.normalized());
  const double a = p.ssm.a_stop_mps2;
  const double v_h = p.ssm.human_speed == HumanSpeedModel::kMeasured ? v_h_true
                     : sep < p.ssm.v_h_near_distance_m                ? p.ssm.v_h_near_mps
                                                                       : p.ssm.v_h_constant_mps;
  const double sp = v_h * (p.ssm.t_r_s + v / a) + v_c * (p.ssm.t_r_s + v / (2.0 * a)) + p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m;
  return sep - sp;
}

TEST(Supervisor, HeadApproachingWithDiAboveFRetreats_SR04) {
  // The shipped defaults (v0 = 0.2 m/s): a head closing at 1 m/s gets s ~ 1, a real retreat.
  // The strategy on its own: SSM on the tracker's measured speed from the first frame (with the
  // constant 2 m/s the robot would be stopped by SSM before the head's DI is ever seen).
  // Geometry: the head appears 1.2 m ahead (outside rho) so that its track has converged when it
  // enters rho; the retreat starts about 0.9 m from it. Retreating at V from a human closing at
  // v_h needs S_p = v_h (T_r + V/a) - V (T_r + V/(2a)) + C + Z_d + Z_r (S_p braking along the
  // path; the human keeps closing while the robot brakes): from the head's first frame at 0.75 m
  // (the earlier geometry) the hold for the head in the movement area lasted until ~0.5 m, where
  // no retreat speed fits, and the retreat was honestly limited to 0.
  SupervisorParams p = test_params();
  ASSERT_DOUBLE_EQ(p.strategy.head_v0_mps, 0.2);
  p.ssm.human_speed = HumanSpeedModel::kMeasured;
  p.ssm.new_track_ns = 0;
  CellSim cell(p);
  cell.start();
  cell.run_for(300 * kMs);  // robot up to speed along +x
  ASSERT_GT(cell.plant.vel.x(), 0.4);
  const std::int64_t t0 = cell.now_ns;
  const double x0 = cell.plant.pos.x() + 1.2;
  auto head_x = [t0, x0](std::int64_t t) { return x0 - 1.0 * static_cast<double>(t - t0) * 1e-9; };
  head_scene(cell, [head_x](std::int64_t t) { return Eigen::Vector2d(head_x(t), 0.0); });
  double worst = 1e9;  // the truth's separation - S_p over every moving tick
  auto judge = [&] { worst = std::min(worst, head_scene_sp_margin(p, cell.plant, {head_x(cell.now_ns), 0.0}, 1.0)); };
  const std::int64_t retreat = cell.run_until(800 * kMs, [&](const TickOutputs& o) {
    judge();
    return o.state.mode == SafetyMode::kHeadRetreat;
  });
  ASSERT_GE(retreat, 0);
  const double retreat_gap = head_x(cell.now_ns) - cell.plant.pos.x();
  EXPECT_GT(cell.out.state.danger_index_mps, p.danger.f_head_mps);
  EXPECT_EQ(cell.out.state.dominant_class, ObstacleClass::kHumanHead);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonHeadDanger));
  // The head's Kalman velocity converges within a few frames; the retreat speed follows it.
  const std::int64_t back = cell.run_until(300 * kMs, [&](const TickOutputs& o) {
    judge();
    return o.command.tcp_vel_mps.x < -0.05;
  });
  EXPECT_GE(back, 0) << "never moved back along -r";
  cell.run_for(200 * kMs, [&](const TickOutputs&) { judge(); });
  std::printf("[measure] head retreat from a head closing at 1 m/s: started %.3f m from the torso, worst S - S_p %.3f m\n",
              retreat_gap, worst);
  EXPECT_GE(worst, 0.0) << "the robot moved inside S_p of the approaching person";
}

TEST(Supervisor, DefaultHeadRetreatMovesAwayFromTheHead_SR04) {
  // v0 in m/s (SPEC §7): with the default 0.2 m/s a head closing at 0.4 m/s gets s ~ 0.95 of the
  // programme speed, a head at v0 half of it; the retreat increases the distance to the head.
  // Geometry (shipped defaults, ISO 13855's constant 1.6 / 2.0 m/s): the head appears 1.2 m
  // ahead, outside rho, and its retreat starts near rho, where S_p braking along the path
  // leaves the retreat room: S_p(V) = 1.6 (T_r + V/a) - V (T_r + V/(2a)) + C + Z_d + Z_r is
  // 0.54 m at V = 0.46 m/s (+ ~0.07 m of Z_d's unpredicted motion), the separation at the
  // retreat's start 0.87 - 0.15 = 0.72 m. From 0.75 m (the earlier geometry) the retreat
  // started 0.37 m from the head, where no motion at all fits S_p (0.27 m at V = 0 > 0.22 m).
  const SupervisorParams p = test_params();
  EXPECT_NEAR(head_retreat_scale(0.2, p.strategy.head_v0_mps, p.strategy.head_k_shape), 0.5, 1e-12);
  EXPECT_GT(head_retreat_scale(0.4, p.strategy.head_v0_mps, p.strategy.head_k_shape), 0.95);
  CellSim cell(p);
  cell.start();
  cell.run_for(300 * kMs);
  const std::int64_t t0 = cell.now_ns;
  const double x0 = cell.plant.pos.x() + 1.2;
  auto head_x = [t0, x0](std::int64_t t) { return x0 - 0.4 * static_cast<double>(t - t0) * 1e-9; };
  head_scene(cell, [head_x](std::int64_t t) { return Eigen::Vector2d(head_x(t), 0.0); });
  double worst = 1e9;
  auto judge = [&] { worst = std::min(worst, head_scene_sp_margin(p, cell.plant, {head_x(cell.now_ns), 0.0}, 0.4)); };
  const std::int64_t retreat = cell.run_until(2 * kSec, [&](const TickOutputs& o) {
    judge();
    return o.state.mode == SafetyMode::kHeadRetreat;
  });
  ASSERT_GE(retreat, 0);
  const double retreat_gap = head_x(cell.now_ns) - cell.plant.pos.x();
  double moved_away = 0.0;
  double fastest_away = 0.0;
  cell.run_for(150 * kMs, [&](const TickOutputs& o) {
    judge();
    if (o.state.mode != SafetyMode::kHeadRetreat) return;
    const Eigen::Vector3d away = (cell.plant.pos - Eigen::Vector3d(head_x(cell.now_ns), 0.0, 1.2)).normalized();
    moved_away = std::max(moved_away, to_eigen(o.command.tcp_vel_mps).dot(away));
    fastest_away = std::max(fastest_away, speed(o));
  });
  std::printf("[measure] head retreat from a head closing at 0.4 m/s: started %.3f m from the torso, fastest away %.3f m/s, worst S - S_p %.3f m\n",
              retreat_gap, moved_away, worst);
  EXPECT_GT(moved_away, 0.1) << "the default retreat is a stop in disguise";
  EXPECT_LE(fastest_away, cell.plant.speed + 1e-9);
  EXPECT_GE(worst, 0.0) << "the robot moved inside S_p of the approaching person";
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
  // The strategy on its own: SSM with the measured human speed (the arm is still: v_h = k sigma_v).
  // Under ISO 13855's constant 1.6 m/s, S_p braking along the path caps the closing speed
  // below F_h = 0.25 m/s from 0.81 m of the arm (1.6 (T_r + 0.5/a) + 0.25 (T_r + 0.5/(2a)) +
  // C + Z_d + Z_r + the T_r shift, at the programme's 0.5 m/s): the arm's DI never exceeds F_h
  // within rho and SSM, not the arm strategy, slides the robot around it (SSM then holds it
  // short of the target's final approach, straight at the arm).
  SupervisorParams sp = test_params();
  sp.ssm.human_speed = HumanSpeedModel::kMeasured;
  CellSim cell(sp);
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
  double worst = 1e9;  // the truth's separation - S_p (measured model: the still arm's v_h = 0)
  const Box2 arm_box = footprint(arm);
  const std::int64_t reached = cell.run_until(15 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector2d tcp(cell.plant.pos.x(), cell.plant.pos.y());
    EXPECT_FALSE(contains(arm_box, tcp)) << "TCP entered the arm's footprint";
    const double v = cell.plant.vel.norm();
    if (v > 1e-3) {
      // The forearm elbow (ax, 0.55, 1.25) - hand (ax, 0.08, 1.2), the SSM's arm radius.
      const Eigen::Vector3d e(ax, 0.55, 1.25);
      const Eigen::Vector3d h(ax, 0.08, 1.2);
      const double t = std::clamp((cell.plant.pos - e).dot(h - e) / (h - e).squaredNorm(), 0.0, 1.0);
      const Eigen::Vector3d d = e + t * (h - e) - cell.plant.pos;
      const double sep = d.norm() - sp.ssm.radius_arm_m;
      const double v_c = cell.plant.vel.dot(d.normalized());
      const double s_p = v_c * (sp.ssm.t_r_s + v / (2.0 * sp.ssm.a_stop_mps2)) + sp.ssm.c_m + sp.ssm.z_d_m + sp.ssm.z_r_m;
      worst = std::min(worst, sep - s_p);
    }
    deflected = deflected || o.state.mode == SafetyMode::kArmDeflect;
    replanned = replanned || o.state.mode == SafetyMode::kReplan;
    max_speed = std::max(max_speed, speed(o));
    return (cell.plant.pos - cell.plant.target).norm() < 0.01;
  });
  EXPECT_TRUE(deflected);
  EXPECT_TRUE(replanned);
  EXPECT_GE(reached, 0) << "never reached the original target; at " << cell.plant.pos.transpose();
  EXPECT_LE(max_speed, test_params().limits.max_tcp_speed_mps);
  EXPECT_GE(worst, 0.0) << "moved inside S_p of the arm";
  std::printf("[measure] arm deflection then re-plan: worst S - S_p %.3f m (truth, measured model)\n", worst);
}

// ---- SR-03: SSM --------------------------------------------------------------------------------

TEST(Supervisor, SpeedTowardsAMovingHumanFitsTheProtectiveDistance_SR03) {
  // A person walking towards the path (Kinect only: the case that fails towards human). The
  // oracle is written here: closing speed v of the TCP towards the torso => separation >= S_p(v)
  // with the constant ISO 13855 speed, T_s = v / a.
  const SupervisorParams p = test_params();
  CellSim cell(p);
  const std::int64_t t0 = cell.now_ns;
  auto torso = [t0](std::int64_t t) {
    return Eigen::Vector3d(1.6 - 0.3 * static_cast<double>(t - t0) * 1e-9, 0.05, 1.2);
  };
  cell.kinect_scene = [torso](SkeletonFrame& f, std::int64_t t) {
    f.count = 1;
    f.persons[0] = Person{};
    const Eigen::Vector3d q = torso(t);
    f.persons[0].joints[kTorsoJ] = joint_at(q.x(), q.y(), q.z());
  };
  cell.start();
  bool capped = false;
  const double a = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
  cell.run_for(3 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector3d tcp = to_eigen(cell.robot.tcp_pos_m);
    const Eigen::Vector3d human = torso(cell.now_ns - kMs);
    const double sep = (human - tcp).norm() - p.ssm.radius_body_m;
    const double closing = to_eigen(o.command.tcp_vel_mps).dot((human - tcp).normalized());
    const double v_h = sep < p.ssm.v_h_near_distance_m ? p.ssm.v_h_near_mps : p.ssm.v_h_constant_mps;
    if (closing > 1e-9 && o.command.command != OverrideCommand::kStop) {
      const double sp = v_h * (p.ssm.t_r_s + closing / a) + closing * p.ssm.t_r_s + closing * closing / (2.0 * a) +
                        p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m;
      EXPECT_GE(sep, sp) << "closing " << closing << " m/s at " << sep << " m";
    }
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

TEST(Supervisor, KinectOnlyHazardStartsWhenTheBodySurfaceIsWithinRho_SR04) {
  // The danger signal of a person only the Kinect sees (SPEC §6): a body part within rho of the
  // TCP. The camera measures a blob's edge; the Kinect gives joint centres, so the part's
  // surface is the centre minus its ssm radius. Oracle (geometry, here): a scripted joint moving
  // at constant velocity towards the path (whatever the robot does, holds included, the surface
  // crosses rho); at every tick the hazard (kReasonHumanUnseenByCamera) holds exactly when
  // |joint - TCP|_xy - radius <= rho, away from the boundary by a few millimetres.
  struct Case {
    const char* what;
    JointId joint;
    Eigen::Vector3d at;
    double radius_m;
  };
  const SupervisorParams base = test_params();
  for (const Case& c : {Case{"head", JointId::kHead, {1.6, 0.6, 1.6}, base.ssm.radius_head_m},
                        Case{"hand", JointId::kHandRight, {1.6, 0.6, 1.2}, base.ssm.radius_arm_m}}) {
    SCOPED_TRACE(c.what);
    SupervisorParams p = base;
    // SSM on the measured joint speed: the robot keeps moving until the part is a danger.
    p.ssm.human_speed = HumanSpeedModel::kMeasured;
    p.ssm.new_track_ns = 0;
    ASSERT_GT(c.radius_m, 0.02);
    CellSim cell(p);
    const std::int64_t t0 = cell.now_ns;
    auto where = [c, t0](std::int64_t t) {
      return Eigen::Vector3d(c.at + Eigen::Vector3d(-0.15, 0.0, 0.0) * (static_cast<double>(t - t0) * 1e-9));
    };
    cell.kinect_scene = [c, where](SkeletonFrame& f, std::int64_t t) {
      const Eigen::Vector3d q = where(t);
      f.count = 1;
      f.persons[0] = Person{};
      f.persons[0].joints[static_cast<std::size_t>(c.joint)] = joint_at(q.x(), q.y(), q.z());
    };
    cell.start();
    const double rho = p.danger.rho_m;
    const double eps = 3e-3;  // > the TCP's travel in one tick (0.5 mm) and the estimate's error
    int outside = 0;
    int inside = 0;
    int centre_outside_surface_inside = 0;
    cell.run_for(4 * kSec, [&](const TickOutputs& o) {
      const Eigen::Vector2d tcp(cell.robot.tcp_pos_m.x, cell.robot.tcp_pos_m.y);
      const double centre = (where(cell.now_ns - kMs).head<2>() - tcp).norm();  // at the tick's time
      const double surface = centre - c.radius_m;
      const bool hazard = bits(o.state.reasons, kReasonHumanUnseenByCamera);
      if (surface > rho + eps) {
        ++outside;
        EXPECT_FALSE(hazard) << "surface " << surface << " m outside rho";
      } else if (surface < rho - eps) {
        ++inside;
        EXPECT_TRUE(hazard) << "surface " << surface << " m within rho (centre " << centre << " m)";
        if (hazard && centre > rho + eps) ++centre_outside_surface_inside;
      }
    });
    EXPECT_GT(outside, 100);
    EXPECT_GT(inside, 100);
    // The ticks a centre test would miss: the TCP crossed the band rho < centre < rho + radius.
    EXPECT_GT(centre_outside_surface_inside, 0);
  }
}

TEST(Supervisor, KinectOnlyHazardTakesTheHighestPartWithinRhoNotTheNearestJoint_SR04) {
  // A person only the Kinect sees, a hand nearer the robot than the head (both at rest beside
  // the path, off the movement area): once the head's surface is within rho the danger is the
  // head's (head > arm > body, as a camera blob is classed), so the head strategy acts on the
  // robot closing in on it (DI > F). Oracle (geometry, here): no head danger while the head's
  // surface is beyond rho; the head danger within two frames of its surface crossing rho.
  SupervisorParams p = test_params();
  p.ssm.human_speed = HumanSpeedModel::kMeasured;  // SSM on the (resting) joints' measured speed
  p.ssm.new_track_ns = 0;
  const Eigen::Vector3d head(1.6, 0.6, 1.6);
  const Eigen::Vector3d hand(1.3, 0.5, 1.2);
  CellSim cell(p);
  cell.kinect_scene = [head, hand](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[kHeadJ] = joint_at(head.x(), head.y(), head.z());
    f.persons[0].joints[static_cast<std::size_t>(JointId::kHandRight)] = joint_at(hand.x(), hand.y(), hand.z());
  };
  cell.start();
  const double rho = p.danger.rho_m;
  std::int64_t crossed = -1;
  std::int64_t head_danger = -1;
  cell.run_for(3 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector3d tcp = to_eigen(cell.robot.tcp_pos_m);
    ASSERT_LT((hand - tcp).norm(), (head - tcp).norm()) << "the hand is the nearest joint throughout";
    const double head_surface = (head - tcp).head<2>().norm() - p.ssm.radius_head_m;
    const bool danger = bits(o.state.reasons, kReasonHeadDanger);
    if (head_surface > rho + 3e-3) {
      EXPECT_FALSE(danger) << "head surface " << head_surface << " m beyond rho";
    } else if (crossed < 0) {
      crossed = cell.now_ns;
    }
    if (danger && head_danger < 0) head_danger = cell.now_ns;
  });
  ASSERT_GE(crossed, 0) << "the robot never brought the head within rho";
  ASSERT_GE(head_danger, 0) << "the head within rho never became the danger (classed by the nearer hand)";
  EXPECT_LE(head_danger - crossed, 2 * cell.frame_period_ns);
  EXPECT_EQ(cell.out.state.dominant_class, ObstacleClass::kHumanHead);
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

  // Arm over obstacle: a person beside the path reaches in (arm class, DI > F_h on a path that
  // runs into it) while a box sits within rho on the other side: the arm deflection wins the
  // mode, and the box's "no approach" constraint still binds the deflected velocity.
  SupervisorParams p = test_params();
  p.ssm.human_speed = HumanSpeedModel::kMeasured;  // let the robot close on the arm at all
  CellSim arm(p);
  arm.plant.target = {1.4, 0.0, 1.2};
  arm.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    Person& q = f.persons[0];
    q = Person{};
    q.joints[kHeadJ] = joint_at(0.9, 1.3, 1.6);
    q.joints[static_cast<std::size_t>(JointId::kElbowRight)] = joint_at(0.9, 0.7, 1.25);
    q.joints[static_cast<std::size_t>(JointId::kHandRight)] = joint_at(0.9, 0.35, 1.2);
  };
  const Obstacle box = obstacle_at(0.5, -0.45, 0.2, 0.2);
  arm.camera_scene = [box](ObstacleFrame& f, std::int64_t) {
    f.count = 3;
    f.obstacles[0] = obstacle_at(0.9, 0.6, 0.12, 0.7);   // forearm and hand
    f.obstacles[1] = obstacle_at(0.9, 1.3, 0.25, 0.25);  // head, far beside the path
    f.obstacles[2] = box;
  };
  arm.start();
  bool deflect_with_box = false;
  arm.run_for(2 * kSec, [&](const TickOutputs& o) {
    const Eigen::Vector2d tcp(arm.plant.pos.x(), arm.plant.pos.y());
    const bool box_in_rho = distance(footprint(box), tcp) <= p.danger.rho_m;
    if (o.state.mode == SafetyMode::kArmDeflect && box_in_rho) {
      deflect_with_box = true;
      EXPECT_EQ(o.state.dominant_class, ObstacleClass::kHumanArm);
      EXPECT_TRUE(bits(o.state.reasons, kReasonObstacle | kReasonArmDanger));
      const Eigen::Vector2d a = (Eigen::Vector2d(0.5, -0.45) - tcp).normalized();
      EXPECT_LE(o.command.tcp_vel_mps.x * a.x() + o.command.tcp_vel_mps.y * a.y(), 1e-9);
    }
  });
  EXPECT_TRUE(deflect_with_box) << "arm deflection never ran beside the box";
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
