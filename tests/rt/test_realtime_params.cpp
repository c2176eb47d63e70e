// Real-time start-up in enforce and permissive modes (SR-07/SR-08 start-up; STYLE 7) with the
// OS calls injected, and LoopParams validation with YAML key paths (SR-09, for issue 5's loader).
#include <gtest/gtest.h>

#include <cellguard/rt/loop_runner.hpp>
#include <cellguard/rt/params.hpp>
#include <cellguard/rt/realtime.hpp>
#include <atomic>
#include <cerrno>
#include <thread>
#include <cstring>
#include <string>

namespace {

using namespace cellguard::rt;

// ---- a fake OS whose answers each test chooses ------------------------------------------------
struct FakeOs {
  static inline int lock = 0, fifo = 0, affinity = 0, preempt = 0, heap = 0;
  static inline int fifo_priority_seen = -1, cpu_seen = -2;
  static inline std::uint64_t stack_seen = 0, heap_seen = 0;
  static void reset() {
    lock = fifo = affinity = preempt = heap = 0;
    fifo_priority_seen = -1;
    cpu_seen = -2;
    stack_seen = heap_seen = 0;
  }
  static int do_lock() noexcept { return lock; }
  static int do_fifo(int p) noexcept {
    fifo_priority_seen = p;
    return fifo;
  }
  static int do_affinity(int c) noexcept {
    cpu_seen = c;
    return affinity;
  }
  static int do_preempt(char* d, std::size_t n) noexcept {
    std::snprintf(d, n, "%s", preempt == 0 ? "6.6.0-rt15 PREEMPT_RT" : "6.1.0 PREEMPT_DYNAMIC");
    return preempt;
  }
  static int do_heap(std::uint64_t b) noexcept {
    heap_seen = b;
    return heap;
  }
  static void do_stack(std::uint64_t b) noexcept { stack_seen = b; }
  static constexpr RealtimeSystem kSys{&do_lock, &do_fifo, &do_affinity, &do_preempt, &do_heap, &do_stack};
};

const RealtimeCheck* find(const RealtimeReport& r, const char* name) {
  for (std::size_t i = 0; i < r.count; ++i) {
    if (std::strcmp(r.checks[i].name.data(), name) == 0) return &r.checks[i];
  }
  return nullptr;
}
/// 1 = check present and ok, 0 = present and failed, -1 = missing.
int state_of(const RealtimeReport& r, const char* name) {
  const RealtimeCheck* c = find(r, name);
  return c == nullptr ? -1 : (c->ok ? 1 : 0);
}
std::string detail_of(const RealtimeReport& r, const char* name) {
  const RealtimeCheck* c = find(r, name);
  return c == nullptr ? std::string("<missing>") : std::string(c->detail.data());
}

TEST(RealtimeSetup, AllGrantedIsRealTimeInEitherMode) {
  FakeOs::reset();
  LoopParams p;
  p.priority = 90;
  p.cpu = 1;
  const RealtimeReport r = apply_realtime_setup(p, FakeOs::kSys);
  EXPECT_TRUE(r.real_time);
  EXPECT_FALSE(r.refused);
  EXPECT_EQ(FakeOs::fifo_priority_seen, 90);
  EXPECT_EQ(FakeOs::cpu_seen, 1);
  EXPECT_EQ(FakeOs::stack_seen, p.stack_prefault_bytes);
  EXPECT_EQ(FakeOs::heap_seen, p.heap_prefault_bytes);
  EXPECT_EQ(r.count, 6U);
}

TEST(RealtimeSetup, EnforceRefusesWhenSchedFifoIsDenied) {
  FakeOs::reset();
  FakeOs::fifo = EPERM;
  LoopParams p;
  p.realtime_mode = RealtimeMode::kEnforce;
  const RealtimeReport r = apply_realtime_setup(p, FakeOs::kSys);
  EXPECT_FALSE(r.real_time);
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(state_of(r, "sched_fifo"), 0);
  EXPECT_NE(detail_of(r, "sched_fifo").find("Operation not permitted"), std::string::npos) << detail_of(r, "sched_fifo");
}

TEST(RealtimeSetup, PermissiveRunsButMarksNotRealTimeWithEveryReason) {
  FakeOs::reset();
  FakeOs::lock = ENOMEM;
  FakeOs::preempt = ENOTSUP;
  FakeOs::affinity = EINVAL;
  LoopParams p;
  p.realtime_mode = RealtimeMode::kPermissive;
  p.cpu = 7;
  const RealtimeReport r = apply_realtime_setup(p, FakeOs::kSys);
  EXPECT_FALSE(r.real_time);
  EXPECT_FALSE(r.refused);
  EXPECT_EQ(state_of(r, "mlockall"), 0);
  EXPECT_EQ(state_of(r, "preempt_rt_kernel"), 0);
  EXPECT_EQ(state_of(r, "cpu_affinity"), 0);
  EXPECT_EQ(state_of(r, "sched_fifo"), 1);
  EXPECT_NE(detail_of(r, "preempt_rt_kernel").find("not a PREEMPT_RT kernel"), std::string::npos);
}

TEST(RealtimeSetup, NoAffinityRequestedIsNotAFailure) {
  FakeOs::reset();
  LoopParams p;
  p.cpu = -1;
  const RealtimeReport r = apply_realtime_setup(p, FakeOs::kSys);
  EXPECT_EQ(state_of(r, "cpu_affinity"), 1);
  EXPECT_EQ(FakeOs::cpu_seen, -2) << "affinity must not be touched";
}

struct CountTicks final : Tickable {
  std::atomic<int> n{0};
  void tick(TickContext&) noexcept override { ++n; }
};

TEST(LoopRunnerStart, EnforceRefusalMeansNoTickEverRuns) {
  FakeOs::reset();
  FakeOs::lock = EPERM;
  LoopParams p;
  p.realtime_mode = RealtimeMode::kEnforce;
  CountTicks t;
  SimClock clock;
  LoopRunner runner(t, p, clock, FakeOs::kSys);
  const StartResult r = runner.start();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.report.refused);
  EXPECT_NE(std::string(r.error).find("enforce"), std::string::npos);
  EXPECT_FALSE(runner.running());
  EXPECT_EQ(t.n.load(), 0);
}

