// cellguard-bench-rt: the real-time runtime's figures (issue 3, SR-08, SR-12).
//
//  * SPSC ring throughput and round-trip latency between two threads, side by side with
//    boost::lockfree::spsc_queue in the same binary: cases .../cellguard/... and .../boost/...
//  * latest-value channel (triple buffer) write/read cost, one and two threads.
//  * loop machinery overhead per tick excluding core (target <= 2 us): the ControlLoop on a
//    LoopRunner with every ring active, each tick timed minus its core_step time.
//  * a separate harness for the wake-up latency histogram over N seconds (not a unit test):
//      cellguard-bench-rt --wakeup-latency SECONDS [--priority P] [--cpu C] [--period-us U]
//                         [--enforce] [--out evidence.json]
//    It runs the real LoopRunner (clock_nanosleep TIMER_ABSTIME, SCHED_FIFO, mlockall, prefault)
//    with an empty tick and writes the same timing evidence JSON as the controller.
//
// Threads are pinned to CPUs 0 and 1 when the machine has two or more; this VM shows
// millisecond scheduling stalls, so compare cellguard and boost within one run, never across.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cellguard/rt/channels.hpp>
#include <cellguard/rt/clock.hpp>
#include <cellguard/rt/control_loop.hpp>
#include <cellguard/rt/evidence.hpp>
#include <cellguard/rt/latest_value.hpp>
#include <cellguard/rt/loop_runner.hpp>
#include <cellguard/rt/spsc_ring.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace cellguard;

constexpr std::size_t kQueueCapacity = 4096;

