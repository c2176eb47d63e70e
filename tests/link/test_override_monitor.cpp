// The robot interface's override monitor, every transition (SR-02, SR-10), with time as values.
#include <gtest/gtest.h>

#include <cmath>

#include "cellguard/link/mapping.hpp"
#include "cellguard/robot/override_monitor.hpp"

namespace cellguard::robot {
namespace {

constexpr std::int64_t kMs = 1'000'000;

link::wire::VelocityOverride ov(std::uint64_t seq, double scale = 0.5) {
  core::VelocityOverride v;
  v.seq = seq;
  v.stamp_ns = static_cast<std::int64_t>(seq) * kMs;
  v.command = core::OverrideCommand::kFollowPath;
  v.mode = core::SafetyMode::kNormal;
  v.speed_scale = scale;
  v.tcp_vel_mps = {0.1, 0.0, 0.0};
  v.source_stamp_ns = 42;
  link::wire::VelocityOverride w{};
  link::to_wire(v, w);
  return w;
}

MonitorParams params() { return MonitorParams{20 * kMs, 100 * kMs, link::OverrideLimits{1.0}}; }

// Feeds one valid override per ms from t0 for n ms, ticking every ms.
std::uint64_t feed(OverrideMonitor& m, std::uint64_t first_seq, std::int64_t t0, int n) {
  for (int i = 0; i < n; ++i) {
    m.on_sample(ov(first_seq + static_cast<std::uint64_t>(i)), t0 + i * kMs);
    (void)m.tick(t0 + i * kMs);
  }
  return first_seq + static_cast<std::uint64_t>(n);
}

TEST(OverrideMonitor, StartsStoppedAndResumesOnlyAfterHoldoff) {
  OverrideMonitor m(params());
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  EXPECT_TRUE(m.tick(0).protective_stop);
  feed(m, 1, 0, 99);  // 0..98 ms: still inside the 100 ms hold-off
  EXPECT_EQ(m.state(), MonitorState::kResuming);
  EXPECT_TRUE(m.tick(99 * kMs).protective_stop);
  m.on_sample(ov(100), 100 * kMs);
  const AppliedCommand c = m.tick(100 * kMs);
  EXPECT_FALSE(c.protective_stop);
  EXPECT_EQ(c.command, core::OverrideCommand::kFollowPath);
  EXPECT_DOUBLE_EQ(c.speed_scale, 0.5);
  EXPECT_EQ(c.seq, 100U);
  EXPECT_EQ(c.source_stamp_ns, 42);
  MonitorEvent e;
  ASSERT_TRUE(m.pop_event(e));
  EXPECT_EQ(e.kind, MonitorEvent::Kind::kResume);
  EXPECT_EQ(e.t_ns, 100 * kMs);
  EXPECT_FALSE(m.pop_event(e));
}

TEST(OverrideMonitor, SR02_LocalDeadlineStopsWithoutAnyDdsStatus) {
  OverrideMonitor m(params());
  feed(m, 1, 0, 150);
  ASSERT_EQ(m.state(), MonitorState::kRunning);
  const std::int64_t last_rx = 149 * kMs;
  EXPECT_FALSE(m.tick(last_rx + 20 * kMs).protective_stop);  // exactly the deadline: still ok
  EXPECT_TRUE(m.tick(last_rx + 20 * kMs + 1).protective_stop);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kTimeout);
  MonitorEvent e;
  ASSERT_TRUE(m.pop_event(e));  // resume
  ASSERT_TRUE(m.pop_event(e));
  EXPECT_EQ(e.kind, MonitorEvent::Kind::kProtectiveStop);
  EXPECT_EQ(e.reason, StopReason::kTimeout);
  EXPECT_EQ(e.t_ns, last_rx + 20 * kMs + 1);
  EXPECT_EQ(m.counters().protective_stops, 1U);
}

TEST(OverrideMonitor, SR02_DdsFaultsStopAndRestartTheHoldoff) {
  for (StopReason r : {StopReason::kDeadlineMissed, StopReason::kLivelinessLost, StopReason::kShutdown}) {
    OverrideMonitor m(params());
    std::uint64_t seq = feed(m, 1, 0, 150);
    ASSERT_EQ(m.state(), MonitorState::kRunning);
    m.on_fault(r, 150 * kMs);
    EXPECT_TRUE(m.tick(150 * kMs).protective_stop);
    EXPECT_EQ(m.last_stop_reason(), r);
    // Valid samples again: the full hold-off counts from the first of them.
    seq = feed(m, seq, 151 * kMs, 99);
    EXPECT_EQ(m.state(), MonitorState::kResuming);
    m.on_sample(ov(seq), 251 * kMs);
    EXPECT_FALSE(m.tick(251 * kMs).protective_stop);
  }
}

TEST(OverrideMonitor, SR10_InvalidSamplesStopWithTheirReason) {
  struct Case {
    void (*edit)(link::wire::VelocityOverride&);
    StopReason reason;
  };
  const Case cases[] = {
      {[](link::wire::VelocityOverride& w) { w.tcp_vel_mps.x = std::nan(""); }, StopReason::kNonFinite},
      {[](link::wire::VelocityOverride& w) { w.speed_scale = INFINITY; }, StopReason::kNonFinite},
      {[](link::wire::VelocityOverride& w) { w.tcp_vel_mps = {2.0, 0, 0}; }, StopReason::kOutOfRange},
      {[](link::wire::VelocityOverride& w) { w.speed_scale = 1.2; }, StopReason::kOutOfRange},
      {[](link::wire::VelocityOverride& w) { w.command = 7; }, StopReason::kBadCode},
      {[](link::wire::VelocityOverride& w) { w.seq = 3; }, StopReason::kSequence},
  };
  for (const Case& c : cases) {
    OverrideMonitor m(params());
    const std::uint64_t seq = feed(m, 1, 0, 150);
    ASSERT_EQ(m.state(), MonitorState::kRunning);
    link::wire::VelocityOverride bad = ov(seq);
    c.edit(bad);
    m.on_sample(bad, 150 * kMs);
    EXPECT_TRUE(m.tick(150 * kMs).protective_stop);
    EXPECT_EQ(m.last_stop_reason(), c.reason);
    EXPECT_EQ(m.counters().rejected, 1U);
  }
}

TEST(OverrideMonitor, InvalidSampleDuringHoldoffRestartsIt) {
  OverrideMonitor m(params());
  feed(m, 1, 0, 50);
  link::wire::VelocityOverride bad = ov(51);
  bad.tcp_vel_mps.z = std::nan("");
  m.on_sample(bad, 50 * kMs);
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  feed(m, 52, 51 * kMs, 99);  // 51..149 ms
  EXPECT_EQ(m.state(), MonitorState::kResuming) << "hold-off must restart at 51 ms";
  m.on_sample(ov(151), 151 * kMs);
  EXPECT_FALSE(m.tick(151 * kMs).protective_stop);
}

TEST(OverrideMonitor, StopCommandFromControllerIsAppliedNotAFault) {
  OverrideMonitor m(params());
  std::uint64_t seq = feed(m, 1, 0, 150);
  link::wire::VelocityOverride s = ov(seq);
  s.command = static_cast<std::uint8_t>(core::OverrideCommand::kStop);
  s.speed_scale = 0.0;
  m.on_sample(s, 150 * kMs);
  const AppliedCommand c = m.tick(150 * kMs);
  EXPECT_FALSE(c.protective_stop);
  EXPECT_EQ(c.command, core::OverrideCommand::kStop);
  EXPECT_EQ(m.state(), MonitorState::kRunning);
}

TEST(OverrideMonitor, EventQueueIsBoundedAndCountsDrops) {
  OverrideMonitor m(MonitorParams{20 * kMs, 0, link::OverrideLimits{1.0}});
  std::uint64_t seq = 1;
  for (std::size_t i = 0; i < kMaxPendingEvents + 10; ++i) {
    m.on_sample(ov(seq++), static_cast<std::int64_t>(i) * 10 * kMs);
    (void)m.tick(static_cast<std::int64_t>(i) * 10 * kMs);  // resume (hold-off 0)
    m.on_fault(StopReason::kDeadlineMissed, static_cast<std::int64_t>(i) * 10 * kMs + 1);
  }
  EXPECT_GT(m.counters().events_dropped, 0U);
  std::size_t n = 0;
  MonitorEvent e;
  while (m.pop_event(e)) ++n;
  EXPECT_EQ(n, kMaxPendingEvents);
}

// SR-15: an override is aged from the earliest time it can have been made (the controller's
// stamp on the robot's clock, from the clock estimate), not from its receipt.
TEST(OverrideMonitor, SR15_AnOverrideIsAgedFromItsMakingNotItsReceipt) {
  OverrideMonitor m(params());
  // Running on overrides made 5 ms before they arrive.
  for (int i = 0; i < 150; ++i) {
    const std::int64_t rx = i * kMs;
    m.on_sample(ov(static_cast<std::uint64_t>(i + 1)), rx, rx - 5 * kMs);
    (void)m.tick(rx);
  }
  ASSERT_EQ(m.state(), MonitorState::kRunning);
  const AppliedCommand c = m.tick(149 * kMs);
  EXPECT_EQ(c.made_ns, 144 * kMs);
  EXPECT_EQ(c.stamp_ns, 150 * kMs);  // the controller's own stamp, carried through
  // The last one was made at 144 ms: stopped once 20 ms have passed since then (164 ms), though
  // it was received only 15 ms before.
  EXPECT_FALSE(m.tick(164 * kMs).protective_stop);
  EXPECT_TRUE(m.tick(165 * kMs).protective_stop);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kTimeout);
}

