// In-process link tests over loopback DDS: the loop thread stays allocation-free while the
// publisher runs at full rate (SR-07); registered-instance writes do not allocate where
// unregistered ones do (the measurement behind writer.hpp); the robot-state receiver rejects and
// counts bad samples, restamps good ones with the local receive time (SR-01 inputs).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include <dds/dds.h>

#include "cellguard/link/publisher.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/receiver.hpp"
#include "cellguard/link/writer.hpp"
#include "cellguard/rt/alloc_guard.hpp"
#include "cellguard/rt/spsc_ring.hpp"
#include "link/child_process.hpp"
#include "link/override_pattern.hpp"

namespace cellguard::link {
namespace {

using test::mono_ns;

LinkParams loopback_params(const char* tag) {
  LinkParams p;
  p.partition = std::string("inproc-") + tag + "-" + std::to_string(getpid());
  p.dds_config = test::loopback_dds_config();
  p.security.enabled = false;  // in-process plumbing; the secured link: test_security_attacks.cpp
  return p;
}

using OutRing = rt::SpscRing<core::TickOutputs, 64>;

// SR-07: the loop thread's side of publishing (ring push + doorbell) never allocates.
TEST(LinkLoopback, SR07_LoopThreadAllocatesNothingWhilePublishingAtFullRate) {
  if (!rt::alloc::active()) GTEST_SKIP() << "allocation counters not active in this build: " << rt::alloc::mechanism();
  Participant part(loopback_params("alloc"));
  auto ring = std::make_unique<OutRing>();
  RingSource<core::TickOutputs, OutRing> src(*ring);
  Doorbell bell;
  OutputPublisher::Sources s;
  s.outputs = &src;
  s.doorbell = &bell;
  OutputPublisher pub(part, s);
  // A reader in another participant, so the writes go through the full path with a match.
  Participant other(loopback_params("alloc"));
  const QosPtr q = make_qos(Topic::kVelocityOverride, Role::kReader, other.params());
  Entity reader(dds_create_reader(other.subscriber(), other.topic(Topic::kVelocityOverride), q.get(), nullptr));
  ASSERT_TRUE(reader);
  pub.start();
  std::atomic<std::uint64_t> loop_allocs{~0ULL};
  std::thread loop([&] {
    // Warm-up as at start-up, then count for 2000 ticks at 1 kHz.
    std::int64_t next = mono_ns();
    for (std::uint64_t i = 1; i <= 100; ++i) {
      (void)ring->try_push(test::pattern_outputs(i, core::OverrideCommand::kFollowPath, next));
      bell.ring();
      next += 1'000'000;
      test::sleep_until_ns(next);
    }
    const rt::alloc::ThreadCounts before = rt::alloc::this_thread();
    for (std::uint64_t i = 101; i <= 2100; ++i) {
      (void)ring->try_push(test::pattern_outputs(i, core::OverrideCommand::kFollowPath, next));  // a full ring counts the drop
      bell.ring();
      next += 1'000'000;
      test::sleep_until_ns(next);
    }
    const rt::alloc::ThreadCounts after = rt::alloc::this_thread();
    loop_allocs = (after.allocations - before.allocations) + (after.frees - before.frees);
  });
  loop.join();
  pub.stop();
  EXPECT_EQ(loop_allocs.load(), 0U);
  EXPECT_GE(pub.counters().overrides.load(), 2000U) << "the publisher did not keep up";
  EXPECT_EQ(pub.counters().write_errors.load(), 0U);
}

std::uint64_t allocs_per_1000_writes(dds_entity_t writer) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  dds_publication_matched_status_t st{};
  while ((dds_get_publication_matched_status(writer, &st) < 0 || st.current_count == 0) &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GT(st.current_count, 0U) << "writer never matched the reader";
  wire::VelocityOverride w{};
  for (int i = 0; i < 200; ++i) {  // warm-up: free lists filled
    w.seq = static_cast<std::uint64_t>(i + 1);
    (void)dds_write(writer, &w);
  }
  const rt::alloc::ThreadCounts before = rt::alloc::this_thread();
  for (int i = 0; i < 1000; ++i) {
    w.seq = static_cast<std::uint64_t>(i + 201);
    (void)dds_write(writer, &w);
  }
  const rt::alloc::ThreadCounts after = rt::alloc::this_thread();
  return after.allocations - before.allocations;
}

// The measurement behind RegisteredWriter: with the instance registered once, a write with a
// matched reader does not allocate on the writing thread.
TEST(LinkLoopback, RegisteredInstanceWritesDoNotAllocate) {
  if (!rt::alloc::active()) GTEST_SKIP() << "allocation counters not active in this build: " << rt::alloc::mechanism();
  {
    // The counter must see Cyclone's own mallocs, or a zero below would prove nothing.
    const rt::alloc::ThreadCounts b = rt::alloc::this_thread();
    dds_qos_t* probe = dds_create_qos();
    const rt::alloc::ThreadCounts a = rt::alloc::this_thread();
    dds_delete_qos(probe);
    ASSERT_GT(a.allocations, b.allocations) << "allocation counter blind to libddsc";
  }
  Participant part(loopback_params("reg"));
  // A matched reader in another participant: the write path then delivers, as in operation.
  Participant other(loopback_params("reg"));
  const QosPtr rq = make_qos(Topic::kVelocityOverride, Role::kReader, other.params());
  Entity reader(dds_create_reader(other.subscriber(), other.topic(Topic::kVelocityOverride), rq.get(), nullptr));
  ASSERT_TRUE(reader);
  // Unregistered first: Cyclone's instance map is per domain, so a registered writer of the
  // same topic would keep the instance alive for the plain writer too.
  std::uint64_t unreg = 0;
  {
    const QosPtr q = make_qos(Topic::kVelocityOverride, Role::kWriter, part.params());
    Entity plain(dds_create_writer(part.publisher(), part.topic(Topic::kVelocityOverride), q.get(), nullptr));
    ASSERT_TRUE(plain);
    unreg = allocs_per_1000_writes(plain.get());
  }
  wire::VelocityOverride proto{};
  RegisteredWriter registered(part, Topic::kVelocityOverride, &proto);
  const std::uint64_t reg = allocs_per_1000_writes(registered.entity());
  std::printf("[measure] heap allocations per 1000 writes: registered %llu, unregistered %llu\n",
              static_cast<unsigned long long>(reg), static_cast<unsigned long long>(unreg));
  // The property the publisher relies on. The unregistered figure is reported, not asserted: in
  // this set-up (Cyclone 0.10.2, keyless topic, reader in the same process) it also measured 0.
  EXPECT_EQ(reg, 0U);
  (void)unreg;
}

struct Sink final : driver_common::RecordSink<core::RobotState> {
  std::mutex mu;
  std::vector<core::RobotState> got;
  bool try_push(const core::RobotState& r) noexcept override {
    const std::lock_guard<std::mutex> lock(mu);
    got.push_back(r);
    return true;
  }
};

// The controller's robot-state receiver (running, into sink) and a robot-side writer, on a
// loopback partition of their own.
struct RobotStateLink {
  Participant ctl;
  Participant robot;
  Sink sink;
  driver_common::DriverStatus status;
  Receiver rx;
  wire::RobotState proto{};
  RegisteredWriter w;
  RobotStateLink(const char* tag, const InputLimits& limits)
      : ctl(loopback_params(tag)),
        robot(loopback_params(tag)),
        rx(ctl, RxStream::kRobotState, limits, &status),
        w(robot, Topic::kRobotState, &proto) {
    rx.set_sink(&sink);
    rx.start();
  }
  /// True once the writer sees the receiver (up to 10 s).
  bool matched() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (w.matched_readers() == 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return w.matched_readers() > 0;
  }
  /// Waits (up to 5 s) until the receiver has accepted or rejected n samples, then stops it.
  void stop_after(std::uint64_t n) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (rx.counters().accepted.load() + rx.counters().rejected_total() < n && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    rx.stop();
  }
};

// Bad robot states are rejected and counted by reason; good ones reach the ring restamped.
TEST(LinkLoopback, ReceiverRejectsAndCountsBadRobotStates) {
  RobotStateLink link("rx", InputLimits{10.0, 10.0});
  ASSERT_TRUE(link.matched());
  RegisteredWriter& w = link.w;
  auto good = [](std::uint64_t seq) {
    core::RobotState r;
    r.stamp_ns = 5;  // the robot's clock: meaningless here
    r.seq = seq;
    r.tcp_pos_m = {0.5, 0.0, 0.4};
    wire::RobotState x{};
    to_wire(r, x);
    return x;
  };
  const std::int64_t t0 = mono_ns();
  wire::RobotState s = good(1);
  ASSERT_GE(w.write(&s), 0);
  s = good(2);
  s.tcp_pos_m.x = std::nan("");
  ASSERT_GE(w.write(&s), 0);
  s = good(3);
  s.tcp_vel_mps.x = 50.0;
  ASSERT_GE(w.write(&s), 0);
  s = good(4);
  s.capsule_count = 100;
  ASSERT_GE(w.write(&s), 0);
  s = good(1);  // backwards
  ASSERT_GE(w.write(&s), 0);
  s = good(2);  // continues from the new baseline
  ASSERT_GE(w.write(&s), 0);
  link.stop_after(6);
  const ReceiverCounters& c = link.rx.counters();
  EXPECT_EQ(c.accepted.load(), 2U);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(RxError::kNonFinite)].load(), 1U);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(RxError::kOutOfRange)].load(), 1U);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(RxError::kCapacity)].load(), 1U);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(RxError::kSequence)].load(), 1U);
  EXPECT_EQ(c.last_remote_stamp_ns.load(), 5);
  const std::lock_guard<std::mutex> lock(link.sink.mu);
  // Each rejected sample travels on as a rejection marker in the same ring, in order (issue 15):
  // good, non-finite, out of range, capacity, sequence, good.
  ASSERT_EQ(link.sink.got.size(), 6U);
  const core::InvalidReason expected[6] = {core::InvalidReason::kNone,       core::InvalidReason::kNonFinite,
                                           core::InvalidReason::kOutOfRange, core::InvalidReason::kCapacity,
                                           core::InvalidReason::kSequence,   core::InvalidReason::kNone};
  for (std::size_t i = 0; i < link.sink.got.size(); ++i) {
    const auto& r = link.sink.got[i];
    EXPECT_GE(r.stamp_ns, t0) << i << ": must carry the local receive time";
    EXPECT_LE(r.stamp_ns, mono_ns()) << i;
    if (expected[i] == core::InvalidReason::kNone) {
      EXPECT_FALSE(core::is_rejected(r.flags)) << i;
      EXPECT_EQ(r.tcp_pos_m.x, 0.5) << i;
    } else {
      EXPECT_TRUE(core::is_rejected(r.flags)) << i;
      EXPECT_EQ(core::rejected_reason(r.flags), expected[i]) << i;
      EXPECT_EQ(r.seq, 0U) << i << ": a marker carries nothing but its reason and stamp";
    }
  }
  EXPECT_EQ(link.status.errors(), 4U);
}

