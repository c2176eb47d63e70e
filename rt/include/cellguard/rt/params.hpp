#pragma once
// Parameters of the real-time runtime: the loop runner, its start-up, the evidence file and the
// record log. Plain data with the shipped defaults; config/ maps YAML keys onto it (issue 5).
// validate() reports the YAML key path of the first bad field (under loop., evidence., record.).
#include <cstdint>
#include <string>

#include "cellguard/core/status.hpp"

namespace cellguard::rt {

/// What to do when the operating system refuses a real-time setting at start-up.
enum class RealtimeMode : std::uint8_t {
  kEnforce = 0,     ///< refuse to start (production on a PREEMPT_RT host)
  kPermissive = 1,  ///< warn, run anyway, and mark the run "real_time": false in its evidence
};

struct LoopParams {
  // ---- loop.* ------------------------------------------------------------------------------
  std::int64_t period_ns{1'000'000};  ///< loop.period_ms: the same key as core's period_ns
  int priority{80};                   ///< loop.priority: SCHED_FIFO priority, 1..99
  int cpu{-1};                        ///< loop.cpu: CPU to pin the loop thread to, -1 = none
  RealtimeMode realtime_mode{RealtimeMode::kEnforce};  ///< loop.realtime_mode: enforce|permissive
  /// loop.max_consecutive_overruns: this many missed deadlines in a row (a tick that overran k
  /// periods counts k) raise kFaultLoopOverrun, i.e. a protective stop (SR-08). Bursts that
  /// recur before as many on-time ticks have paid them back add up (a leaky bucket), so a loop
  /// slowed to a fraction of its rate by repeated overruns faults too.
  std::uint32_t max_consecutive_overruns{10};
  /// loop.overrun_clear_ticks: on-time ticks in a row before the overrun fault clears (the
  /// supervisor's recovery hold-off follows).
  std::uint32_t overrun_clear_ticks{100};
  std::int64_t heartbeat_timeout_ns{250'000'000};  ///< loop.heartbeat_timeout_ms: driver silence
  std::uint64_t stack_bytes{1U << 20};  ///< loop.stack_bytes: usable loop-thread stack (TLS room added)
  std::uint64_t stack_prefault_bytes{256U << 10};  ///< loop.stack_prefault_bytes
  std::uint64_t heap_prefault_bytes{8U << 20};     ///< loop.heap_prefault_bytes
  /// loop.allocation_guard_strict: a heap allocation or free on the loop thread after start-up
  /// is a fault (kFaultAllocation, protective stop), not only a counter (SR-07).
  bool allocation_strict{true};

  // ---- evidence.* --------------------------------------------------------------------------
  std::string evidence_path{"cellguard-evidence.json"};  ///< evidence.path ("" = do not write)
  std::int64_t evidence_period_ns{1'000'000'000};  ///< evidence.write_period_ms

  // ---- record.* ----------------------------------------------------------------------------
  std::string record_path{};  ///< record.path: binary record log (SR-11); "" = off
};

/// Checks ranges and consistency; `field` is the YAML key path of the first problem. Not RT.
[[nodiscard]] core::Status validate(const LoopParams& p) noexcept;

/// Name of a mode as written in YAML ("enforce" / "permissive"). RT-safe (static strings).
[[nodiscard]] const char* to_string(RealtimeMode m) noexcept;

}  // namespace cellguard::rt
