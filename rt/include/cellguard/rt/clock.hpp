#pragma once
// The loop's time source, injectable so tests run the loop in simulated time (deterministic
// overrun and watchdog tests) and benchmarks can run it without sleeping.
// Time is CLOCK_MONOTONIC nanoseconds as int64 (SPEC §2).
//
// monotonic_now_ns() and sleep_until_ns() are the one clock helper of the whole tree (header
// only: drivers and tools that do not link rt get them through cellguard::rt_clock).
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>

namespace cellguard::rt {

/// Reads CLOCK_MONOTONIC directly (ns). Real-time safe (vDSO, no allocation).
inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(ts.tv_nsec);
}

/// Sleeps until the absolute CLOCK_MONOTONIC time deadline_ns (at once when it has passed); a
/// signal interrupting the sleep sleeps again to the same instant. Blocking: the loop's period
/// boundary and driver threads only.
inline void sleep_until_ns(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// Sleeps for duration_ns (relative; <= 0 returns at once). Tools and test harnesses.
inline void sleep_for_ns(std::int64_t duration_ns) noexcept {
  if (duration_ns > 0) {
    sleep_until_ns(monotonic_now_ns() + duration_ns);
  }
}

class Clock {
 public:
  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;

  /// Current time, ns. Real-time safe.
  virtual std::int64_t now_ns() noexcept = 0;
  /// Blocks until the absolute time deadline_ns (returns at once if it has passed). This is the
  /// loop's only blocking call; it is the period boundary itself.
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;

 protected:
  ~Clock() = default;
};

/// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME) (SR-08: absolute deadlines, no drift).
class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override;
  void sleep_until(std::int64_t deadline_ns) noexcept override;
};

/// The process-wide monotonic clock.
MonotonicClock& monotonic_clock() noexcept;

/// Simulated time for tests and offline runs: now_ns() returns the simulated time,
/// sleep_until() jumps to the deadline (never backwards), advance() models work taking time.
/// Thread-safe (atomic), so a test thread may also advance it.
class SimClock final : public Clock {
 public:
  explicit SimClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  std::int64_t now_ns() noexcept override { return now_.load(std::memory_order_acquire); }
  void sleep_until(std::int64_t deadline_ns) noexcept override;
  /// Moves simulated time forward by dt_ns (>= 0).
  void advance(std::int64_t dt_ns) noexcept { now_.fetch_add(dt_ns, std::memory_order_acq_rel); }
  void set(std::int64_t t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }
  /// Number of sleep_until() calls (lets a test see that the runner slept per period).
  [[nodiscard]] std::uint64_t sleeps() const noexcept { return sleeps_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> now_;
  std::atomic<std::uint64_t> sleeps_{0};
};

/// Real time without sleeping: for benchmarks of the loop machinery (each tick runs at once).
class FreeRunningClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override { return monotonic_now_ns(); }
  void sleep_until(std::int64_t /*deadline_ns*/) noexcept override {}
};

}  // namespace cellguard::rt
