// DriverStatus: the block a driver thread writes and the control loop's watchdogs read
// (supports SR-01: the watchdogs decide "stale / not ready / unhealthy" from it).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"

using cellguard::driver_common::DriverHealth;
using cellguard::driver_common::DriverReason;
using cellguard::driver_common::DriverStatus;

TEST(DriverStatus, StartsNotReadyWithoutHeartbeat_SR01) {
  DriverStatus s;
  EXPECT_EQ(s.health(), DriverHealth::kNotReady);
  EXPECT_EQ(s.reason(), DriverReason::kStarting);
  EXPECT_EQ(s.heartbeat_ns(), 0);
  EXPECT_TRUE(s.heartbeat_stale(1'000'000'000, 100'000'000));  // never beat -> stale
}

TEST(DriverStatus, HeartbeatAgeDecidesStaleness_SR01) {
  DriverStatus s;
  s.beat(1'000'000'000);
  EXPECT_FALSE(s.heartbeat_stale(1'050'000'000, 100'000'000));
  EXPECT_FALSE(s.heartbeat_stale(1'100'000'000, 100'000'000));
  EXPECT_TRUE(s.heartbeat_stale(1'100'000'001, 100'000'000));
}

TEST(DriverStatus, HealthAndReasonSetTogetherAndCountersCount) {
  DriverStatus s;
  s.set_health(DriverHealth::kUnhealthy, DriverReason::kFrozenFrame);
  s.add_frame();
  s.add_frame();
  s.add_drop();
  s.add_error();
  s.add_recovery();
  const auto snap = s.snapshot();
  EXPECT_EQ(snap.health, DriverHealth::kUnhealthy);
  EXPECT_EQ(snap.reason, DriverReason::kFrozenFrame);
  EXPECT_EQ(snap.frames, 2U);
  EXPECT_EQ(snap.drops, 1U);
  EXPECT_EQ(snap.errors, 1U);
  EXPECT_EQ(snap.recoveries, 1U);
  EXPECT_STREQ(to_string(DriverReason::kFrozenFrame), "frozen frame");
  EXPECT_STREQ(to_string(DriverHealth::kUnhealthy), "unhealthy");
}

// A reader on another thread never sees a health value paired with another value's reason.
TEST(DriverStatus, ConcurrentReaderSeesConsistentPairs_SR01) {
  DriverStatus s;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int i = 0; !stop.load(); ++i) {
      if (i % 2 == 0) {
        s.set_health(DriverHealth::kOk, DriverReason::kNone);
      } else {
        s.set_health(DriverHealth::kUnhealthy, DriverReason::kDeviceLost);
      }
      s.add_frame();
    }
  });
  std::uint64_t last_frames = 0;
  for (int i = 0; i < 200000; ++i) {
    const auto snap = s.snapshot();
    const bool ok_pair = snap.health == DriverHealth::kOk && snap.reason == DriverReason::kNone;
    const bool bad_pair = snap.health == DriverHealth::kUnhealthy && snap.reason == DriverReason::kDeviceLost;
    const bool initial = snap.health == DriverHealth::kNotReady && snap.reason == DriverReason::kStarting;
    ASSERT_TRUE(ok_pair || bad_pair || initial) << i;
    ASSERT_GE(snap.frames, last_frames);  // counters never go backwards
    last_frames = snap.frames;
  }
  stop = true;
  writer.join();
}

namespace {
struct BoundedRing {
  int stored{0};
  int capacity{2};
  bool try_push(const int&) noexcept {
    if (stored >= capacity) {
      return false;
    }
    ++stored;
    return true;
  }
};
}  // namespace

TEST(RecordSink, RingSinkForwardsAndReportsFull) {
  BoundedRing ring;
  cellguard::driver_common::RingSink<int, BoundedRing> sink(ring);
  cellguard::driver_common::RecordSink<int>& base = sink;
  EXPECT_TRUE(base.try_push(1));
  EXPECT_TRUE(base.try_push(2));
  EXPECT_FALSE(base.try_push(3));  // full: refused, not blocked
  EXPECT_EQ(ring.stored, 2);
}
