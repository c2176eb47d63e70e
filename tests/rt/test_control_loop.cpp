// The control loop's tick in simulated time: what it hands core (newest camera frame, skeleton
// frames in order up to the per-tick capacity, newest robot state), the output ring, the final
// operator stop, loop faults reaching the supervisor (SR-08 overrun, SR-07 allocation), the
// event ring and its spdlog logger, and the wiring checks of init().
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <cellguard/rt/loop_logger.hpp>
#include <cellguard/rt/record_format.hpp>
#include <string>
#include <vector>

#include "rt_fixtures.hpp"

namespace {

using namespace rttest;

/// Pops every record-ring slot, returns (kind, seq) of each input record plus tick entries.
struct Drained {
  std::vector<std::uint64_t> camera_seqs, kinect_seqs, robot_seqs;
  std::vector<rt::record::TickEntry> ticks;
};
Drained drain_all(rt::RecordRing& ring) {
  Drained d;
  while (ring.try_consume([&d](const rt::record::RecordSlot& s) {
    using rt::record::EntryKind;
    switch (s.kind) {
      case EntryKind::kCamera: {
        core::ObstacleFrame f;
        ASSERT_TRUE(rt::record::decode(s.payload.data(), s.size, f));
        d.camera_seqs.push_back(f.seq);
        break;
      }
      case EntryKind::kKinect: {
        core::SkeletonFrame f;
        ASSERT_TRUE(rt::record::decode(s.payload.data(), s.size, f));
        d.kinect_seqs.push_back(f.seq);
        break;
      }
      case EntryKind::kRobot: {
        core::RobotState r;
        ASSERT_TRUE(rt::record::decode(s.payload.data(), s.size, r));
        d.robot_seqs.push_back(r.seq);
        break;
      }
      case EntryKind::kTick: {
        rt::record::TickEntry t;
        ASSERT_TRUE(rt::record::decode_plain(s.payload.data(), s.size, t));
        d.ticks.push_back(t);
        break;
      }
      default:
        break;
    }
  })) {
  }
  return d;
}

core::ObstacleFrame cam(std::uint64_t seq, std::int64_t stamp) {
  core::ObstacleFrame f;
  f.seq = seq;
  f.stamp_ns = stamp;
  f.threshold = 40.0;
  return f;
}
core::SkeletonFrame sk(std::uint64_t seq, std::int64_t stamp) {
  core::SkeletonFrame f;
  f.seq = seq;
  f.stamp_ns = stamp;
  return f;
}

TEST(ControlLoop, HandsCoreTheNewestCameraFrameAllSkeletonsInOrderAndTheNewestRobotState) {
  Rig rig;
  ASSERT_TRUE(rig.init(/*with_record=*/true).ok());
  const std::int64_t now = rig.clock.now_ns();
  for (std::uint64_t i = 1; i <= 3; ++i) rig.camera->try_push(cam(i, now - static_cast<std::int64_t>(10 - i) * kMs));
  for (std::uint64_t i = 1; i <= 3; ++i) rig.kinect->try_push(sk(i, now - static_cast<std::int64_t>(10 - i) * kMs));
  for (int i = 0; i < 5; ++i) rig.robot->try_push(rig.plant.state(now - (5 - i) * kMs));
  rig.runner->run_ticks(1);
  Drained d = drain_all(*rig.record);
  EXPECT_EQ(d.camera_seqs, (std::vector<std::uint64_t>{3}));
  EXPECT_EQ(d.kinect_seqs, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(d.robot_seqs, (std::vector<std::uint64_t>{5}));
  ASSERT_EQ(d.ticks.size(), 1U);
  EXPECT_EQ(d.ticks[0].n_kinect, 3U);
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_EQ(st.streams[0].superseded, 2U);
  EXPECT_EQ(st.streams[2].superseded, 4U);
  EXPECT_EQ(st.streams[1].consumed, 3U);
}

TEST(ControlLoop, SkeletonBacklogBeyondCapacityKeepsTheNewestFramesInOrder) {
  Rig rig;
  ASSERT_TRUE(rig.init(true).ok());
  const std::int64_t now = rig.clock.now_ns();
  for (std::uint64_t i = 1; i <= 7; ++i) rig.kinect->try_push(sk(i, now - static_cast<std::int64_t>(20 - i) * kMs));
  rig.runner->run_ticks(1);
  Drained d = drain_all(*rig.record);
  EXPECT_EQ(d.kinect_seqs, (std::vector<std::uint64_t>{4, 5, 6, 7}));
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_EQ(st.streams[1].skipped, 3U);
  static_assert(core::kMaxSkeletonFramesPerTick == 4);
}

TEST(ControlLoop, LatestValueChannelsFeedCameraAndRobot) {
  Rig rig;
  auto cam_ch = std::make_unique<rt::CameraChannel>();
  auto rob_ch = std::make_unique<rt::RobotChannel>();
  auto record = std::make_unique<rt::RecordRing>();
  rt::LoopInputs in;
  in.camera_latest = cam_ch.get();
  in.kinect = rig.kinect.get();
  in.robot_latest = rob_ch.get();
  rt::LoopOutputs o;
  o.outputs = rig.outputs.get();
  o.record = record.get();
  ASSERT_TRUE(rig.loop->init(rig.sp, rig.lp, in, o).ok());
  rt::LoopRunner runner(*rig.loop, rig.lp, rig.clock);
  const std::int64_t now = rig.clock.now_ns();
  cam_ch->write(cam(1, now - 5 * kMs));
  cam_ch->write(cam(2, now - 4 * kMs));
  rob_ch->write(rig.plant.state(now));
  runner.run_ticks(1);
  runner.run_ticks(1);  // nothing new: nothing handed to core
  Drained d = drain_all(*record);
  EXPECT_EQ(d.camera_seqs, (std::vector<std::uint64_t>{2}));
  EXPECT_EQ(d.robot_seqs, (std::vector<std::uint64_t>{1}));
  ASSERT_EQ(d.ticks.size(), 2U);
  EXPECT_EQ(d.ticks[1].n_camera + d.ticks[1].n_robot, 0);
}

TEST(ControlLoop, OutputRingFullCountsDropsAndLogsOncePerBurst) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  // Nobody drains the output ring (publisher stuck).
  for (std::size_t i = 0; i < rt::kOutputRingCapacity + 10; ++i) {
    rig.produce();
    rig.runner->run_ticks(1);
  }
  EXPECT_EQ(rig.outputs->dropped(), 10U);
  EXPECT_EQ(rig.loop->ring_drops().outputs, 10U);
  rt::LoopEvent e;
  int drop_events = 0;
  while (rig.events->try_pop(e)) drop_events += e.kind == rt::LoopEventKind::kOutputDropped ? 1 : 0;
  EXPECT_EQ(drop_events, 1);
}

/// Counts wake-ups and checks that each comes with a record already in the ring.
struct CountingNotifier final : rt::OutputNotifier {
  rt::OutputRing* ring{nullptr};
  std::size_t calls{0};
  std::size_t calls_with_empty_ring{0};
  void outputs_ready() noexcept override {
    ++calls;
    if (ring->read_available() == 0) ++calls_with_empty_ring;
  }
};

TEST(ControlLoop, NotifiesThePublisherAfterEveryPushedOutputAndNotForDrops) {
  Rig rig;
  CountingNotifier n;
  n.ring = rig.outputs.get();
  ASSERT_TRUE(rig.init(false, &n).ok());
  for (int i = 0; i < 5; ++i) {
    rig.produce();
    rig.runner->run_ticks(1);
  }
  EXPECT_EQ(n.calls, 5U);
  EXPECT_EQ(n.calls_with_empty_ring, 0U);  // the record is visible before the wake-up
  // Fill the ring: drops are not announced (nothing new to publish).
  for (std::size_t i = 0; i < rt::kOutputRingCapacity + 3; ++i) {
    rig.produce();
    rig.runner->run_ticks(1);
  }
  EXPECT_EQ(rig.outputs->dropped(), 8U);
  EXPECT_EQ(n.calls, rt::kOutputRingCapacity);
}

TEST(ControlLoop, FinalStopIsAProtectiveStopWithTheOperatorReasonAndIsReportedSent) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  EXPECT_FALSE(rig.loop->final_stop_sent());
  rig.loop->request_final_stop();
  rig.step();
  EXPECT_EQ(rig.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_NE(rig.out.state.reasons & core::kReasonOperatorStop, 0U);
  EXPECT_EQ(rig.out.command.command, core::OverrideCommand::kStop);
  EXPECT_EQ(rig.out.command.speed_scale, 0.0);
  EXPECT_TRUE(rig.loop->final_stop_sent());
  rig.run_for(50 * kMs);
  EXPECT_EQ(rig.out.state.mode, SafetyMode::kProtectiveStop) << "the final stop holds";
  bool requested = false, sent = false;
  rt::LoopEvent e;
  while (rig.events->try_pop(e)) {
    requested = requested || e.kind == rt::LoopEventKind::kFinalStopRequested;
    sent = sent || e.kind == rt::LoopEventKind::kFinalStopSent;
  }
  EXPECT_TRUE(requested);
  EXPECT_TRUE(sent);
}

TEST(ControlLoop, FinalStopIsOnlySentOnceItIsReallyInTheOutputRing) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  for (std::size_t i = 0; i < rt::kOutputRingCapacity; ++i) {  // fill the ring, no consumer
    rig.produce();
    rig.runner->run_ticks(1);
  }
  rig.loop->request_final_stop();
  rig.produce();
  rig.runner->run_ticks(1);
  EXPECT_FALSE(rig.loop->final_stop_sent()) << "the stop could not be handed over";
  core::TickOutputs o;
  ASSERT_TRUE(rig.outputs->try_pop(o));  // the publisher frees one slot
  rig.produce();
  rig.runner->run_ticks(1);
  EXPECT_TRUE(rig.loop->final_stop_sent());
}

