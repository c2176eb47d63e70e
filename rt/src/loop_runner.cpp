#include "cellguard/rt/loop_runner.hpp"

#include <climits>

#include "cellguard/core/records.hpp"
#include "cellguard/rt/alloc_guard.hpp"

namespace cellguard::rt {

namespace {
// glibc carves static TLS (and the thread descriptor) out of the stack it is given. Normally a
// few KiB; a TSan runtime keeps its large per-thread state there, so sanitizer builds get more.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr std::size_t kTlsAllowanceBytes = 32U << 20;
#else
constexpr std::size_t kTlsAllowanceBytes = 256U << 10;
#endif
}  // namespace

LoopRunner::LoopRunner(Tickable& tickable, const LoopParams& params, Clock& clock, const RealtimeSystem& sys) noexcept
    : tickable_(tickable), params_(params), clock_(clock), sys_(sys) {}

LoopRunner::~LoopRunner() { stop(); }

StartResult LoopRunner::start() noexcept {
  StartResult r;
  if (thread_started_) {
    r.error = "loop runner already started";
    return r;
  }
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) {
    r.error = "pthread_attr_init failed";
    return r;
  }
  if (pthread_attr_setstacksize(&attr, static_cast<std::size_t>(params_.stack_bytes) + kTlsAllowanceBytes) != 0) {
    pthread_attr_destroy(&attr);
    r.error = "loop.stack_bytes refused by pthread_attr_setstacksize";
    return r;
  }
  stop_.store(false, std::memory_order_release);
  setup_state_.store(0, std::memory_order_release);
  const int err = pthread_create(&thread_, &attr, &LoopRunner::thread_main, this);
  pthread_attr_destroy(&attr);
  if (err != 0) {
    r.error = "could not create the loop thread";
    return r;
  }
  thread_started_ = true;
  setup_state_.wait(0, std::memory_order_acquire);
  r.report = report_;
  if (setup_state_.load(std::memory_order_acquire) == 2) {
    join();
    r.error = "real-time start-up refused (loop.realtime_mode = enforce); see the report";
    return r;
  }
  r.ok = true;
  return r;
}

void LoopRunner::join() noexcept {
  if (thread_started_) {
    pthread_join(thread_, nullptr);
    thread_started_ = false;
  }
}

void* LoopRunner::thread_main(void* arg) noexcept {
  auto* self = static_cast<LoopRunner*>(arg);
  self->report_ = apply_realtime_setup(self->params_, self->sys_);
  if (self->report_.refused) {
    self->setup_state_.store(2, std::memory_order_release);
    self->setup_state_.notify_all();
    return nullptr;
  }
  self->running_.store(true, std::memory_order_release);
  self->setup_state_.store(1, std::memory_order_release);
  self->setup_state_.notify_all();
  self->loop_body(UINT64_MAX);
  self->running_.store(false, std::memory_order_release);
  return nullptr;
}

void LoopRunner::loop_body(std::uint64_t max_ticks) noexcept {
  for (std::uint64_t i = 0; i < max_ticks && !stop_.load(std::memory_order_acquire); ++i) {
    one_tick();
  }
}

void LoopRunner::run_ticks(std::uint64_t n) noexcept {
  for (std::uint64_t i = 0; i < n; ++i) {
    one_tick();
  }
}

void LoopRunner::one_tick() noexcept {
  LoopCounters& k = evidence_.counters;
  const std::int64_t period = params_.period_ns;
  if (!scheduled_) {
    scheduled_ = true;
    next_release_ns_ = clock_.now_ns() + period;
  }
  // Start-up is over: every heap operation on this thread from here to the end of the tick
  // counts (SR-07) — the sleep, the tick and the runner's own bookkeeping. (Taken per tick so
  // run_ticks() on a test thread does not blame the loop for the test's own allocations.)
  {
    const alloc::ThreadCounts c = alloc::this_thread();
    alloc_base_ = c.allocations;
    free_base_ = c.frees;
  }

  clock_.sleep_until(next_release_ns_);
  const std::int64_t wake = clock_.now_ns();
  const std::int64_t release = next_release_ns_;
  ++tick_;

  TickContext ctx;
  ctx.tick = tick_;
  ctx.release_ns = release;
  ctx.now_ns = wake;
  ctx.loop_faults = (overrun_fault_ ? core::kFaultLoopOverrun : 0U) | (allocation_fault_ ? core::kFaultAllocation : 0U);
  ctx.clock = &clock_;
  tickable_.tick(ctx);
  const std::int64_t end = clock_.now_ns();

  // Heap operations on this thread during this period (sleep, tick and runner alike).
  const alloc::ThreadCounts c = alloc::this_thread();
  const std::uint64_t allocs = c.allocations - alloc_base_;
  const std::uint64_t frees = c.frees - free_base_;
  if (allocs != 0 || frees != 0) {
    bump(k.heap_allocations, allocs);
    bump(k.heap_frees, frees);
    if (params_.allocation_strict) {
      // A programming error on the loop thread: latched for the rest of the run.
      allocation_fault_ = true;
      bump(k.allocation_faults);
    }
  }

  evidence_.stage(Stage::kWakeLatency).record(wake - release, tick_);
  for (const Stage s : {Stage::kReadInputs, Stage::kCoreStep, Stage::kHandoff}) {
    const std::int64_t d = ctx.stage_ns[static_cast<std::size_t>(s)];
    if (d >= 0) {
      evidence_.stage(s).record(d, tick_);
    }
  }
  evidence_.stage(Stage::kTickTotal).record(end - wake, tick_);

  // Deadline = next release. A late tick skips every release that has already passed.
  if (end > release + period) {
    const auto missed = static_cast<std::uint64_t>((end - release - 1) / period);
    next_release_ns_ = release + static_cast<std::int64_t>(missed + 1) * period;
    bump(k.deadline_misses);
    bump(k.missed_periods, missed);
    consecutive_misses_ += missed;
    miss_debt_ += missed;
    on_time_streak_ = 0;
  } else {
    next_release_ns_ = release + period;
    consecutive_misses_ = 0;
    ++on_time_streak_;
    // Leaky bucket: an on-time tick pays back one missed period; a healthy streak forgives all.
    // One burst counts exactly as consecutive misses; bursts that keep coming back before the
    // debt is paid (a loop degraded to a fraction of its rate by slow ticks separated by single
    // on-time ones) accumulate instead of resetting on every on-time tick.
    miss_debt_ = on_time_streak_ >= params_.overrun_clear_ticks || miss_debt_ == 0 ? 0 : miss_debt_ - 1;
  }
  if (consecutive_misses_ > k.max_consecutive_misses.load(std::memory_order_relaxed)) {
    k.max_consecutive_misses.store(consecutive_misses_, std::memory_order_relaxed);
  }
  if (!overrun_fault_ && miss_debt_ >= params_.max_consecutive_overruns) {
    overrun_fault_ = true;
    bump(k.overrun_faults);
  } else if (overrun_fault_ && on_time_streak_ >= params_.overrun_clear_ticks) {
    overrun_fault_ = false;
  }

  if (tick_ == 1) {
    k.first_tick_ns.store(wake, std::memory_order_relaxed);
  }
  k.last_tick_ns.store(wake, std::memory_order_relaxed);
  k.active_faults.store((overrun_fault_ ? core::kFaultLoopOverrun : 0U) | (allocation_fault_ ? core::kFaultAllocation : 0U),
                        std::memory_order_relaxed);
  bump(k.ticks);
}

}  // namespace cellguard::rt
