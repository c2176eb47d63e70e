#pragma once
// Live timing evidence of the loop (SR-08, SR-12), written by the loop thread without allocation
// and read by the evidence writer thread at any time (relaxed atomics, single writer).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "cellguard/rt/histogram.hpp"

namespace cellguard::rt {

/// Timed stages of one tick. kReadInputs, kCoreStep and kHandoff are measured by the tickable
/// (ControlLoop), the others by the runner.
enum class Stage : std::uint8_t {
  kWakeLatency = 0,  ///< actual wake-up minus the scheduled release
  kReadInputs = 1,   ///< drain rings, run watchdogs, build the supervisor's inputs
  kCoreStep = 2,     ///< core::Supervisor::step(): fuse, track (Kalman), danger index, decide
  kHandoff = 3,      ///< push outputs / record / log entries, publish the status snapshot
  kTickTotal = 4,    ///< wake-up to end of tick (execution time of the whole tick)
  kCount = 5,
};
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::kCount);

/// Stage name as used in the evidence JSON ("wakeup_latency", ...). Static strings.
[[nodiscard]] const char* to_string(Stage s) noexcept;

/// Counters of the loop runner. Single writer (loop thread); any reader.
struct LoopCounters {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> deadline_misses{0};   ///< ticks that ended after their deadline
  std::atomic<std::uint64_t> missed_periods{0};    ///< releases skipped because of overruns
  std::atomic<std::uint64_t> max_consecutive_misses{0};
  std::atomic<std::uint64_t> overrun_faults{0};    ///< times kFaultLoopOverrun was raised
  std::atomic<std::uint64_t> heap_allocations{0};  ///< on the loop thread since the first tick
  std::atomic<std::uint64_t> heap_frees{0};        ///< on the loop thread since the first tick
  std::atomic<std::uint64_t> allocation_faults{0}; ///< ticks with a heap operation (strict mode)
  std::atomic<std::int64_t> first_tick_ns{0};
  std::atomic<std::int64_t> last_tick_ns{0};
  std::atomic<std::uint32_t> active_faults{0};     ///< loop faults currently raised (bits)
};

struct TimingEvidence {
  std::array<LatencyHistogram, kStageCount> stages{};
  LoopCounters counters{};

  [[nodiscard]] LatencyHistogram& stage(Stage s) noexcept { return stages[static_cast<std::size_t>(s)]; }
  [[nodiscard]] const LatencyHistogram& stage(Stage s) const noexcept {
    return stages[static_cast<std::size_t>(s)];
  }
};

/// Single-writer increment of a relaxed counter (no RMW instruction needed). RT-safe.
inline void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) noexcept {
  c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
}

}  // namespace cellguard::rt