TEST(LoopRunnerStart, PermissiveRunsTicksOnItsThreadAndStops) {
  FakeOs::reset();
  FakeOs::fifo = EPERM;
  LoopParams p;
  p.realtime_mode = RealtimeMode::kPermissive;
  CountTicks t;
  SimClock clock;  // sleeps return at once: the thread ticks as fast as it can
  LoopRunner runner(t, p, clock, FakeOs::kSys);
  const StartResult r = runner.start();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.report.real_time);
  while (t.n.load() < 100) std::this_thread::yield();
  runner.stop();
  EXPECT_FALSE(runner.running());
  const int after = t.n.load();
  EXPECT_GE(after, 100);
  EXPECT_EQ(runner.evidence().counters.ticks.load(), static_cast<std::uint64_t>(after));
}

// ---- LoopParams validation: each bad field names its YAML key ---------------------------------
struct BadCase {
  const char* key;
  void (*mutate)(LoopParams&);
};

TEST(LoopParamsValidate, DefaultsAreValid) { EXPECT_TRUE(validate(LoopParams{}).ok()); }

TEST(LoopParamsValidate, EachBadFieldReportsItsYamlKey) {
  const BadCase cases[] = {
      {"loop.period_ms", [](LoopParams& p) { p.period_ns = 50'000; }},
      {"loop.period_ms", [](LoopParams& p) { p.period_ns = 200'000'000; }},
      {"loop.priority", [](LoopParams& p) { p.priority = 0; }},
      {"loop.priority", [](LoopParams& p) { p.priority = 100; }},
      {"loop.cpu", [](LoopParams& p) { p.cpu = -2; }},
      {"loop.realtime_mode", [](LoopParams& p) { p.realtime_mode = static_cast<RealtimeMode>(7); }},
      {"loop.max_consecutive_overruns", [](LoopParams& p) { p.max_consecutive_overruns = 0; }},
      {"loop.overrun_clear_ticks", [](LoopParams& p) { p.overrun_clear_ticks = 0; }},
      {"loop.heartbeat_timeout_ms", [](LoopParams& p) { p.heartbeat_timeout_ns = p.period_ns; }},
      {"loop.stack_bytes", [](LoopParams& p) { p.stack_bytes = 1024; }},
      {"loop.stack_prefault_bytes", [](LoopParams& p) { p.stack_prefault_bytes = p.stack_bytes; }},
      {"loop.heap_prefault_bytes", [](LoopParams& p) { p.heap_prefault_bytes = 2ULL << 30; }},
      {"evidence.write_period_ms", [](LoopParams& p) { p.evidence_period_ns = 1'000'000; }},
  };
  for (const BadCase& c : cases) {
    LoopParams p;
    c.mutate(p);
    const cellguard::core::Status s = validate(p);
    EXPECT_FALSE(s.ok()) << c.key;
    EXPECT_STREQ(s.field, c.key);
    EXPECT_GT(std::strlen(s.reason), 0U);
  }
}

}  // namespace
