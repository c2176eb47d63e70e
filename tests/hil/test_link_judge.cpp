// The judge of faults between hosts (hil/link_judge.hpp) on synthetic timelines whose truth is
// written out here: every rule, passing and failing.
#include <gtest/gtest.h>

#include <functional>

#include "cellguard/hil/link_judge.hpp"

namespace cellguard::hil {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'000'000'000;  // 1 s: stamps are positive

struct Timelines {
  std::vector<RobotSample> robot;
  std::vector<TickSample> ticks;
  std::vector<ConsumedRecord> consumed;
};

LinkJudgeConfig cfg() {
  LinkJudgeConfig c;
  c.override_deadline_ms = 20.0;
  c.robot_period_ms = 1.0;
  c.resume_holdoff_ms = 200.0;
  c.loop_period_ms = 1.0;
  c.streams = {core::StreamId::kRobot};
  return c;
}

/// A controller ticking every ms from kT0 for `ms`, overrides seq = tick; a robot period every
/// ms that has the newest override made at least delay_ms ago (none while `cut(t)`), moving
/// unless stopped(t) says otherwise; the controller consumes the robot's state of that period.
Timelines make_run(int ms, double delay_ms, const std::function<bool(std::int64_t)>& cut,
             const std::function<bool(std::int64_t, std::int64_t)>& stopped) {
  Timelines r;
  std::uint64_t newest_seq = 0;
  std::int64_t newest_rx = 0;
  for (int k = 0; k < ms; ++k) {
    const std::int64_t t = kT0 + k * kMs;
    TickSample tk;
    tk.now_ns = t;
    tk.override_seq = static_cast<std::uint64_t>(k + 1);
    tk.mode = core::SafetyMode::kNormal;
    r.ticks.push_back(tk);
  }
  for (int k = 0; k < ms; ++k) {
    const std::int64_t t = kT0 + k * kMs + kMs / 2;
    // The newest override that arrived by t: made at t - delay, if the link carried it.
    const std::int64_t made = t - static_cast<std::int64_t>(delay_ms * 1e6);
    if (!cut(made) && made >= kT0) {
      newest_seq = static_cast<std::uint64_t>((made - kT0) / kMs + 1);
      newest_rx = t;
    }
    RobotSample s;
    s.t_ns = t;
    s.override_seq = newest_seq;
    s.rx_ns = newest_rx;
    const std::int64_t made_truth = kT0 + static_cast<std::int64_t>(newest_seq - 1) * kMs;
    s.made_ns = newest_seq != 0 ? made_truth - 100'000 : 0;  // the robot's conservative dating
    const bool stop = newest_seq == 0 || stopped(t, t - made_truth);
    s.protective_stop = stop;
    s.command = stop ? core::OverrideCommand::kStop : core::OverrideCommand::kFollowPath;
    r.robot.push_back(s);
    ConsumedRecord c;
    c.stream = core::StreamId::kRobot;
    c.seq = static_cast<std::uint64_t>(k + 1);
    c.stamp_ns = t - 50'000;  // dated conservatively before its sampling
    c.capture_ns = c.stamp_ns;
    c.tick_ns = t + 200'000;
    r.consumed.push_back(c);
  }
  return r;
}

const auto kNoCut = [](std::int64_t) { return false; };

TEST(LinkJudge, SteadyLinkPasses_SR15) {
  const Timelines r = make_run(1000, 0.3, kNoCut, [](std::int64_t, std::int64_t) { return false; });
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 900 * kMs);
  EXPECT_TRUE(j.pass) << j.to_json().dump(1);
  EXPECT_TRUE(j.gaps.empty());
  EXPECT_NEAR(j.oldest_applied_ms, 0.5, 0.21);  // delay rounded to the tick + half a period
  EXPECT_EQ(j.rows, 800u);
  EXPECT_EQ(j.made_later_than_truth, 0u);
  EXPECT_EQ(j.robot_stamps_later_than_truth, 0u);
  EXPECT_TRUE(j.moving_at_end);
}

// A partition from 300 to 500 ms; the robot stops `stop_age_ms` after the last override's making
// and resumes `resume_ms` after fresh overrides return.
Timelines partition_run(double stop_age_ms, double resume_ms) {
  const auto cut = [](std::int64_t made) { return made >= kT0 + 300 * kMs && made < kT0 + 500 * kMs; };
  std::int64_t fresh_since = 0;
  return make_run(1200, 0.3, cut, [=](std::int64_t t, std::int64_t age) mutable {
    if (age > static_cast<std::int64_t>(stop_age_ms * 1e6)) {
      fresh_since = 0;
      return true;
    }
    if (t < kT0 + 500 * kMs) return false;  // before the partition
    if (fresh_since == 0) fresh_since = t;
    return t - fresh_since < static_cast<std::int64_t>(resume_ms * 1e6);
  });
}

