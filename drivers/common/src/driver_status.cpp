#include "cellguard/driver_common/driver_status.hpp"

namespace cellguard::driver_common {

const char* to_string(DriverReason r) noexcept {
  switch (r) {
    case DriverReason::kNone: return "none";
    case DriverReason::kStarting: return "starting";
    case DriverReason::kLearning: return "learning background";
    case DriverReason::kOpenFailed: return "source open failed";
    case DriverReason::kDeviceLost: return "device lost";
    case DriverReason::kEmptyFrame: return "empty frame";
    case DriverReason::kFrozenFrame: return "frozen frame";
    case DriverReason::kBadFrame: return "bad frame";
    case DriverReason::kStalled: return "no new frame (stalled)";
    case DriverReason::kEndOfStream: return "end of stream";
    case DriverReason::kInvalidData: return "invalid data";
    case DriverReason::kProcessingError: return "processing error";
    case DriverReason::kStopped: return "stopped";
    case DriverReason::kLightingUnknown: return "lighting change not explained by a gain";
  }
  return "unknown";
}

const char* to_string(DriverHealth h) noexcept {
  switch (h) {
    case DriverHealth::kOk: return "ok";
    case DriverHealth::kNotReady: return "not ready";
    case DriverHealth::kUnhealthy: return "unhealthy";
  }
  return "unknown";
}

DriverStatusSnapshot DriverStatus::snapshot() const noexcept {
  DriverStatusSnapshot s;
  s.heartbeat_ns = heartbeat_ns();
  const std::uint32_t w = health_word_.load(std::memory_order_acquire);
  s.health = unpack_health(w);
  s.reason = unpack_reason(w);
  s.frames = frames();
  s.drops = drops();
  s.errors = errors();
  s.recoveries = recoveries();
  return s;
}

}  // namespace cellguard::driver_common
