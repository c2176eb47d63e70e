// SPSC ring (issue 3 item 1; SR-07: wait-free, no allocation). Unit behaviour, then the stress
// test under two threads: every record carries a sequence number; none may be lost except
// those counted as dropped, none duplicated, order kept. Label "concurrent": TSan runs it.
#include <gtest/gtest.h>

#include <atomic>
#include <cellguard/rt/spsc_ring.hpp>
#include <cstdint>
#include <thread>
#include <vector>

namespace {

using cellguard::rt::SpscRing;

struct Rec {
  std::uint64_t seq{0};
  std::uint64_t check{0};  // seq * a constant: a torn or stale slot would not match
  std::uint8_t pad[48]{};
};
constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ULL;

TEST(SpscRing, CapacityIsUsableAndFullRingDropsAndCounts) {
  SpscRing<int, 8> r;
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(r.try_push(i)) << i;
  }
  EXPECT_FALSE(r.try_push(99));
  EXPECT_FALSE(r.try_push(100));
  EXPECT_EQ(r.dropped(), 2U);
  EXPECT_EQ(r.pushed(), 8U);
  EXPECT_EQ(r.size_approx(), 8U);
  int v = -1;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);  // FIFO; the refused records never appear
  }
  EXPECT_FALSE(r.try_pop(v));
  EXPECT_EQ(r.popped(), 8U);
  EXPECT_TRUE(r.try_push(7));  // room again after popping
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint32_t, 4> r;
  std::uint32_t next_out = 0;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(r.try_push(i));
    if (i % 3 == 2) {
      std::uint32_t v = 0;
      while (r.try_pop(v)) {
        ASSERT_EQ(v, next_out++);
      }
    }
  }
  EXPECT_EQ(r.dropped(), 0U);
}

TEST(SpscRing, DrainLatestKeepsNewestAndReportsSuperseded) {
  SpscRing<int, 16> r;
  int v = -1;
  EXPECT_EQ(r.drain_latest(v), 0U);
  EXPECT_EQ(v, -1);  // untouched when empty
  for (int i = 1; i <= 5; ++i) r.try_push(i);
  EXPECT_EQ(r.drain_latest(v), 5U);
  EXPECT_EQ(v, 5);
  EXPECT_EQ(r.read_available(), 0U);
  r.try_push(6);
  EXPECT_EQ(r.drain_latest(v), 1U);
  EXPECT_EQ(v, 6);
}

TEST(SpscRing, DrainLatestKeepAlsoReturnsTheNewestRecordToKeep) {
  // Issue 15: a source's rejection marker must not be superseded by a newer good record.
  SpscRing<int, 16> r;
  int v = -1;
  int kept = -1;
  bool found = true;
  const auto odd = [](int x) { return x % 2 != 0; };
  EXPECT_EQ(r.drain_latest_keep(v, kept, found, odd), 0U);
  EXPECT_FALSE(found);
  EXPECT_EQ(v, -1);
  for (int i : {2, 3, 4, 5, 6, 8}) r.try_push(i);
  EXPECT_EQ(r.drain_latest_keep(v, kept, found, odd), 6U);
  EXPECT_EQ(v, 8);
  EXPECT_TRUE(found);
  EXPECT_EQ(kept, 5);  // the newest odd one, not the first
  EXPECT_EQ(r.read_available(), 0U);
  for (int i : {10, 12}) r.try_push(i);
  EXPECT_EQ(r.drain_latest_keep(v, kept, found, odd), 2U);
  EXPECT_FALSE(found);  // none to keep this time
  EXPECT_EQ(v, 12);
  r.try_push(7);
  EXPECT_EQ(r.drain_latest_keep(v, kept, found, odd), 1U);
  EXPECT_TRUE(found);
  EXPECT_EQ(kept, 7);
  EXPECT_EQ(v, 7);  // the newest is also the one kept
}

TEST(SpscRing, SkipAndReadAvailable) {
  SpscRing<int, 8> r;
  for (int i = 0; i < 6; ++i) r.try_push(i);
  EXPECT_EQ(r.read_available(), 6U);
  EXPECT_EQ(r.skip(4), 4U);
  int v = 0;
  ASSERT_TRUE(r.try_pop(v));
  EXPECT_EQ(v, 4);
  EXPECT_EQ(r.skip(10), 1U);  // only what is there
  EXPECT_EQ(r.read_available(), 0U);
}

TEST(SpscRing, EmplaceAndConsumeInPlace) {
  SpscRing<Rec, 4> r;
  EXPECT_TRUE(r.try_emplace([](Rec& s) noexcept {
    s.seq = 42;
    s.check = 42 * kMul;
  }));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(r.try_emplace([](Rec& s) noexcept { s.seq = 1; }));
  bool called = false;
  EXPECT_FALSE(r.try_emplace([&called](Rec&) noexcept { called = true; }));
  EXPECT_FALSE(called) << "fill must not run when the ring is full";
  EXPECT_EQ(r.dropped(), 1U);
  EXPECT_EQ(r.write_available(), 0U);
  std::uint64_t seen = 0;
  EXPECT_TRUE(r.try_consume([&seen](const Rec& s) noexcept { seen = s.check; }));
  EXPECT_EQ(seen, 42 * kMul);
  EXPECT_EQ(r.write_available(), 1U);
}

TEST(SpscRing, IndicesSitOnSeparateCacheLines) {
  // The producer's and consumer's indices must not share a line (false sharing): the layout
  // is checked through the object size, which includes the padding of both index lines.
  EXPECT_GE(sizeof(SpscRing<char, 2>), 3 * cellguard::rt::kCacheLineBytes);
  EXPECT_EQ(alignof(SpscRing<char, 2>), cellguard::rt::kCacheLineBytes);
}

