#include "cellguard/rt/params.hpp"

namespace cellguard::rt {

using core::Status;
using core::StatusCode;

core::Status validate(const LoopParams& p) noexcept {
  if (const Status s = core::check_table(kLoopTable, &p); !s.ok()) return s;
  if (p.heartbeat_timeout_ns < 2 * p.period_ns) {
    return Status::error(StatusCode::kOutOfRange, "loop.heartbeat_timeout_ms",
                         "must be at least two loop periods and at most 60000 ms");
  }
  if (p.stack_prefault_bytes > p.stack_bytes / 2) {
    return Status::error(StatusCode::kInconsistent, "loop.stack_prefault_bytes",
                         "must be at most half of loop.stack_bytes");
  }
  return Status::success();
}

}  // namespace cellguard::rt
