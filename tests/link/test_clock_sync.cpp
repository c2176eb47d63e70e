// Clock probes over loopback DDS (clock_sync.hpp), in one process: the requester's estimate of a
// responder on the same clock must bound the true offset (0); a receiver that requires the
// estimate rejects records until there is one, then dates them no later than their capture and
// reports the one-way delay; a node's health report reaches its reader.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/dds_xml.hpp"
#include "cellguard/link/node_health.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/link/receiver.hpp"
#include "link/child_process.hpp"

namespace cellguard::link {
namespace {

using test::mono_ns;

LinkParams params(const char* tag) {
  LinkParams p;
  p.partition = std::string("clock-") + tag + "-" + std::to_string(getpid());
  p.dds_config = loopback_dds_xml();
  p.security.enabled = false;  // in-process plumbing; the secured link: test_security_attacks.cpp
  return p;
}

bool wait_for(const std::function<bool()>& f, int ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return f();
}

TEST(ClockSync, RequesterBoundsTheOffsetOfAResponderOnTheSameClock_SR15) {
  Participant a(params("pair"));
  Participant b(params("pair"));
  ClockSyncOptions ao;
  ao.own_streams = kStreamBitOverride;
  ao.probe = true;
  ao.probe_period_ns = 20'000'000;
  ClockSync requester(a, ao);
  ClockSyncOptions bo;
  bo.own_streams = kStreamBitRobotState;
  ClockSync responder(b, bo);
  requester.start();
  responder.start();
  ASSERT_TRUE(wait_for([&] { return requester.estimate(kStreamBitRobotState).valid; }, 5000))
      << "no estimate; probes sent " << requester.counters().probes_sent.load() << ", answered "
      << responder.counters().probes_answered.load();
  // Several exchanges, then the bound must hold at every look (the truth: offset 0).
  for (int i = 0; i < 50; ++i) {
    const ClockEstimate e = requester.estimate(kStreamBitRobotState);
    ASSERT_TRUE(e.valid);
    ASSERT_LE(std::abs(e.offset_ns), e.uncertainty_ns) << "offset " << e.offset_ns << " bound " << e.uncertainty_ns;
    ASSERT_LT(e.uncertainty_ns, 20'000'000) << "loopback round trips are short";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(requester.estimate(kStreamBitObstacles).valid) << "nobody announced obstacles";
  EXPECT_FALSE(responder.estimate(kStreamBitOverride).valid) << "the responder does not probe";
  EXPECT_GT(requester.counters().echoes_accepted.load(), 5U);
  std::printf("[measure] loopback clock probe: offset %lld ns, bound %lld ns after %llu exchanges\n",
              static_cast<long long>(requester.estimate(kStreamBitRobotState).offset_ns),
              static_cast<long long>(requester.estimate(kStreamBitRobotState).uncertainty_ns),
              static_cast<unsigned long long>(requester.counters().echoes_accepted.load()));
  requester.stop();
  responder.stop();
}

// An echo counts only with the send time the requester sent: a responder that alters it (a bug,
// or worse) could shrink the round trip and with it the bound.
TEST(ClockSync, EchoesWithAnAlteredSendTimeAreRefused_SR15) {
  Participant a(params("forge"));
  Participant b(params("forge"));
  ClockSyncOptions ao;
  ao.own_streams = kStreamBitOverride;
  ao.probe = true;
  ao.probe_period_ns = 20'000'000;
  ClockSync requester(a, ao);
  TypedReader<wire::ClockProbe, 1> probes(b, Topic::kClockProbe);
  wire::ClockEcho proto{};
  RegisteredWriter echo(b, Topic::kClockEcho, &proto);
  requester.start();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  std::uint64_t forged = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (probes.take() == 1 && probes.valid(0)) {
      const wire::ClockProbe& pr = probes.sample(0);
      wire::ClockEcho e{};
      e.requester_id = pr.requester_id;
      e.seq = pr.seq;
      e.t1_ns = pr.t1_ns + 1'000'000;  // "sent 1 ms later than it was"
      e.t2_ns = mono_ns();
      e.t3_ns = e.t2_ns;
      e.responder_id = 77;
      e.streams = kStreamBitRobotState;
      ASSERT_GE(echo.write(&e), 0);
      ++forged;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  requester.stop();
  ASSERT_GT(forged, 5U);
  EXPECT_FALSE(requester.estimate(kStreamBitRobotState).valid);
  EXPECT_GT(requester.counters().echoes_rejected.load(), 3U);
  EXPECT_EQ(requester.counters().echoes_accepted.load(), 0U);
}

struct Sink final : driver_common::RecordSink<core::RobotState> {
  bool try_push(const core::RobotState& r) noexcept override {
    const std::lock_guard<std::mutex> lock(mu);
    got.push_back(r);
    return true;
  }
  std::mutex mu;
  std::vector<core::RobotState> got;
};

TEST(ClockSync, ReceiverRequiringTheEstimateDatesRecordsNoLaterThanTheirCapture_SR01) {
  Participant ctrl(params("rx"));
  Participant robot(params("rx"));
  ClockSyncOptions co;
  co.own_streams = kStreamBitOverride;
  co.probe = true;
  co.probe_period_ns = 20'000'000;
  ClockSync clock(ctrl, co);
  clock.start();
  Receiver rx(ctrl, RxStream::kRobotState, InputLimits{10.0, 10.0}, nullptr);
  Sink sink;
  rx.set_sink(&sink);
  rx.set_clock(&clock, kStreamBitRobotState, true);
  rx.start();
  wire::RobotState proto{};
  RegisteredWriter w(robot, Topic::kRobotState, &proto);
  ASSERT_TRUE(wait_for([&] { return w.matched_readers() > 0; }, 5000));
  std::uint64_t seq = 0;
  auto send = [&](std::int64_t captured) {
    core::RobotState r;
    r.stamp_ns = captured;
    r.seq = ++seq;
    r.tcp_pos_m = {0.5, 0.0, 0.4};
    wire::RobotState x{};
    to_wire(r, x);
    ASSERT_GE(w.write(&x), 0);
  };
  // No responder for robot states yet: nothing can be dated; only rejection markers (reason
  // "stamp") reach the loop, which stops on them as on any invalid record (issue 15).
  for (int i = 0; i < 5; ++i) {
    send(mono_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(wait_for([&] { return rx.counters().rejected[static_cast<std::size_t>(RxError::kNoClock)].load() == 5; }, 2000));
  EXPECT_EQ(rx.counters().accepted.load(), 0U);
  // The robot interface answers probes: its records are dated from then on.
  ClockSyncOptions ro;
  ro.own_streams = kStreamBitRobotState;
  ClockSync robot_clock(robot, ro);
  robot_clock.start();
  ASSERT_TRUE(wait_for([&] { return clock.estimate(kStreamBitRobotState).valid; }, 5000));
  std::vector<std::int64_t> captured;
  for (int i = 0; i < 20; ++i) {
    const std::int64_t c = mono_ns() - 80'000'000;  // captured 80 ms before sent: a slow peer pipeline
    captured.push_back(c);
    send(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  ASSERT_TRUE(wait_for([&] { return rx.counters().accepted.load() >= 19; }, 2000));
  rx.stop();
  const std::lock_guard<std::mutex> lock(sink.mu);
  std::size_t markers = 0;
  std::size_t dated = 0;
  for (const core::RobotState& r : sink.got) {
    if (core::is_rejected(r.flags)) {
      EXPECT_EQ(core::rejected_reason(r.flags), core::InvalidReason::kStamp);
      ++markers;
      continue;
    }
    ++dated;
    const std::int64_t truth = captured[static_cast<std::size_t>(r.seq - 6)];
    EXPECT_LE(r.stamp_ns, truth) << "dated later than it was captured (seq " << r.seq << ")";
    EXPECT_GE(r.stamp_ns, truth - 40'000'000) << "the bound is the loopback round trip, not more";
  }
  EXPECT_EQ(markers, 5U) << "each undatable record is a rejection marker";
  EXPECT_GE(dated, 19U);
  EXPECT_GE(rx.counters().max_delay_ns.load(), 79'000'000) << "the pipeline shows as an 80 ms one-way delay";
  EXPECT_LT(rx.counters().last_delay_ns.load(), 120'000'000);
  EXPECT_GE(rx.counters().delay_bound_ns.load(), 0);
  robot_clock.stop();
  clock.stop();
}

TEST(NodeHealth, ReportsReachTheReaderAndAgeOut) {
  Participant node(params("health"));
  Participant ctrl(params("health"));
  NodeHealthWriter wr(node);
  NodeHealthReader rd(ctrl);
  NodeHealthReport r;
  r.stamp_ns = mono_ns();
  r.streams = kStreamBitObstacles;
  r.camera.health = 0;
  r.camera.frames = 1234;
  r.camera.pipeline_ns = 7'000'000;
  NodeHealthReport got;
  ASSERT_TRUE(wait_for([&] {
    (void)wr.write(r);
    rd.poll(mono_ns());
    return rd.latest(kStreamBitObstacles, mono_ns(), 1'000'000'000, got);
  }, 5000));
  EXPECT_EQ(got.camera.frames, 1234U);
  EXPECT_EQ(got.camera.pipeline_ns, 7'000'000);
  EXPECT_EQ(got.kinect.health, 255) << "this node has no Kinect";
  EXPECT_FALSE(rd.latest(kStreamBitSkeletons, mono_ns(), 1'000'000'000, got));
  EXPECT_FALSE(rd.latest(kStreamBitObstacles, mono_ns() + 2'000'000'000, 1'000'000'000, got)) << "too old";
  // A report with an unknown health code is refused.
  r.camera.health = 9;
  (void)wr.write(r);
  ASSERT_TRUE(wait_for([&] {
    rd.poll(mono_ns());
    return rd.rejected() > 0;
  }, 3000));
}

}  // namespace
}  // namespace cellguard::link
