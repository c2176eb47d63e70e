#pragma once
// Parameters of the real-time runtime: the loop runner, its start-up, the evidence file and the
// record log. Plain data with the shipped defaults; every YAML key (loop.*, evidence.*,
// record.*) has a row in kLoopTable below (core/param_table.hpp), which drives validate()'s
// range checks, the config loader and config/REFERENCE.md.
#include <cstdint>
#include <string>

#include "cellguard/core/param_table.hpp"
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

inline constexpr core::EnumName kRealtimeModeNameList[] = {
    {static_cast<std::int64_t>(RealtimeMode::kEnforce), "enforce"},
    {static_cast<std::int64_t>(RealtimeMode::kPermissive), "permissive"},
};
/// loop.realtime_mode's names.
inline constexpr core::EnumNames kRealtimeModeNames{kRealtimeModeNameList};

inline constexpr core::Param kLoopRows[] = {
    core::duration_ms<&LoopParams::period_ns>("loop.period_ms", 0.1, 100, "control loop period (core and rt)",
                                              core::kParamSharedKey),
    core::number<&LoopParams::priority>("loop.priority", 1, 99, "", "SCHED_FIFO priority of the loop thread"),
    core::number<&LoopParams::cpu>("loop.cpu", -1, 1023, "", "CPU the loop thread is pinned to; -1 = no pinning"),
    core::choice<&LoopParams::realtime_mode>("loop.realtime_mode", kRealtimeModeNames,
                                             "a refused real-time setting stops the start (enforce) or is reported"),
    core::number<&LoopParams::max_consecutive_overruns>("loop.max_consecutive_overruns", 1, 100'000, "",
                                                        "missed deadlines in a row (leaky bucket) that stop (SR-08)"),
    core::number<&LoopParams::overrun_clear_ticks>("loop.overrun_clear_ticks", 1, 1'000'000, "",
                                                   "on-time ticks in a row that clear the overrun fault"),
    core::duration_ms<&LoopParams::heartbeat_timeout_ns>("loop.heartbeat_timeout_ms", 0, 60'000,
                                                         "a driver thread silent this long is a fault (>= 2 loop periods)"),
    core::number<&LoopParams::stack_bytes>("loop.stack_bytes", 64 << 10, 256 << 20, "bytes",
                                           "usable loop-thread stack (room for TLS is added)"),
    core::number<&LoopParams::stack_prefault_bytes>("loop.stack_prefault_bytes", 0, 128 << 20, "bytes",
                                                    "stack touched at start-up (at most half of loop.stack_bytes)"),
    core::number<&LoopParams::heap_prefault_bytes>("loop.heap_prefault_bytes", 0, 1 << 30, "bytes",
                                                   "heap touched at start-up"),
    core::flag<&LoopParams::allocation_strict>("loop.allocation_guard_strict",
                                               "a heap operation on the loop thread after start-up is a fault (SR-07)"),
    core::text<&LoopParams::evidence_path>("evidence.path", "timing evidence JSON (SR-12); \"\" = not written"),
    core::duration_ms<&LoopParams::evidence_period_ns>("evidence.write_period_ms", 10, 3'600'000,
                                                       "how often the evidence file is rewritten"),
    core::text<&LoopParams::record_path>("record.path", "binary record log for `cellguard replay` (SR-11); \"\" = off"),
};
/// Every YAML key of the runtime: loop.*, evidence.*, record.*.
inline constexpr core::ParamTable kLoopTable{kLoopRows};

/// Checks every row's range (kLoopTable), then the consistency between keys; `field` is the
/// YAML key path of the first problem. Not RT.
[[nodiscard]] core::Status validate(const LoopParams& p) noexcept;

/// Name of a mode as written in YAML ("enforce" / "permissive"). RT-safe (static strings).
[[nodiscard]] inline const char* to_string(RealtimeMode m) noexcept { return core::enum_name(kRealtimeModeNames, m, "?"); }

}  // namespace cellguard::rt
