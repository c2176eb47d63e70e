// Watchdogs (SR-01): per-stream maximum age, frozen (sequence/capture time not advancing),
// ordering, driver heartbeats — first as units, then through the real ControlLoop and core
// Supervisor in simulated time: stale, frozen, invalid and silent streams force a protective
// stop within the stream's timeout plus two loop periods, and the loop recovers when fresh data
// returns.
#include <gtest/gtest.h>

#include <cellguard/rt/watchdog.hpp>

#include "rt_fixtures.hpp"

namespace {

using namespace rttest;
using rt::HeartbeatVerdict;
using rt::RecordVerdict;
using rt::StreamWatchdog;

rt::StreamWatchdogConfig cfg(std::int64_t max_age = 100 * kMs) {
  rt::StreamWatchdogConfig c;
  c.enabled = true;
  c.max_age_ns = max_age;
  c.future_tolerance_ns = 5 * kMs;
  return c;
}

// ---- units ------------------------------------------------------------------------------------

TEST(StreamWatchdog, DisabledMissingOkStale) {
  StreamWatchdog w;
  w.configure({});
  EXPECT_EQ(w.evaluate(0), StreamHealth::kDisabled);
  w.configure(cfg());
  EXPECT_EQ(w.evaluate(kSec), StreamHealth::kMissing);
  EXPECT_EQ(w.observe(1, kSec, kSec), RecordVerdict::kFresh);
  EXPECT_EQ(w.evaluate(kSec + 100 * kMs), StreamHealth::kOk) << "exactly max_age is still fresh";
  EXPECT_EQ(w.evaluate(kSec + 100 * kMs + 1), StreamHealth::kStale);
  EXPECT_EQ(w.observe(2, kSec + 150 * kMs, kSec + 150 * kMs), RecordVerdict::kFresh);
  EXPECT_EQ(w.evaluate(kSec + 160 * kMs), StreamHealth::kOk) << "recovered by a fresh record";
}

TEST(StreamWatchdog, DuplicateAndStuckStampAreFrozenUntilFreshData) {
  StreamWatchdog w;
  w.configure(cfg());
  EXPECT_EQ(w.observe(5, kSec, kSec), RecordVerdict::kFresh);
  EXPECT_EQ(w.observe(5, kSec, kSec), RecordVerdict::kDuplicate);
  EXPECT_EQ(w.evaluate(kSec + kMs), StreamHealth::kFrozen);
  EXPECT_EQ(w.observe(6, kSec, kSec), RecordVerdict::kStampStuck);
  EXPECT_EQ(w.evaluate(kSec + kMs), StreamHealth::kFrozen);
  EXPECT_EQ(w.observe(7, kSec + 33 * kMs, kSec + 33 * kMs), RecordVerdict::kFresh);
  EXPECT_EQ(w.evaluate(kSec + 34 * kMs), StreamHealth::kOk);
  EXPECT_EQ(w.counters().duplicates, 1U);
  EXPECT_EQ(w.counters().stamp_stuck, 1U);
}

TEST(StreamWatchdog, BackwardsSequenceOrTimeIsInvalidUntilItAdvancesPastTheNewest) {
  StreamWatchdog w;
  w.configure(cfg());
  w.observe(10, kSec, kSec);
  EXPECT_EQ(w.observe(3, kSec + kMs, kSec + kMs), RecordVerdict::kOutOfOrder) << "sequence restarted";
  EXPECT_EQ(w.evaluate(kSec + 2 * kMs), StreamHealth::kInvalid);
  EXPECT_EQ(w.observe(11, kSec - kMs, kSec - kMs), RecordVerdict::kOutOfOrder) << "capture time went back";
  EXPECT_EQ(w.observe(11, kSec + 3 * kMs, kSec + 3 * kMs), RecordVerdict::kFresh);
  EXPECT_EQ(w.evaluate(kSec + 4 * kMs), StreamHealth::kOk);
  EXPECT_EQ(w.counters().out_of_order, 2U);
}

TEST(StreamWatchdog, StampInTheFutureIsInvalid) {
  StreamWatchdog w;
  w.configure(cfg());
  EXPECT_EQ(w.observe(1, kSec + 6 * kMs, kSec + kMs), RecordVerdict::kFresh) << "within the 5 ms tolerance";
  EXPECT_EQ(w.evaluate(kSec), StreamHealth::kInvalid);
  EXPECT_EQ(w.evaluate(kSec + kMs), StreamHealth::kOk);
}

// A stamp far in the future (a peer's clock an hour ahead) or not a time at all (<= 0) makes the
// stream invalid but is never adopted as the reference: the next plausible record recovers the
// stream at once instead of being rejected as "older" until the clock catches up, and the age
// arithmetic never sees a negative stamp.
TEST(StreamWatchdog, ImplausibleStampIsInvalidAndNeverBecomesTheReference_SR01) {
  StreamWatchdog w;
  w.configure(cfg());
  EXPECT_EQ(w.observe(1, kSec, kSec), RecordVerdict::kFresh);
  EXPECT_EQ(w.observe(2, kSec + 3600 * kSec, kSec + kMs), RecordVerdict::kOutOfOrder);
  EXPECT_EQ(w.evaluate(kSec + kMs), StreamHealth::kInvalid);
  EXPECT_EQ(w.last_stamp_ns(), kSec) << "the future stamp must not become the reference";
  EXPECT_EQ(w.observe(3, kSec + 2 * kMs, kSec + 2 * kMs), RecordVerdict::kFresh);
  EXPECT_EQ(w.evaluate(kSec + 2 * kMs), StreamHealth::kOk) << "recovers with the next plausible record";
  EXPECT_EQ(w.observe(4, -5 * kSec, kSec + 3 * kMs), RecordVerdict::kOutOfOrder);
  EXPECT_EQ(w.evaluate(kSec + 3 * kMs), StreamHealth::kInvalid);
  EXPECT_EQ(w.observe(5, 0, kSec + 4 * kMs), RecordVerdict::kOutOfOrder);
  EXPECT_EQ(w.counters().bad_stamp, 3U);
  // Never seen a plausible record: invalid (not merely missing) after a bad one.
  StreamWatchdog fresh;
  fresh.configure(cfg());
  EXPECT_EQ(fresh.observe(1, -1, kSec), RecordVerdict::kOutOfOrder);
  EXPECT_EQ(fresh.evaluate(kSec), StreamHealth::kInvalid);
}

TEST(Heartbeat, Verdicts) {
  rt::Heartbeat hb;
  const std::int64_t start = 10 * kSec;
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 100 * kMs, 250 * kMs, start), HeartbeatVerdict::kAlive)
      << "a thread that never beat gets the timeout from the loop start";
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 251 * kMs, 250 * kMs, start), HeartbeatVerdict::kSilent);
  hb.beat(start + 300 * kMs);
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 400 * kMs, 250 * kMs, start), HeartbeatVerdict::kAlive);
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 551 * kMs, 250 * kMs, start), HeartbeatVerdict::kSilent);
  hb.beat(start + 600 * kMs, rt::HeartbeatState::kFailed);
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 601 * kMs, 250 * kMs, start), HeartbeatVerdict::kFailed);
  hb.set_state(rt::HeartbeatState::kStopped);
  EXPECT_EQ(check_heartbeat(hb.sample(), start + 601 * kMs, 250 * kMs, start), HeartbeatVerdict::kStopped);
}

