// The clock estimate (clock_estimate.hpp) on its own: exchanges built from a known offset and
// known one-way delays, so the truth is here; the bound |estimate - offset| <= uncertainty must
// hold whatever the asymmetry, and the conversions must never make a stamp look younger.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "cellguard/link/clock_estimate.hpp"
#include "cellguard/link/dds_xml.hpp"

namespace cellguard::link {
namespace {

constexpr std::int64_t kMs = 1'000'000;

/// One exchange with the peer's clock = ours + offset, delays d1 (to the peer), d2 (back) and
/// the peer holding the probe for `hold`.
ClockExchange exchange(std::int64_t t1, std::int64_t offset, std::int64_t d1, std::int64_t d2, std::int64_t hold) {
  ClockExchange x;
  x.t1_ns = t1;
  x.t2_ns = t1 + d1 + offset;
  x.t3_ns = x.t2_ns + hold;
  x.t4_ns = t1 + d1 + hold + d2;
  return x;
}

TEST(ClockEstimate, SymmetricDelaysGiveTheOffsetExactly_SR15) {
  ClockFilter f(0.0, 5'000 * kMs);
  ASSERT_TRUE(f.add(exchange(10 * kMs, 123'456'789, 300'000, 300'000, 50'000)));
  const ClockEstimate e = f.estimate(11 * kMs);
  ASSERT_TRUE(e.valid);
  EXPECT_EQ(e.offset_ns, 123'456'789);
  EXPECT_EQ(e.rtt_ns, 600'000);
  EXPECT_EQ(e.uncertainty_ns, 300'000);
}

TEST(ClockEstimate, TheBoundHoldsForAnyAsymmetryAndConversionsAreConservative_SR15) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> delay(0, 40 * kMs);
  std::uniform_int_distribution<std::int64_t> offs(-1'000'000 * kMs, 1'000'000 * kMs);
  for (int i = 0; i < 20000; ++i) {
    ClockFilter f(200.0, 5'000 * kMs);
    const std::int64_t offset = offs(rng);
    const std::int64_t t1 = 5'000 * kMs + i;
    const ClockExchange x = exchange(t1, offset, delay(rng), delay(rng), delay(rng) / 10);
    ASSERT_TRUE(f.add(x));
    const ClockEstimate e = f.estimate(x.t4_ns);
    ASSERT_TRUE(e.valid);
    ASSERT_LE(std::abs(e.offset_ns - offset), e.uncertainty_ns) << i;
    // A peer stamp taken at our time T: converted at its earliest, never after T.
    const std::int64_t T = x.t4_ns + 7 * kMs;
    const std::int64_t remote = T + offset;
    ASSERT_LE(earliest_local_ns(remote, e), T);
    ASSERT_GE(earliest_local_ns(remote, e), T - 2 * e.uncertainty_ns);
  }
}

TEST(ClockEstimate, ShortestRoundTripWinsAndOldOnesFadeWithDrift_SR15) {
  ClockFilter f(100.0, 5'000 * kMs);
  const std::int64_t off = 42 * kMs;
  ASSERT_TRUE(f.add(exchange(1'000 * kMs, off, 10 * kMs, 2 * kMs, 0)));  // rtt 12 ms
  ASSERT_TRUE(f.add(exchange(1'100 * kMs, off, 100'000, 100'000, 0)));   // rtt 0.2 ms
  ASSERT_TRUE(f.add(exchange(1'200 * kMs, off, 3 * kMs, 3 * kMs, 0)));   // rtt 6 ms
  ClockEstimate e = f.estimate(1'300 * kMs);
  EXPECT_EQ(e.rtt_ns, 200'000);
  EXPECT_EQ(e.exchanges, 3u);
  // 199.8 ms after it (t4 = 1100.2 ms), the bound has grown by 100 ppm x 199.8 ms = 19.98 us.
  EXPECT_NEAR(static_cast<double>(e.uncertainty_ns), 100'000.0 + 19'980.0, 2.0);
  // Long after, drift makes a fresh but longer exchange better: 1 s x 100 ppm = 0.1 ms.
  ASSERT_TRUE(f.add(exchange(4'000 * kMs, off, 120'000, 120'000, 0)));  // rtt 0.24 ms, fresh
  e = f.estimate(4'001 * kMs);
  EXPECT_EQ(e.rtt_ns, 240'000);
  // Nothing within max age: invalid (a peer that stopped answering is no longer dated).
  EXPECT_FALSE(f.estimate(10'000 * kMs).valid);
}

TEST(ClockEstimate, InconsistentExchangesAreRefused) {
  ClockFilter f;
  ClockExchange x = exchange(10 * kMs, 0, kMs, kMs, 0);
  x.t3_ns = x.t2_ns - 1;  // answered before it was received
  EXPECT_FALSE(f.add(x));
  x = exchange(10 * kMs, 0, kMs, kMs, 0);
  x.t4_ns = x.t1_ns - 1;  // received before it was sent
  EXPECT_FALSE(f.add(x));
  x = exchange(10 * kMs, 0, kMs, kMs, 5 * kMs);
  x.t3_ns += 10 * kMs;  // the peer claims to have held it longer than the round trip
  EXPECT_FALSE(f.add(x));
  EXPECT_FALSE(f.estimate(11 * kMs).valid);
}

TEST(ClockEstimate, SharedEstimateReadsWholeSnapshotsWhileWritten) {
  SharedClockEstimate s;
  EXPECT_FALSE(s.load().valid);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::int64_t i = 1; !stop.load(); ++i) {
      ClockEstimate e;
      e.valid = true;
      e.offset_ns = i;
      e.uncertainty_ns = 2 * i;
      e.rtt_ns = 4 * i;
      e.measured_ns = 8 * i;
      s.store(e);
    }
  });
  for (int k = 0; k < 200000; ++k) {
    const ClockEstimate e = s.load();
    if (!e.valid) continue;
    ASSERT_EQ(e.uncertainty_ns, 2 * e.offset_ns);
    ASSERT_EQ(e.rtt_ns, 4 * e.offset_ns);
    ASSERT_EQ(e.measured_ns, 8 * e.offset_ns);
  }
  stop = true;
  writer.join();
}

TEST(DdsXml, UnicastFragmentsAndRejectedNames) {
  EXPECT_EQ(loopback_dds_xml(),
            "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
            "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20"
            "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>");
  UnicastXml x;
  x.interface = "10.42.0.1";
  x.peers = {"10.42.0.1", "10.42.0.2", "robot-pc.cell"};
  x.max_auto_participant_index = 9;
  const std::string s = unicast_dds_xml(x);
  EXPECT_NE(s.find("<NetworkInterface address=\"10.42.0.1\"/>"), std::string::npos) << s;
  EXPECT_NE(s.find("<Peer address=\"robot-pc.cell\"/>"), std::string::npos) << s;
  EXPECT_NE(s.find("<MaxAutoParticipantIndex>9<"), std::string::npos) << s;
  x.peers = {"a\"/><Peer address=\"evil"};
  EXPECT_EQ(unicast_dds_xml(x), "") << "no XML injection through a name";
  x.peers = {};
  EXPECT_EQ(unicast_dds_xml(x), "");
  x.peers = {"10.0.0.1"};
  x.interface = "eth 0";
  EXPECT_EQ(unicast_dds_xml(x), "");
  x.interface = "eth0";
  x.max_auto_participant_index = 500;
  EXPECT_EQ(unicast_dds_xml(x), "");
}

}  // namespace
}  // namespace cellguard::link
