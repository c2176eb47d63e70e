#include "cellguard/robot/sim_robot.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::robot {

namespace {
using core::Vec3;
Vec3 sub(const Vec3& a, const Vec3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 add(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 mul(const Vec3& a, double s) noexcept { return {a.x * s, a.y * s, a.z * s}; }
double dot(const Vec3& a, const Vec3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(const Vec3& a) noexcept { return std::sqrt(dot(a, a)); }
bool finite(const Vec3& v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
// Within this distance of the target the program counts as arrived.
constexpr double kArriveM = 1e-4;
// A longer step (the process was descheduled or stopped) is integrated as this long only: the
// simulated robot must not teleport after a stall.
constexpr double kMaxStepS = 0.05;
}  // namespace

SimRobot::SimRobot(const SimParams& p) noexcept
    : p_(p), pos_(p.start_m), leg_start_(p.start_m), leg_target_(p.target_m) {}

Vec3 SimRobot::planned_velocity() const noexcept {
  const Vec3 d = sub(leg_target_, pos_);
  const double dist = norm(d);
  if (dist <= kArriveM || at_target_) return {};
  // Nominal speed, limited so the program can still brake to rest at the target.
  const double speed = std::min(p_.nominal_speed_mps, std::sqrt(2.0 * p_.accel_mps2 * dist));
  return mul(d, speed / dist);
}

core::RobotState SimRobot::step(const AppliedCommand& cmd, std::int64_t now_ns) noexcept {
  double dt = started_ ? static_cast<double>(now_ns - last_ns_) * 1e-9 : 0.0;
  dt = std::clamp(dt, 0.0, kMaxStepS);
  started_ = true;
  last_ns_ = now_ns;

  // Shuttle: after the dwell at one end, the program heads back.
  if (at_target_ && p_.repeat && now_ns - arrived_ns_ >= p_.dwell_ns) {
    std::swap(leg_start_, leg_target_);
    at_target_ = false;
  }

  const Vec3 planned = planned_velocity();
  Vec3 desired{};
  bool braking = true;
  const double scale = std::clamp(cmd.speed_scale, 0.0, 1.0);
  if (!cmd.protective_stop) {
    switch (cmd.command) {
      case core::OverrideCommand::kStop:
        break;
      case core::OverrideCommand::kFollowPath:
        desired = mul(planned, scale);
        braking = false;
        break;
      case core::OverrideCommand::kVelocity:
        desired = p_.velocity_capable && finite(cmd.tcp_vel_mps) ? cmd.tcp_vel_mps : mul(planned, scale);
        braking = false;
        break;
    }
  }
  // Velocity follows the demand within the acceleration limit; a speed reduction towards zero
  // (stop) uses the braking limit.
  const Vec3 dv = sub(desired, vel_);
  const bool slowing = norm(desired) < norm(vel_);
  const double a = (braking || slowing) ? std::max(p_.stop_decel_mps2, p_.accel_mps2) : p_.accel_mps2;
  const double dv_max = a * dt;
  const double dv_n = norm(dv);
  vel_ = dv_n <= dv_max ? desired : add(vel_, mul(dv, dv_max / dv_n));

  const Vec3 before = sub(leg_target_, pos_);
  pos_ = add(pos_, mul(vel_, dt));
  const Vec3 after = sub(leg_target_, pos_);
  // Arrival under the program: reached or passed the target while heading for it.
  const bool program = !cmd.protective_stop && cmd.command == core::OverrideCommand::kFollowPath;
  if (!at_target_ && program && (norm(after) <= kArriveM || (dot(before, after) < 0.0 && norm(before) < 0.05))) {
    pos_ = leg_target_;
    vel_ = {};
    at_target_ = true;
    arrived_ns_ = now_ns;
  }

  core::RobotState s;
  s.stamp_ns = now_ns;
  s.seq = ++seq_;
  s.tcp_pos_m = pos_;
  s.tcp_vel_mps = vel_;
  s.planned_vel_mps = planned_velocity();
  s.path_start_m = leg_start_;
  s.path_target_m = leg_target_;
  s.flags = (p_.velocity_capable ? core::kRobotVelocityCapable : 0U) |
            (at_target_ ? core::kRobotAtTarget : 0U) | (cmd.protective_stop ? core::kRobotStopped : 0U);
  s.stop_decel_mps2 = std::max(p_.stop_decel_mps2, p_.accel_mps2);  // what step() brakes with
  if (p_.link_radius_m > 0.0) {
    // One link from the fixed base to the TCP (a point at fraction t moves with t V_tcp: base
    // end still, map 0; TCP end with the TCP, map I) and the tool ball at the TCP (convention 2).
    s.capsule_count = 2;
    core::Capsule& link = s.capsules[0];
    link.a_m = p_.base_m;
    link.b_m = pos_;
    link.radius_m = p_.link_radius_m;
    link.vel_a_mps = {};
    link.vel_b_mps = vel_;
    link.map_a = {};
    link.map_b = core::kIdentityMap;
    link.flags = core::kCapsuleMapsValid;
    core::Capsule& tool = s.capsules[1];
    tool.a_m = pos_;
    tool.b_m = pos_;
    tool.radius_m = p_.tool_radius_m;
    tool.vel_a_mps = vel_;
    tool.vel_b_mps = vel_;
    tool.map_a = core::kIdentityMap;
    tool.map_b = core::kIdentityMap;
    tool.flags = core::kCapsuleMapsValid;
  }
  s.applied_override_seq = cmd.seq;
  return s;
}

}  // namespace cellguard::robot
