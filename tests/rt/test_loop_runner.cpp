// Loop runner in simulated time (SR-08, SR-12): absolute deadlines, wake-up latency, overrun
// accounting with an artificially slow step, skipped periods, the consecutive-miss fault and
// its clearing, and the strict allocation guard (SR-07).
#include <gtest/gtest.h>

#include <cellguard/core/records.hpp>
#include <cellguard/rt/clock.hpp>
#include <cellguard/rt/loop_runner.hpp>
#include <array>
#include <functional>
#include <memory>
#include <vector>

namespace {

using namespace cellguard::rt;
using cellguard::core::kFaultAllocation;
using cellguard::core::kFaultLoopOverrun;

constexpr std::int64_t kMs = 1'000'000;
void* volatile g_keep = nullptr;

/// A step whose duration the test sets (advances the simulated clock inside the tick).
struct SlowStep final : Tickable {
  SimClock* clock{nullptr};
  std::function<std::int64_t(std::uint64_t)> work_ns = [](std::uint64_t) { return 0; };
  std::function<void()> extra;
  std::vector<TickContext> seen;
  void tick(TickContext& ctx) noexcept override {
    seen.push_back(ctx);  // test-only: the vector reserve()d up front, see below
    ctx.stage_ns[static_cast<std::size_t>(Stage::kCoreStep)] = work_ns(ctx.tick);
    clock->advance(work_ns(ctx.tick));
    if (extra) extra();
  }
};

LoopParams params(std::uint32_t bound = 10, std::uint32_t clear = 5) {
  LoopParams p;
  p.period_ns = kMs;
  p.max_consecutive_overruns = bound;
  p.overrun_clear_ticks = clear;
  p.allocation_strict = true;
  return p;
}

TEST(LoopRunnerSim, ReleasesOnAbsoluteDeadlinesWithoutDrift) {
  SimClock clock(5 * kMs);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(1000);
  step.work_ns = [](std::uint64_t t) { return static_cast<std::int64_t>(100'000 + (t % 7) * 50'000); };
  LoopRunner r(step, params(), clock);
  r.run_ticks(500);
  ASSERT_EQ(step.seen.size(), 500U);
  for (std::size_t i = 0; i < step.seen.size(); ++i) {
    // Release k is start + k * period exactly, whatever each tick's duration was.
    EXPECT_EQ(step.seen[i].release_ns, 5 * kMs + static_cast<std::int64_t>(i + 1) * kMs);
    EXPECT_EQ(step.seen[i].now_ns, step.seen[i].release_ns);
    EXPECT_EQ(step.seen[i].tick, i + 1);
    EXPECT_EQ(step.seen[i].loop_faults, 0U);
  }
  const LoopCounters& k = r.evidence().counters;
  EXPECT_EQ(k.ticks.load(), 500U);
  EXPECT_EQ(k.deadline_misses.load(), 0U);
  EXPECT_EQ(k.missed_periods.load(), 0U);
  EXPECT_EQ(clock.sleeps(), 500U);
  const auto core = r.evidence().stage(Stage::kCoreStep).snapshot();
  EXPECT_EQ(core.count, 500U);
  EXPECT_EQ(core.max_ns, 400'000);
  EXPECT_EQ(r.evidence().stage(Stage::kTickTotal).snapshot().max_ns, 400'000);
}

TEST(LoopRunnerSim, SlowStepCountsOverrunsSkipsMissedPeriodsAndRaisesTheFaultAtTheBound) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(100);
  // Ticks 1-3 on time, then every tick takes 2.5 periods.
  step.work_ns = [](std::uint64_t t) { return t <= 3 ? 200'000 : 2'500'000; };
  LoopRunner r(step, params(/*bound=*/10, /*clear=*/5), clock);
  r.run_ticks(3);
  EXPECT_EQ(r.evidence().counters.deadline_misses.load(), 0U);

  r.run_ticks(1);  // tick 4: release 4 ms, ends 6.5 ms: releases 5 and 6 missed
  const LoopCounters& k = r.evidence().counters;
  EXPECT_EQ(k.deadline_misses.load(), 1U);
  EXPECT_EQ(k.missed_periods.load(), 2U);
  r.run_ticks(1);
  EXPECT_EQ(step.seen.back().release_ns, 7 * kMs) << "next release is the first one after the overrun";
  EXPECT_EQ(k.missed_periods.load(), 4U);

  // 2 misses per tick: the bound of 10 consecutive is reached after 5 slow ticks (ticks 4-8).
  r.run_ticks(2);  // ticks 6, 7
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  r.run_ticks(1);  // tick 8: 10 consecutive
  EXPECT_NE(r.active_faults() & kFaultLoopOverrun, 0U);
  EXPECT_EQ(k.overrun_faults.load(), 1U);
  EXPECT_EQ(k.max_consecutive_misses.load(), 10U);
  r.run_ticks(1);  // tick 9 is told about it
  EXPECT_EQ(step.seen.back().loop_faults & kFaultLoopOverrun, kFaultLoopOverrun);
  EXPECT_EQ(k.overrun_faults.load(), 1U) << "one fault per episode, not per tick";

  // Back to fast: the fault clears after overrun_clear_ticks (5) on-time ticks.
  step.work_ns = [](std::uint64_t) { return 100'000; };
  r.run_ticks(4);
  EXPECT_NE(r.active_faults() & kFaultLoopOverrun, 0U);
  r.run_ticks(1);
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  r.run_ticks(1);
  EXPECT_EQ(step.seen.back().loop_faults, 0U);
  EXPECT_EQ(k.deadline_misses.load(), 6U);  // ticks 4..9
  EXPECT_EQ(k.missed_periods.load(), 12U);
  EXPECT_EQ(r.evidence().stage(Stage::kTickTotal).snapshot().max_ns, 2'500'000);
}

TEST(LoopRunnerSim, IsolatedOverrunsBelowTheBoundNeverFault) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(2000);
  // Every 10th tick overruns by 3 periods (3 misses), then on-time ticks reset the streak.
  step.work_ns = [](std::uint64_t t) { return t % 10 == 0 ? 3'500'000 : 100'000; };
  LoopRunner r(step, params(/*bound=*/4, /*clear=*/5), clock);
  r.run_ticks(1000);
  const LoopCounters& k = r.evidence().counters;
  EXPECT_EQ(k.overrun_faults.load(), 0U);
  EXPECT_EQ(k.max_consecutive_misses.load(), 3U);
  EXPECT_EQ(k.deadline_misses.load(), 100U);
  EXPECT_EQ(k.missed_periods.load(), 300U);
}

// A loop slowed to a fraction of its rate: every other tick overruns by 8 periods, the ticks
// between are on time. No run of consecutive misses reaches the bound of 10, but the missed
// periods are never paid back by on-time ticks: the leaky bucket fills and faults (SR-08).
TEST(LoopRunnerSim, RecurringBurstsWithShortGapsAddUpAndFault) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(100);
  step.work_ns = [](std::uint64_t t) { return t % 2 == 0 ? 8'500'000 : 100'000; };
  LoopRunner r(step, params(/*bound=*/10, /*clear=*/5), clock);
  r.run_ticks(2);  // tick 2: 8 missed, debt 8
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  r.run_ticks(1);  // tick 3 on time: debt 7
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  r.run_ticks(1);  // tick 4: 8 more, debt 15
  EXPECT_NE(r.active_faults() & kFaultLoopOverrun, 0U);
  const LoopCounters& k = r.evidence().counters;
  EXPECT_EQ(k.max_consecutive_misses.load(), 8U) << "no single run reached the bound";
  EXPECT_EQ(k.overrun_faults.load(), 1U);
  // Healthy again: the fault clears after overrun_clear_ticks on-time ticks, and a later single
  // burst below the bound does not fault (the streak forgave the old debt).
  step.work_ns = [](std::uint64_t) { return 100'000; };
  r.run_ticks(5);
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  step.work_ns = [](std::uint64_t) { return 9'500'000; };
  r.run_ticks(1);  // 9 missed: below the bound
  EXPECT_EQ(r.active_faults() & kFaultLoopOverrun, 0U);
  EXPECT_EQ(k.overrun_faults.load(), 1U);
}

TEST(LoopRunnerSim, LongStallIsOneOverrunOfManyPeriodsAndFaults) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(10);
  step.work_ns = [](std::uint64_t t) { return t == 2 ? 50 * kMs : 0; };  // a 50 ms stall
  LoopRunner r(step, params(/*bound=*/10), clock);
  r.run_ticks(3);
  const LoopCounters& k = r.evidence().counters;
  EXPECT_EQ(k.deadline_misses.load(), 1U);
  // Tick 2 (release 2 ms) ends at 52 ms: releases 3..51 ms passed, 52 ms is next.
  EXPECT_EQ(k.missed_periods.load(), 49U);
  EXPECT_EQ(k.overrun_faults.load(), 1U);
  EXPECT_EQ(step.seen[2].release_ns, 52 * kMs);
  EXPECT_EQ(step.seen[2].loop_faults & kFaultLoopOverrun, kFaultLoopOverrun);
}

TEST(LoopRunnerSim, WakeUpLatencyIsMeasuredAgainstTheRelease) {
  // A clock that wakes 30 us late on every sleep.
  struct LateClock final : Clock {
    std::int64_t t{0};
    std::int64_t now_ns() noexcept override { return t; }
    void sleep_until(std::int64_t d) noexcept override { t = std::max(t, d) + 30'000; }
  } clock;
  struct Nop final : Tickable {
    void tick(TickContext&) noexcept override {}
  } nop;
  LoopRunner r(nop, params(), clock);
  r.run_ticks(100);
  const auto s = r.evidence().stage(Stage::kWakeLatency).snapshot();
  EXPECT_EQ(s.count, 100U);
  EXPECT_EQ(s.min_ns, 30'000);
  EXPECT_EQ(s.max_ns, 30'000);
  EXPECT_EQ(r.evidence().counters.deadline_misses.load(), 0U);
}

TEST(LoopRunnerSim, StrictModeTurnsAnAllocationOnTheLoopThreadIntoALatchedFault) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(100);
  LoopRunner r(step, params(), clock);
  r.run_ticks(5);
  EXPECT_EQ(r.evidence().counters.heap_allocations.load(), 0U);
  // A "programming error" on tick 6: one heap allocation.
  step.extra = [] {
    auto p = std::make_unique<int>(5);
    g_keep = p.get();
  };
  r.run_ticks(1);
  step.extra = nullptr;
  EXPECT_GE(r.evidence().counters.heap_allocations.load(), 1U);
  EXPECT_GE(r.evidence().counters.heap_frees.load(), 1U);
  EXPECT_NE(r.active_faults() & kFaultAllocation, 0U);
  r.run_ticks(20);
  EXPECT_EQ(step.seen.back().loop_faults & kFaultAllocation, kFaultAllocation) << "latched for the run";
  EXPECT_EQ(r.evidence().counters.allocation_faults.load(), 1U);
}

TEST(LoopRunnerSim, PermissiveAllocationModeCountsButDoesNotFault) {
  SimClock clock(0);
  SlowStep step;
  step.clock = &clock;
  step.seen.reserve(100);
  LoopParams p = params();
  p.allocation_strict = false;
  LoopRunner r(step, p, clock);
  step.extra = [] {
    auto v = std::make_unique<std::array<char, 64>>();
    g_keep = v.get();  // the optimiser may not elide an allocation whose address escapes
  };
  r.run_ticks(3);
  EXPECT_GE(r.evidence().counters.heap_allocations.load(), 3U);
  EXPECT_EQ(r.active_faults() & kFaultAllocation, 0U);
}

}  // namespace