TEST(ControlLoop, RepeatedOverrunsReachTheSupervisorAsAProtectiveStop_SR08) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  // Each tick now takes 2.5 periods: its end passes two releases (2 misses per tick).
  rig.hooked.after = [&rig](rt::TickContext&) { rig.clock.advance(2 * kMs + kMs / 2); };
  const std::int64_t t =
      rig.run_until(kSec, [](const core::TickOutputs& o) { return has(o.state.reasons, core::kReasonLoopOverrun); });
  ASSERT_GE(t, 0);
  EXPECT_EQ(rig.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_EQ(rig.runner->evidence().counters.overrun_faults.load(), 1U);
  // Bound 10 misses at 2 per tick: the fault is raised after the 5th slow tick, seen on the 6th.
  EXPECT_LE(rig.runner->evidence().counters.deadline_misses.load(), 6U);
  rig.hooked.after = nullptr;
  EXPECT_GE(rig.run_until(2 * kSec, [](const core::TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; }),
            0)
      << "recovers once the loop is on time again";
}

TEST(ControlLoop, AllocationOnTheLoopThreadIsAProtectiveStop_SR07) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.run_for(50 * kMs);
  EXPECT_EQ(rig.runner->evidence().counters.heap_allocations.load(), 0U)
      << "the loop itself must not allocate";
  rig.hooked.after = [](rt::TickContext&) { std::string s(100, 'x'); (void)s; };
  rig.step();
  rig.hooked.after = nullptr;
  rig.step();
  EXPECT_EQ(rig.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_NE(rig.out.state.reasons & core::kReasonAllocation, 0U);
}

