#pragma once
// Names of core's and rt's enums and bit sets for logs, the evidence JSON and replay messages.
// The to_string / *_bit_name functions return static strings (RT-safe); the bit-set formatters
// use snprintf into a caller's buffer and are meant for the service threads.
#include <cstddef>
#include <cstdint>

#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/loop_events.hpp"
#include "cellguard/rt/watchdog.hpp"

namespace cellguard::rt {

[[nodiscard]] const char* to_string(core::SafetyMode m) noexcept;
[[nodiscard]] const char* to_string(core::StreamHealth h) noexcept;
[[nodiscard]] const char* to_string(core::StreamId s) noexcept;
[[nodiscard]] const char* to_string(core::SupervisorState s) noexcept;
[[nodiscard]] const char* to_string(HeartbeatVerdict v) noexcept;
[[nodiscard]] const char* to_string(LoopEventKind k) noexcept;

/// Name of one core::Reason bit (bit index 0..63), "" for an unused bit.
[[nodiscard]] const char* reason_bit_name(unsigned bit) noexcept;
/// Name of one core::InputFault bit (0..31), "" for an unused bit.
[[nodiscard]] const char* fault_bit_name(unsigned bit) noexcept;

/// Writes "a|b|c" (or "none") for a reason / fault bit set into buf (truncated to n); returns buf.
const char* format_reasons(std::uint64_t reasons, char* buf, std::size_t n) noexcept;
const char* format_faults(std::uint32_t faults, char* buf, std::size_t n) noexcept;

/// Text of an errno value, thread-safe (strerror_r into buf or a static string); returns it.
const char* errno_text(int err, char* buf, std::size_t n) noexcept;

}  // namespace cellguard::rt