// A robot interface that keeps publishing its last cached state (new sequence numbers, the same
// capture stamp) must not look fresh after restamping: every copy keeps the first one's local
// stamp, so the loop's watchdog sees the stream frozen and then stale (SR-01). A peer stamp
// of zero is rejected as out of range.
TEST(LinkLoopback, ReceiverDoesNotRefreshAPeerThatRepeatsOldData_SR01) {
  RobotStateLink link("rxrep", InputLimits{10.0, 10.0});
  ASSERT_TRUE(link.matched());
  RegisteredWriter& w = link.w;
  auto state = [](std::uint64_t seq, std::int64_t stamp) {
    core::RobotState r;
    r.stamp_ns = stamp;
    r.seq = seq;
    r.tcp_pos_m = {0.5, 0.0, 0.4};
    wire::RobotState x{};
    to_wire(r, x);
    return x;
  };
  wire::RobotState s = state(1, 1'000'000);
  ASSERT_GE(w.write(&s), 0);
  for (std::uint64_t seq = 2; seq <= 4; ++seq) {
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
    s = state(seq, 1'000'000);  // the same cached state again
    ASSERT_GE(w.write(&s), 0);
  }
  s = state(5, 0);  // no capture time at all
  ASSERT_GE(w.write(&s), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  s = state(6, 2'000'000);  // the peer's clock moves again: new data
  ASSERT_GE(w.write(&s), 0);
  link.stop_after(6);
  EXPECT_EQ(link.rx.counters().accepted.load(), 5U);
  EXPECT_EQ(link.rx.counters().rejected[static_cast<std::size_t>(RxError::kOutOfRange)].load(), 1U);
  const std::lock_guard<std::mutex> lock(link.sink.mu);
  const std::vector<core::RobotState>& got = link.sink.got;
  ASSERT_EQ(got.size(), 6U);  // 5 accepted + the rejection marker of the zero stamp (issue 15)
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_EQ(got[i].stamp_ns, got[0].stamp_ns) << "copy " << i << " must not look fresh";
  }
  EXPECT_TRUE(core::is_rejected(got[4].flags));
  EXPECT_EQ(core::rejected_reason(got[4].flags), core::InvalidReason::kOutOfRange);
  EXPECT_FALSE(core::is_rejected(got[5].flags));
  EXPECT_GT(got[5].stamp_ns, got[0].stamp_ns) << "new data gets its receive time";
}

