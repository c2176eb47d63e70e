#pragma once
// Wakes a link thread when the control loop has handed it something, without the loop ever
// blocking: ring() is one atomic increment plus, only if the consumer is asleep, one
// FUTEX_WAKE system call (bounded, never blocks). The consumer waits with a timeout so it
// also wakes for periodic work and shutdown. One producer side may ring from any thread.
#include <atomic>
#include <cstdint>

namespace cellguard::link {

class Doorbell {
 public:
  /// Signals the consumer. Real-time safe: no allocation, no lock, never blocks.
  void ring() noexcept;
  /// Current ring count; pass it to wait() to sleep until it changes.
  [[nodiscard]] std::uint32_t count() const noexcept { return count_.load(std::memory_order_acquire); }
  /// Sleeps until count() differs from seen or timeout_ns passed. Consumer thread only.
  void wait(std::uint32_t seen, std::int64_t timeout_ns) noexcept;

 private:
  std::atomic<std::uint32_t> count_{0};
  std::atomic<std::uint32_t> sleeping_{0};
};

}  // namespace cellguard::link
