#pragma once
// Start-up of the loop thread (SR-07, SR-08; STYLE 7): PREEMPT_RT check, mlockall, SCHED_FIFO,
// CPU affinity, stack and heap prefault. Each step's outcome is kept with the OS's reason, so
// the evidence can say exactly why a run was not real-time. The OS calls are injectable so the
// enforce/permissive logic is tested without depending on the host's permissions.
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/rt/params.hpp"

namespace cellguard::rt {

/// One start-up step's outcome. Fixed-size text: filled on the loop thread before its first tick.
struct RealtimeCheck {
  std::array<char, 32> name{};
  bool ok{false};
  std::array<char, 160> detail{};
};

struct RealtimeReport {
  static constexpr std::size_t kMaxChecks = 8;
  RealtimeMode mode{RealtimeMode::kEnforce};
  bool real_time{false};  ///< every check passed: the run may be reported as real-time
  bool refused{false};    ///< enforce mode and a check failed: the loop did not start
  std::array<RealtimeCheck, kMaxChecks> checks{};
  std::size_t count{0};

  /// Appends a check (printf-style detail). Not for the tick path.
  void add(const char* name, bool ok, const char* fmt, ...) noexcept __attribute__((format(printf, 4, 5)));
};

/// The OS operations of the start-up, as plain function pointers. Each returns 0 or an errno.
struct RealtimeSystem {
  int (*lock_memory)() noexcept;                  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int (*set_fifo_priority)(int priority) noexcept;  ///< SCHED_FIFO for the calling thread
  int (*set_cpu_affinity)(int cpu) noexcept;      ///< pin the calling thread
  /// 0 when the kernel is PREEMPT_RT; fills detail with what was found either way.
  int (*check_preempt_rt)(char* detail, std::size_t n) noexcept;
  int (*prefault_heap)(std::uint64_t bytes) noexcept;   ///< keep and touch heap memory
  void (*prefault_stack)(std::uint64_t bytes) noexcept; ///< touch stack pages
};

/// The real operating system (sanitizer builds: mlockall is skipped and reported as failed,
/// because locking the sanitizers' shadow mappings would exhaust memory).
[[nodiscard]] const RealtimeSystem& os_realtime_system() noexcept;

/// Runs every start-up step on the calling thread (the loop thread, before its first tick) and
/// reports each. In enforce mode, report.refused is set when any step failed.
[[nodiscard]] RealtimeReport apply_realtime_setup(const LoopParams& p, const RealtimeSystem& sys) noexcept;

}  // namespace cellguard::rt
