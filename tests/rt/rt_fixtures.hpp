#pragma once
// A simulated cell around the real ControlLoop for rt tests: rings, heartbeats and a kinematic
// robot, all driven in simulated time on the test thread, so watchdog, overrun and replay tests
// are deterministic. Producers push between ticks exactly as driver threads would.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cellguard/rt/channels.hpp>
#include <cellguard/rt/clock.hpp>
#include <cellguard/rt/control_loop.hpp>
#include <cellguard/rt/heartbeat.hpp>
#include <cellguard/rt/loop_runner.hpp>
#include <functional>
#include <memory>

namespace rttest {

using namespace cellguard;
using core::SafetyMode;
using core::StreamHealth;
using core::StreamId;

inline constexpr std::int64_t kMs = 1'000'000;
inline constexpr std::int64_t kSec = 1'000'000'000;

/// Supervisor parameters for the rig: camera, Kinect and robot required, short recovery.
inline core::SupervisorParams rig_supervisor_params() {
  core::SupervisorParams p;
  p.recovery_holdoff_ns = 100 * kMs;
  return p;
}

/// Loop parameters for simulated runs: permissive, no evidence file, no record path.
inline rt::LoopParams rig_loop_params() {
  rt::LoopParams p;
  p.realtime_mode = rt::RealtimeMode::kPermissive;
  p.evidence_path = "";
  p.heap_prefault_bytes = 0;
  return p;
}

inline core::Joint joint_at(double x, double y, double z) {
  core::Joint j;
  j.pos_m = {x, y, z};
  j.confidence = 0.9F;
  j.valid = 1;
  return j;
}

/// A standing person at (x, y): head, neck, torso, shoulders.
inline core::Person person_at(double x, double y) {
  core::Person p;
  using core::JointId;
  p.joints[static_cast<std::size_t>(JointId::kHead)] = joint_at(x, y, 1.60);
  p.joints[static_cast<std::size_t>(JointId::kNeck)] = joint_at(x, y, 1.45);
  p.joints[static_cast<std::size_t>(JointId::kTorso)] = joint_at(x, y, 1.20);
  p.joints[static_cast<std::size_t>(JointId::kShoulderLeft)] = joint_at(x, y - 0.2, 1.40);
  p.joints[static_cast<std::size_t>(JointId::kShoulderRight)] = joint_at(x, y + 0.2, 1.40);
  return p;
}

/// Kinematic robot that follows the override; its programme runs along +x at `speed`.
struct Plant {
  Eigen::Vector3d pos{0.0, 0.0, 1.2};
  Eigen::Vector3d target{1.5, 0.0, 1.2};
  Eigen::Vector3d vel{Eigen::Vector3d::Zero()};
  double speed{0.4};
  std::uint64_t seq{0};
  [[nodiscard]] Eigen::Vector3d planned() const {
    const Eigen::Vector3d d = target - pos;
    const double dist = d.norm();
    return dist < 1e-4 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(d / dist * std::min(speed, dist / 0.05));
  }
  core::RobotState state(std::int64_t stamp_ns) {
    core::RobotState r;
    r.stamp_ns = stamp_ns;
    r.seq = ++seq;
    r.tcp_pos_m = core::from_eigen(pos);
    r.tcp_vel_mps = core::from_eigen(vel);
    r.planned_vel_mps = core::from_eigen(planned());
    r.path_start_m = {0.0, 0.0, 1.2};
    r.path_target_m = core::from_eigen(target);
    r.flags = core::kRobotVelocityCapable;
    return r;
  }
  void apply(const core::VelocityOverride& o, double dt) {
    switch (o.command) {
      case core::OverrideCommand::kStop:
        vel.setZero();
        break;
      case core::OverrideCommand::kFollowPath:
        vel = planned() * o.speed_scale;
        break;
      case core::OverrideCommand::kVelocity:
        vel = core::to_eigen(o.tcp_vel_mps);
        break;
    }
    pos += vel * dt;
  }
};

/// Tickable wrapper: runs the loop's tick, then lets a test hook act on the loop thread
/// (advance the simulated clock = a slow step, allocate = a programming error, ...).
struct HookedTick final : rt::Tickable {
  rt::Tickable* inner{nullptr};
  std::function<void(rt::TickContext&)> after;
  void tick(rt::TickContext& ctx) noexcept override {
    if (inner != nullptr) inner->tick(ctx);
    if (after) after(ctx);
  }
};

struct Rig {
  rt::SimClock clock{10 * kSec};
  core::SupervisorParams sp{rig_supervisor_params()};
  rt::LoopParams lp{rig_loop_params()};
  std::unique_ptr<rt::CameraRing> camera{std::make_unique<rt::CameraRing>()};
  std::unique_ptr<rt::SkeletonRing> kinect{std::make_unique<rt::SkeletonRing>()};
  std::unique_ptr<rt::RobotRing> robot{std::make_unique<rt::RobotRing>()};
  std::unique_ptr<rt::OutputRing> outputs{std::make_unique<rt::OutputRing>()};
  std::unique_ptr<rt::RecordRing> record;
  std::unique_ptr<rt::EventRing> events{std::make_unique<rt::EventRing>()};
  rt::Heartbeat camera_hb, kinect_hb, link_hb;
  std::unique_ptr<rt::ControlLoop> loop{std::make_unique<rt::ControlLoop>()};
  HookedTick hooked;
  std::unique_ptr<rt::LoopRunner> runner;
  Plant plant;

