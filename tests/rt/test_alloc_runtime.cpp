// Allocation guard (SR-07) and the whole runtime on real threads: per-thread heap counters
// (operator new and the malloc family), then a long run with every ring active — camera, Kinect
// and robot producer threads, the publisher draining outputs, the record writer, the logger and
// the evidence writer — that must show zero heap operations on the loop thread, hand the final
// stop to the publisher, leave timing evidence (SR-12) and a log that replays bit for bit (SR-11).
// Label "concurrent": TSan runs it.
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cellguard/rt/alloc_guard.hpp>
#include <cellguard/rt/evidence.hpp>
#include <cellguard/rt/replay.hpp>
#include <cellguard/rt/runtime.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "record_helpers.hpp"

namespace {

using namespace rttest;
namespace alloc = cellguard::rt::alloc;

// Keeps the compiler from removing an allocation/free pair.
void* volatile g_sink = nullptr;

TEST(AllocGuard, CountsOperatorNewAndTheMallocFamilyOnTheCallingThread) {
  ASSERT_TRUE(alloc::active()) << alloc::mechanism();
  struct Case {
    const char* what{nullptr};
    void (*op)(){nullptr};
    bool tsan_hooks_miss{false};  // GCC 12's TSan runtime runs no malloc hook for these
  };
  const Case cases[] = {
      {"new", [] { auto* p = new int(1); g_sink = p; delete p; }},
      {"new[]", [] { auto* p = new char[100]; g_sink = p; delete[] p; }},
      {"aligned new", [] {
         struct alignas(64) A { char c[64]; };
         auto* p = new A;
         g_sink = p;
         delete p;
       }},
      {"malloc", [] { void* p = std::malloc(32); g_sink = p; std::free(p); }},
      {"calloc", [] { void* p = std::calloc(4, 8); g_sink = p; std::free(p); }},
      {"realloc", [] { void* p = std::realloc(nullptr, 16); g_sink = p; std::free(p); }},
      {"posix_memalign", [] {
         void* p = nullptr;
         ASSERT_EQ(posix_memalign(&p, 64, 128), 0);
         g_sink = p;
         std::free(p);
       }, true},
      {"aligned_alloc", [] { void* p = std::aligned_alloc(64, 128); g_sink = p; std::free(p); }, true},
      {"strdup (libc-internal malloc)", [] { char* p = strdup("abc"); g_sink = p; std::free(p); }},
      {"std::string", [] { std::string s(200, 'x'); g_sink = s.data(); }},
  };
  for (const Case& c : cases) {
    const alloc::ThreadCounts before = alloc::this_thread();
    c.op();
    const alloc::ThreadCounts after = alloc::this_thread();
#if defined(__SANITIZE_THREAD__)
    if (c.tsan_hooks_miss) {
      // Not verified in this build (normal and ASan builds verify it); said, not hidden.
      std::printf("note: TSan build: %s allocation not visible to the sanitizer hooks\n", c.what);
      continue;
    }
#endif
    EXPECT_GE(after.allocations - before.allocations, 1U) << c.what << " (" << alloc::mechanism() << ")";
    EXPECT_GE(after.frees - before.frees, 1U) << c.what;
  }
}

TEST(AllocGuard, CountersArePerThread) {
  const alloc::ThreadCounts before = alloc::this_thread();
  std::uint64_t other = 0;
  std::thread t([&other] {
    const alloc::ThreadCounts b = alloc::this_thread();
    for (int i = 0; i < 100; ++i) {
      auto p = std::make_unique<std::array<char, 256>>();
      g_sink = p.get();
    }
    other = alloc::this_thread().allocations - b.allocations;
  });
  t.join();  // std::thread itself allocated on this thread; measure after it
  const alloc::ThreadCounts mid = alloc::this_thread();
  EXPECT_GE(other, 100U);
  // None of the other thread's 100 allocations are on this thread's counter.
  EXPECT_LT(mid.allocations - before.allocations, 100U);
}

TEST(AllocGuard, NothingCountedWithoutHeapUse) {
  const alloc::ThreadCounts before = alloc::this_thread();
  volatile int x = 0;
  for (int i = 0; i < 1000; ++i) x = x + i;
  const alloc::ThreadCounts after = alloc::this_thread();
  EXPECT_EQ(after.allocations, before.allocations);
  EXPECT_EQ(after.frees, before.frees);
}

// ---- the whole runtime, real threads ----------------------------------------------------------

struct Producers {
  rt::CameraRing& camera;
  rt::SkeletonRing& kinect;
  rt::RobotRing& robot;
  rt::Heartbeat& camera_hb;
  rt::Heartbeat& kinect_hb;
  rt::Heartbeat& link_hb;
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;

