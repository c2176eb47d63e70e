// One pinned override writer (SR-13): WriterPin's rules and the monitor's second-writer stop,
// every transition, with writer handles and time as values.
#include <gtest/gtest.h>

#include <vector>

#include "cellguard/link/mapping.hpp"
#include "cellguard/robot/override_monitor.hpp"
#include "cellguard/robot/writer_pin.hpp"

namespace cellguard::robot {
namespace {

constexpr std::int64_t kMs = 1'000'000;

WriterPin::Change set(WriterPin& p, std::vector<std::uint64_t> w) { return p.update(w.data(), w.size()); }

TEST(WriterPin, PinsTheOnlyWriterAndAdmitsNoOther) {
  WriterPin p;
  EXPECT_FALSE(p.admits(7));  // nothing pinned: nothing admitted
  auto c = set(p, {7});
  EXPECT_TRUE(c.pinned);
  EXPECT_EQ(c.pinned_writer, 7U);
  EXPECT_FALSE(c.conflict_began);
  EXPECT_TRUE(p.admits(7));
  EXPECT_FALSE(p.admits(8));
  EXPECT_FALSE(p.admits(0));
  c = set(p, {7});  // unchanged set: no change reported
  EXPECT_FALSE(c.pinned || c.released || c.conflict_began || c.conflict_ended);
}

TEST(WriterPin, ASecondWriterIsAConflictAndIsNeverAdmitted) {
  WriterPin p;
  set(p, {7});
  auto c = set(p, {7, 9});
  EXPECT_TRUE(c.conflict_began);
  EXPECT_EQ(c.other_writer, 9U);
  EXPECT_EQ(c.writers, 2U);
  EXPECT_TRUE(p.conflict());
  EXPECT_TRUE(p.admits(7));   // the pinned one stays pinned
  EXPECT_FALSE(p.admits(9));  // the second is never followed
  c = set(p, {9, 7});         // same set, other order
  EXPECT_FALSE(c.conflict_began || c.conflict_ended);
  c = set(p, {7});  // the second left
  EXPECT_TRUE(c.conflict_ended);
  EXPECT_FALSE(p.conflict());
  EXPECT_TRUE(p.admits(7));
}

TEST(WriterPin, TwoAtOncePinNeitherUntilOneLeaves) {
  WriterPin p;
  auto c = set(p, {3, 4});
  EXPECT_FALSE(c.pinned);
  EXPECT_TRUE(c.conflict_began);
  EXPECT_FALSE(p.admits(3));
  EXPECT_FALSE(p.admits(4));
  c = set(p, {4});
  EXPECT_TRUE(c.pinned);
  EXPECT_EQ(c.pinned_writer, 4U);
  EXPECT_TRUE(c.conflict_ended);
}

TEST(WriterPin, ThePinnedWriterLeavingReleasesThePin) {
  WriterPin p;
  set(p, {7});
  auto c = set(p, {});
  EXPECT_TRUE(c.released);
  EXPECT_EQ(c.released_writer, 7U);
  EXPECT_FALSE(p.admits(7));
  c = set(p, {11});  // a restarted controller: the next single writer is pinned
  EXPECT_TRUE(c.pinned);
  EXPECT_EQ(p.pinned(), 11U);
  // The pinned writer gone while another is matched: released, and the remaining one pinned.
  set(p, {11, 12});
  c = set(p, {12});
  EXPECT_TRUE(c.released);
  EXPECT_TRUE(c.pinned);
  EXPECT_TRUE(c.conflict_ended);
  EXPECT_EQ(p.pinned(), 12U);
}

TEST(WriterPin, MoreWritersThanTrackedIsStillAConflict) {
  WriterPin p;
  std::vector<std::uint64_t> many(kMaxTrackedWriters);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = 100 + i;
  const auto c = p.update(many.data(), kMaxTrackedWriters + 5);  // n beyond the array's length
  EXPECT_TRUE(c.conflict_began);
  EXPECT_FALSE(c.pinned);
}

link::wire::VelocityOverride ov(std::uint64_t seq) {
  core::VelocityOverride v;
  v.seq = seq;
  v.stamp_ns = static_cast<std::int64_t>(seq) * kMs;
  v.command = core::OverrideCommand::kFollowPath;
  v.mode = core::SafetyMode::kNormal;
  v.speed_scale = 0.5;
  link::wire::VelocityOverride w{};
  link::to_wire(v, w);
  return w;
}

MonitorParams params() { return MonitorParams{20 * kMs, 100 * kMs, link::OverrideLimits{1.0}}; }

TEST(OverrideMonitor, SR13_SecondWriterHoldsAProtectiveStopWhileItLasts) {
  OverrideMonitor m(params());
  std::uint64_t seq = 1;
  std::int64_t t = 0;
  for (; t <= 150 * kMs; t += kMs) {
    m.on_sample(ov(seq++), t);
    (void)m.tick(t);
  }
  ASSERT_EQ(m.state(), MonitorState::kRunning);
  MonitorEvent e;
  while (m.pop_event(e)) {
  }
  m.on_writer_conflict(true, t);
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kSecondWriter);
  ASSERT_TRUE(m.pop_event(e));
  EXPECT_EQ(e.kind, MonitorEvent::Kind::kProtectiveStop);
  EXPECT_STREQ(to_string(e.reason), "second_writer");
  // Valid overrides of the pinned writer keep coming: still stopped, however long.
  const std::int64_t conflict_end = t + 500 * kMs;
  for (; t < conflict_end; t += kMs) {
    m.on_sample(ov(seq++), t);
    EXPECT_TRUE(m.tick(t).protective_stop);
  }
  EXPECT_EQ(m.state(), MonitorState::kStopped);
  // Conflict over: resumes only after a full hold-off of overrides received after it.
  m.on_writer_conflict(false, t);
  const std::int64_t t_clear = t;
  for (; t < t_clear + 99 * kMs; t += kMs) {
    m.on_sample(ov(seq++), t);
    EXPECT_TRUE(m.tick(t).protective_stop) << (t - t_clear) / kMs;
  }
  for (; t <= t_clear + 101 * kMs; t += kMs) {
    m.on_sample(ov(seq++), t);
    (void)m.tick(t);
  }
  EXPECT_EQ(m.state(), MonitorState::kRunning);
}

TEST(OverrideMonitor, SR13_SecondWriterWhileStoppedKeepsTheRobotStopped) {
  OverrideMonitor m(params());
  m.on_writer_conflict(true, 0);
  EXPECT_EQ(m.last_stop_reason(), StopReason::kSecondWriter);
  std::uint64_t seq = 1;
  for (std::int64_t t = 0; t < 400 * kMs; t += kMs) {
    m.on_sample(ov(seq++), t);
    EXPECT_TRUE(m.tick(t).protective_stop);
  }
  EXPECT_EQ(m.state(), MonitorState::kStopped);
}

}  // namespace
}  // namespace cellguard::robot
