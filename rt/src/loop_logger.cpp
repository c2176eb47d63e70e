#include "cellguard/rt/loop_logger.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>

#include "cellguard/rt/names.hpp"
#include "service_threads.hpp"

namespace cellguard::rt {

namespace {
const char* stream_name(std::uint8_t s) noexcept {
  return s < core::kStreamCount ? to_string(static_cast<core::StreamId>(s)) : "unknown";
}
spdlog::level::level_enum level_of(const LoopEvent& e) noexcept {
  switch (e.kind) {
    case LoopEventKind::kModeChanged:
      return static_cast<core::SafetyMode>(e.to) == core::SafetyMode::kProtectiveStop ? spdlog::level::warn
                                                                                      : spdlog::level::info;
    case LoopEventKind::kStreamHealth: {
      const auto h = static_cast<core::StreamHealth>(e.to);
      return h == core::StreamHealth::kOk || h == core::StreamHealth::kDisabled ? spdlog::level::info
                                                                                : spdlog::level::warn;
    }
    case LoopEventKind::kHeartbeat:
      return static_cast<HeartbeatVerdict>(e.to) == HeartbeatVerdict::kAlive ? spdlog::level::info
                                                                             : spdlog::level::err;
    case LoopEventKind::kFaultsChanged:
      return e.value != 0 ? spdlog::level::warn : spdlog::level::info;
    case LoopEventKind::kOutputDropped:
    case LoopEventKind::kRecordGap:
      return spdlog::level::err;
    default:
      return spdlog::level::info;
  }
}
}  // namespace

std::string format_event(const LoopEvent& e) {
  char reasons[512];
  char a[128];
  char b[128];
  char line[768];
  const double t_s = static_cast<double>(e.t_ns) / 1e9;
  switch (e.kind) {
    case LoopEventKind::kStarted:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: control loop started (%s)", e.tick, t_s,
                    format_reasons(e.reasons, reasons, sizeof reasons));
      break;
    case LoopEventKind::kModeChanged:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: mode %s -> %s (%s)", e.tick, t_s,
                    to_string(static_cast<core::SafetyMode>(e.from)), to_string(static_cast<core::SafetyMode>(e.to)),
                    format_reasons(e.reasons, reasons, sizeof reasons));
      break;
    case LoopEventKind::kSupervisorState:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: supervisor %s -> %s (%s)", e.tick, t_s,
                    to_string(static_cast<core::SupervisorState>(e.from)),
                    to_string(static_cast<core::SupervisorState>(e.to)),
                    format_reasons(e.reasons, reasons, sizeof reasons));
      break;
    case LoopEventKind::kStreamHealth:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: stream %s %s -> %s", e.tick, t_s,
                    stream_name(e.stream), to_string(static_cast<core::StreamHealth>(e.from)),
                    to_string(static_cast<core::StreamHealth>(e.to)));
      break;
    case LoopEventKind::kFaultsChanged:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: loop faults %s -> %s", e.tick, t_s,
                    format_faults(static_cast<std::uint32_t>(e.reasons), a, sizeof a),
                    format_faults(static_cast<std::uint32_t>(e.value), b, sizeof b));
      break;
    case LoopEventKind::kOutputDropped:
      std::snprintf(line, sizeof line,
                    "tick %" PRIu64 " t=%.6f s: output ring full, override dropped (%" PRIu64
                    " so far): publisher thread not keeping up",
                    e.tick, t_s, e.value);
      break;
    case LoopEventKind::kRecordGap:
      std::snprintf(line, sizeof line,
                    "tick %" PRIu64 " t=%.6f s: record ring full: ticks from %" PRIu64
                    " not recorded (gap marked in the log)",
                    e.tick, t_s, e.value);
      break;
    case LoopEventKind::kFinalStopRequested:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: final stop requested", e.tick, t_s);
      break;
    case LoopEventKind::kFinalStopSent:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: final stop override #%" PRIu64 " handed to the publisher",
                    e.tick, t_s, e.value);
      break;
    case LoopEventKind::kHeartbeat:
      std::snprintf(line, sizeof line, "tick %" PRIu64 " t=%.6f s: %s producer heartbeat %s -> %s", e.tick, t_s,
                    stream_name(e.stream), to_string(static_cast<HeartbeatVerdict>(e.from)),
                    to_string(static_cast<HeartbeatVerdict>(e.to)));
      break;
  }
  return line;
}

LoopLogger::LoopLogger(EventRing& ring, std::shared_ptr<spdlog::logger> logger)
    : ring_(ring), logger_(logger ? std::move(logger) : spdlog::default_logger()) {}

LoopLogger::~LoopLogger() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
}

std::size_t LoopLogger::drain() {
  std::size_t n = 0;
  LoopEvent e;
  while (ring_.try_pop(e)) {
    logger_->log(level_of(e), "{}", format_event(e));
    ++n;
  }
  logged_ += n;
  const std::uint64_t dropped = ring_.dropped();
  const std::uint64_t seen = dropped_seen_.load();
  if (dropped > seen) {
    logger_->error("{} loop events lost (event ring full): this log is incomplete", dropped - seen);
    dropped_seen_.store(dropped);
  }
  return n;
}

void LoopLogger::start(std::int64_t poll_ns) {
  stop_.store(false);
  thread_ = std::thread([this, poll_ns] {
    name_this_thread("cg-looplog");
    while (!stop_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::nanoseconds(poll_ns));
    }
  });
}

void LoopLogger::stop() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
  drain();
  logger_->flush();
}

}  // namespace cellguard::rt
