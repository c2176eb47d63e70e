#pragma once
// Simulated kinematic robot (HIL, demos): a TCP point whose program runs a straight line from
// start to target at a nominal speed, decelerating to stop at the target (and back again when
// `repeat`). Under kFollowPath it runs its program scaled by speed_scale; under kVelocity it
// tracks tcp_vel_mps; on kStop or a protective stop it brakes to zero. Every change of velocity
// respects the acceleration limit (braking: stop_decel_mps2). It always reports as
// planned_vel_mps what its program would command now, unscaled, so the controller knows the
// robot's intent. Deterministic: a function of the commands and the step times only.
#include "cellguard/robot/adapter.hpp"
#include "cellguard/robot/params.hpp"

namespace cellguard::robot {

class SimRobot final : public RobotAdapter {
 public:
  explicit SimRobot(const SimParams& p) noexcept;

  core::RobotState step(const AppliedCommand& cmd, std::int64_t now_ns) noexcept override;
  [[nodiscard]] const char* name() const noexcept override { return "sim"; }

  /// The program's velocity at the current position, unscaled (m/s). RT-safe.
  [[nodiscard]] core::Vec3 planned_velocity() const noexcept;
  [[nodiscard]] core::Vec3 position() const noexcept { return pos_; }
  [[nodiscard]] core::Vec3 velocity() const noexcept { return vel_; }

 private:
  SimParams p_;
  core::Vec3 pos_{};
  core::Vec3 vel_{};
  core::Vec3 leg_start_{};
  core::Vec3 leg_target_{};
  std::int64_t last_ns_{0};
  bool started_{false};
  bool at_target_{false};
  std::int64_t arrived_ns_{0};
  std::uint64_t seq_{0};
};

}  // namespace cellguard::robot
