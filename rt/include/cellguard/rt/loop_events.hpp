#pragma once
// What the loop tells its logger thread (SPEC §1: the loop never calls the logger itself).
// Fixed-size events through an SPSC ring; the logger thread formats them with spdlog.
#include <cstdint>

namespace cellguard::rt {

enum class LoopEventKind : std::uint8_t {
  kStarted = 0,            ///< first tick
  kModeChanged = 1,        ///< SafetyMode from -> to; reasons = the new state's reasons
  kSupervisorState = 2,    ///< core::SupervisorState from -> to
  kStreamHealth = 3,       ///< stream's watchdog health from -> to
  kFaultsChanged = 4,      ///< InputHealth.faults: value = new bits, reasons = old bits
  kOutputDropped = 5,      ///< output ring full; value = drops so far (first of a burst only)
  kRecordGap = 6,          ///< record ring full: ticks not recorded; value = first lost tick
  kFinalStopRequested = 7, ///< operator stop requested
  kFinalStopSent = 8,      ///< the final stop override is in the output ring
  kHeartbeat = 9,          ///< a producer's heartbeat verdict changed; stream, from -> to
};

struct LoopEvent {
  std::int64_t t_ns{0};        ///< tick time
  std::uint64_t tick{0};
  LoopEventKind kind{LoopEventKind::kStarted};
  std::uint8_t stream{0};      ///< core::StreamId where relevant
  std::uint8_t from{0};        ///< old enum value where relevant
  std::uint8_t to{0};          ///< new enum value where relevant
  std::uint32_t reserved{0};
  std::uint64_t reasons{0};    ///< core::Reason bits (or old fault bits)
  std::uint64_t value{0};
};

}  // namespace cellguard::rt
