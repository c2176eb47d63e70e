#pragma once
// The fixed-rate loop (SR-08): absolute deadlines with clock_nanosleep(TIMER_ABSTIME), missed
// periods skipped and counted, consecutive misses past a bound raised as kFaultLoopOverrun;
// wake-up latency and per-stage execution times into fixed histograms (SR-12); heap operations
// on the loop thread counted per tick, a fault in strict mode (SR-07). It runs any Tickable on
// its own thread after the real-time start-up, or synchronously for tests in simulated time.
#include <array>
#include <atomic>
#include <cstdint>
#include <pthread.h>

#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/params.hpp"
#include "cellguard/rt/realtime.hpp"
#include "cellguard/rt/timing.hpp"

namespace cellguard::rt {

/// What the runner tells the tickable about this tick, and what the tickable reports back.
struct TickContext {
  std::uint64_t tick{0};         ///< 1-based tick index
  std::int64_t release_ns{0};    ///< scheduled release time of this tick
  std::int64_t now_ns{0};        ///< actual wake-up time: the time to decide with
  std::uint32_t loop_faults{0};  ///< core::InputFault bits raised by the runner (overrun, allocation)
  Clock* clock{nullptr};         ///< for the tickable's own stage timestamps
  /// Durations the tickable measured for kReadInputs, kCoreStep, kHandoff (ns); -1 = not measured.
  std::array<std::int64_t, kStageCount> stage_ns{-1, -1, -1, -1, -1};
};

/// Work done once per period. tick() runs on the loop thread: it must be real-time safe.
class Tickable {
 public:
  Tickable() = default;
  Tickable(const Tickable&) = delete;
  Tickable& operator=(const Tickable&) = delete;
  virtual void tick(TickContext& ctx) noexcept = 0;

 protected:
  ~Tickable() = default;
};

struct StartResult {
  bool ok{false};
  RealtimeReport report{};
  const char* error{""};  ///< why the thread did not start (static string), when !ok
};

class LoopRunner {
 public:
  /// Binds the runner to a tickable, parameters (validated by the caller) and a clock.
  /// sys: the OS operations of the real-time start-up (tests inject failures).
  LoopRunner(Tickable& tickable, const LoopParams& params, Clock& clock,
             const RealtimeSystem& sys = os_realtime_system()) noexcept;
  ~LoopRunner();
  LoopRunner(const LoopRunner&) = delete;
  LoopRunner& operator=(const LoopRunner&) = delete;

  /// Creates the loop thread (stack of params.stack_bytes), runs the real-time start-up on it
  /// and returns once that is done: ok with the report, or not ok when enforce mode refused a
  /// step (the thread has then exited) or the thread could not be created. Not RT; call once.
  StartResult start() noexcept;

  /// Asks the loop to end after the current tick. Any thread.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Waits for the loop thread to end. Not RT.
  void join() noexcept;
  /// request_stop() + join().
  void stop() noexcept {
    request_stop();
    join();
  }
  [[nodiscard]] bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  /// Runs n ticks on the calling thread (no real-time start-up, same schedule and accounting):
  /// deterministic tests with a SimClock. Not while the thread runs.
  void run_ticks(std::uint64_t n) noexcept;

  [[nodiscard]] const TimingEvidence& evidence() const noexcept { return evidence_; }
  [[nodiscard]] const LoopParams& params() const noexcept { return params_; }
  /// The start-up report (valid once start() returned).
  [[nodiscard]] const RealtimeReport& realtime_report() const noexcept { return report_; }
  /// Loop faults currently raised (core::InputFault bits). Any thread.
  [[nodiscard]] std::uint32_t active_faults() const noexcept {
    return evidence_.counters.active_faults.load(std::memory_order_relaxed);
  }

 private:
  static void* thread_main(void* self) noexcept;
  void loop_body(std::uint64_t max_ticks) noexcept;
  void one_tick() noexcept;

  Tickable& tickable_;
  LoopParams params_;
  Clock& clock_;
  const RealtimeSystem& sys_;
  TimingEvidence evidence_{};
  RealtimeReport report_{};

  // Schedule and overrun state (loop thread only).
  bool scheduled_{false};
  std::int64_t next_release_ns_{0};
  std::uint64_t tick_{0};
  std::uint64_t consecutive_misses_{0};
  std::uint64_t miss_debt_{0};  // missed periods not yet paid back by on-time ticks (leaky bucket)
  std::uint64_t on_time_streak_{0};
  bool overrun_fault_{false};
  bool allocation_fault_{false};
  std::uint64_t alloc_base_{0};
  std::uint64_t free_base_{0};

  pthread_t thread_{};
  bool thread_started_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<int> setup_state_{0};  // 0 pending, 1 running, 2 refused
};

}  // namespace cellguard::rt