  void start() {
    threads.emplace_back([this] {  // camera driver: 30 Hz, one obstacle far from the robot
      std::uint64_t seq = 0;
      while (!stop.load()) {
        const std::int64_t now = rt::monotonic_now_ns();
        core::ObstacleFrame f;
        f.stamp_ns = now - 5 * kMs;
        f.seq = ++seq;
        f.threshold = 30.0;
        f.count = 1;
        f.obstacles[0].center_m = {3.0, 3.0, 0.0};
        f.obstacles[0].length_m = 0.3;
        f.obstacles[0].width_m = 0.3;
        camera.try_push(f);
        camera_hb.beat(rt::monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(33));
      }
      camera_hb.set_state(rt::HeartbeatState::kStopped);
    });
    threads.emplace_back([this] {  // Kinect driver: 30 Hz, one person far away
      std::uint64_t seq = 0;
      while (!stop.load()) {
        core::SkeletonFrame f;
        f.stamp_ns = rt::monotonic_now_ns() - 5 * kMs;
        f.seq = ++seq;
        f.count = 1;
        f.persons[0] = person_at(3.0, 3.0);
        kinect.try_push(f);
        kinect_hb.beat(rt::monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(33));
      }
    });
    threads.emplace_back([this] {  // robot-state receiver: every ms, stamped on receipt
      Plant plant;
      while (!stop.load()) {
        const std::int64_t now = rt::monotonic_now_ns();
        robot.try_push(plant.state(now));
        link_hb.beat(now);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  void join() {
    stop.store(true);
    for (auto& t : threads) t.join();
  }
};

TEST(RuntimeConcurrent, LongRunWithAllRingsActiveHasZeroLoopAllocationsAndLeavesEvidenceAndAReplayableLog) {
  auto camera = std::make_unique<rt::CameraRing>();
  auto kinect = std::make_unique<rt::SkeletonRing>();
  auto robot = std::make_unique<rt::RobotRing>();
  rt::Heartbeat camera_hb, kinect_hb, link_hb;
  rt::LoopInputs in;
  in.camera = camera.get();
  in.kinect = kinect.get();
  in.robot = robot.get();
  in.camera_heartbeat = &camera_hb;
  in.kinect_heartbeat = &kinect_hb;
  in.link_heartbeat = &link_hb;

  core::SupervisorParams sp = rig_supervisor_params();
  rt::LoopParams lp;
  lp.realtime_mode = rt::RealtimeMode::kPermissive;  // this VM is not a PREEMPT_RT host
  lp.record_path = temp_path("run.cgrec");
  lp.evidence_path = temp_path("evidence.json");
  lp.evidence_period_ns = 200 * kMs;
  lp.heap_prefault_bytes = 1U << 20;
  // This VM stalls for milliseconds: a stall must not end the run in a latched fault here.
  lp.max_consecutive_overruns = 1000;

  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(512);
  rt::RuntimeOptions opts;
  opts.logger = std::make_shared<spdlog::logger>("rt-runtime-test", sink);
  rt::Runtime runtime;
  const core::Status s = runtime.init(sp, lp, in, opts);
  ASSERT_TRUE(s.ok()) << s.field << ": " << s.reason;

  Producers prod{*camera, *kinect, *robot, camera_hb, kinect_hb, link_hb, {false}, {}};
  prod.start();
  std::atomic<bool> pub_stop{false};
  std::atomic<std::uint64_t> published{0};
  std::atomic<bool> saw_final_stop{false};
  std::thread publisher([&] {  // stands in for the DDS publisher: drains every output
    core::TickOutputs o;
    while (!pub_stop.load()) {
      while (runtime.outputs().try_pop(o)) {
        ++published;
        if ((o.state.reasons & core::kReasonOperatorStop) != 0U) saw_final_stop.store(true);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    while (runtime.outputs().try_pop(o)) {
      ++published;
      if ((o.state.reasons & core::kReasonOperatorStop) != 0U) saw_final_stop.store(true);
    }
  });

  const rt::StartResult r = runtime.start();
  ASSERT_TRUE(r.ok) << r.error;
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const bool sent = runtime.shutdown();
  pub_stop.store(true);
  publisher.join();
  prod.join();

  EXPECT_TRUE(sent) << "the final stop must reach the output ring";
  EXPECT_TRUE(saw_final_stop.load()) << "and the publisher";
  const rt::TimingEvidence& ev = runtime.runner().evidence();
  const std::uint64_t ticks = ev.counters.ticks.load();
  EXPECT_GE(ticks, 1000U) << "3 s at 1 kHz, even on a stalling VM";
  EXPECT_EQ(ev.counters.heap_allocations.load(), 0U) << "SR-07: no heap allocation on the loop thread";
  EXPECT_EQ(ev.counters.heap_frees.load(), 0U);
  EXPECT_EQ(ev.counters.allocation_faults.load(), 0U);
  rt::LoopStatus st;
  ASSERT_TRUE(runtime.loop().read_status(st));
  EXPECT_EQ(st.tick, ticks);
  EXPECT_EQ(published.load(), st.outputs_pushed) << "every output handed over reached the publisher";
  EXPECT_EQ(st.outputs_pushed + runtime.outputs().dropped(), ticks);
  EXPECT_GT(st.streams[0].consumed, 40U) << "camera ring active";
  EXPECT_GT(st.streams[1].consumed, 40U) << "Kinect ring active";
  EXPECT_GT(st.streams[2].consumed, 500U) << "robot ring active";
  EXPECT_GT(st.record_ticks_recorded, 0U) << "record ring active";
  EXPECT_GT(runtime.loop().supervisor().counters().ticks, 0U);

  // Evidence (SR-12): the final document, parseable, with the figures an auditor needs.
  std::ifstream f(lp.evidence_path);
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["schema"], rt::kEvidenceSchema);
  EXPECT_EQ(j["final"], true);
  EXPECT_EQ(j["real_time"], r.report.real_time);
  if (!r.report.real_time) {
    EXPECT_FALSE(j["real_time_reasons"].empty()) << "a non-real-time run must say why";
  }
  EXPECT_EQ(j["timing"]["ticks"], ticks);
  EXPECT_EQ(j["timing"]["heap"]["allocations_on_loop_thread"], 0);
  for (const char* stage : {"wakeup_latency", "read_inputs", "core_step", "handoff", "tick_total"}) {
    EXPECT_EQ(j["timing"]["stages"][stage]["count"], ticks) << stage;
    EXPECT_GT(j["timing"]["stages"][stage]["max_ns"].get<std::int64_t>(), 0) << stage;
  }
  EXPECT_TRUE(j["loop"]["final_stop_sent"].get<bool>());
  EXPECT_TRUE(j["loop"]["dropped"].contains("record_entries"));
  EXPECT_GE(j["record"]["ticks_written"].get<std::uint64_t>(), st.record_ticks_recorded);
  EXPECT_GT(j["log"]["events_logged"].get<std::uint64_t>(), 0U);

  // The log replays bit for bit, unless the record ring overflowed (then it says so).
  const auto rep = rt::replay::replay_file(lp.record_path);
  if (st.record_ticks_lost == 0) {
    EXPECT_EQ(rep.outcome, rt::replay::Outcome::kIdentical) << rep.message;
    EXPECT_EQ(rep.ticks_verified, ticks);
  } else {
    EXPECT_EQ(rep.outcome, rt::replay::Outcome::kGap) << rep.message;
  }

  std::string log;
  for (const auto& line : sink->last_formatted()) log += line;
  EXPECT_NE(log.find("control loop started"), std::string::npos) << log;
  EXPECT_NE(log.find("final stop override"), std::string::npos) << log;
  std::filesystem::remove(lp.record_path);
}

TEST(RuntimeConcurrent, EnforceModeRefusalStartsNothingAndStillLeavesEvidence) {
  auto camera = std::make_unique<rt::CameraRing>();
  auto kinect = std::make_unique<rt::SkeletonRing>();
  auto robot = std::make_unique<rt::RobotRing>();
  rt::LoopInputs in;
  in.camera = camera.get();
  in.kinect = kinect.get();
  in.robot = robot.get();
  rt::LoopParams lp;
  lp.realtime_mode = rt::RealtimeMode::kEnforce;
  lp.evidence_path = temp_path("evidence.json");
  static constexpr rt::RealtimeSystem kDenied{
      [] () noexcept { return EPERM; }, [](int) noexcept { return EPERM; }, [](int) noexcept { return 0; },
      [](char* d, std::size_t n) noexcept {
        std::snprintf(d, n, "test kernel");
        return ENOTSUP;
      },
      [](std::uint64_t) noexcept { return 0; }, [](std::uint64_t) noexcept {}};
  rt::RuntimeOptions opts;
  opts.realtime = &kDenied;
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  opts.logger = std::make_shared<spdlog::logger>("rt-enforce-test", sink);
  rt::Runtime runtime;
  ASSERT_TRUE(runtime.init(rig_supervisor_params(), lp, in, opts).ok());
  const rt::StartResult r = runtime.start();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.report.refused);
  EXPECT_EQ(runtime.runner().evidence().counters.ticks.load(), 0U);
  std::ifstream f(lp.evidence_path);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["real_time"], false);
  EXPECT_EQ(j["final"], true);
  bool mentions = false;
  for (const auto& reason : j["real_time_reasons"]) {
    mentions = mentions || reason.get<std::string>().find("enforce mode refused") != std::string::npos;
  }
  EXPECT_TRUE(mentions) << j["real_time_reasons"].dump();
  std::string log;
  for (const auto& line : sink->last_formatted()) log += line;
  EXPECT_NE(log.find("control loop not started"), std::string::npos) << log;
}

TEST(RuntimeInit, UnwritableEvidenceOrRecordPathIsRejectedWithItsKey) {
  auto camera = std::make_unique<rt::CameraRing>();
  auto kinect = std::make_unique<rt::SkeletonRing>();
  auto robot = std::make_unique<rt::RobotRing>();
  rt::LoopInputs in;
  in.camera = camera.get();
  in.kinect = kinect.get();
  in.robot = robot.get();
  auto quiet = std::make_shared<spdlog::logger>("rt-quiet", std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(8));
  {
    rt::LoopParams lp;
    lp.evidence_path = "/nonexistent/dir/evidence.json";
    rt::Runtime rt1;
    rt::RuntimeOptions o;
    o.logger = quiet;
    EXPECT_STREQ(rt1.init(rig_supervisor_params(), lp, in, o).field, "evidence.path");
  }
  {
    rt::LoopParams lp;
    lp.evidence_path = "";
    lp.record_path = "/nonexistent/dir/run.cgrec";
    rt::Runtime rt2;
    rt::RuntimeOptions o;
    o.logger = quiet;
    EXPECT_STREQ(rt2.init(rig_supervisor_params(), lp, in, o).field, "record.path");
  }
}

}  // namespace
