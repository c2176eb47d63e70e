#pragma once
// A closed-loop miniature of the cell for supervisor tests: 1 kHz ticks, camera and skeleton
// frames at 30 Hz with a capture latency, robot state every tick, and the Plant integrating the
// override. Scenes are callbacks of time. Test-only (uses std::function).
#include <cstring>
#include <functional>

#include "fixtures.hpp"

namespace cgtest {

struct CellSim {
  Supervisor sup;
  Plant plant;
  std::int64_t now_ns{10 * kSec};
  std::int64_t frame_period_ns{33 * kMs};
  std::int64_t sensor_latency_ns{10 * kMs};  ///< capture -> arrival at the loop
  std::int64_t last_frame_ns{-kSec};
  std::uint64_t cam_seq{0};
  std::uint64_t sk_seq{0};
  bool camera_on{true};
  bool kinect_on{true};
  bool robot_on{true};
  InputHealth health{all_ok()};
  std::function<void(ObstacleFrame&, std::int64_t)> camera_scene;   ///< fill obstacles at capture time
  std::function<void(SkeletonFrame&, std::int64_t)> kinect_scene;   ///< fill persons at capture time
  std::function<void(TickInputs&)> tamper;                           ///< last-minute input edits
  TickOutputs out{};
  ObstacleFrame cam_frame{};
  SkeletonFrame sk_frame{};
  RobotState robot{};

  explicit CellSim(const SupervisorParams& p = test_params()) { EXPECT_TRUE(sup.init(p).ok()); }

  const TickOutputs& tick() {
    TickInputs in;
    in.health = health;
    if (now_ns - last_frame_ns >= frame_period_ns) {
      last_frame_ns = now_ns;
      const std::int64_t capture = now_ns - sensor_latency_ns;
      if (camera_on) {
        cam_frame = camera_frame(capture, ++cam_seq);
        if (camera_scene) camera_scene(cam_frame, capture);
        in.camera = &cam_frame;
      }
      if (kinect_on) {
        sk_frame = skeleton_frame(capture, ++sk_seq);
        if (kinect_scene) kinect_scene(sk_frame, capture);
        in.kinect = &sk_frame;
        in.kinect_count = 1;
      }
    }
    if (robot_on) {
      robot = plant.state(now_ns);
      in.robot = &robot;
    }
    if (tamper) tamper(in);
    out = sup.step(in, now_ns);
    plant.apply(out.command, 1e-3);
    now_ns += kMs;
    return out;
  }

  /// Runs until pred(out) holds or the time runs out; returns the time it held (or -1).
  std::int64_t run_until(std::int64_t max_ns, const std::function<bool(const TickOutputs&)>& pred) {
    const std::int64_t end = now_ns + max_ns;
    while (now_ns < end) {
      const std::int64_t t = now_ns;
      if (pred(tick())) return t;
    }
    return -1;
  }
  void run_for(std::int64_t ns, const std::function<void(const TickOutputs&)>& each = {}) {
    const std::int64_t end = now_ns + ns;
    while (now_ns < end) {
      tick();
      if (each) each(out);
    }
  }
  /// Starts up: runs until the supervisor leaves the recovery stop.
  void start() {
    const std::int64_t t = run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
    EXPECT_GE(t, 0) << "supervisor never became active";
  }
};

inline bool bits(std::uint64_t reasons, std::uint64_t mask) { return (reasons & mask) == mask; }

}  // namespace cgtest