TEST(ControlLoop, StageTimesAreRecordedEveryTick) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.run_for(20 * kMs);
  const auto& ev = rig.runner->evidence();
  for (const rt::Stage s : {rt::Stage::kReadInputs, rt::Stage::kCoreStep, rt::Stage::kHandoff, rt::Stage::kTickTotal,
                            rt::Stage::kWakeLatency}) {
    EXPECT_EQ(ev.stage(s).count(), ev.counters.ticks.load()) << rt::to_string(s);
  }
}

TEST(ControlLoopLogger, StateChangesAndFaultsReachSpdlogThroughTheRing) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.camera_on = false;
  rig.run_for(200 * kMs);
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256);
  auto logger = std::make_shared<spdlog::logger>("rt-test", sink);
  rt::LoopLogger ll(*rig.events, logger);
  EXPECT_GT(ll.drain(), 3U);
  std::string all;
  for (const auto& line : sink->last_formatted()) all += line;
  EXPECT_NE(all.find("control loop started"), std::string::npos) << all;
  EXPECT_NE(all.find("mode protective_stop -> "), std::string::npos) << all;
  EXPECT_NE(all.find("stream camera ok -> stale"), std::string::npos) << all;
  EXPECT_NE(all.find("-> protective_stop (camera_stale"), std::string::npos) << all;
}

