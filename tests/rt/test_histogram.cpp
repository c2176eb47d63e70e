// Fixed-bucket histograms of the timing evidence (SR-12): bucket edges, O(1) placement,
// conservative quantiles, exact extremes.
#include <gtest/gtest.h>

#include <cellguard/rt/histogram.hpp>
#include <cstdint>
#include <random>

namespace {

using cellguard::rt::LatencyHistogram;

TEST(Histogram, EveryValueLandsInTheBucketWhoseEdgesContainIt) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200'000; ++i) {
    // log-uniform over 1 ns .. 1 s
    const double e = std::uniform_real_distribution<double>(0.0, 9.0)(rng);
    const auto v = static_cast<std::int64_t>(std::pow(10.0, e));
    const std::size_t b = LatencyHistogram::bucket_of(v);
    ASSERT_LT(b, LatencyHistogram::kBucketCount);
    ASSERT_LE(LatencyHistogram::bucket_lower_ns(b), v) << v;
    ASSERT_LT(v, LatencyHistogram::bucket_upper_ns(b)) << v;
  }
}

TEST(Histogram, BucketsAreContiguousAndAtMostOneEighthWide) {
  for (std::size_t i = 1; i < LatencyHistogram::kOverflowBucket; ++i) {
    const std::int64_t lo = LatencyHistogram::bucket_lower_ns(i);
    const std::int64_t hi = LatencyHistogram::bucket_upper_ns(i);
    ASSERT_EQ(hi, LatencyHistogram::bucket_lower_ns(i + 1));
    ASSERT_GT(hi, lo);
    EXPECT_LE(static_cast<double>(hi - lo) / static_cast<double>(lo), 0.125 + 1e-12) << i;
    EXPECT_EQ(LatencyHistogram::bucket_of(lo), i);
    EXPECT_EQ(LatencyHistogram::bucket_of(hi - 1), i);
  }
}

TEST(Histogram, UnderflowOverflowAndNegative) {
  EXPECT_EQ(LatencyHistogram::bucket_of(-5), 0U);
  EXPECT_EQ(LatencyHistogram::bucket_of(0), 0U);
  EXPECT_EQ(LatencyHistogram::bucket_of(std::int64_t{1} << 28), LatencyHistogram::kOverflowBucket);
  EXPECT_EQ(LatencyHistogram::bucket_of(std::int64_t{60} * 1'000'000'000), LatencyHistogram::kOverflowBucket);
  EXPECT_EQ(LatencyHistogram::bucket_of((std::int64_t{1} << 28) - 1), LatencyHistogram::kOverflowBucket - 1);
}

TEST(Histogram, StatisticsAndConservativeQuantiles) {
  LatencyHistogram h;
  // 990 samples of 1000 ns, 9 of 50 us, 1 of 3 ms at tick 77.
  for (int i = 0; i < 990; ++i) h.record(1000, static_cast<std::uint64_t>(i));
  for (int i = 0; i < 9; ++i) h.record(50'000, 1000);
  h.record(3'000'000, 77);
  const auto s = h.snapshot();
  EXPECT_EQ(s.count, 1000U);
  EXPECT_EQ(s.min_ns, 1000);
  EXPECT_EQ(s.max_ns, 3'000'000);
  EXPECT_EQ(s.max_at_tick, 77U);
  EXPECT_DOUBLE_EQ(s.mean_ns(), (990.0 * 1000 + 9.0 * 50'000 + 3'000'000) / 1000.0);
  // Quantiles are upper bucket edges: never below the true value, at most 12.5 % above.
  const std::int64_t p50 = s.quantile_upper_ns(0.5);
  EXPECT_GE(p50, 1000);
  EXPECT_LE(p50, 1125);
  const std::int64_t p995 = s.quantile_upper_ns(0.995);
  EXPECT_GE(p995, 50'000);
  EXPECT_LE(p995, 56'250);
  EXPECT_EQ(s.quantile_upper_ns(1.0), 3'000'000) << "q = 1 is the exact maximum";
}

TEST(Histogram, EmptySnapshot) {
  LatencyHistogram h;
  const auto s = h.snapshot();
  EXPECT_EQ(s.count, 0U);
  EXPECT_EQ(s.quantile_upper_ns(0.99), 0);
  EXPECT_DOUBLE_EQ(s.mean_ns(), 0.0);
}

}  // namespace
