#include "cellguard/rt/clock.hpp"

#include <cerrno>
#include <ctime>

namespace cellguard::rt {

std::int64_t MonotonicClock::now_ns() noexcept { return monotonic_now_ns(); }

void MonotonicClock::sleep_until(std::int64_t deadline_ns) noexcept { sleep_until_ns(deadline_ns); }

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