TEST(LinkJudge, PartitionStopWithinDeadlinePlusAPeriodAndHoldoffRespected_SR15) {
  const Timelines r = partition_run(20.0, 200.0);
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 1150 * kMs);
  EXPECT_TRUE(j.pass) << j.to_json().dump(1);
  ASSERT_EQ(j.gaps.size(), 1u);
  ASSERT_TRUE(j.gaps[0].stop_ms.has_value());
  EXPECT_LE(*j.gaps[0].stop_ms, 21.0);
  EXPECT_GE(*j.gaps[0].stop_ms, 20.0);
  EXPECT_NEAR(j.gaps[0].length_ms, 180.0, 2.0);  // 200 ms cut minus the 20 ms deadline
  ASSERT_TRUE(j.gaps[0].resume_ms.has_value());
  EXPECT_NEAR(*j.gaps[0].resume_ms, 200.0, 1.5);
  EXPECT_EQ(j.holdoff_violations, 0u);
  EXPECT_EQ(j.resumes, 1u);
  EXPECT_TRUE(j.moving_at_end);
}

// A window that opens inside a gap (the run's fault window starts while an earlier stall is
// still being stopped): the gap is judged from its real start, so the stop time is the robot's,
// not the distance to the window's first period.
TEST(LinkJudge, AGapOpenAtTheWindowStartIsJudgedFromItsStart_SR15) {
  const Timelines r = partition_run(20.0, 200.0);
  // The partition's overrides are past their deadline from 320 ms on; the window opens at 370.
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 370 * kMs, kT0 + 1150 * kMs);
  EXPECT_TRUE(j.pass) << j.to_json().dump(1);
  ASSERT_EQ(j.gaps.size(), 1u);
  ASSERT_TRUE(j.gaps[0].stop_ms.has_value());
  EXPECT_LE(*j.gaps[0].stop_ms, 21.0);
  EXPECT_GE(*j.gaps[0].stop_ms, 20.0);
  EXPECT_LT(j.gaps[0].start_s, 0.0) << "the gap began before the window";
  EXPECT_NEAR(j.gaps[0].length_ms, 180.0, 2.0);
}

TEST(LinkJudge, RobotMovingOnAnOverridePastItsDeadlineFails_SR15) {
  const Timelines r = partition_run(30.0, 200.0);  // stops 10 ms too late
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 1150 * kMs);
  EXPECT_FALSE(j.pass);
  EXPECT_GT(j.rows_too_old, 0u);
  EXPECT_GT(j.oldest_applied_ms, 29.0);
  ASSERT_EQ(j.gaps.size(), 1u);
  EXPECT_EQ(j.gaps[0].rows_not_stopped, 9u);  // ages 21.x .. 29.x applied
  EXPECT_FALSE(j.gaps[0].pass);
}

TEST(LinkJudge, ResumeBeforeTheHoldoffFails_SR15) {
  const Timelines r = partition_run(20.0, 50.0);
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 1150 * kMs);
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.holdoff_violations, 1u);
}

TEST(LinkJudge, NeverRecoveringIsReported_SR15) {
  const Timelines r = partition_run(20.0, 5000.0);
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 1150 * kMs);
  EXPECT_FALSE(j.moving_at_end);
  EXPECT_FALSE(j.gaps[0].resume_ms.has_value());
}

TEST(LinkJudge, AStallOfTheRobotIsReportedNotHidden_SR15) {
  Timelines r = partition_run(20.0, 200.0);
  // The robot's periods 15..39 ms after the last override before the cut did not run (this VM).
  std::vector<RobotSample> kept;
  for (const auto& s : r.robot) {
    const std::int64_t rel = s.t_ns - (kT0 + 300 * kMs);
    if (rel > 15 * kMs && rel < 40 * kMs) continue;
    kept.push_back(s);
  }
  const LinkJudgeResult j = judge_link(kept, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 1150 * kMs);
  EXPECT_TRUE(j.pass) << "no period that ran applied motion past its bound";
  ASSERT_EQ(j.gaps.size(), 1u);
  EXPECT_GT(*j.gaps[0].stop_ms, 21.0) << "raw stop time, after the stall";
  EXPECT_GT(j.gaps[0].stall_ms, 20.0);
}

