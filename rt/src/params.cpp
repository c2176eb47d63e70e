#include "cellguard/rt/params.hpp"

namespace cellguard::rt {

using core::Status;
using core::StatusCode;

core::Status validate(const LoopParams& p) noexcept {
  if (!(p.period_ns >= 100'000 && p.period_ns <= 100'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "loop.period_ms", "must be in [0.1, 100] ms");
  }
  if (!(p.priority >= 1 && p.priority <= 99)) {
    return Status::error(StatusCode::kOutOfRange, "loop.priority", "must be a SCHED_FIFO priority in [1, 99]");
  }
  if (!(p.cpu >= -1 && p.cpu <= 1023)) {
    return Status::error(StatusCode::kOutOfRange, "loop.cpu", "must be -1 (no pinning) or a CPU index in [0, 1023]");
  }
  if (p.realtime_mode != RealtimeMode::kEnforce && p.realtime_mode != RealtimeMode::kPermissive) {
    return Status::error(StatusCode::kOutOfRange, "loop.realtime_mode", "must be enforce or permissive");
  }
  if (!(p.max_consecutive_overruns >= 1 && p.max_consecutive_overruns <= 100'000)) {
    return Status::error(StatusCode::kOutOfRange, "loop.max_consecutive_overruns", "must be in [1, 100000]");
  }
  if (!(p.overrun_clear_ticks >= 1 && p.overrun_clear_ticks <= 1'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "loop.overrun_clear_ticks", "must be in [1, 1000000]");
  }
  if (!(p.heartbeat_timeout_ns >= 2 * p.period_ns && p.heartbeat_timeout_ns <= 60'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "loop.heartbeat_timeout_ms",
                         "must be at least two loop periods and at most 60000 ms");
  }
  if (!(p.stack_bytes >= (64U << 10) && p.stack_bytes <= (256U << 20))) {
    return Status::error(StatusCode::kOutOfRange, "loop.stack_bytes", "must be in [64 KiB, 256 MiB]");
  }
  if (p.stack_prefault_bytes > p.stack_bytes / 2) {
    return Status::error(StatusCode::kInconsistent, "loop.stack_prefault_bytes",
                         "must be at most half of loop.stack_bytes");
  }
  if (p.heap_prefault_bytes > (1ULL << 30)) {
    return Status::error(StatusCode::kOutOfRange, "loop.heap_prefault_bytes", "must be at most 1 GiB");
  }
  if (!(p.evidence_period_ns >= 10'000'000 && p.evidence_period_ns <= 3'600'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "evidence.write_period_ms", "must be in [10, 3600000] ms");
  }
  return Status::success();
}

const char* to_string(RealtimeMode m) noexcept {
  switch (m) {
    case RealtimeMode::kEnforce:
      return "enforce";
    case RealtimeMode::kPermissive:
      return "permissive";
  }
  return "?";
}

}  // namespace cellguard::rt
