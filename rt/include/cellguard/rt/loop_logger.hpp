#pragma once
// The loop's logger thread (issue 3 item 7): drains the loop's event ring and writes each event
// through spdlog. The loop itself never formats or logs (SPEC §1). Dropped events (ring full)
// are reported as such, so the log says when it is incomplete.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "cellguard/rt/channels.hpp"
#include "cellguard/rt/loop_events.hpp"

namespace spdlog {
class logger;
}

namespace cellguard::rt {

/// One line for an event, e.g. "tick 812: mode normal -> protective_stop (camera_stale|heartbeat)".
[[nodiscard]] std::string format_event(const LoopEvent& e);

class LoopLogger {
 public:
  /// logger: where to write (nullptr = spdlog's default logger).
  LoopLogger(EventRing& ring, std::shared_ptr<spdlog::logger> logger);
  ~LoopLogger();
  LoopLogger(const LoopLogger&) = delete;
  LoopLogger& operator=(const LoopLogger&) = delete;

  /// Starts the thread, draining every poll_ns. Not RT.
  void start(std::int64_t poll_ns = 10'000'000);
  /// Stops the thread and logs what is left. Not RT.
  void stop();
  /// Logs every pending event now (thread or direct use by tests, not both). Returns how many.
  std::size_t drain();

  [[nodiscard]] std::uint64_t logged() const noexcept { return logged_.load(); }
  [[nodiscard]] std::uint64_t dropped_reported() const noexcept { return dropped_seen_.load(); }

 private:
  EventRing& ring_;
  std::shared_ptr<spdlog::logger> logger_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> logged_{0};
  std::atomic<std::uint64_t> dropped_seen_{0};
};

}  // namespace cellguard::rt
