#pragma once
// Driver-thread heartbeats watched by the control loop (SPEC §8, SR-01): a producer thread that
// stops beating (hung on I/O, crashed, deadlocked) or declares itself failed raises a fault.
// The loop reads heartbeats through the HeartbeatSource interface, so a driver's own status
// block can serve as its heartbeat; rt::Heartbeat is the ready-made implementation.
#include <atomic>
#include <cstdint>

namespace cellguard::rt {

/// What a producer thread says about itself.
enum class HeartbeatState : std::uint8_t {
  kStarting = 0,  ///< thread running, not yet producing (opening a device, learning)
  kRunning = 1,   ///< producing records
  kFailed = 2,    ///< cannot produce trustworthy records (device lost, retrying): a fault
  kStopped = 3,   ///< thread ended: a fault
};

struct HeartbeatSample {
  std::int64_t last_beat_ns{0};  ///< CLOCK_MONOTONIC time of the last beat, 0 = never
  HeartbeatState state{HeartbeatState::kStarting};
};

/// Read side, used by the loop's watchdog. sample() must be real-time safe (lock-free).
class HeartbeatSource {
 public:
  HeartbeatSource() = default;
  HeartbeatSource(const HeartbeatSource&) = delete;
  HeartbeatSource& operator=(const HeartbeatSource&) = delete;
  [[nodiscard]] virtual HeartbeatSample sample() const noexcept = 0;

 protected:
  ~HeartbeatSource() = default;
};

/// One producer thread's heartbeat: beat() from that thread, sample() from anywhere.
/// A driver beats at least every loop.heartbeat_timeout_ms / 4, also while it waits for I/O
/// with a timeout, so a silence means the thread itself is stuck.
class Heartbeat final : public HeartbeatSource {
 public:
  /// Records that the thread is alive at now_ns, in the given state. Real-time safe.
  void beat(std::int64_t now_ns, HeartbeatState state = HeartbeatState::kRunning) noexcept {
    // State first, then the time: a reader that sees the new time also sees the new state.
    state_.store(static_cast<std::uint8_t>(state), std::memory_order_relaxed);
    last_beat_ns_.store(now_ns, std::memory_order_release);
  }
  /// Changes the state without a beat (e.g. kStopped when the thread exits). Real-time safe.
  void set_state(HeartbeatState state) noexcept {
    state_.store(static_cast<std::uint8_t>(state), std::memory_order_release);
  }
  [[nodiscard]] HeartbeatSample sample() const noexcept override {
    HeartbeatSample s;
    s.last_beat_ns = last_beat_ns_.load(std::memory_order_acquire);
    s.state = static_cast<HeartbeatState>(state_.load(std::memory_order_acquire));
    return s;
  }

 private:
  std::atomic<std::int64_t> last_beat_ns_{0};
  std::atomic<std::uint8_t> state_{static_cast<std::uint8_t>(HeartbeatState::kStarting)};
};

}  // namespace cellguard::rt
