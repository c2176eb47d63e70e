#include "cellguard/core/params.hpp"

namespace cellguard::core {

namespace {

Status inconsistent(const char* field, const char* why) noexcept {
  return Status::error(StatusCode::kInconsistent, field, why);
}

constexpr std::size_t index(StreamId s) noexcept { return static_cast<std::size_t>(s); }

}  // namespace

Status validate(const SupervisorParams& p) noexcept {
  // Every key's own range, from the table.
  if (const Status s = check_table(kSupervisorTable, &p); !s.ok()) return s;

  // Consistency between keys.
  static constexpr const char* kStreamAge[kStreamCount] = {
      "watchdog.camera.max_age_ms", "watchdog.kinect.max_age_ms", "watchdog.robot.max_age_ms",
      "watchdog.external_skeleton.max_age_ms"};
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    if (p.streams[i].max_age_ns < 2 * p.period_ns) {
      return Status::error(StatusCode::kOutOfRange, kStreamAge[i],
                           "must be at least two loop periods and at most 10000 ms");
    }
  }
  if (!p.streams[index(StreamId::kRobot)].required) {
    return inconsistent("watchdog.robot.required", "robot state is always required");
  }
  const TrackerParams& t = p.tracker;
  if (t.noise_model == ProcessNoiseModel::kConstant && t.q_pos_m2 <= 0.0 && t.q_vel_m2ps2 <= 0.0) {
    return inconsistent("tracker.q_pos_m2", "constant model needs some process noise");
  }
  if (t.noise_model == ProcessNoiseModel::kWhiteAcceleration && t.sigma_accel_mps2 <= 0.0) {
    return inconsistent("tracker.sigma_accel_mps2", "white-acceleration model needs sigma_accel_mps2 > 0");
  }
  if (t.joint_timeout_ns > t.track_timeout_ns) {
    return inconsistent("tracker.joint_timeout_ms", "must not exceed tracker.track_timeout_ms");
  }
  if (p.strategy.escape_distance_m >= p.danger.rho_m) {
    return inconsistent("strategy.escape_distance_m", "must be below danger.rho_m");
  }
  if (p.ssm.v_h_near_mps < p.ssm.v_h_constant_mps) {
    return inconsistent("ssm.v_h_near_mps", "must be at least ssm.v_h_constant_mps (ISO 13855: faster closer in)");
  }
  // A robot cannot stop from its top speed sooner than its guaranteed deceleration allows: a
  // stopping time below max speed / a_stop contradicts a_stop (SPEC §7).
  if (p.ssm.t_s_s * p.ssm.a_stop_mps2 < p.limits.max_tcp_speed_mps * (1.0 - 1e-12)) {
    return inconsistent("ssm.t_s_s",
                        "is shorter than limits.max_tcp_speed_mps / ssm.a_stop_mps2: the robot cannot stop that fast");
  }
  if (p.strategy.replan_margin_m <= p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m) {
    return inconsistent("strategy.replan_margin_m",
                        "must exceed ssm.c_m + ssm.z_d_m + ssm.z_r_m, or the re-planned path stops at the arm");
  }
  if (p.strategy.replan_workspace_min_m >= p.strategy.replan_workspace_max_m) {
    return inconsistent("strategy.replan_workspace_min_m", "must be below strategy.replan_workspace_max_m");
  }
  const StreamParams& kinect = p.streams[index(StreamId::kKinect)];
  if (t.joint_timeout_ns < kinect.max_age_ns && kinect.required) {
    // A joint must outlive the Kinect watchdog, or tracks vanish before the stream is declared stale.
    return inconsistent("tracker.joint_timeout_ms", "must be at least watchdog.kinect.max_age_ms");
  }
  return Status::success();
}

}  // namespace cellguard::core
