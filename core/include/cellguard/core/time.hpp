#pragma once
// Nanosecond arithmetic without signed overflow (SPEC §2: CLOCK_MONOTONIC ns as int64). Stamps
// come from other processes and files; a difference of two arbitrary int64 values can overflow,
// which is undefined behaviour. These saturate instead. Real-time safe, constexpr.
#include <cstdint>
#include <limits>

namespace cellguard::core {

/// a - b, saturated to the int64 range.
constexpr std::int64_t sat_sub_ns(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  if (__builtin_sub_overflow(a, b, &r)) {
    return b < 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  }
  return r;
}

/// a + b, saturated to the int64 range.
constexpr std::int64_t sat_add_ns(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) {
    return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  }
  return r;
}

/// Nanoseconds to seconds.
constexpr double ns_to_s(std::int64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

}  // namespace cellguard::core
