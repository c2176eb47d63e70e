#pragma once
// The benchmark cell: 16 obstacles and 2 persons of 15 joints each near a moving robot, the
// heaviest input the supervisor is sized for (issue 2's benchmark case).
#include <cellguard/core/supervisor.hpp>

namespace cgbench {

using namespace cellguard::core;

struct FullScene {
  ObstacleFrame camera{};
  SkeletonFrame skeletons{};
  RobotState robot{};

  /// Fills the scene for tick i at time now_ns (persons move a little every frame).
  void fill(std::int64_t i, std::int64_t now_ns) {
    camera = ObstacleFrame{};
    camera.stamp_ns = now_ns - 5'000'000;
    camera.seq = static_cast<std::uint64_t>(i + 1);
    camera.threshold = 40.0;
    camera.count = kMaxObstacles;
    for (std::size_t k = 0; k < kMaxObstacles; ++k) {
      Obstacle& o = camera.obstacles[k];
      o.center_m = {-1.0 + 0.13 * static_cast<double>(k), 0.6, 0.0};
      o.length_m = 0.1;
      o.width_m = 0.1;
      o.area_px = 400;
    }
    skeletons = SkeletonFrame{};
    skeletons.stamp_ns = now_ns - 5'000'000;
    skeletons.seq = static_cast<std::uint64_t>(i + 1);
    skeletons.count = 2;
    const double drift = 0.001 * static_cast<double>(i % 200);
    for (std::size_t p = 0; p < 2; ++p) {
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        Joint& jt = skeletons.persons[p].joints[j];
        jt.pos_m = {0.4 * static_cast<double>(p) + 0.02 * static_cast<double>(j), 0.65 + drift, 0.9 + 0.05 * static_cast<double>(j)};
        jt.confidence = 0.9F;
        jt.valid = 1;
      }
    }
    robot = RobotState{};
    robot.stamp_ns = now_ns;
    robot.seq = static_cast<std::uint64_t>(i + 1);
    robot.tcp_pos_m = {0.0, 0.0, 1.2};
    robot.tcp_vel_mps = {0.4, 0.0, 0.0};
    robot.planned_vel_mps = {0.5, 0.0, 0.0};
    robot.path_target_m = {1.0, 0.0, 1.2};
    robot.flags = kRobotVelocityCapable;
  }
};

inline InputHealth healthy() {
  InputHealth h;
  h.stream = {StreamHealth::kOk, StreamHealth::kOk, StreamHealth::kOk, StreamHealth::kDisabled};
  return h;
}

}  // namespace cgbench
