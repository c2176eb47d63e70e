#pragma once
// CLOCK_MONOTONIC in nanoseconds, the time base of every record (SPEC §2).
#include <cstdint>
#include <ctime>

namespace cellguard::driver_common {

/// Current CLOCK_MONOTONIC time in nanoseconds. Real-time safe (vDSO call, no allocation).
inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(ts.tv_nsec);
}

/// Sleeps until the absolute CLOCK_MONOTONIC time deadline_ns (restarts after signals).
/// Blocking: driver threads only, never the control loop.
inline void sleep_until_ns(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace cellguard::driver_common
