#pragma once
// Errors as values (STYLE 9): core never throws. A Status names what was wrong with a static
// string, so callers (config loader, drivers) can report it without allocating.

namespace cellguard::core {

enum class StatusCode : unsigned char {
  kOk = 0,
  kNonFinite,      ///< NaN or Inf where a number was required
  kOutOfRange,     ///< a value outside its allowed interval
  kInconsistent,   ///< values that contradict each other
  kNotReady,       ///< object used before a successful init
};

struct Status {
  StatusCode code{StatusCode::kOk};
  const char* field{""};   ///< the offending parameter (static storage)
  const char* reason{""};  ///< short human-readable reason (static storage)

  [[nodiscard]] constexpr bool ok() const noexcept { return code == StatusCode::kOk; }
  static constexpr Status success() noexcept { return {}; }
  static constexpr Status error(StatusCode c, const char* f, const char* r) noexcept {
    return {c, f, r};
  }
};

}  // namespace cellguard::core
