#pragma once
// Record log format version 1 (cellguard 3c607be): the record layouts as that build wrote them,
// frozen here so logs recorded then stay readable after core's records grow (convention 4).
// Internal to rt. Only the records whose layout changed in version 2 are kept: the header (its
// SupervisorParams gained the SSM model terms) and RobotState (capsules with velocities and maps,
// the published stop deceleration). The other records are unchanged (static_asserts in
// record_v1.cpp guard that).
#include <array>
#include <cstdint>

#include "cellguard/core/records.hpp"

namespace cellguard::rt::record::v1 {

struct TrackerParams {
  double sigma0_m;
  double init_interval_s;
  std::uint8_t noise_model;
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
  double head_v0_mps;  ///< 0 meant 2 / rho_m in version 1
  std::int64_t head_retreat_min_ns;
  std::int64_t arm_deflect_min_ns;
  std::int64_t hold_off_ns;
  double movement_area_margin_m;
  double arm_c;
  double replan_margin_m;
  double replan_reach_m;
  std::int64_t replan_timeout_ns;
};

struct SsmParams {
  double t_r_s;
  double t_s_s;
  double a_stop_mps2;
  double c_m;
  double z_d_m;
  double z_r_m;
  double v_h_min_mps;
};

struct LimitParams {
  double max_tcp_speed_mps;
  double max_position_m;
  double max_input_speed_mps;
};

struct StreamParams {
  std::int64_t max_age_ns;
  bool required;
};

struct SupervisorParams {
  std::int64_t period_ns;
  std::array<StreamParams, core::kStreamCount> streams;
  std::int64_t future_tolerance_ns;
  std::int64_t recovery_holdoff_ns;
  TrackerParams tracker;
  DangerParams danger;
  StrategyParams strategy;
  SsmParams ssm;
  LimitParams limits;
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

struct Capsule {
  core::Vec3 a_m;
  core::Vec3 b_m;
  double radius_m;
};

struct RobotState {
  std::int64_t stamp_ns;
  std::uint64_t seq;
  core::Vec3 tcp_pos_m;
  core::Vec3 tcp_vel_mps;
  core::Vec3 planned_vel_mps;
  core::Vec3 path_start_m;
  core::Vec3 path_target_m;
  std::uint32_t flags;
  std::uint32_t capsule_count;
  std::array<Capsule, core::kMaxCapsules> capsules;
  std::uint64_t applied_override_seq;
};

// The sizes version 1 wrote into its header (measured on the 3c607be build).
inline constexpr std::uint32_t kObstacleFrameBytes = 1064;
inline constexpr std::uint32_t kSkeletonFrameBytes = 2456;
inline constexpr std::uint32_t kRobotStateBytes = 600;
inline constexpr std::uint32_t kInputHealthBytes = 8;
inline constexpr std::uint32_t kTickOutputsBytes = 176;
inline constexpr std::uint32_t kSupervisorParamsBytes = 440;
inline constexpr std::uint32_t kHeaderBytes = 496;

}  // namespace cellguard::rt::record::v1