// ---- through the loop and the supervisor (SR-01) ------------------------------------------------

bool stopped_for(const core::TickOutputs& o, std::uint64_t reason) {
  return o.state.mode == SafetyMode::kProtectiveStop && (o.state.reasons & reason) != 0U &&
         o.command.command == core::OverrideCommand::kStop && o.command.speed_scale == 0.0;
}

TEST(WatchdogLoopSR01, CameraStaleStopsWithinTimeoutPlusTwoPeriodsAndRecovers) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.run_for(200 * kMs);
  ASSERT_NE(rig.out.state.mode, SafetyMode::kProtectiveStop);

  rig.camera_on = false;  // the camera driver stops delivering
  const std::int64_t last_capture = rig.last_cam.stamp_ns;
  const std::uint64_t stale = core::stream_reason(StreamId::kCamera, StreamHealth::kStale);
  const std::int64_t t = rig.run_until(kSec, [&](const core::TickOutputs& o) { return stopped_for(o, stale); });
  ASSERT_GE(t, 0) << "camera going silent must stop the robot";
  const std::int64_t bound = rig.sp.streams[0].max_age_ns + 2 * rig.lp.period_ns;
  EXPECT_LE(t - last_capture, bound) << "SR-01: stop within the stream timeout plus two loop periods";
  EXPECT_GT(t - last_capture, rig.sp.streams[0].max_age_ns) << "not before the data is actually stale";
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_EQ(st.health.stream[0], StreamHealth::kStale);

  // Fresh data again: the stop holds for the recovery hold-off, then the loop is active again.
  rig.camera_on = true;
  rig.last_frame_ns = -kSec;
  const std::int64_t back = rig.clock.now_ns();
  const std::int64_t t2 =
      rig.run_until(2 * kSec, [](const core::TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
  ASSERT_GE(t2, 0) << "the loop must recover once fresh data returns";
  EXPECT_GE(t2 - back, rig.sp.recovery_holdoff_ns);
}

TEST(WatchdogLoopSR01, RobotStateStaleStops) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.robot_on = false;
  const std::int64_t last = rig.clock.now_ns();  // last robot state was stamped at this time - 1 period
  const std::uint64_t stale = core::stream_reason(StreamId::kRobot, StreamHealth::kStale);
  const std::int64_t t = rig.run_until(kSec, [&](const core::TickOutputs& o) { return stopped_for(o, stale); });
  ASSERT_GE(t, 0);
  EXPECT_LE(t - last, rig.sp.streams[2].max_age_ns + 2 * rig.lp.period_ns);
}

