#pragma once
// Builders for core tests: a cell with a robot moving along X, obstacles, persons, and a tiny
// kinematic robot that integrates the supervisor's override (the test's "plant").
#include <cellguard/core/supervisor.hpp>

#include <cstdint>

namespace cgtest {

using namespace cellguard::core;

inline constexpr std::int64_t kMs = 1'000'000;
inline constexpr std::int64_t kSec = 1'000'000'000;

inline InputHealth all_ok(bool external = false) {
  InputHealth h;
  h.stream = {StreamHealth::kOk, StreamHealth::kOk, StreamHealth::kOk,
              external ? StreamHealth::kOk : StreamHealth::kDisabled};
  return h;
}

inline SupervisorParams test_params() {
  SupervisorParams p;
  p.recovery_holdoff_ns = 100 * kMs;
  return p;
}

inline RobotState robot_at(Vec3 pos, Vec3 target, double speed, std::int64_t stamp_ns, std::uint64_t seq) {
  RobotState r;
  r.stamp_ns = stamp_ns;
  r.seq = seq;
  r.tcp_pos_m = pos;
  r.path_start_m = pos;
  r.path_target_m = target;
  const Eigen::Vector3d d = to_eigen(target) - to_eigen(pos);
  const Eigen::Vector3d v = d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized() * speed) : Eigen::Vector3d::Zero();
  r.planned_vel_mps = from_eigen(v);
  r.tcp_vel_mps = r.planned_vel_mps;
  r.flags = kRobotVelocityCapable;
  return r;
}

inline Obstacle obstacle_at(double x, double y, double l, double w) {
  Obstacle o;
  o.center_m = {x, y, 0.0};
  o.length_m = l;
  o.width_m = w;
  o.area_px = 100;
  o.px = {0, 0, 10, 10};
  return o;
}

inline ObstacleFrame camera_frame(std::int64_t stamp_ns, std::uint64_t seq) {
  ObstacleFrame f;
  f.stamp_ns = stamp_ns;
  f.seq = seq;
  f.threshold = 40.0;
  return f;
}

inline Joint joint_at(double x, double y, double z, float conf = 0.9F) {
  Joint j;
  j.pos_m = {x, y, z};
  j.confidence = conf;
  j.valid = 1;
  return j;
}

/// A person whose head is at (x, y, 1.6) and whose other joints hang below it.
inline Person person_at(double x, double y, std::uint32_t id = 0) {
  Person p;
  p.id = id;
  p.joints[static_cast<std::size_t>(JointId::kHead)] = joint_at(x, y, 1.60);
  p.joints[static_cast<std::size_t>(JointId::kNeck)] = joint_at(x, y, 1.45);
  p.joints[static_cast<std::size_t>(JointId::kTorso)] = joint_at(x, y, 1.20);
  p.joints[static_cast<std::size_t>(JointId::kShoulderLeft)] = joint_at(x, y - 0.2, 1.40);
  p.joints[static_cast<std::size_t>(JointId::kShoulderRight)] = joint_at(x, y + 0.2, 1.40);
  return p;
}

inline SkeletonFrame skeleton_frame(std::int64_t stamp_ns, std::uint64_t seq) {
  SkeletonFrame f;
  f.stamp_ns = stamp_ns;
  f.seq = seq;
  return f;
}

/// Minimal kinematic robot: follows the override exactly (no acceleration limit), programme
/// = straight line to the target at `speed`, reports planned velocity like the real adapter.
struct Plant {
  Eigen::Vector3d pos{0.0, 0.0, 1.2};
  Eigen::Vector3d target{1.0, 0.0, 1.2};
  Eigen::Vector3d vel{Eigen::Vector3d::Zero()};
  double speed{0.5};
  std::uint64_t seq{0};
  bool planar{false};  ///< a robot that works in its plane (the paper's planar method): z velocity dropped

  [[nodiscard]] Eigen::Vector3d planned() const {
    const Eigen::Vector3d d = target - pos;
    const double dist = d.norm();
    if (dist < 1e-4) return Eigen::Vector3d::Zero();
    return d / dist * std::min(speed, dist / 0.05);  // slow into the target
  }
  RobotState state(std::int64_t stamp_ns) {
    RobotState r;
    r.stamp_ns = stamp_ns;
    r.seq = ++seq;
    r.tcp_pos_m = from_eigen(pos);
    r.tcp_vel_mps = from_eigen(vel);
    r.planned_vel_mps = from_eigen(planned());
    r.path_start_m = {0.0, 0.0, 1.2};
    r.path_target_m = from_eigen(target);
    r.flags = kRobotVelocityCapable;
    return r;
  }
  void apply(const VelocityOverride& o, double dt) {
    switch (o.command) {
      case OverrideCommand::kStop:
        vel.setZero();
        break;
      case OverrideCommand::kFollowPath:
        vel = planned() * o.speed_scale;
        break;
      case OverrideCommand::kVelocity:
        vel = to_eigen(o.tcp_vel_mps);
        break;
    }
    if (planar) vel.z() = 0.0;
    pos += vel * dt;
  }
};

}  // namespace cgtest