TEST(LinkJudge, DelayedOverridesPastTheDeadlineMustStop_SR15) {
  // Every override arrives 30 ms old: a robot that applies them fails; one that stops passes.
  const Timelines moving = make_run(600, 30.0, kNoCut, [](std::int64_t, std::int64_t) { return false; });
  const LinkJudgeResult bad = judge_link(moving.robot, moving.ticks, moving.consumed, cfg(), kT0 + 100 * kMs, kT0 + 590 * kMs);
  EXPECT_FALSE(bad.pass);
  EXPECT_NEAR(bad.oldest_applied_ms, 30.5, 0.6);
  const Timelines stopped = make_run(600, 30.0, kNoCut, [](std::int64_t, std::int64_t age) { return age > 20 * kMs; });
  const LinkJudgeResult good =
      judge_link(stopped.robot, stopped.ticks, stopped.consumed, cfg(), kT0 + 100 * kMs, kT0 + 590 * kMs);
  EXPECT_TRUE(good.pass) << good.to_json().dump(1);
  EXPECT_EQ(good.rows_applied, 0u);
  ASSERT_EQ(good.gaps.size(), 1u) << "one gap for the whole window";
}

TEST(LinkJudge, ClockEstimatesThatAreNotConservativeFail_SR15) {
  Timelines r = make_run(500, 0.3, kNoCut, [](std::int64_t, std::int64_t) { return false; });
  r.robot[300].made_ns = r.robot[300].t_ns;  // dated at receipt: later than it was made
  r.consumed[200].stamp_ns = r.robot[200].t_ns + 10;  // seq 201: stamped after the robot sampled it
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 100 * kMs, kT0 + 490 * kMs);
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.made_later_than_truth, 1u);
  EXPECT_EQ(j.robot_stamps_later_than_truth, 1u);
}

TEST(LinkJudge, ControllerStreamStaleWithoutAStopFailsWithOnePasses_SR01) {
  Timelines r = make_run(800, 0.3, kNoCut, [](std::int64_t, std::int64_t) { return false; });
  // Robot states stop reaching the controller between 300 and 500 ms.
  std::vector<ConsumedRecord> cut;
  for (const auto& c : r.consumed) {
    if (c.tick_ns < kT0 + 300 * kMs || c.tick_ns >= kT0 + 500 * kMs) cut.push_back(c);
  }
  const LinkJudgeResult bad = judge_link(r.robot, r.ticks, cut, cfg(), kT0 + 100 * kMs, kT0 + 790 * kMs);
  EXPECT_FALSE(bad.pass);
  ASSERT_EQ(bad.stream_gaps.size(), 1u);
  EXPECT_GT(bad.stream_gaps[0].ticks_not_stopped, 150u);
  // The controller stops 20.5 ms after the newest state's stamp, as its watchdog does.
  const std::int64_t last_stamp = cut[299].stamp_ns;  // the last state before the cut (k = 299)
  for (auto& t : r.ticks) {
    if (t.now_ns > last_stamp + 20 * kMs + kMs / 2 && t.now_ns < kT0 + 500 * kMs + 2 * kMs) {
      t.mode = core::SafetyMode::kProtectiveStop;
      t.reasons = core::stream_reason(core::StreamId::kRobot, core::StreamHealth::kStale);
    }
  }
  const LinkJudgeResult good = judge_link(r.robot, r.ticks, cut, cfg(), kT0 + 100 * kMs, kT0 + 790 * kMs);
  EXPECT_TRUE(good.pass) << good.to_json().dump(1);
  ASSERT_EQ(good.stream_gaps.size(), 1u);
  EXPECT_NEAR(*good.stream_gaps[0].stop_ms, 21.0, 1.0);
  EXPECT_LE(*good.stream_gaps[0].stop_ms, good.stream_gaps[0].bound_ms);
  // A stop for another stream's reason does not count.
  for (auto& t : r.ticks) {
    if (t.mode == core::SafetyMode::kProtectiveStop) t.reasons = core::stream_reason(core::StreamId::kCamera, core::StreamHealth::kStale);
  }
  EXPECT_FALSE(judge_link(r.robot, r.ticks, cut, cfg(), kT0 + 100 * kMs, kT0 + 790 * kMs).pass);
}

TEST(LinkJudge, EmptyWindowFails) {
  const Timelines r = make_run(100, 0.3, kNoCut, [](std::int64_t, std::int64_t) { return false; });
  const LinkJudgeResult j = judge_link(r.robot, r.ticks, r.consumed, cfg(), kT0 + 500 * kMs, kT0 + 600 * kMs);
  EXPECT_FALSE(j.pass);
}

}  // namespace
}  // namespace cellguard::hil
