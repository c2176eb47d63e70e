#pragma once
// Record log format version 2 (issue 9, main @33850b1): the header as that build wrote it,
// frozen here so its logs stay readable after issue 15 grew SupervisorParams (convention 4).
// Internal to rt. Only the header changed in version 3 (TrackerParams gained the head's slow
// trigger filter, DangerParams the trigger's noise gate, StrategyParams the re-planner's reach
// limits, each appended); every record and TickOutputs are unchanged (static_asserts in
// record_format.cpp).
#include <array>
#include <cstdint>

#include "cellguard/core/params.hpp"

namespace cellguard::rt::record::v2 {

struct TrackerParams {
  double sigma0_m;
  double init_interval_s;
  core::ProcessNoiseModel noise_model;
  double q_pos_m2;
  double q_vel_m2ps2;
  double sigma_accel_mps2;
  double meas_sigma_m;
  double gate_chi2;
  std::uint32_t reinit_after_rejects;
  std::int64_t joint_timeout_ns;
  std::int64_t track_timeout_ns;
  double max_update_dt_s;
  double association_gate_m;
  double min_confidence;
  std::int64_t max_prediction_ns;
};

struct DangerParams {
  double rho_m;
  double f_head_mps;
  double f_arm_mps;
  double classify_margin_m;
  double di_exit_ratio;
};

struct StrategyParams {
  double escape_distance_m;
  double escape_speed_ratio;
  double escape_min_speed_mps;
  double escape_hysteresis_m;
  double head_k_shape;
  double head_v0_mps;
  std::int64_t head_retreat_min_ns;
  std::int64_t arm_deflect_min_ns;
  std::int64_t hold_off_ns;
  double movement_area_margin_m;
  double arm_c;
  double replan_margin_m;
  double replan_reach_m;
  std::int64_t replan_timeout_ns;
};

struct SupervisorParams {
  std::int64_t period_ns;
  std::array<core::StreamParams, core::kStreamCount> streams;
  std::int64_t future_tolerance_ns;
  std::int64_t recovery_holdoff_ns;
  TrackerParams tracker;
  DangerParams danger;
  StrategyParams strategy;
  core::SsmParams ssm;  // unchanged in version 3
  core::LimitParams limits;
};

struct Header {
  std::uint32_t endian;
  std::uint32_t sizeof_obstacle_frame;
  std::uint32_t sizeof_skeleton_frame;
  std::uint32_t sizeof_robot_state;
  std::uint32_t sizeof_input_health;
  std::uint32_t sizeof_tick_outputs;
  std::uint32_t sizeof_supervisor_params;
  std::uint32_t reserved;
  std::int64_t period_ns;
  std::int64_t start_monotonic_ns;
  std::int64_t start_realtime_ns;
  SupervisorParams params;
};

/// The version-2 parameters in this build's layout; the keys version 3 added take their defaults.
inline core::SupervisorParams from_v2(const SupervisorParams& o) noexcept {
  core::SupervisorParams p;
  p.period_ns = o.period_ns;
  p.streams = o.streams;
  p.future_tolerance_ns = o.future_tolerance_ns;
  p.recovery_holdoff_ns = o.recovery_holdoff_ns;
  core::TrackerParams& t = p.tracker;
  t.sigma0_m = o.tracker.sigma0_m;
  t.init_interval_s = o.tracker.init_interval_s;
  t.noise_model = o.tracker.noise_model;
  t.q_pos_m2 = o.tracker.q_pos_m2;
  t.q_vel_m2ps2 = o.tracker.q_vel_m2ps2;
  t.sigma_accel_mps2 = o.tracker.sigma_accel_mps2;
  t.meas_sigma_m = o.tracker.meas_sigma_m;
  t.gate_chi2 = o.tracker.gate_chi2;
  t.reinit_after_rejects = o.tracker.reinit_after_rejects;
  t.joint_timeout_ns = o.tracker.joint_timeout_ns;
  t.track_timeout_ns = o.tracker.track_timeout_ns;
  t.max_update_dt_s = o.tracker.max_update_dt_s;
  t.association_gate_m = o.tracker.association_gate_m;
  t.min_confidence = o.tracker.min_confidence;
  t.max_prediction_ns = o.tracker.max_prediction_ns;
  core::DangerParams& d = p.danger;
  d.rho_m = o.danger.rho_m;
  d.f_head_mps = o.danger.f_head_mps;
  d.f_arm_mps = o.danger.f_arm_mps;
  d.classify_margin_m = o.danger.classify_margin_m;
  d.di_exit_ratio = o.danger.di_exit_ratio;
  core::StrategyParams& s = p.strategy;
  s.escape_distance_m = o.strategy.escape_distance_m;
  s.escape_speed_ratio = o.strategy.escape_speed_ratio;
  s.escape_min_speed_mps = o.strategy.escape_min_speed_mps;
  s.escape_hysteresis_m = o.strategy.escape_hysteresis_m;
  s.head_k_shape = o.strategy.head_k_shape;
  s.head_v0_mps = o.strategy.head_v0_mps;
  s.head_retreat_min_ns = o.strategy.head_retreat_min_ns;
  s.arm_deflect_min_ns = o.strategy.arm_deflect_min_ns;
  s.hold_off_ns = o.strategy.hold_off_ns;
  s.movement_area_margin_m = o.strategy.movement_area_margin_m;
  s.arm_c = o.strategy.arm_c;
  s.replan_margin_m = o.strategy.replan_margin_m;
  s.replan_reach_m = o.strategy.replan_reach_m;
  s.replan_timeout_ns = o.strategy.replan_timeout_ns;
  p.ssm = o.ssm;
  p.limits = o.limits;
  return p;
}

}  // namespace cellguard::rt::record::v2