TEST(ControlLoopLogger, ReportsLostEvents) {
  auto ring = std::make_unique<rt::EventRing>();
  for (std::size_t i = 0; i < rt::kEventRingCapacity + 5; ++i) ring->try_push(rt::LoopEvent{});
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1024);
  auto logger = std::make_shared<spdlog::logger>("rt-test2", sink);
  rt::LoopLogger ll(*ring, logger);
  ll.drain();
  std::string all;
  for (const auto& line : sink->last_formatted()) all += line;
  EXPECT_NE(all.find("5 loop events lost"), std::string::npos) << all;
  EXPECT_EQ(ll.dropped_reported(), 5U);
}

TEST(ControlLoopInit, WiringAndParameterErrorsNameTheKey) {
  Rig rig;
  rt::LoopInputs in;
  in.camera = rig.camera.get();
  in.kinect = rig.kinect.get();
  in.robot = rig.robot.get();
  rt::LoopOutputs o;
  o.outputs = rig.outputs.get();
  {
    rt::ControlLoop l;
    rt::LoopParams lp = rig.lp;
    lp.period_ns = 2 * kMs;
    EXPECT_STREQ(l.init(rig.sp, lp, in, o).field, "loop.period_ms");
  }
  {
    rt::ControlLoop l;
    core::SupervisorParams sp = rig.sp;
    sp.danger.rho_m = -1.0;
    EXPECT_STREQ(l.init(sp, rig.lp, in, o).field, "danger.rho_m");
  }
  {
    rt::ControlLoop l;
    rt::LoopOutputs none;
    EXPECT_STREQ(l.init(rig.sp, rig.lp, in, none).field, "wiring.outputs");
  }
  {
    rt::ControlLoop l;
    auto ch = std::make_unique<rt::CameraChannel>();
    rt::LoopInputs both = in;
    both.camera_latest = ch.get();
    EXPECT_STREQ(l.init(rig.sp, rig.lp, both, o).field, "wiring.camera");
  }
  {
    rt::ControlLoop l;
    rt::LoopParams lp = rig.lp;
    lp.priority = 0;
    EXPECT_STREQ(l.init(rig.sp, lp, in, o).field, "loop.priority");
  }
}

TEST(ControlLoopInit, AnUninitialisedLoopOutputsNothing) {
  Rig rig;
  rt::ControlLoop l;  // init() never called / failed
  rt::LoopRunner runner(l, rig.lp, rig.clock);
  runner.run_ticks(5);
  EXPECT_EQ(rig.outputs->size_approx(), 0U);
  rt::LoopStatus st;
  EXPECT_FALSE(l.read_status(st));
}

}  // namespace