TEST(OverrideMonitor, SR15_LateOrUndatableOverridesAreNeverApplied) {
  OverrideMonitor m(params());
  feed(m, 1, 0, 150);
  ASSERT_EQ(m.state(), MonitorState::kRunning);
  // Arrives 25 ms after it was made: rejected, and the robot stops (the previous one is older).
  m.on_sample(ov(151), 150 * kMs, 125 * kMs);
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kLate);
  EXPECT_TRUE(m.tick(150 * kMs).protective_stop);
  EXPECT_EQ(m.tick(150 * kMs).seq, 150U) << "the late one is not the applied one";
  MonitorEvent e;
  while (m.pop_event(e)) {
  }
  // Delayed ones keep it stopped; a fresh one starts the hold-off again.
  m.on_sample(ov(152), 151 * kMs, 130 * kMs);
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  feed(m, 153, 152 * kMs, 99);
  EXPECT_EQ(m.state(), MonitorState::kResuming);
  m.on_sample(ov(300), 252 * kMs);
  EXPECT_FALSE(m.tick(252 * kMs).protective_stop);
  // No clock estimate: cannot be aged, not applied.
  m.on_sample(ov(301), 253 * kMs, OverrideMonitor::kUnknownMadeNs);
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kNoClock);
  EXPECT_STREQ(to_string(StopReason::kNoClock), "clock_unknown");
  EXPECT_STREQ(to_string(StopReason::kLate), "override_late");
  EXPECT_GE(m.counters().rejected, 3U);
}

}  // namespace
}  // namespace cellguard::robot
