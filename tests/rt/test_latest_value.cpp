// Latest-value channel (triple buffer): never a torn record, never older than one already
// read, overwrites counted. The record carries a checksum over its whole payload, so a torn
// copy (half old, half new) cannot pass. Label "concurrent": TSan runs it.
#include <gtest/gtest.h>

#include <atomic>
#include <cellguard/rt/latest_value.hpp>
#include <cstdint>
#include <thread>

namespace {

using cellguard::rt::LatestValue;

struct Big {
  std::uint64_t seq{0};
  std::uint64_t words[62]{};  // 512 bytes: a copy takes many stores
  std::uint64_t checksum{0};
};

Big make(std::uint64_t seq) {
  Big b;
  b.seq = seq;
  std::uint64_t x = seq * 0x9E3779B97F4A7C15ULL + 1;
  std::uint64_t sum = seq;
  for (auto& w : b.words) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    w = x;
    sum = sum * 31 + w;
  }
  b.checksum = sum;
  return b;
}

bool intact(const Big& b) {
  std::uint64_t sum = b.seq;
  for (const auto w : b.words) sum = sum * 31 + w;
  return sum == b.checksum;
}

TEST(LatestValue, ReadsOnlyNewValuesAndCountsOverwrites) {
  LatestValue<Big> ch;
  Big out;
  EXPECT_FALSE(ch.try_read_new(out)) << "nothing published yet";
  ch.write(make(1));
  ASSERT_TRUE(ch.try_read_new(out));
  EXPECT_EQ(out.seq, 1U);
  EXPECT_FALSE(ch.try_read_new(out)) << "the same value is not new twice";
  EXPECT_EQ(out.seq, 1U);
  ch.write(make(2));
  ch.write(make(3));
  ch.write(make(4));
  ASSERT_TRUE(ch.try_read_new(out));
  EXPECT_EQ(out.seq, 4U) << "only the newest matters";
  EXPECT_TRUE(intact(out));
  EXPECT_EQ(ch.writes(), 4U);
  EXPECT_EQ(ch.overwritten(), 2U) << "values 2 and 3 were never read";
}

TEST(LatestValue, WriteWithFillsInPlace) {
  LatestValue<Big> ch;
  ch.write_with([](Big& b) noexcept { b = make(9); });
  Big out;
  ASSERT_TRUE(ch.try_read_new(out));
  EXPECT_EQ(out.seq, 9U);
  EXPECT_TRUE(intact(out));
}

#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t kWrites = 300'000;
#else
constexpr std::uint64_t kWrites = 2'000'000;
#endif

TEST(LatestValueConcurrent, NeverTornNeverBackwards) {
  auto ch = std::make_unique<LatestValue<Big>>();
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) ch->write(make(i));
    done.store(true, std::memory_order_release);
  });
  std::uint64_t reads = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  std::uint64_t last = 0;
  Big b;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    if (ch->try_read_new(b)) {
      ++reads;
      if (!intact(b)) ++torn;
      if (b.seq <= last) ++backwards;
      last = b.seq;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_EQ(last, kWrites) << "the final value must be seen";
  EXPECT_GT(reads, 1U);
  // Every write was either read or overwritten (the final read covers the last one).
  EXPECT_EQ(reads + ch->overwritten(), kWrites);
}

}  // namespace
