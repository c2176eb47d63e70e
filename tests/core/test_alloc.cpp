// SR-07: zero heap allocations over 100,000 supervisor steps with full inputs (16 obstacles,
// 2 persons of 15 joints, robot capsules). Global operator new/delete are replaced in this
// binary to count; core's archive is also checked at build time for allocator symbols.
#include <cellguard/core/supervisor.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fixtures.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// noinline: GCC 12 at -O1 and above inlines these replacements into gtest's call sites and then
// warns (-Wmismatched-new-delete) that free() meets operator new; out of line they pair as written.
[[gnu::noinline]] void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) { return operator new(n); }
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace cgtest;

TEST(Allocation, HundredThousandFullStepsAllocateNothing_SR07) {
  static Supervisor sup;  // static: the object itself is not on the heap either
  ASSERT_TRUE(sup.init(test_params()).ok());
  static ObstacleFrame cam;
  static SkeletonFrame sk;
  static RobotState robot;
  std::int64_t now = 10 * kSec;
  std::uint64_t seq = 0;
  const long before = g_allocations.load();
  long ticks_active = 0;
  for (int i = 0; i < 100000; ++i) {
    TickInputs in;
    in.health = all_ok();
    if (i % 33 == 0) {
      ++seq;
      cam = camera_frame(now - 5 * kMs, seq);
      cam.count = kMaxObstacles;
      for (std::size_t k = 0; k < kMaxObstacles; ++k) {
        cam.obstacles[k] = obstacle_at(-1.0 + 0.13 * static_cast<double>(k), 0.6 + 0.01 * (i % 7), 0.1, 0.1);
      }
      sk = skeleton_frame(now - 5 * kMs, seq);
      sk.count = 2;
      for (std::size_t p = 0; p < 2; ++p) {
        for (std::size_t j = 0; j < kMaxJoints; ++j) {
          sk.persons[p].joints[j] =
              joint_at(0.3 * static_cast<double>(p) + 0.02 * static_cast<double>(j), 0.7 + 0.001 * (i % 100), 1.0 + 0.05 * static_cast<double>(j));
        }
      }
      in.camera = &cam;
      in.kinect = &sk;
      in.kinect_count = 1;
    }
    robot = robot_at({0.0, 0.0, 1.2}, {1.0, 0.0, 1.2}, 0.5, now, static_cast<std::uint64_t>(i + 1));
    robot.capsule_count = 3;
    robot.capsules[0] = {{0, 0, 0}, {0, 0, 0.8}, 0.08};
    robot.capsules[1] = {{0, 0, 0.8}, {0.0, 0.0, 1.2}, 0.06};
    robot.capsules[2] = {{0.0, 0.0, 1.2}, {0.0, 0.0, 1.25}, 0.04};
    in.robot = &robot;
    const TickOutputs o = sup.step(in, now);
    ticks_active += o.state.mode != SafetyMode::kProtectiveStop ? 1 : 0;
    now += kMs;
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_GT(ticks_active, 90000);  // the full decision path ran, not just the stop path
  // The counter works: an allocation here is seen.
  auto* probe = new int(3);
  EXPECT_EQ(g_allocations.load() - after, 1);
  delete probe;
}

}  // namespace