void pin(int cpu) {
  if (std::thread::hardware_concurrency() < 2) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

struct Record64 {
  std::uint64_t seq{0};
  std::uint64_t payload[7]{};
};

// ---- adapters: the same benchmark body for both queues -----------------------------------------
template <class T>
struct CgQueue {
  rt::SpscRing<T, kQueueCapacity> q;
  bool push(const T& v) noexcept { return q.try_push(v); }
  bool pop(T& v) noexcept { return q.try_pop(v); }
};
template <class T>
struct BoostQueue {
  boost::lockfree::spsc_queue<T, boost::lockfree::capacity<kQueueCapacity>> q;
  bool push(const T& v) noexcept { return q.push(v); }
  bool pop(T& v) noexcept { return q.pop(v); }
};

// Flags on cache lines of their own: a flag (or any variable) on the producer's stack makes the
// consumer's polling false-share with every push (measured here: it distorted results 2-5x).
struct alignas(128) StopFlag {
  std::atomic<bool> stop{false};
  std::atomic<bool> ready{false};
  std::atomic<std::uint64_t> count{0};
};

// Throughput: the benchmark thread produces, a pinned consumer thread pops. One iteration is a
// batch of kBatch records, so the harness's per-iteration overhead and the consumer's start-up
// do not set the pace; the consumer is running before timing starts. items/s reported.
constexpr std::uint64_t kBatch = 100'000;

template <class Q, class T>
void bm_throughput(benchmark::State& state) {
  auto q = std::make_unique<Q>();
  auto flag = std::make_unique<StopFlag>();
  // The thread gets raw pointers by value: capturing the unique_ptrs by reference would make it
  // read the producer's stack (which the producer writes every push) on every pop.
  std::thread consumer([q = q.get(), flag = flag.get()] {
    pin(1);
    flag->ready.store(true, std::memory_order_release);
    T v{};
    std::uint64_t n = 0;
    for (;;) {
      if (q->pop(v)) {
        benchmark::DoNotOptimize(v);  // the record is really read
        ++n;
      } else if (flag->stop.load(std::memory_order_acquire)) {
        while (q->pop(v)) ++n;
        break;
      }
    }
    flag->count.store(n);
  });
  pin(0);
  while (!flag->ready.load(std::memory_order_acquire)) {
  }
  T v{};
  std::uint64_t pushed = 0;
  for (auto _ : state) {
    for (std::uint64_t i = 0; i < kBatch; ++i) {
      v.seq = pushed;
      while (!q->push(v)) {
      }
      ++pushed;
    }
  }
  flag->stop.store(true, std::memory_order_release);
  consumer.join();
  if (flag->count.load() != pushed) state.SkipWithError("records lost");
  state.SetItemsProcessed(static_cast<std::int64_t>(pushed));
  state.SetBytesProcessed(static_cast<std::int64_t>(pushed * sizeof(T)));
  state.counters["ns_per_record"] = benchmark::Counter(static_cast<double>(pushed),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

struct U64 {
  std::uint64_t seq{0};
};

// Round trip: ping through one queue, an echo thread returns it through another.
template <class Q, class T>
void bm_round_trip(benchmark::State& state) {
  auto ping = std::make_unique<Q>();
  auto pong = std::make_unique<Q>();
  auto flag = std::make_unique<StopFlag>();
  std::thread echo([ping = ping.get(), pong = pong.get(), flag = flag.get()] {
    pin(1);
    flag->ready.store(true, std::memory_order_release);
    T v{};
    for (;;) {
      if (ping->pop(v)) {
        while (!pong->push(v)) {
        }
      } else if (flag->stop.load(std::memory_order_acquire)) {
        break;
      }
    }
  });
  pin(0);
  while (!flag->ready.load(std::memory_order_acquire)) {
  }
  T v{};
  std::uint64_t i = 0;
  for (auto _ : state) {
    v.seq = ++i;
    while (!ping->push(v)) {
    }
    T back{};
    while (!pong->pop(back)) {
    }
    if (back.seq != i) {
      state.SkipWithError("echo out of order");
      break;
    }
  }
  flag->stop.store(true, std::memory_order_release);
  echo.join();
  state.counters["rtt_ns"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Push then pop on one thread: the instruction cost of the operations themselves, free of
// cross-core effects (the figure to compare under callgrind, which is repeatable on this VM).
template <class Q, class T>
void bm_push_pop_1thread(benchmark::State& state) {
  auto q = std::make_unique<Q>();
  T v{};
  T out{};
  for (auto _ : state) {
    ++v.seq;
    benchmark::DoNotOptimize(q->push(v));
    benchmark::DoNotOptimize(q->pop(out));
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_TEMPLATE(bm_push_pop_1thread, CgQueue<U64>, U64)->Name("ring_push_pop_1thread/cellguard/u64");
BENCHMARK_TEMPLATE(bm_push_pop_1thread, BoostQueue<U64>, U64)->Name("ring_push_pop_1thread/boost/u64");
// Smallest time of the repetitions (on a shared VM interference only ever makes a run slower;
// ignore the other counters on this row: the statistic takes the minimum of each).
double best_of(const std::vector<double>& v) {
  double m = v.empty() ? 0.0 : v[0];
  for (const double x : v) m = x < m ? x : m;
  return m;
}

BENCHMARK_TEMPLATE(bm_throughput, CgQueue<U64>, U64)->Name("ring_throughput/cellguard/u64")->UseRealTime()->ComputeStatistics("min_time", best_of);
BENCHMARK_TEMPLATE(bm_throughput, BoostQueue<U64>, U64)->Name("ring_throughput/boost/u64")->UseRealTime()->ComputeStatistics("min_time", best_of);
BENCHMARK_TEMPLATE(bm_throughput, CgQueue<Record64>, Record64)->Name("ring_throughput/cellguard/record64")->UseRealTime()->ComputeStatistics("min_time", best_of);
BENCHMARK_TEMPLATE(bm_throughput, BoostQueue<Record64>, Record64)->Name("ring_throughput/boost/record64")->UseRealTime()->ComputeStatistics("min_time", best_of);
BENCHMARK_TEMPLATE(bm_round_trip, CgQueue<U64>, U64)->Name("ring_roundtrip/cellguard/u64")->UseRealTime()->ComputeStatistics("min_time", best_of);
BENCHMARK_TEMPLATE(bm_round_trip, BoostQueue<U64>, U64)->Name("ring_roundtrip/boost/u64")->UseRealTime()->ComputeStatistics("min_time", best_of);

// ---- latest-value channel ---------------------------------------------------------------------
void bm_latest_value_write_read_1thread(benchmark::State& state) {
  auto ch = std::make_unique<rt::LatestValue<core::RobotState>>();
  core::RobotState r;
  core::RobotState out;
  for (auto _ : state) {
    ++r.seq;
    ch->write(r);
    benchmark::DoNotOptimize(ch->try_read_new(out));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(bm_latest_value_write_read_1thread)->Name("latest_value/cellguard/robot_state_write_read_1thread");

void bm_latest_value_write_with_reader(benchmark::State& state) {
  auto ch = std::make_unique<rt::LatestValue<core::RobotState>>();
  auto flag = std::make_unique<StopFlag>();
  std::thread reader([ch = ch.get(), flag = flag.get()] {
    pin(1);
    core::RobotState out;
    std::uint64_t n = 0;
    while (!flag->stop.load(std::memory_order_relaxed)) n += ch->try_read_new(out) ? 1U : 0U;
    flag->count.store(n);
  });
  pin(0);
  core::RobotState r;
  for (auto _ : state) {
    ++r.seq;
    ch->write(r);
  }
  flag->stop.store(true);
  reader.join();
  state.SetItemsProcessed(state.iterations());
  state.counters["reads"] = static_cast<double>(flag->count.load());
}
BENCHMARK(bm_latest_value_write_with_reader)->Name("latest_value/cellguard/robot_state_write_with_reader")->UseRealTime();

// ---- loop machinery overhead per tick, excluding core -------------------------------------------
core::Person far_person() {
  core::Person p;
  for (std::size_t j = 0; j < 5; ++j) {
    p.joints[j].pos_m = {3.0, 3.0, 1.2 + 0.1 * static_cast<double>(j)};
    p.joints[j].confidence = 0.9F;
    p.joints[j].valid = 1;
  }
  return p;
}

// state.range(0): 1 = record ring on. Every tick: a robot state; every 33 ticks a camera and a
// Kinect frame (30 Hz); outputs, events and record entries drained between ticks, untimed.
void bm_loop_machinery(benchmark::State& state) {
  const bool with_record = state.range(0) != 0;
  auto camera = std::make_unique<rt::CameraRing>();
  auto kinect = std::make_unique<rt::SkeletonRing>();
  auto robot = std::make_unique<rt::RobotRing>();
  auto outputs = std::make_unique<rt::OutputRing>();
  auto record = std::make_unique<rt::RecordRing>();
  auto events = std::make_unique<rt::EventRing>();
  rt::Heartbeat hb_cam, hb_kin, hb_link;
  rt::LoopInputs in;
  in.camera = camera.get();
  in.kinect = kinect.get();
  in.robot = robot.get();
  in.camera_heartbeat = &hb_cam;
  in.kinect_heartbeat = &hb_kin;
  in.link_heartbeat = &hb_link;
  rt::LoopOutputs out;
  out.outputs = outputs.get();
  out.events = events.get();
  out.record = with_record ? record.get() : nullptr;
  core::SupervisorParams sp;
  rt::LoopParams lp;
  lp.realtime_mode = rt::RealtimeMode::kPermissive;
  lp.allocation_strict = false;
  auto loop = std::make_unique<rt::ControlLoop>();
  if (!loop->init(sp, lp, in, out).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  rt::FreeRunningClock clock;
  auto runner = std::make_unique<rt::LoopRunner>(*loop, lp, clock);
  const rt::LatencyHistogram& core_h = runner->evidence().stage(rt::Stage::kCoreStep);
  std::uint64_t seq = 0;
  std::uint64_t frame_seq = 0;
  double overhead_sum = 0;
  double core_sum = 0;
  for (auto _ : state) {
    const std::int64_t now = rt::monotonic_now_ns();
    hb_cam.beat(now);
    hb_kin.beat(now);
    hb_link.beat(now);
    core::RobotState r;
    r.stamp_ns = now;
    r.seq = ++seq;
    r.tcp_pos_m = {0.5, 0.0, 1.2};
    r.planned_vel_mps = {0.2, 0.0, 0.0};
    r.path_target_m = {1.5, 0.0, 1.2};
    r.flags = core::kRobotVelocityCapable;
    robot->try_push(r);
    if (seq % 33 == 1) {
      core::ObstacleFrame f;
      f.stamp_ns = now - 5'000'000;
      f.seq = ++frame_seq;
      f.threshold = 30.0;
      f.count = 1;
      f.obstacles[0].center_m = {3.0, 3.0, 0.0};
      f.obstacles[0].length_m = 0.3;
      f.obstacles[0].width_m = 0.3;
      camera->try_push(f);
      core::SkeletonFrame s;
      s.stamp_ns = f.stamp_ns;
      s.seq = frame_seq;
      s.count = 1;
      s.persons[0] = far_person();
      kinect->try_push(s);
    }
    const std::int64_t core_before = core_h.snapshot().sum_ns;
    const std::int64_t t0 = rt::monotonic_now_ns();
    runner->run_ticks(1);
    const std::int64_t t1 = rt::monotonic_now_ns();
    const std::int64_t core_ns = core_h.snapshot().sum_ns - core_before;
    const double machinery_ns = static_cast<double>(t1 - t0 - core_ns);
    overhead_sum += machinery_ns;
    core_sum += static_cast<double>(core_ns);
    state.SetIterationTime(machinery_ns / 1e9);
    core::TickOutputs o;
    while (outputs->try_pop(o)) benchmark::DoNotOptimize(o);
    rt::LoopEvent e;
    while (events->try_pop(e)) benchmark::DoNotOptimize(e);
    while (record->try_consume([](const rt::record::RecordSlot& s) { benchmark::DoNotOptimize(s.size); })) {
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["machinery_ns"] = overhead_sum / n;
  state.counters["core_step_ns"] = core_sum / n;
  state.counters["tick_p99_ns"] =
      static_cast<double>(runner->evidence().stage(rt::Stage::kTickTotal).snapshot().quantile_upper_ns(0.99));
}
BENCHMARK(bm_loop_machinery)->Name("loop_machinery_excluding_core/cellguard/no_record")->Arg(0)->UseManualTime();
BENCHMARK(bm_loop_machinery)->Name("loop_machinery_excluding_core/cellguard/with_record")->Arg(1)->UseManualTime();

// ---- wake-up latency harness -------------------------------------------------------------------
// An empty tick: only the runner's own stages (wake-up latency, tick total) are recorded.
struct Empty final : rt::Tickable {
  void tick(rt::TickContext& /*ctx*/) noexcept override {}
};

int wakeup_latency(int argc, char** argv) {
  double seconds = 60;
  rt::LoopParams lp;
  lp.realtime_mode = rt::RealtimeMode::kPermissive;
  lp.max_consecutive_overruns = 100'000;  // measure, do not fault
  std::string out = "wakeup-latency-evidence.json";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> double {
      char* end = nullptr;
      const double v = i + 1 < argc ? std::strtod(argv[i + 1], &end) : 0.0;
      if (i + 1 >= argc || end == argv[i + 1] || *end != '\0') {
        std::fprintf(stderr, "cellguard-bench-rt: %s needs a number\n", what);
        std::exit(2);
      }
      ++i;
      return v;
    };
    if (a == "--wakeup-latency") {
      seconds = next("--wakeup-latency");
    } else if (a == "--priority") {
      lp.priority = static_cast<int>(next("--priority"));
    } else if (a == "--cpu") {
      lp.cpu = static_cast<int>(next("--cpu"));
    } else if (a == "--period-us") {
      lp.period_ns = static_cast<std::int64_t>(next("--period-us") * 1000.0);
    } else if (a == "--enforce") {
      lp.realtime_mode = rt::RealtimeMode::kEnforce;
    } else if (a == "--out") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "cellguard-bench-rt: --out needs a path\n");
        return 2;
      }
      out = argv[++i];
    } else {
      std::fprintf(stderr, "cellguard-bench-rt: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (const core::Status s = rt::validate(lp); !s.ok() || !(seconds > 0)) {
    std::fprintf(stderr, "cellguard-bench-rt: invalid setting: %s %s\n", s.field, s.reason);
    return 2;
  }
  Empty empty;
  rt::LoopRunner runner(empty, lp, rt::monotonic_clock());
  const rt::StartResult r = runner.start();
  for (std::size_t i = 0; i < r.report.count; ++i) {
    std::fprintf(stderr, "start-up %-18s %s  %s\n", r.report.checks[i].name.data(), r.report.checks[i].ok ? "ok  " : "FAIL",
                 r.report.checks[i].detail.data());
  }
  if (!r.ok) {
    std::fprintf(stderr, "cellguard-bench-rt: %s\n", r.error);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  runner.stop();
  nlohmann::json j = rt::realtime_to_json(r.report);
  j["schema"] = rt::kEvidenceSchema;
  j["final"] = true;
  j["harness"] = "cellguard-bench-rt --wakeup-latency (empty tick)";
  j["host"] = rt::host_to_json();
  j["timing"] = rt::timing_to_json(runner.evidence(), lp);
  std::string err;
  if (!rt::write_json_file(out, j, &err)) {
    std::fprintf(stderr, "cellguard-bench-rt: %s\n", err.c_str());
    return 1;
  }
  const auto s = runner.evidence().stage(rt::Stage::kWakeLatency).snapshot();
  const auto& k = runner.evidence().counters;
  std::printf("wake-up latency over %.0f s, %llu ticks, period %lld us, real_time=%s\n", seconds,
              static_cast<unsigned long long>(s.count), static_cast<long long>(lp.period_ns / 1000),
              r.report.real_time ? "true" : "false");
  std::printf("  min %.1f us  p50 <= %.1f us  p99 <= %.1f us  p99.9 <= %.1f us  p99.99 <= %.1f us  max %.1f us\n",
              static_cast<double>(s.min_ns) / 1e3, static_cast<double>(s.quantile_upper_ns(0.5)) / 1e3,
              static_cast<double>(s.quantile_upper_ns(0.99)) / 1e3, static_cast<double>(s.quantile_upper_ns(0.999)) / 1e3,
              static_cast<double>(s.quantile_upper_ns(0.9999)) / 1e3, static_cast<double>(s.max_ns) / 1e3);
  std::printf("  deadline misses %llu, missed periods %llu, longest miss run %llu; evidence: %s\n",
              static_cast<unsigned long long>(k.deadline_misses.load()),
              static_cast<unsigned long long>(k.missed_periods.load()),
              static_cast<unsigned long long>(k.max_consecutive_misses.load()), out.c_str());
  return 0;
}

// ---- instruction counts for callgrind (repeatable on a noisy VM) ------------------------------
//   valgrind --tool=callgrind --callgrind-out-file=cg.out ./cellguard-bench-rt --count-ops 100000
//   callgrind_annotate --inclusive=yes cg.out | grep -E 'count_(cellguard|boost)|tick|Supervisor::step'
// Each count_* function does n push+pop pairs on one thread; divide its inclusive Ir by n.
template <class Q>
__attribute__((noinline)) std::uint64_t count_ops(Q& q, std::uint64_t n) {
  U64 v{};
  U64 out{};
  std::uint64_t sum = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    v.seq = i;
    q.push(v);
    q.pop(out);
    sum += out.seq;
  }
  return sum;
}
__attribute__((noinline)) std::uint64_t count_cellguard_ring(std::uint64_t n) {
  auto q = std::make_unique<CgQueue<U64>>();
  return count_ops(*q, n);
}
__attribute__((noinline)) std::uint64_t count_boost_ring(std::uint64_t n) {
  auto q = std::make_unique<BoostQueue<U64>>();
  return count_ops(*q, n);
}

// ---- paired alternation (robust on a shared VM) -------------------------------------------------
//   cellguard-bench-rt --paired [ROUNDS]
// Alternates short measurements of cellguard and boost (5000 round trips / 100000 records each)
// ROUNDS times in one process, with one helper thread serving both queues, so host-side drift
// (vCPU placement, other jobs) hits both alike; prints medians and the median paired ratio.
double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int paired_mode(int rounds) {
  auto cg_ping = std::make_unique<CgQueue<U64>>();
  auto cg_pong = std::make_unique<CgQueue<U64>>();
  auto bo_ping = std::make_unique<BoostQueue<U64>>();
  auto bo_pong = std::make_unique<BoostQueue<U64>>();
  auto cg_tp = std::make_unique<CgQueue<Record64>>();
  auto bo_tp = std::make_unique<BoostQueue<Record64>>();
  auto flag = std::make_unique<StopFlag>();
  std::thread helper([a = cg_ping.get(), b = cg_pong.get(), c = bo_ping.get(), d = bo_pong.get(), e = cg_tp.get(),
                      f = bo_tp.get(), flag = flag.get()] {
    pin(1);
    flag->ready.store(true, std::memory_order_release);
    U64 v{};
    Record64 r{};
    while (!flag->stop.load(std::memory_order_relaxed)) {
      if (a->pop(v)) {
        while (!b->push(v)) {
        }
      }
      if (c->pop(v)) {
        while (!d->push(v)) {
        }
      }
      while (e->pop(r)) benchmark::DoNotOptimize(r);
      while (f->pop(r)) benchmark::DoNotOptimize(r);
    }
  });
  pin(0);
  while (!flag->ready.load(std::memory_order_acquire)) {
  }
  constexpr int kRtt = 5000;
  constexpr int kRecords = 100'000;
  std::vector<double> rtt_cg, rtt_bo, tp_cg, tp_bo;
  auto now = [] { return std::chrono::steady_clock::now(); };
  for (int round = 0; round < rounds; ++round) {
    for (int which = 0; which < 2; ++which) {
      U64 v{};
      U64 back{};
      auto t0 = now();
      for (int i = 0; i < kRtt; ++i) {
        v.seq = static_cast<std::uint64_t>(i);
        if (which == 0) {
          while (!cg_ping->push(v)) {
          }
          while (!cg_pong->pop(back)) {
          }
        } else {
          while (!bo_ping->push(v)) {
          }
          while (!bo_pong->pop(back)) {
          }
        }
      }
      const double rtt = std::chrono::duration<double, std::nano>(now() - t0).count() / kRtt;
      (which == 0 ? rtt_cg : rtt_bo).push_back(rtt);
      Record64 r{};
      t0 = now();
      for (int i = 0; i < kRecords; ++i) {
        r.seq = static_cast<std::uint64_t>(i);
        if (which == 0) {
          while (!cg_tp->push(r)) {
          }
        } else {
          while (!bo_tp->push(r)) {
          }
        }
      }
      const double per = std::chrono::duration<double, std::nano>(now() - t0).count() / kRecords;
      (which == 0 ? tp_cg : tp_bo).push_back(per);
    }
  }
  flag->stop.store(true);
  helper.join();
  std::vector<double> rtt_ratio, tp_ratio;
  for (std::size_t i = 0; i < rtt_cg.size(); ++i) {
    rtt_ratio.push_back(rtt_bo[i] / rtt_cg[i]);
    tp_ratio.push_back(tp_bo[i] / tp_cg[i]);
  }
  std::printf("paired, %d rounds (ratio > 1: cellguard faster)\n", rounds);
  std::printf("  round trip u64:    cellguard %.0f ns, boost %.0f ns, boost/cellguard %.2f\n", median_of(rtt_cg),
              median_of(rtt_bo), median_of(rtt_ratio));
  std::printf("  throughput rec64:  cellguard %.1f ns/record, boost %.1f ns/record, boost/cellguard %.2f\n",
              median_of(tp_cg), median_of(tp_bo), median_of(tp_ratio));
  return 0;
}

int count_mode(std::uint64_t n) {
  const std::uint64_t a = count_cellguard_ring(n);
  const std::uint64_t b = count_boost_ring(n);
  std::printf("count_cellguard_ring / count_boost_ring: %llu push+pop pairs each (checksums %llu %llu)\n",
              static_cast<unsigned long long>(n), static_cast<unsigned long long>(a), static_cast<unsigned long long>(b));
  return a == b ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--wakeup-latency") == 0) {
      return wakeup_latency(argc, argv);
    }
    if (std::strcmp(argv[i], "--paired") == 0) {
      return paired_mode(i + 1 < argc ? std::atoi(argv[i + 1]) : 200);  // NOLINT(cert-err34-c): 0 -> no rounds
    }
    if (std::strcmp(argv[i], "--count-ops") == 0 && i + 1 < argc) {
      return count_mode(std::strtoull(argv[i + 1], nullptr, 10));
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
