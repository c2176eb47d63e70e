#include "cellguard/core/params.hpp"

#include <cmath>

namespace cellguard::core {

namespace {

// Each check returns early with the dotted field name of the first offending parameter.
#define CG_CHECK_FINITE(expr, name)                                                  \
  do {                                                                               \
    if (!std::isfinite(static_cast<double>(expr))) {                                 \
      return Status::error(StatusCode::kNonFinite, name, "must be a finite number"); \
    }                                                                                \
  } while (false)

#define CG_CHECK_RANGE(expr, lo, hi, name, why)                                    \
  do {                                                                             \
    CG_CHECK_FINITE(expr, name);                                                   \
    if (!(static_cast<double>(expr) >= (lo) && static_cast<double>(expr) <= (hi))) { \
      return Status::error(StatusCode::kOutOfRange, name, why);                    \
    }                                                                              \
  } while (false)

constexpr double kSecond = 1e9;

Status validate_tracker(const TrackerParams& t) noexcept {
  CG_CHECK_RANGE(t.sigma0_m, 1e-4, 1.0, "tracker.sigma0_m", "must be in [0.0001, 1] m");
  CG_CHECK_RANGE(t.init_interval_s, 1e-3, 1.0, "tracker.init_interval_s", "must be in [0.001, 1] s");
  CG_CHECK_RANGE(t.q_pos_m2, 0.0, 1.0, "tracker.q_pos_m2", "must be in [0, 1] m^2");
  CG_CHECK_RANGE(t.q_vel_m2ps2, 0.0, 100.0, "tracker.q_vel_m2ps2", "must be in [0, 100] m^2/s^2");
  CG_CHECK_RANGE(t.sigma_accel_mps2, 0.0, 100.0, "tracker.sigma_accel_mps2", "must be in [0, 100] m/s^2");
  if (t.noise_model == ProcessNoiseModel::kConstant && t.q_pos_m2 <= 0.0 && t.q_vel_m2ps2 <= 0.0) {
    return Status::error(StatusCode::kInconsistent, "tracker.q_pos_m2", "constant model needs some process noise");
  }
  if (t.noise_model == ProcessNoiseModel::kWhiteAcceleration && t.sigma_accel_mps2 <= 0.0) {
    return Status::error(StatusCode::kInconsistent, "tracker.sigma_accel_mps2",
                         "white-acceleration model needs sigma_accel_mps2 > 0");
  }
  CG_CHECK_RANGE(t.meas_sigma_m, 1e-4, 1.0, "tracker.meas_sigma_m", "must be in [0.0001, 1] m");
  CG_CHECK_RANGE(t.gate_chi2, 1.0, 1e6, "tracker.gate_chi2", "must be in [1, 1e6]");
  CG_CHECK_RANGE(t.reinit_after_rejects, 1, 1000, "tracker.reinit_after_rejects", "must be in [1, 1000]");
  CG_CHECK_RANGE(t.joint_timeout_ns, 1e6, 10 * kSecond, "tracker.joint_timeout_ms", "must be in [1, 10000] ms");
  CG_CHECK_RANGE(t.track_timeout_ns, 1e6, 10 * kSecond, "tracker.track_timeout_ms", "must be in [1, 10000] ms");
  if (t.joint_timeout_ns > t.track_timeout_ns) {
    return Status::error(StatusCode::kInconsistent, "tracker.joint_timeout_ms",
                         "must not exceed tracker.track_timeout_ms");
  }
  CG_CHECK_RANGE(t.max_update_dt_s, 1e-3, 10.0, "tracker.max_update_dt_s", "must be in [0.001, 10] s");
  CG_CHECK_RANGE(t.association_gate_m, 0.01, 5.0, "tracker.association_gate_m", "must be in [0.01, 5] m");
  CG_CHECK_RANGE(t.min_confidence, 0.0, 1.0, "tracker.min_confidence", "must be in [0, 1]");
  CG_CHECK_RANGE(t.max_prediction_ns, 0.0, 1 * kSecond, "tracker.max_prediction_ms", "must be in [0, 1000] ms");
  return Status::success();
}

Status validate_danger(const DangerParams& d) noexcept {
  CG_CHECK_RANGE(d.rho_m, 0.05, 10.0, "danger.rho_m", "must be in [0.05, 10] m");
  CG_CHECK_RANGE(d.f_head_mps, 1e-3, 10.0, "danger.f_head_mps", "must be in [0.001, 10] m/s");
  CG_CHECK_RANGE(d.f_arm_mps, 1e-3, 10.0, "danger.f_arm_mps", "must be in [0.001, 10] m/s");
  CG_CHECK_RANGE(d.classify_margin_m, 0.0, 1.0, "danger.classify_margin_m", "must be in [0, 1] m");
  CG_CHECK_RANGE(d.di_exit_ratio, 0.1, 1.0, "danger.di_exit_ratio", "must be in [0.1, 1]");
  return Status::success();
}

Status validate_strategy(const StrategyParams& s, const DangerParams& d) noexcept {
  CG_CHECK_RANGE(s.escape_distance_m, 0.0, 5.0, "strategy.escape_distance_m", "must be in [0, 5] m");
  if (s.escape_distance_m >= d.rho_m) {
    return Status::error(StatusCode::kInconsistent, "strategy.escape_distance_m", "must be below danger.rho_m");
  }
  CG_CHECK_RANGE(s.escape_speed_ratio, 0.0, 1.0, "strategy.escape_speed_ratio", "must be in [0, 1]");
  CG_CHECK_RANGE(s.escape_min_speed_mps, 0.0, 1.0, "strategy.escape_min_speed_mps", "must be in [0, 1] m/s");
  CG_CHECK_RANGE(s.escape_hysteresis_m, 0.0, 1.0, "strategy.escape_hysteresis_m", "must be in [0, 1] m");
  CG_CHECK_RANGE(s.arm_deflect_min_ns, 0.0, 10 * kSecond, "strategy.arm_deflect_min_ms", "must be in [0, 10000] ms");
  CG_CHECK_RANGE(s.head_k_shape, 0.1, 100.0, "strategy.head_k_shape", "must be in [0.1, 100]");
  CG_CHECK_RANGE(s.head_v0_mps, 0.0, 100.0, "strategy.head_v0_mps", "must be in [0, 100] m/s (0: 2/rho)");
  CG_CHECK_RANGE(s.head_retreat_min_ns, 0.0, 10 * kSecond, "strategy.head_retreat_min_ms", "must be in [0, 10000] ms");
  CG_CHECK_RANGE(s.hold_off_ns, 0.0, 60 * kSecond, "strategy.hold_off_ms", "must be in [0, 60000] ms");
  CG_CHECK_RANGE(s.movement_area_margin_m, 0.0, 5.0, "strategy.movement_area_margin_m", "must be in [0, 5] m");
  CG_CHECK_RANGE(s.arm_c, 0.1, 100.0, "strategy.arm_c", "must be in [0.1, 100]");
  CG_CHECK_RANGE(s.replan_margin_m, 0.0, 2.0, "strategy.replan_margin_m", "must be in [0, 2] m");
  CG_CHECK_RANGE(s.replan_reach_m, 1e-3, 1.0, "strategy.replan_reach_m", "must be in [0.001, 1] m");
  CG_CHECK_RANGE(s.replan_timeout_ns, 1e6, 600 * kSecond, "strategy.replan_timeout_ms", "must be in [1, 600000] ms");
  return Status::success();
}

Status validate_ssm(const SsmParams& s) noexcept {
  CG_CHECK_RANGE(s.t_r_s, 0.0, 5.0, "ssm.t_r_s", "must be in [0, 5] s");
  CG_CHECK_RANGE(s.t_s_s, 0.0, 5.0, "ssm.t_s_s", "must be in [0, 5] s");
  CG_CHECK_RANGE(s.a_stop_mps2, 0.01, 100.0, "ssm.a_stop_mps2", "must be in [0.01, 100] m/s^2");
  CG_CHECK_RANGE(s.c_m, 0.0, 2.0, "ssm.c_m", "must be in [0, 2] m");
  CG_CHECK_RANGE(s.z_d_m, 0.0, 1.0, "ssm.z_d_m", "must be in [0, 1] m");
  CG_CHECK_RANGE(s.z_r_m, 0.0, 1.0, "ssm.z_r_m", "must be in [0, 1] m");
  CG_CHECK_RANGE(s.v_h_min_mps, 0.0, 5.0, "ssm.v_h_min_mps", "must be in [0, 5] m/s");
  return Status::success();
}

Status validate_limits(const LimitParams& l) noexcept {
  CG_CHECK_RANGE(l.max_tcp_speed_mps, 1e-3, 10.0, "limits.max_tcp_speed_mps", "must be in [0.001, 10] m/s");
  CG_CHECK_RANGE(l.max_position_m, 0.1, 1000.0, "limits.max_position_m", "must be in [0.1, 1000] m");
  CG_CHECK_RANGE(l.max_input_speed_mps, 0.1, 1000.0, "limits.max_input_speed_mps", "must be in [0.1, 1000] m/s");
  return Status::success();
}

#undef CG_CHECK_RANGE
#undef CG_CHECK_FINITE

}  // namespace

Status validate(const SupervisorParams& p) noexcept {
  if (!(p.period_ns >= 100'000 && p.period_ns <= 100'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "loop.period_ms", "must be in [0.1, 100] ms");
  }
  static constexpr const char* kStreamAge[kStreamCount] = {
      "watchdog.camera.max_age_ms", "watchdog.kinect.max_age_ms", "watchdog.robot.max_age_ms",
      "watchdog.external_skeleton.max_age_ms"};
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    const auto age = p.streams[i].max_age_ns;
    if (!(age >= 2 * p.period_ns && age <= 10'000'000'000)) {
      return Status::error(StatusCode::kOutOfRange, kStreamAge[i],
                           "must be at least two loop periods and at most 10000 ms");
    }
  }
  if (!p.streams[static_cast<std::size_t>(StreamId::kRobot)].required) {
    return Status::error(StatusCode::kInconsistent, "watchdog.robot.required",
                         "robot state is always required");
  }
  if (!(p.future_tolerance_ns >= 0 && p.future_tolerance_ns <= 1'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "watchdog.future_tolerance_ms", "must be in [0, 1000] ms");
  }
  if (!(p.recovery_holdoff_ns >= 0 && p.recovery_holdoff_ns <= 60'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "watchdog.recovery_holdoff_ms", "must be in [0, 60000] ms");
  }
  if (Status s = validate_tracker(p.tracker); !s.ok()) return s;
  if (Status s = validate_danger(p.danger); !s.ok()) return s;
  if (Status s = validate_strategy(p.strategy, p.danger); !s.ok()) return s;
  if (Status s = validate_ssm(p.ssm); !s.ok()) return s;
  if (Status s = validate_limits(p.limits); !s.ok()) return s;
  if (p.strategy.replan_margin_m <= p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m) {
    return Status::error(StatusCode::kInconsistent, "strategy.replan_margin_m",
                         "must exceed ssm.c_m + ssm.z_d_m + ssm.z_r_m, or the re-planned path stops at the arm");
  }
  if (p.tracker.joint_timeout_ns < p.streams[static_cast<std::size_t>(StreamId::kKinect)].max_age_ns &&
      p.streams[static_cast<std::size_t>(StreamId::kKinect)].required) {
    // A joint must outlive the Kinect watchdog, or tracks vanish before the stream is declared stale.
    return Status::error(StatusCode::kInconsistent, "tracker.joint_timeout_ms",
                         "must be at least watchdog.kinect.max_age_ms");
  }
  return Status::success();
}

}  // namespace cellguard::core