// link.shared_clock: peers on this host's clock keep their capture stamps, so a stream that
// arrives late but steadily ages by its capture time (SR-01) instead of looking fresh.
TEST(LinkLoopback, SharedClockKeepsThePeersCaptureStamps_SR01) {
  InputLimits limits{10.0, 10.0};
  limits.peer_clock_shared = true;
  RobotStateLink link("rxclk", limits);
  ASSERT_TRUE(link.matched());
  const std::int64_t captured = mono_ns() - 150'000'000;  // captured 150 ms ago (a delayed stream)
  core::RobotState r;
  r.stamp_ns = captured;
  r.seq = 1;
  r.tcp_pos_m = {0.5, 0.0, 0.4};
  wire::RobotState x{};
  to_wire(r, x);
  ASSERT_GE(link.w.write(&x), 0);
  link.stop_after(1);
  EXPECT_EQ(link.rx.counters().accepted.load(), 1U);
  const std::lock_guard<std::mutex> lock(link.sink.mu);
  ASSERT_EQ(link.sink.got.size(), 1U);
  EXPECT_EQ(link.sink.got[0].stamp_ns, captured);
}

// ROS 2 naming end to end: a reader and writer under the ROS 2 convention match and exchange.
TEST(LinkLoopback, Ros2NamingExchangesSamples) {
  LinkParams p = loopback_params("ros");
  p.naming = Naming::kRos2;
  Participant a(p);
  Participant b(p);
  wire::SafetyState proto{};
  RegisteredWriter w(a, Topic::kSafetyState, &proto);
  const QosPtr q = make_qos(Topic::kSafetyState, Role::kReader, p);
  Entity reader(dds_create_reader(b.subscriber(), b.topic(Topic::kSafetyState), q.get(), nullptr));
  ASSERT_TRUE(reader);
  char name[128];
  ASSERT_GE(dds_get_name(b.topic(Topic::kSafetyState), name, sizeof name), 0);
  EXPECT_STREQ(name, "rt/cellguard/safety_state");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w.matched_readers() == 0 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(w.matched_readers(), 0U);
  wire::SafetyState s{};
  s.seq = 77;
  s.mode = 3;
  ASSERT_GE(w.write(&s), 0);
  wire::SafetyState got{};
  void* ptr = &got;
  dds_sample_info_t info;
  int n = 0;
  while (n <= 0 && std::chrono::steady_clock::now() < end) {
    n = dds_take(reader.get(), &ptr, &info, 1, 1);
    if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(n, 1);
  EXPECT_EQ(got.seq, 77U);
  EXPECT_EQ(got.mode, 3);
}

// TypedReader (reader.hpp): a sample arrives through wait/take_each, and the reader tells which
// matched writer sent it (what a pinned override writer checks, SR-13).
TEST(LinkLoopback, TypedReaderTellsWhichMatchedWriterSentASample) {
  const LinkParams p = loopback_params("typed");
  Participant a(p);
  Participant b(p);
  TypedReader<wire::SafetyState> r(b, Topic::kSafetyState, kWatchWriters);
  wire::SafetyState proto{};
  RegisteredWriter w(a, Topic::kSafetyState, &proto);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w.matched_readers() == 0 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(w.matched_readers(), 0U);
  EXPECT_TRUE(r.writers_changed());
  EXPECT_FALSE(r.writers_changed()) << "a change is reported once";
  WriterHandle writers[4]{};
  ASSERT_EQ(r.matched_writers(writers, 4), 1);
  char guid[40];
  r.writer_guid(writers[0], guid);
  EXPECT_EQ(std::strlen(guid), 32U) << guid;
  wire::SafetyState s{};
  s.seq = 41;
  ASSERT_GE(w.write(&s), 0);
  std::size_t got = 0;
  WriterHandle from = 0;
  while (got == 0 && std::chrono::steady_clock::now() < end) {
    (void)r.wait(100'000'000);
    got = r.take_each([&](const wire::SafetyState& x) { EXPECT_EQ(x.seq, 41U); });
    if (got > 0) from = r.writer(0);
  }
  ASSERT_EQ(got, 1U);
  EXPECT_EQ(from, writers[0]);
}

}  // namespace
}  // namespace cellguard::link
