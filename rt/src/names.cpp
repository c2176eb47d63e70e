#include "cellguard/rt/names.hpp"

#include <cstdio>
#include <cstring>

#include "cellguard/core/names.hpp"
#include "cellguard/rt/timing.hpp"

namespace cellguard::rt {

const char* to_string(core::SafetyMode m) noexcept { return core::enum_name(core::kSafetyModeNames, m); }

const char* to_string(core::StreamHealth h) noexcept { return core::enum_name(core::kStreamHealthNames, h); }

const char* to_string(core::StreamId s) noexcept { return core::enum_name(core::kStreamIdNames, s); }

const char* to_string(core::SupervisorState s) noexcept { return core::enum_name(core::kSupervisorStateNames, s); }

const char* to_string(HeartbeatVerdict v) noexcept {
  switch (v) {
    case HeartbeatVerdict::kAlive:
      return "alive";
    case HeartbeatVerdict::kSilent:
      return "silent";
    case HeartbeatVerdict::kFailed:
      return "failed";
    case HeartbeatVerdict::kStopped:
      return "stopped";
  }
  return "unknown";
}

const char* to_string(LoopEventKind k) noexcept {
  switch (k) {
    case LoopEventKind::kStarted:
      return "started";
    case LoopEventKind::kModeChanged:
      return "mode_changed";
    case LoopEventKind::kSupervisorState:
      return "supervisor_state";
    case LoopEventKind::kStreamHealth:
      return "stream_health";
    case LoopEventKind::kFaultsChanged:
      return "faults_changed";
    case LoopEventKind::kOutputDropped:
      return "output_dropped";
    case LoopEventKind::kRecordGap:
      return "record_gap";
    case LoopEventKind::kFinalStopRequested:
      return "final_stop_requested";
    case LoopEventKind::kFinalStopSent:
      return "final_stop_sent";
    case LoopEventKind::kHeartbeat:
      return "heartbeat";
  }
  return "unknown";
}

const char* to_string(Stage s) noexcept {
  switch (s) {
    case Stage::kWakeLatency:
      return "wakeup_latency";
    case Stage::kReadInputs:
      return "read_inputs";
    case Stage::kCoreStep:
      return "core_step";
    case Stage::kHandoff:
      return "handoff";
    case Stage::kTickTotal:
      return "tick_total";
    case Stage::kCount:
      break;
  }
  return "unknown";
}

const char* reason_bit_name(unsigned bit) noexcept {
  // Stream reasons: 4 bits per stream (core::stream_reason). Written as "camera_stale" etc.
  static constexpr const char* kStream[16] = {
      "camera_missing", "camera_stale", "camera_frozen", "camera_invalid",
      "kinect_missing", "kinect_stale", "kinect_frozen", "kinect_invalid",
      "robot_missing",  "robot_stale",  "robot_frozen",  "robot_invalid",
      "external_skeleton_missing", "external_skeleton_stale", "external_skeleton_frozen",
      "external_skeleton_invalid"};
  if (bit < 16) {
    return kStream[bit];
  }
  switch (bit) {
    case 16:
      return "stream_not_ready";
    case 17:
      return "loop_overrun";
    case 18:
      return "heartbeat";
    case 19:
      return "allocation";
    case 20:
      return "operator_stop";
    case 21:
      return "startup";
    case 22:
      return "output_invalid";
    case 23:
      return "recovering";
    case 24:
      return "ssm_stop";
    case 25:
      return "ssm_cap";
    case 26:
      return "head_danger";
    case 27:
      return "head_in_area";
    case 28:
      return "arm_danger";
    case 29:
      return "obstacle";
    case 30:
      return "obstacle_escape";
    case 31:
      return "track_lost_in_zone";
    case 32:
      return "hold_off";
    case 33:
      return "capacity";
    case 34:
      return "human_unseen_by_camera";
    case 35:
      return "robot_not_velocity_capable";
    case 36:
      return "gate_rejected";
    case 37:
      return "clock_fault";
    case 38:
      return "ssm_speed_stop";
    case 39:
      return "unknown_human";
    case 40:
      return "robot_stop_decel";
    case 41:
      return "stale_record";
    case 42:
      return "replan_no_path";
    default:
      return "";
  }
}

const char* fault_bit_name(unsigned bit) noexcept {
  switch (bit) {
    case 0:
      return "loop_overrun";
    case 1:
      return "camera_heartbeat";
    case 2:
      return "kinect_heartbeat";
    case 3:
      return "link_heartbeat";
    case 4:
      return "allocation";
    case 5:
      return "operator_stop";
    case 6:
      return "startup";
    default:
      return "";
  }
}

namespace {
template <class Bits, class NameOf>
const char* format_bits(Bits bits, unsigned width, char* buf, std::size_t n, NameOf name_of) noexcept {
  if (n == 0) {
    return buf;
  }
  buf[0] = '\0';
  std::size_t used = 0;
  bool any = false;
  for (unsigned b = 0; b < width; ++b) {
    if (((bits >> b) & 1U) == 0U) {
      continue;
    }
    const char* name = name_of(b);
    char tmp[16];
    if (name[0] == '\0') {
      std::snprintf(tmp, sizeof tmp, "bit%u", b);
      name = tmp;
    }
    const int w = std::snprintf(buf + used, n - used, "%s%s", any ? "|" : "", name);
    if (w < 0 || static_cast<std::size_t>(w) >= n - used) {
      break;  // truncated: the buffer holds what fit
    }
    used += static_cast<std::size_t>(w);
    any = true;
  }
  if (!any) {
    std::snprintf(buf, n, "none");
  }
  return buf;
}
}  // namespace

const char* format_reasons(std::uint64_t reasons, char* buf, std::size_t n) noexcept {
  return format_bits(reasons, 64, buf, n, [](unsigned b) { return reason_bit_name(b); });
}
const char* format_faults(std::uint32_t faults, char* buf, std::size_t n) noexcept {
  return format_bits(faults, 32, buf, n, [](unsigned b) { return fault_bit_name(b); });
}

const char* errno_text(int err, char* buf, std::size_t n) noexcept {
  // GNU strerror_r (g++ defines _GNU_SOURCE): returns either buf or a static string.
  return strerror_r(err, buf, n);
}

}  // namespace cellguard::rt