TEST(WatchdogLoopSR01, FrozenCameraStopsOnTheFirstRepeatedFrameAndIsNotFedToCore) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.run_for(100 * kMs);
  rt::LoopStatus before;
  ASSERT_TRUE(rig.loop->read_status(before));

  rig.camera_repeat = true;  // the driver keeps re-sending its last frame
  const std::int64_t from = rig.clock.now_ns();
  const std::uint64_t frozen = core::stream_reason(StreamId::kCamera, StreamHealth::kFrozen);
  const std::int64_t t = rig.run_until(kSec, [&](const core::TickOutputs& o) { return stopped_for(o, frozen); });
  ASSERT_GE(t, 0) << "a frozen camera must stop the robot";
  // The first repeat arrives at most one frame period later; it is caught on that tick.
  EXPECT_LE(t - from, rig.frame_period_ns + 2 * rig.lp.period_ns);
  rig.run_for(200 * kMs);
  rt::LoopStatus after;
  ASSERT_TRUE(rig.loop->read_status(after));
  const auto& c0 = before.streams[0];
  const auto& c1 = after.streams[0];
  EXPECT_GT(c1.duplicates, c0.duplicates);
  EXPECT_EQ(c1.consumed, c0.consumed) << "re-sent frames are not new data for core";
  EXPECT_EQ(after.mode, SafetyMode::kProtectiveStop);
}

TEST(WatchdogLoopSR01, CameraCaptureTimeStuckIsFrozen) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  // Sequence advances but every frame carries the same capture time (a stuck source).
  std::int64_t stuck = -1;
  rig.camera_scene = [&stuck](core::ObstacleFrame& f, std::int64_t) {
    if (stuck < 0) stuck = f.stamp_ns;
    f.stamp_ns = stuck;
  };
  const std::uint64_t frozen = core::stream_reason(StreamId::kCamera, StreamHealth::kFrozen);
  EXPECT_GE(rig.run_until(kSec, [&](const core::TickOutputs& o) { return stopped_for(o, frozen); }), 0);
}

TEST(WatchdogLoopSR01, CameraSequenceGoingBackwardsIsInvalid) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.cam_seq = 0;  // the driver restarts its frame counter
  const std::uint64_t invalid = core::stream_reason(StreamId::kCamera, StreamHealth::kInvalid);
  EXPECT_GE(rig.run_until(kSec, [&](const core::TickOutputs& o) { return stopped_for(o, invalid); }), 0);
}

