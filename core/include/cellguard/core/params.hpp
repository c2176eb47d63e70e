#pragma once
// Parameters of the safety supervisor, in SI units with the unit in each name (SPEC §2).
// Defaults are the values cellguard ships with; each is justified in core/README.md.
// validate() is the single source of truth for ranges: the config loader (config/) maps YAML
// keys onto these structs and reports validate()'s field name with the YAML position.
#include <array>
#include <cstdint>

#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"

namespace cellguard::core {

/// Process-noise model of the per-axis constant-velocity Kalman filter (SPEC §5).
enum class ProcessNoiseModel : std::uint8_t {
  kConstant = 0,           ///< the paper's Q0 = diag(q_pos, q_vel) per update (eq. 12)
  kWhiteAcceleration = 1,  ///< discrete white-noise acceleration, sigma_a, scales with dt
};

struct TrackerParams {
  double sigma0_m{0.010};           ///< P(0) sigma (paper eq. 11: 10 mm)
  double init_interval_s{1.0 / 30.0};  ///< t in P(0): the nominal frame interval (paper eq. 11)
  ProcessNoiseModel noise_model{ProcessNoiseModel::kWhiteAcceleration};
  double q_pos_m2{1.0e-5};          ///< constant model: Q0[0][0] (paper: 10 mm^2)
  double q_vel_m2ps2{1.0e-5};       ///< constant model: Q0[1][1] (paper: 10 (mm/s)^2)
  double sigma_accel_mps2{4.0};     ///< white-acceleration model: sigma_a
  double meas_sigma_m{0.020};       ///< R = sigma^2 per axis (Kinect v1: 10-30 mm)
  double gate_chi2{16.27};          ///< Mahalanobis gate over 3 axes (chi2(3), p = 0.999)
  std::uint32_t reinit_after_rejects{3};  ///< consecutive gated measurements -> re-initialise
  std::int64_t joint_timeout_ns{300'000'000};  ///< joint unused after this long unmeasured
  std::int64_t track_timeout_ns{500'000'000};  ///< person dropped after this long unmeasured
  double max_update_dt_s{1.0};      ///< larger gap between measurements -> re-initialise
  double association_gate_m{0.6};   ///< max mean joint distance to keep a person's identity
  double min_confidence{0.2};       ///< joints below this confidence are not measurements
  std::int64_t max_prediction_ns{200'000'000};  ///< latency compensation horizon cap
};

struct DangerParams {
  double rho_m{0.8};            ///< safe detection distance: obstacle within rho = danger signal
  double f_head_mps{0.10};      ///< F: head danger-index threshold
  double f_arm_mps{0.25};       ///< F_h: arm danger-index threshold
  double classify_margin_m{0.10};  ///< obstacle rectangle growth when matching joints to it
  double di_exit_ratio{0.8};    ///< hysteresis: leave a DI-triggered mode below ratio * threshold
};

struct StrategyParams {
  double escape_distance_m{0.10};     ///< non-human: closer than this -> retreat along -a
  double escape_speed_ratio{0.5};     ///< retreat speed as a fraction of |V_r| (min escape_min)
  double escape_min_speed_mps{0.05};  ///< retreat speed floor when V_r is ~0
  double escape_hysteresis_m{0.02};   ///< escape ends beyond escape_distance_m + this
  double head_k_shape{6.0};           ///< eq. 30 shape factor
  double head_v0_mps{0.0};            ///< eq. 30 v0; 0 -> 2 / rho_m as SPEC §7 reads it
  std::int64_t head_retreat_min_ns{200'000'000};  ///< minimum dwell in head retreat
  std::int64_t arm_deflect_min_ns{200'000'000};   ///< minimum dwell in arm deflection
  std::int64_t hold_off_ns{1'000'000'000};  ///< area clear this long before resuming (SR-04)
  double movement_area_margin_m{0.25};  ///< movement area: remaining path grown by this
  double arm_c{5.0};                  ///< arm deflection proportional constant c
  double replan_margin_m{0.25};       ///< clearance of a re-planned path around the arm box
                                      ///< (> ssm c+z_d+z_r, or SSM stops the detour)
  double replan_reach_m{0.02};        ///< via point reached within this distance
  std::int64_t replan_timeout_ns{10'000'000'000};  ///< give up re-planning, fall back to path
};

/// ISO/TS 15066 speed and separation monitoring (SPEC §7).
struct SsmParams {
  double t_r_s{0.05};       ///< robot reaction time: loop + link + robot controller
  double t_s_s{0.20};       ///< robot stopping time
  double a_stop_mps2{2.0};  ///< robot deceleration used for v_r^2 / (2 a)
  double c_m{0.10};         ///< intrusion distance C
  double z_d_m{0.05};       ///< sensor position uncertainty Z_d
  double z_r_m{0.02};       ///< robot position uncertainty Z_r
  double v_h_min_mps{0.0};  ///< floor on the human approach speed (ISO 13855 walks: 1.6)
};

struct LimitParams {
  double max_tcp_speed_mps{1.0};  ///< override magnitude limit (SR-10); V_r is clamped to it
  double max_position_m{10.0};    ///< |coordinate| beyond this is invalid input
  double max_input_speed_mps{10.0};  ///< joint or TCP speeds beyond this are invalid input
};

struct StreamParams {
  std::int64_t max_age_ns{100'000'000};  ///< newest record older than this -> stale (SR-01)
  bool required{true};                   ///< a required stream's fault stops the robot
};

struct SupervisorParams {
  std::int64_t period_ns{1'000'000};  ///< control loop period
  std::array<StreamParams, kStreamCount> streams{
      StreamParams{100'000'000, true},   // camera: 3 frames at 30 Hz
      StreamParams{100'000'000, true},   // kinect
      StreamParams{20'000'000, true},    // robot state
      StreamParams{100'000'000, false},  // external skeletons
  };
  std::int64_t future_tolerance_ns{5'000'000};  ///< stamps further in the future are invalid
  std::int64_t recovery_holdoff_ns{500'000'000};  ///< fresh valid data this long after a fault
  TrackerParams tracker{};
  DangerParams danger{};
  StrategyParams strategy{};
  SsmParams ssm{};
  LimitParams limits{};
};

/// Checks ranges and consistency. Returns the first problem; `field` is the dotted parameter
/// path (e.g. "danger.rho_m") that config/ maps to a YAML key.
[[nodiscard]] Status validate(const SupervisorParams& p) noexcept;

}  // namespace cellguard::core
