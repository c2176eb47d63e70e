#include "cellguard/rt/clock.hpp"

#include <cerrno>
#include <ctime>

namespace cellguard::rt {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(ts.tv_nsec);
}

std::int64_t MonotonicClock::now_ns() noexcept { return monotonic_now_ns(); }

void MonotonicClock::sleep_until(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  // Absolute deadline: a signal interrupting the sleep just sleeps again to the same instant.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

MonotonicClock& monotonic_clock() noexcept {
  static MonotonicClock clock;
  return clock;
}

void SimClock::sleep_until(std::int64_t deadline_ns) noexcept {
  sleeps_.fetch_add(1, std::memory_order_relaxed);
  std::int64_t cur = now_.load(std::memory_order_acquire);
  while (cur < deadline_ns && !now_.compare_exchange_weak(cur, deadline_ns, std::memory_order_acq_rel)) {
  }
}

}  // namespace cellguard::rt
