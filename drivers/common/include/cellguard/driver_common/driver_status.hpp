#pragma once
// Status block a driver thread updates and anyone (control loop watchdogs, diagnostics, tests)
// reads without locking: heartbeat, health with a reason code, and counters.
// Every member is a lock-free atomic, so reading it is real-time safe.
#include <atomic>
#include <cstdint>

namespace cellguard::driver_common {

/// Coarse health of a driver.
enum class DriverHealth : std::uint8_t {
  kOk = 0,         ///< producing valid records
  kNotReady = 1,   ///< alive but not yet able to see (starting, opening, learning background)
  kUnhealthy = 2,  ///< not producing trustworthy records; see the reason; recovery under way
};

/// Why a driver is not ok. Shared by all drivers so the loop and diagnostics can print them.
enum class DriverReason : std::uint16_t {
  kNone = 0,
  kStarting = 1,         ///< thread started, source not yet opened
  kLearning = 2,         ///< building the background model
  kOpenFailed = 3,       ///< source could not be opened (retrying with backoff)
  kDeviceLost = 4,       ///< a read failed on an open source (retrying with backoff)
  kEmptyFrame = 5,       ///< the source delivered empty frames
  kFrozenFrame = 6,      ///< frame content identical to the previous frame(s)
  kBadFrame = 7,         ///< wrong size, type or header
  kStalled = 8,          ///< no new frame within the stall timeout (e.g. writer died)
  kEndOfStream = 9,      ///< a recording ended (not retried)
  kInvalidData = 10,     ///< frame readable but its content is unusable (e.g. all-invalid depth)
  kProcessingError = 11, ///< the pipeline could not produce a record (e.g. back-projection failed)
  kStopped = 12,         ///< the driver was stopped
  kLightingUnknown = 13, ///< camera: a global image change no lighting gain explains (blind until it does)
};

/// Human-readable name of a reason (static storage).
const char* to_string(DriverReason r) noexcept;
/// Human-readable name of a health value (static storage).
const char* to_string(DriverHealth h) noexcept;

/// A consistent copy of a DriverStatus.
struct DriverStatusSnapshot {
  std::int64_t heartbeat_ns{0};
  DriverHealth health{DriverHealth::kNotReady};
  DriverReason reason{DriverReason::kStarting};
  std::uint64_t frames{0};
  std::uint64_t drops{0};
  std::uint64_t errors{0};
  std::uint64_t recoveries{0};
};

/// Written by one driver thread, read by any thread. Health and reason are packed into one
/// atomic word so a reader never sees a reason that belongs to another health value.
class DriverStatus {
 public:
  DriverStatus() noexcept = default;
  DriverStatus(const DriverStatus&) = delete;
  DriverStatus& operator=(const DriverStatus&) = delete;

  /// Records that the driver thread is alive at now_ns (CLOCK_MONOTONIC). Real-time safe.
  void beat(std::int64_t now_ns) noexcept { heartbeat_ns_.store(now_ns, std::memory_order_release); }
  /// Sets health and reason together. Real-time safe.
  void set_health(DriverHealth h, DriverReason r) noexcept {
    health_word_.store(pack(h, r), std::memory_order_release);
  }
  void add_frame() noexcept { frames_.fetch_add(1, std::memory_order_relaxed); }
  void add_drop() noexcept { drops_.fetch_add(1, std::memory_order_relaxed); }
  void add_error() noexcept { errors_.fetch_add(1, std::memory_order_relaxed); }
  void add_recovery() noexcept { recoveries_.fetch_add(1, std::memory_order_relaxed); }

  [[nodiscard]] std::int64_t heartbeat_ns() const noexcept {
    return heartbeat_ns_.load(std::memory_order_acquire);
  }
  [[nodiscard]] DriverHealth health() const noexcept {
    return unpack_health(health_word_.load(std::memory_order_acquire));
  }
  [[nodiscard]] DriverReason reason() const noexcept {
    return unpack_reason(health_word_.load(std::memory_order_acquire));
  }
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t errors() const noexcept { return errors_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t recoveries() const noexcept {
    return recoveries_.load(std::memory_order_relaxed);
  }
  /// Copy of everything; health and reason consistent with each other. Real-time safe.
  [[nodiscard]] DriverStatusSnapshot snapshot() const noexcept;

  /// True when the heartbeat is older than max_age_ns at now_ns (or never beat).
  [[nodiscard]] bool heartbeat_stale(std::int64_t now_ns, std::int64_t max_age_ns) const noexcept {
    const std::int64_t hb = heartbeat_ns();
    return hb == 0 || now_ns - hb > max_age_ns;
  }

 private:
  static constexpr std::uint32_t pack(DriverHealth h, DriverReason r) noexcept {
    return static_cast<std::uint32_t>(h) | (static_cast<std::uint32_t>(r) << 8U);
  }
  static constexpr DriverHealth unpack_health(std::uint32_t w) noexcept {
    return static_cast<DriverHealth>(w & 0xFFU);
  }
  static constexpr DriverReason unpack_reason(std::uint32_t w) noexcept {
    return static_cast<DriverReason>((w >> 8U) & 0xFFFFU);
  }

  std::atomic<std::int64_t> heartbeat_ns_{0};
  std::atomic<std::uint32_t> health_word_{pack(DriverHealth::kNotReady, DriverReason::kStarting)};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<std::uint64_t> recoveries_{0};

  static_assert(std::atomic<std::int64_t>::is_always_lock_free);
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
};

}  // namespace cellguard::driver_common