  // Producer behaviour (tests switch these).
  std::int64_t frame_period_ns{33 * kMs};
  std::int64_t sensor_latency_ns{10 * kMs};
  std::int64_t last_frame_ns{-kSec};
  std::uint64_t cam_seq{0}, sk_seq{0};
  bool camera_on{true}, kinect_on{true}, robot_on{true};
  bool camera_repeat{false};  ///< re-send the previous camera frame unchanged (frozen producer)
  bool beats_on{true};
  std::function<void(core::ObstacleFrame&, std::int64_t)> camera_scene;
  std::function<void(core::SkeletonFrame&, std::int64_t)> kinect_scene;
  core::ObstacleFrame last_cam{};
  core::TickOutputs out{};
  std::uint64_t outputs_seen{0};

  /// Wires and initialises the loop. Returns the init status.
  core::Status init(bool with_record = false, rt::OutputNotifier* notify = nullptr) {
    if (with_record) record = std::make_unique<rt::RecordRing>();
    rt::LoopInputs in;
    in.camera = camera.get();
    in.kinect = kinect.get();
    in.robot = robot.get();
    in.camera_heartbeat = &camera_hb;
    in.kinect_heartbeat = &kinect_hb;
    in.link_heartbeat = &link_hb;
    rt::LoopOutputs o;
    o.outputs = outputs.get();
    o.record = record.get();
    o.events = events.get();
    o.notify = notify;
    const core::Status s = loop->init(sp, lp, in, o);
    hooked.inner = loop.get();
    runner = std::make_unique<rt::LoopRunner>(hooked, lp, clock);
    return s;
  }

  /// Producer work before a tick, at the current simulated time.
  void produce() {
    const std::int64_t now = clock.now_ns();
    if (beats_on) {
      camera_hb.beat(now);
      kinect_hb.beat(now);
      link_hb.beat(now);
    }
    if (now - last_frame_ns >= frame_period_ns) {
      last_frame_ns = now;
      const std::int64_t capture = now - sensor_latency_ns;
      if (camera_on) {
        if (camera_repeat) {
          camera->try_push(last_cam);
        } else {
          core::ObstacleFrame f;
          f.stamp_ns = capture;
          f.seq = ++cam_seq;
          f.threshold = 40.0;
          if (camera_scene) camera_scene(f, capture);
          last_cam = f;
          camera->try_push(f);
        }
      }
      if (kinect_on) {
        core::SkeletonFrame f;
        f.stamp_ns = capture;
        f.seq = ++sk_seq;
        if (kinect_scene) kinect_scene(f, capture);
        kinect->try_push(f);
      }
    }
    if (robot_on) robot->try_push(plant.state(now));
  }

  /// One period: produce, run one tick, apply the newest output to the plant.
  const core::TickOutputs& step() {
    produce();
    runner->run_ticks(1);
    core::TickOutputs o;
    while (outputs->try_pop(o)) {
      out = o;
      ++outputs_seen;
    }
    plant.apply(out.command, static_cast<double>(lp.period_ns) / 1e9);
    return out;
  }
  /// Steps until pred holds (returns the tick time) or max_ns elapses (returns -1).
  std::int64_t run_until(std::int64_t max_ns, const std::function<bool(const core::TickOutputs&)>& pred) {
    const std::int64_t end = clock.now_ns() + max_ns;
    while (clock.now_ns() < end) {
      const core::TickOutputs& o = step();
      if (pred(o)) return o.state.stamp_ns;
    }
    return -1;
  }
  void run_for(std::int64_t ns) {
    const std::int64_t end = clock.now_ns() + ns;
    while (clock.now_ns() < end) step();
  }
  /// Runs until the supervisor leaves its start-up / recovery stop.
  void start_active() {
    const std::int64_t t =
        run_until(2 * kSec, [](const core::TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
    ASSERT_GE(t, 0) << "supervisor never became active";
  }
};

inline bool has(std::uint64_t reasons, std::uint64_t bits) { return (reasons & bits) == bits; }

}  // namespace rttest
