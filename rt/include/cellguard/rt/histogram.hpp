#pragma once
// Fixed-bucket latency histogram (STYLE 11, SR-12): no allocation, O(1) record, log-spaced
// buckets in nanoseconds — 8 sub-buckets per power of two (12.5 % relative width) from 64 ns to
// 2^28 ns (268 ms), plus an underflow bucket [0, 64 ns) and an overflow bucket [268 ms, inf).
// One writer (the loop thread) records; any thread may read a snapshot at any time. Counters
// are relaxed atomics written with plain load/store by the single writer, so recording costs
// about as much as a non-atomic increment and a reader never sees a torn counter.
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace cellguard::rt {

class LatencyHistogram {
 public:
  static constexpr unsigned kSubBits = 3;
  static constexpr std::size_t kSubBuckets = 1U << kSubBits;  ///< per power of two
  static constexpr unsigned kMinShift = 6;                     ///< first regular bucket: 64 ns
  static constexpr std::size_t kOctaves = 22;                  ///< 64 ns .. 2^28 ns
  static constexpr std::size_t kBucketCount = 1 + kOctaves * kSubBuckets + 1;
  static constexpr std::size_t kOverflowBucket = kBucketCount - 1;

  /// Bucket index of a duration (negative durations land in the underflow bucket). RT-safe.
  static constexpr std::size_t bucket_of(std::int64_t ns) noexcept {
    if (ns < (std::int64_t{1} << kMinShift)) {
      return 0;
    }
    const auto v = static_cast<std::uint64_t>(ns);
    const unsigned msb = 63U - static_cast<unsigned>(std::countl_zero(v));
    const std::size_t octave = msb - kMinShift;
    if (octave >= kOctaves) {
      return kOverflowBucket;
    }
    const std::size_t sub = (v >> (msb - kSubBits)) & (kSubBuckets - 1);
    return 1 + octave * kSubBuckets + sub;
  }
  /// Inclusive lower edge of bucket i, ns.
  static constexpr std::int64_t bucket_lower_ns(std::size_t i) noexcept {
    if (i == 0) {
      return 0;
    }
    if (i >= kOverflowBucket) {
      return std::int64_t{1} << (kMinShift + kOctaves);
    }
    const std::size_t octave = (i - 1) / kSubBuckets;
    const std::size_t sub = (i - 1) % kSubBuckets;
    return static_cast<std::int64_t>((kSubBuckets + sub) << (octave + kMinShift - kSubBits));
  }
  /// Exclusive upper edge of bucket i, ns (int64 max for the overflow bucket).
  static constexpr std::int64_t bucket_upper_ns(std::size_t i) noexcept {
    return i >= kOverflowBucket ? std::numeric_limits<std::int64_t>::max() : bucket_lower_ns(i + 1);
  }

  struct Snapshot {
    std::array<std::uint64_t, kBucketCount> buckets{};
    std::uint64_t count{0};
    std::int64_t min_ns{0};
    std::int64_t max_ns{0};
    std::uint64_t max_at_tick{0};  ///< tick index where the maximum was seen
    std::int64_t sum_ns{0};
    /// Upper edge of the bucket holding the q-quantile (q in [0, 1]): a conservative value.
    /// The exact maximum is returned for q = 1 and whenever the edge would exceed it.
    [[nodiscard]] std::int64_t quantile_upper_ns(double q) const noexcept;
    [[nodiscard]] double mean_ns() const noexcept {
      return count == 0 ? 0.0 : static_cast<double>(sum_ns) / static_cast<double>(count);
    }
  };

  /// Adds one sample (writer thread only). tick tags the maximum. Real-time safe, O(1).
  void record(std::int64_t ns, std::uint64_t tick = 0) noexcept {
    bump(buckets_[bucket_of(ns)]);
    const std::uint64_t n = count_.load(std::memory_order_relaxed);
    if (n == 0 || ns < min_.load(std::memory_order_relaxed)) {
      min_.store(ns, std::memory_order_relaxed);
    }
    if (n == 0 || ns > max_.load(std::memory_order_relaxed)) {
      max_.store(ns, std::memory_order_relaxed);
      max_at_.store(tick, std::memory_order_relaxed);
    }
    sum_.store(sum_.load(std::memory_order_relaxed) + ns, std::memory_order_relaxed);
    count_.store(n + 1, std::memory_order_release);
  }

  /// Copies the counters (any thread). Buckets are read after count, so under concurrent
  /// recording the bucket total may exceed count by the samples added meanwhile; writers of a
  /// report use the bucket total. Real-time safe.
  [[nodiscard]] Snapshot snapshot() const noexcept {
    Snapshot s;
    s.count = count_.load(std::memory_order_acquire);
    s.min_ns = min_.load(std::memory_order_relaxed);
    s.max_ns = max_.load(std::memory_order_relaxed);
    s.max_at_tick = max_at_.load(std::memory_order_relaxed);
    s.sum_ns = sum_.load(std::memory_order_relaxed);
    for (std::size_t i = 0; i < kBucketCount; ++i) {
      s.buckets[i] = buckets_[i].load(std::memory_order_relaxed);
    }
    return s;
  }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_.load(std::memory_order_relaxed); }

 private:
  static void bump(std::atomic<std::uint64_t>& c) noexcept {
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  std::array<std::atomic<std::uint64_t>, kBucketCount> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> min_{0};
  std::atomic<std::int64_t> max_{0};
  std::atomic<std::uint64_t> max_at_{0};
  std::atomic<std::int64_t> sum_{0};
};

inline std::int64_t LatencyHistogram::Snapshot::quantile_upper_ns(double q) const noexcept {
  std::uint64_t total = 0;
  for (const std::uint64_t b : buckets) {
    total += b;
  }
  if (total == 0) {
    return 0;
  }
  if (!(q < 1.0)) {
    return max_ns;
  }
  const double want = (q > 0.0 ? q : 0.0) * static_cast<double>(total);
  std::uint64_t acc = 0;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    acc += buckets[i];
    if (buckets[i] != 0 && static_cast<double>(acc) >= want) {
      const std::int64_t edge = bucket_upper_ns(i);
      return edge < max_ns ? edge : max_ns;
    }
  }
  return max_ns;
}

static_assert(LatencyHistogram::bucket_of(63) == 0);
static_assert(LatencyHistogram::bucket_of(64) == 1);
static_assert(LatencyHistogram::bucket_lower_ns(1) == 64);
static_assert(LatencyHistogram::bucket_lower_ns(LatencyHistogram::kOverflowBucket) == (std::int64_t{1} << 28));

}  // namespace cellguard::rt