// ---- two threads ------------------------------------------------------------------------------

#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t kRecords = 1'000'000;  // TSan is ~10x slower; still a million
#else
constexpr std::uint64_t kRecords = 5'000'000;
#endif

// Producer pushes seq 0..n-1 (a refused push is a counted drop and the record is gone);
// consumer checks strictly increasing order, no duplicate, payload intact, and that
// received + dropped == sent.
template <std::size_t N>
void stress(bool consumer_slow) {
  auto ring = std::make_unique<SpscRing<Rec, N>>();
  std::atomic<bool> done{false};
  std::uint64_t refused_by_producer = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kRecords; ++i) {
      Rec r;
      r.seq = i;
      r.check = i * kMul;
      if (!ring->try_push(r)) ++refused_by_producer;
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0;
  std::uint64_t last = 0;
  bool first = true;
  std::uint64_t bad_order = 0;
  std::uint64_t bad_payload = 0;
  Rec r;
  for (;;) {
    if (ring->try_pop(r)) {
      if (!first && r.seq <= last) ++bad_order;
      if (r.check != r.seq * kMul) ++bad_payload;
      last = r.seq;
      first = false;
      ++received;
      if (consumer_slow && (received % 64) == 0) std::this_thread::yield();
    } else if (done.load(std::memory_order_acquire) && ring->read_available() == 0) {
      break;
    }
  }
  producer.join();
  EXPECT_EQ(bad_order, 0U) << "records duplicated or reordered";
  EXPECT_EQ(bad_payload, 0U) << "a record was torn or stale";
  EXPECT_EQ(received + ring->dropped(), kRecords) << "records lost without being counted";
  EXPECT_EQ(ring->dropped(), refused_by_producer);
  EXPECT_EQ(ring->pushed(), received);
}

TEST(SpscRingConcurrent, MillionsOfRecordsNoneLostUncountedNoneDuplicatedOrderKept) { stress<1024>(false); }

TEST(SpscRingConcurrent, SmallRingWithSlowConsumerDropsOnlyCounted) {
  // A 16-slot ring and a consumer that yields: the producer must hit "full" often.
  stress<16>(true);
}

TEST(SpscRingConcurrent, DrainLatestUnderConcurrencyNeverGoesBackwards) {
  auto ring = std::make_unique<SpscRing<Rec, 64>>();
  std::atomic<bool> done{false};
  constexpr std::uint64_t kDrainRecords = kRecords / 10;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kDrainRecords; ++i) {
      Rec r;
      r.seq = i;
      r.check = i * kMul;
      while (!ring->try_push(r)) std::this_thread::yield();  // lossless here: count via taken
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0;
  std::uint64_t taken = 0;
  std::uint64_t regressions = 0;
  std::uint64_t torn = 0;
  Rec r;
  while (!(done.load(std::memory_order_acquire) && ring->read_available() == 0)) {
    const std::size_t k = ring->drain_latest(r);
    if (k == 0) continue;
    taken += k;
    if (r.seq <= last) ++regressions;
    if (r.check != r.seq * kMul) ++torn;
    last = r.seq;
  }
  producer.join();
  EXPECT_EQ(regressions, 0U);
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(last, kDrainRecords) << "the newest record must be the last one pushed";
  EXPECT_EQ(taken, kDrainRecords) << "drain_latest must account for every record it discards";
}

TEST(SpscRingConcurrent, DrainLatestKeepNeverLosesTheNewestMarkedRecord) {
  // Every 10th record is "marked" (a rejection marker). After each drain the kept record must
  // be exactly the newest marked one among the records that drain took (oracle: the sequence
  // numbers), never torn, and the newest record must never go backwards.
  auto ring = std::make_unique<SpscRing<Rec, 64>>();
  std::atomic<bool> done{false};
  constexpr std::uint64_t kN = kRecords / 10;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) {
      Rec r;
      r.seq = i;
      r.check = i * kMul;
      while (!ring->try_push(r)) std::this_thread::yield();
    }
    done.store(true, std::memory_order_release);
  });
  const auto marked = [](const Rec& r) { return r.seq % 10 == 0; };
  std::uint64_t last = 0;
  std::uint64_t taken = 0;
  std::uint64_t wrong_kept = 0;
  std::uint64_t torn = 0;
  std::uint64_t regressions = 0;
  std::uint64_t markers_seen = 0;
  Rec r;
  Rec kept;
  bool found = false;
  while (!(done.load(std::memory_order_acquire) && ring->read_available() == 0)) {
    const std::size_t k = ring->drain_latest_keep(r, kept, found, marked);
    if (k == 0) continue;
    taken += k;
    if (r.seq <= last || r.seq - last != k) ++regressions;  // took exactly (last, r.seq]
    if (r.check != r.seq * kMul) ++torn;
    const std::uint64_t newest_marked = r.seq / 10 * 10;  // the oracle
    const bool expect = newest_marked > last;
    if (found != expect || (found && (kept.seq != newest_marked || kept.check != kept.seq * kMul))) ++wrong_kept;
    if (found) ++markers_seen;
    last = r.seq;
  }
  producer.join();
  EXPECT_EQ(regressions, 0U);
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(wrong_kept, 0U);
  EXPECT_EQ(taken, kN);
  EXPECT_GT(markers_seen, 0U);
}

}  // namespace
