#include "cellguard/robot/log_robot.hpp"

#include <utility>

namespace cellguard::robot {

LogOnlyRobot::LogOnlyRobot(const LogParams& p, ChangeFn on_change) : p_(p), on_change_(std::move(on_change)) {}

core::RobotState LogOnlyRobot::step(const AppliedCommand& cmd, std::int64_t now_ns) noexcept {
  const bool changed = !have_last_ || cmd.command != last_.command || cmd.protective_stop != last_.protective_stop ||
                       cmd.speed_scale != last_.speed_scale;
  if (changed && on_change_) on_change_(cmd, now_ns);
  last_ = cmd;
  have_last_ = true;
  core::RobotState s;
  s.stamp_ns = now_ns;
  s.seq = ++seq_;
  s.tcp_pos_m = p_.tcp_pos_m;
  s.path_start_m = p_.tcp_pos_m;
  s.path_target_m = p_.tcp_pos_m;
  s.flags = core::kRobotAtTarget | (p_.velocity_capable ? core::kRobotVelocityCapable : 0U) |
            (cmd.protective_stop ? core::kRobotStopped : 0U);
  s.applied_override_seq = cmd.seq;
  return s;
}

}  // namespace cellguard::robot
