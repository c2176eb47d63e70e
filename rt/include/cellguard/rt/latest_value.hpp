#pragma once
// Latest-value channel: one writer, one reader, only the newest value matters (robot state,
// status snapshots). A triple buffer rather than a seqlock: both sides are wait-free and the
// reader never retries. With a seqlock, a normal-priority writer preempted half-way through a
// write would leave the real-time reader spinning (or giving up) until the writer runs again;
// here the reader always gets the last complete value in bounded time, never a torn one.
//
// Three slots: the writer owns "back", the reader owns "front", and "middle" is exchanged
// atomically together with a "fresh" bit. write() fills back, then swaps it into middle;
// try_read_new() swaps middle into front when it is fresh.
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "cellguard/rt/spsc_ring.hpp"

namespace cellguard::rt {

template <class T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue carries trivially copyable records");
  static_assert(std::is_default_constructible_v<T>);
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

 public:
  LatestValue() noexcept = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  /// Publishes v as the newest value (writer thread only). Real-time safe, wait-free.
  void write(const T& v) noexcept {
    write_with([&v](T& slot) noexcept { slot = v; });
  }

  /// Lets fill(T&) write the value in place, then publishes it. Writer thread only.
  template <class Fill>
  void write_with(Fill&& fill) noexcept {
    fill(slots_[back_].value);
    const std::uint32_t prev = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = prev & kIndexMask;
    if ((prev & kFresh) != 0U) {
      // The value we just displaced was never read: superseded (normal for a latest-value
      // stream, counted for the evidence report). Single writer: plain load/store.
      overwritten_.store(overwritten_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    }
    writes_.store(writes_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  /// Copies the newest value into out if one was published since the previous successful
  /// call (reader thread only). Returns false, leaving out untouched, when nothing is new.
  /// Real-time safe, wait-free.
  bool try_read_new(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0U) {
      return false;
    }
    // Only the reader clears kFresh, so middle is still fresh here.
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndexMask;
    out = slots_[front_].value;
    return true;
  }

  /// Values published since construction. Any thread.
  [[nodiscard]] std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_relaxed); }
  /// Values replaced before the reader took them. Any thread.
  [[nodiscard]] std::uint64_t overwritten() const noexcept {
    return overwritten_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::uint32_t kIndexMask = 0x3U;
  static constexpr std::uint32_t kFresh = 0x4U;

  struct alignas(kCacheLineBytes) Slot {
    T value{};
  };

  std::array<Slot, 3> slots_{};
  alignas(kCacheLineBytes) std::atomic<std::uint32_t> middle_{1};
  // Writer's line.
  alignas(kCacheLineBytes) std::uint32_t back_{0};
  std::atomic<std::uint64_t> writes_{0};
  std::atomic<std::uint64_t> overwritten_{0};
  // Reader's line.
  alignas(kCacheLineBytes) std::uint32_t front_{2};
};

}  // namespace cellguard::rt
