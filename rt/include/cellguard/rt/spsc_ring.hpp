#pragma once
// Single-producer single-consumer ring of fixed capacity (STYLE 4, SPEC §1): the only way a
// driver thread hands records to the control loop, and the loop hands records to its service
// threads. Wait-free on both sides: no lock, no allocation, no system call. A full ring refuses
// the record and counts the drop; it never blocks and never overwrites.
//
// Layout: the producer's index and its cached copy of the consumer's index share one cache line,
// the consumer's index and its cached copy of the producer's index another, so in steady state
// each side touches only its own line and reads the other's index only when its cache says
// "full" / "empty" (the trick that makes rigtorp's SPSCQueue faster than boost's).
// Indices count records since construction (64-bit, never wrap in practice); the slot is
// index & (N - 1), which is why N must be a power of two.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace cellguard::rt {

/// Cache-line size assumed for padding (x86-64 and the aarch64 cores we target).
inline constexpr std::size_t kCacheLineBytes = 64;

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two >= 2");
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing carries trivially copyable records");
  static_assert(std::is_default_constructible_v<T>, "SpscRing slots are default constructed");
  static_assert(std::atomic<std::size_t>::is_always_lock_free);
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free);

 public:
  using value_type = T;
  static constexpr std::size_t kCapacity = N;

  /// Value-initialises every slot, which also touches (prefaults) the ring's memory.
  /// Not real-time (construct before the loop starts). Large: allocate it once at start-up.
  SpscRing() noexcept = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // ---- producer side (one thread) ------------------------------------------------------------

  /// Copies v into the ring. Returns false (and counts a drop) when the ring is full.
  /// Real-time safe, wait-free.
  bool try_push(const T& v) noexcept {
    return try_emplace([&v](T& slot) noexcept { slot = v; });
  }

  /// Lets fill(T&) write the next slot in place (no full-size copy for large records), then
  /// publishes it. Returns false (and counts a drop) when full; fill is not called then.
  /// Real-time safe if fill is.
  template <class Fill>
  bool try_emplace(Fill&& fill) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_cache_ == N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (h - tail_cache_ == N) {
        // Only the producer writes dropped_: a plain load/store pair is enough (no RMW).
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    fill(slots_[h & kMask]);
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  /// Free slots as seen by the producer (exact at the time of the call; more may free up).
  /// Lets a producer reserve room for a group of records. Real-time safe.
  [[nodiscard]] std::size_t write_available() noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    tail_cache_ = tail_.load(std::memory_order_acquire);
    return N - (h - tail_cache_);
  }

  /// Counts a drop the producer decided itself (e.g. a group that did not fit). Real-time safe.
  void count_drop(std::uint64_t n = 1) noexcept {
    dropped_.store(dropped_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }

  // ---- consumer side (one thread) ------------------------------------------------------------

  /// Moves the oldest record into out. Returns false when empty. Real-time safe, wait-free.
  bool try_pop(T& out) noexcept {
    return try_consume([&out](const T& slot) noexcept { out = slot; });
  }

  /// Calls use(const T&) on the oldest record in place, then releases its slot.
  /// Returns false when empty. Real-time safe if use is.
  template <class Use>
  bool try_consume(Use&& use) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (t == head_cache_) {
        return false;
      }
    }
    use(static_cast<const T&>(slots_[t & kMask]));
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

  /// "Newest only": copies the newest record into out and discards every older one.
  /// Returns how many records were taken off the ring (0: empty, out untouched; n > 1: n - 1
  /// older records were superseded). O(1). Real-time safe, wait-free.
  std::size_t drain_latest(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    if (t == head_cache_) {
      return 0;
    }
    out = slots_[(head_cache_ - 1) & kMask];
    tail_.store(head_cache_, std::memory_order_release);
    return head_cache_ - t;
  }

  /// As drain_latest(), and also copies the newest record for which keep(record) holds into
  /// kept (kept_found true), so a record that must not be superseded by newer ones (a source's
  /// rejection marker, issue 15) still reaches the consumer. O(records taken), bounded by the
  /// capacity. Real-time safe, wait-free.
  template <class Keep>
  std::size_t drain_latest_keep(T& out, T& kept, bool& kept_found, Keep keep) noexcept {
    kept_found = false;
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    if (t == head_cache_) {
      return 0;
    }
    for (std::size_t i = head_cache_; i != t; --i) {
      const T& r = slots_[(i - 1) & kMask];
      if (keep(r)) {
        kept = r;
        kept_found = true;
        break;
      }
    }
    out = slots_[(head_cache_ - 1) & kMask];
    tail_.store(head_cache_, std::memory_order_release);
    return head_cache_ - t;
  }

  /// Records ready for the consumer. Real-time safe.
  [[nodiscard]] std::size_t read_available() noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    return head_cache_ - t;
  }

  /// Discards up to n of the oldest records; returns how many were discarded. Real-time safe.
  std::size_t skip(std::size_t n) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    const std::size_t avail = head_cache_ - t;
    const std::size_t k = n < avail ? n : avail;
    if (k > 0) {
      tail_.store(t + k, std::memory_order_release);
    }
    return k;
  }

  // ---- observers (any thread) ----------------------------------------------------------------

  /// Pushes refused because the ring was full (plus count_drop()). Any thread.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// Records accepted since construction. Any thread.
  [[nodiscard]] std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_relaxed); }
  /// Records taken by the consumer since construction. Any thread.
  [[nodiscard]] std::uint64_t popped() const noexcept { return tail_.load(std::memory_order_relaxed); }
  /// Occupancy at some instant; exact only when both sides are quiet. Any thread.
  [[nodiscard]] std::size_t size_approx() const noexcept {
    const std::size_t t = tail_.load(std::memory_order_acquire);
    const std::size_t h = head_.load(std::memory_order_acquire);
    return h >= t ? h - t : 0;
  }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return N; }

 private:
  static constexpr std::size_t kMask = N - 1;

  // Producer's line: its index and its cache of the consumer's index.
  alignas(kCacheLineBytes) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_{0};
  // The drop counter on a line of its own: a producer spinning on a full ring writes it, and
  // must not disturb the consumer's reads of head_.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> dropped_{0};
  // Consumer's line.
  alignas(kCacheLineBytes) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_{0};
  // Slots start on their own line so neither index line is shared with data.
  alignas(kCacheLineBytes) std::array<T, N> slots_{};
};

}  // namespace cellguard::rt
