#include "cellguard/rt/realtime.hpp"

#include "cellguard/rt/names.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CELLGUARD_RT_SANITIZED 1
#else
#define CELLGUARD_RT_SANITIZED 0
#endif

namespace cellguard::rt {

namespace {

template <std::size_t N>
void copy_text(std::array<char, N>& dst, const char* src) noexcept {
  std::snprintf(dst.data(), N, "%s", src);
}

int os_lock_memory() noexcept {
#if CELLGUARD_RT_SANITIZED
  return ENOTSUP;
#else
  return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno;
#endif
}

int os_set_fifo(int priority) noexcept {
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
}

int os_set_affinity(int cpu) noexcept {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

int os_check_preempt_rt(char* detail, std::size_t n) noexcept {
  // PREEMPT_RT kernels expose /sys/kernel/realtime = 1 and say "PREEMPT_RT" in their version.
  bool rt = false;
  if (std::FILE* f = std::fopen("/sys/kernel/realtime", "r")) {
    char line[16] = {};
    rt = std::fgets(line, sizeof line, f) != nullptr && std::strtol(line, nullptr, 10) == 1;
    std::fclose(f);
  }
  utsname u{};
  const bool have_uname = uname(&u) == 0;
  if (have_uname && std::strstr(u.version, "PREEMPT_RT") != nullptr) {
    rt = true;
  }
  std::snprintf(detail, n, "%s %s", have_uname ? u.release : "?", have_uname ? u.version : "?");
  return rt ? 0 : ENOTSUP;
}

int os_prefault_heap(std::uint64_t bytes) noexcept {
  if (bytes == 0) {
    return 0;
  }
#if !CELLGUARD_RT_SANITIZED
  // Keep freed memory in the heap (no trimming, no per-allocation mmap), so the prefaulted and
  // locked pages serve later allocations of the service threads without page faults.
  // Process-wide on purpose; runs once at start-up.
  mallopt(M_TRIM_THRESHOLD, -1);  // NOLINT(concurrency-mt-unsafe)
  mallopt(M_MMAP_MAX, 0);         // NOLINT(concurrency-mt-unsafe)
#endif
  auto* p = static_cast<volatile unsigned char*>(std::malloc(static_cast<std::size_t>(bytes)));
  if (p == nullptr) {
    return ENOMEM;
  }
  const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
  for (std::uint64_t i = 0; i < bytes; i += page) {
    p[i] = 0;
  }
  std::free(const_cast<unsigned char*>(p));
  return 0;
}

__attribute__((noinline)) void os_prefault_stack(std::uint64_t bytes) noexcept {
  if (bytes == 0) {
    return;
  }
  auto* p = static_cast<volatile unsigned char*>(alloca(static_cast<std::size_t>(bytes)));
  const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
  for (std::uint64_t i = 0; i < bytes; i += page) {
    p[i] = 0;
  }
}

constexpr RealtimeSystem kOs{&os_lock_memory, &os_set_fifo, &os_set_affinity, &os_check_preempt_rt,
                             &os_prefault_heap, &os_prefault_stack};

}  // namespace

void RealtimeReport::add(const char* name, bool ok, const char* fmt, ...) noexcept {
  if (count >= kMaxChecks) {
    return;
  }
  RealtimeCheck& c = checks[count++];
  copy_text(c.name, name);
  c.ok = ok;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(c.detail.data(), c.detail.size(), fmt, ap);
  va_end(ap);
}

const RealtimeSystem& os_realtime_system() noexcept { return kOs; }

RealtimeReport apply_realtime_setup(const LoopParams& p, const RealtimeSystem& sys) noexcept {
  RealtimeReport r;
  char ebuf[96];
  r.mode = p.realtime_mode;

  char kernel[128] = {};
  const int rt_err = sys.check_preempt_rt(kernel, sizeof kernel);
  r.add("preempt_rt_kernel", rt_err == 0, "%s%s", rt_err == 0 ? "" : "not a PREEMPT_RT kernel: ", kernel);

  const int lock_err = sys.lock_memory();
  if (lock_err == 0) {
    r.add("mlockall", true, "MCL_CURRENT | MCL_FUTURE");
  } else if (lock_err == ENOTSUP && CELLGUARD_RT_SANITIZED) {
    r.add("mlockall", false, "skipped: sanitizer build (locking shadow memory would exhaust RAM)");
  } else {
    r.add("mlockall", false, "refused: %s (raise the memlock limit)", errno_text(lock_err, ebuf, sizeof ebuf));
  }

  const int fifo_err = sys.set_fifo_priority(p.priority);
  if (fifo_err == 0) {
    r.add("sched_fifo", true, "SCHED_FIFO priority %d", p.priority);
  } else {
    r.add("sched_fifo", false, "SCHED_FIFO priority %d refused: %s (rtprio limit / CAP_SYS_NICE)", p.priority,
          errno_text(fifo_err, ebuf, sizeof ebuf));
  }

  if (p.cpu < 0) {
    r.add("cpu_affinity", true, "not requested (loop.cpu = -1)");
  } else {
    const int aff_err = sys.set_cpu_affinity(p.cpu);
    if (aff_err == 0) {
      r.add("cpu_affinity", true, "pinned to CPU %d", p.cpu);
    } else {
      r.add("cpu_affinity", false, "CPU %d refused: %s", p.cpu, errno_text(aff_err, ebuf, sizeof ebuf));
    }
  }

  const int heap_err = sys.prefault_heap(p.heap_prefault_bytes);
  if (heap_err == 0) {
    r.add("heap_prefault", true, "%llu bytes", static_cast<unsigned long long>(p.heap_prefault_bytes));
  } else {
    r.add("heap_prefault", false, "%llu bytes failed: %s", static_cast<unsigned long long>(p.heap_prefault_bytes),
          errno_text(heap_err, ebuf, sizeof ebuf));
  }
  sys.prefault_stack(p.stack_prefault_bytes);
  r.add("stack_prefault", true, "%llu bytes", static_cast<unsigned long long>(p.stack_prefault_bytes));

  bool all_ok = true;
  for (std::size_t i = 0; i < r.count; ++i) {
    all_ok = all_ok && r.checks[i].ok;
  }
  r.real_time = all_ok;
  r.refused = !all_ok && p.realtime_mode == RealtimeMode::kEnforce;
  return r;
}

}  // namespace cellguard::rt