TEST(WatchdogLoopSR01, MissingStreamNeverLetsTheLoopStart) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.kinect_on = false;  // the Kinect never delivers
  const std::uint64_t missing = core::stream_reason(StreamId::kKinect, StreamHealth::kMissing);
  rig.run_for(kSec);
  EXPECT_TRUE(stopped_for(rig.out, missing));
}

TEST(WatchdogLoopSR01, SilentDriverHeartbeatStopsEvenWhileRecordsStillArrive) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.beats_on = false;  // threads stop beating (e.g. stuck after pushing), records keep coming
  const std::int64_t last_beat = rig.camera_hb.sample().last_beat_ns;
  const std::int64_t t = rig.run_until(kSec, [](const core::TickOutputs& o) {
    return stopped_for(o, core::kReasonHeartbeat);
  });
  ASSERT_GE(t, 0);
  EXPECT_LE(t - last_beat, rig.lp.heartbeat_timeout_ns + 2 * rig.lp.period_ns);
  EXPECT_GT(t - last_beat, rig.lp.heartbeat_timeout_ns);
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_NE(st.faults & core::kFaultCameraHeartbeat, 0U);
  EXPECT_NE(st.faults & core::kFaultKinectHeartbeat, 0U);
  EXPECT_NE(st.faults & core::kFaultLinkHeartbeat, 0U);
  EXPECT_GT(st.streams[0].heartbeat_faults, 0U);

  rig.beats_on = true;  // beating again: recovers after the hold-off
  EXPECT_GE(rig.run_until(2 * kSec, [](const core::TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; }),
            0)
      << std::hex << rig.out.state.reasons;
}

TEST(WatchdogLoopSR01, DriverDeclaringItselfFailedStopsOnTheNextTick) {
  Rig rig;
  ASSERT_TRUE(rig.init().ok());
  rig.start_active();
  rig.beats_on = false;
  const std::int64_t now = rig.clock.now_ns();
  rig.camera_hb.beat(now, rt::HeartbeatState::kFailed);
  rig.kinect_hb.beat(now);
  rig.link_hb.beat(now);
  rig.step();
  EXPECT_TRUE(stopped_for(rig.out, core::kReasonHeartbeat));
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_EQ(st.faults & (core::kFaultCameraHeartbeat | core::kFaultKinectHeartbeat | core::kFaultLinkHeartbeat),
            core::kFaultCameraHeartbeat);
}

TEST(WatchdogLoopSR01, OptionalExternalTrackerFailingDoesNotStopTheRobot) {
  Rig rig;
  auto external = std::make_unique<rt::SkeletonRing>();
  rt::Heartbeat ext_hb;
  ext_hb.beat(rig.clock.now_ns(), rt::HeartbeatState::kStopped);
  rt::LoopInputs in;
  in.camera = rig.camera.get();
  in.kinect = rig.kinect.get();
  in.robot = rig.robot.get();
  in.external = external.get();
  in.external_heartbeat = &ext_hb;
  rt::LoopOutputs o;
  o.outputs = rig.outputs.get();
  ASSERT_TRUE(rig.loop->init(rig.sp, rig.lp, in, o).ok());
  rig.hooked.inner = rig.loop.get();
  rig.runner = std::make_unique<rt::LoopRunner>(rig.hooked, rig.lp, rig.clock);
  rig.start_active();
  rig.run_for(300 * kMs);
  EXPECT_NE(rig.out.state.mode, SafetyMode::kProtectiveStop) << "optional stream faults do not stop (SPEC §8)";
  rt::LoopStatus st;
  ASSERT_TRUE(rig.loop->read_status(st));
  EXPECT_NE(st.health.stream[3], StreamHealth::kOk) << "but its health shows the problem";
}

TEST(WatchdogLoopSR01, RequiredStreamWithoutProducerIsRejectedAtInit) {
  Rig rig;
  rt::LoopInputs in;
  in.camera = rig.camera.get();
  in.robot = rig.robot.get();  // no Kinect, but watchdog.kinect.required is true
  rt::LoopOutputs o;
  o.outputs = rig.outputs.get();
  const core::Status s = rig.loop->init(rig.sp, rig.lp, in, o);
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field, "watchdog.kinect.required");
}

}  // namespace
