#pragma once
// The benchmark cell: 16 obstacles and 2 persons of 15 joints each near a moving robot, the
// heaviest input the supervisor is sized for (issue 2's benchmark case).
#include <cellguard/core/supervisor.hpp>

#include <cmath>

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

/// The worst case SSM is sized for (capacity.hpp kMaxSsmConstraints): 4 tracked persons and 4
/// persons of unknown speed (every joint below the confidence floor, on the external stream)
/// with all 15 joints, 16 camera blobs taken for humans (the skeleton frame says it left people
/// out), a robot of 8 link capsules, everything within reach so that no constraint is pruned.
struct WorstScene {
  /// The unseen-hand rule's worst case instead (views.cpp is_unseen_hand): every person without
  /// hands, every blob beyond their reach, so each blob is tested against every origin; no
  /// capacity flag (blobs taken for humans skip the rule).
  bool hands_unseen{false};
  ObstacleFrame camera{};
  SkeletonFrame skeletons{};
  SkeletonFrame unknown{};
  RobotState robot{};

  void fill(std::int64_t i, std::int64_t now_ns) {
    camera = ObstacleFrame{};
    camera.stamp_ns = now_ns - 5'000'000;
    camera.seq = static_cast<std::uint64_t>(i + 1);
    camera.threshold = 40.0;
    camera.count = kMaxObstacles;
    for (std::size_t k = 0; k < kMaxObstacles; ++k) {
      Obstacle& o = camera.obstacles[k];
      // A ring of blobs around the robot, away from every joint (nobody explains them).
      const double a = 0.39 * static_cast<double>(k);
      const double ring = hands_unseen ? 3.5 : 0.9;  // 3.5 m: >= 2 m from every joint
      o.center_m = {ring * std::cos(a), ring * std::sin(a), 0.0};
      o.length_m = 0.05;
      o.width_m = 0.05;
      o.area_px = 400;
    }
    const double drift = 0.001 * static_cast<double>(i % 200);
    auto person = [&](Person& p, double x, double y, float conf) {
      for (std::size_t j = 0; j < kMaxJoints; ++j) {
        Joint& jt = p.joints[j];
        jt.pos_m = {x + 0.03 * static_cast<double>(j % 4), y + drift + 0.03 * static_cast<double>(j / 4),
                    0.8 + 0.06 * static_cast<double>(j)};
        jt.confidence = conf;
        jt.valid = 1;
      }
    };
    skeletons = SkeletonFrame{};
    skeletons.stamp_ns = now_ns - 5'000'000;
    skeletons.seq = static_cast<std::uint64_t>(i + 1);
    skeletons.count = kMaxPersons;
    skeletons.flags = hands_unseen ? 0U : kSkeletonTruncated;
    unknown = skeletons;
    unknown.flags = 0;
    for (std::size_t p = 0; p < kMaxPersons; ++p) {
      skeletons.persons[p].id = static_cast<std::uint32_t>(p + 1);
      person(skeletons.persons[p], 0.5 + 0.12 * static_cast<double>(p), 0.45, 0.9F);
      unknown.persons[p].id = static_cast<std::uint32_t>(p + 11);
      person(unknown.persons[p], 0.5 + 0.12 * static_cast<double>(p), -0.45, 0.05F);
      if (hands_unseen) {
        for (Person* q : {&skeletons.persons[p], &unknown.persons[p]}) {
          q->joints[static_cast<std::size_t>(JointId::kHandLeft)].valid = 0;
          q->joints[static_cast<std::size_t>(JointId::kHandRight)].valid = 0;
        }
      }
    }
    robot = RobotState{};
    robot.stamp_ns = now_ns;
    robot.seq = static_cast<std::uint64_t>(i + 1);
    robot.tcp_pos_m = {0.4, 0.0, 1.2};
    robot.tcp_vel_mps = {0.3, 0.0, 0.0};
    robot.planned_vel_mps = {0.5, 0.0, 0.0};
    robot.path_target_m = {1.0, 0.0, 1.2};
    robot.flags = kRobotVelocityCapable;
    robot.capsule_count = kMaxCapsules;
    for (std::size_t k = 0; k < kMaxCapsules; ++k) {
      Capsule& c = robot.capsules[k];
      const double f0 = static_cast<double>(k) / kMaxCapsules;
      const double f1 = static_cast<double>(k + 1) / kMaxCapsules;
      c.a_m = {0.4 * f0, 0.0, 1.2 * f0};
      c.b_m = {0.4 * f1, 0.0, 1.2 * f1};
      c.radius_m = 0.05;
      c.vel_a_mps = {0.3 * f0, 0.0, 0.0};
      c.vel_b_mps = {0.3 * f1, 0.0, 0.0};
      c.map_a = {f0, 0, 0, 0, f0, 0, 0, 0, f0};
      c.map_b = {f1, 0, 0, 0, f1, 0, 0, 0, f1};
      c.flags = kCapsuleMapsValid;
    }
  }
};

inline InputHealth healthy() {
  InputHealth h;
  h.stream = {StreamHealth::kOk, StreamHealth::kOk, StreamHealth::kOk, StreamHealth::kDisabled};
  return h;
}

}  // namespace cgbench
