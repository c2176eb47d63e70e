#pragma once
// Parameters of the safety supervisor, in SI units with the unit in each name (SPEC §2).
// Defaults are the values cellguard ships with (the members' initialisers); each is justified
// in core/README.md. Every YAML key has one row in the struct's table below (param_table.hpp:
// key, member, range, unit, meaning): the table drives validate()'s range checks, the config
// loader and config/REFERENCE.md. Adding a key = a member here and one row in its table.
#include <array>
#include <cstdint>

#include "cellguard/core/param_table.hpp"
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
  /// The head's second, slow filter (white acceleration with this sigma_a): the head trigger's
  /// estimate of a sustained approach (SR-04), whose velocity sigma is small enough to tell a
  /// slow lean-in from the fast filter's noise (core/README.md "Head trigger").
  double trigger_sigma_accel_mps2{0.05};
};

struct DangerParams {
  double rho_m{0.8};            ///< safe detection distance: obstacle within rho = danger signal
  double f_head_mps{0.10};      ///< F: head danger-index threshold
  double f_arm_mps{0.25};       ///< F_h: arm danger-index threshold
  double classify_margin_m{0.10};  ///< obstacle rectangle growth when matching joints to it
  double di_exit_ratio{0.8};    ///< hysteresis: leave a DI-triggered mode below ratio * threshold
  /// Head trigger above the noise (SR-04): DI - di_sigma_k * sigma_DI > F, sigma_DI from the
  /// joint's Kalman velocity covariance along u (inflated when its innovations say the noise is
  /// larger than R) and the robot's speed noise.
  double di_sigma_k{3.0};
  double robot_speed_sigma_mps{0.01};  ///< noise of the robot's measured TCP velocity
};

struct StrategyParams {
  double escape_distance_m{0.10};     ///< non-human: closer than this -> retreat along -a
  double escape_speed_ratio{0.5};     ///< retreat speed as a fraction of |V_r| (min escape_min)
  double escape_min_speed_mps{0.05};  ///< retreat speed floor when V_r is ~0
  double escape_hysteresis_m{0.02};   ///< escape ends beyond escape_distance_m + this
  double head_k_shape{6.0};           ///< eq. 30 shape factor
  double head_v0_mps{0.2};            ///< eq. 30 v0, a reference speed (SPEC §7): a head closing at v0 gets s = 1/2
  std::int64_t head_retreat_min_ns{200'000'000};  ///< minimum dwell in head retreat
  std::int64_t arm_deflect_min_ns{200'000'000};   ///< minimum dwell in arm deflection
  std::int64_t hold_off_ns{1'000'000'000};  ///< area clear this long before resuming (SR-04)
  double movement_area_margin_m{0.25};  ///< movement area: remaining path grown by this
  double arm_c{5.0};                  ///< arm deflection proportional constant c
  double replan_margin_m{0.25};       ///< clearance of a re-planned path around the arm box
                                      ///< (> ssm c+z_d+z_r, or SSM stops the detour)
  double replan_reach_m{0.02};        ///< via point reached within this distance
  std::int64_t replan_timeout_ns{10'000'000'000};  ///< give up re-planning, fall back to path
  /// Reach limits of re-planned way points in the working plane: within replan_workspace_max_m
  /// of the robot base (the world origin), outside a square of half side replan_workspace_min_m
  /// around it (the robot's own column). No path within them -> hold (SR-05).
  double replan_workspace_max_m{1.3};
  double replan_workspace_min_m{0.15};
};

/// Human speed model of SSM (SPEC §7): the Kinect is not a safety-rated sensor.
enum class HumanSpeedModel : std::uint8_t {
  kConstant = 0,  ///< ISO 13855: v_h_constant_mps, v_h_near_mps closer than v_h_near_distance_m
  kMeasured = 1,  ///< the point's closing speed + k_sigma * sigma_v; the constant value while new
};

/// ISO/TS 15066 speed and separation monitoring (SPEC §7):
///   S_p(v) = v_h (T_r + T_s(v)) + v T_r + B_s(v) + C + Z_d + Z_r,
///   T_s(v) = v / a, B_s(v) = v^2 / (2 a) (constant deceleration a),
///   a = min(a_stop_mps2, max_tcp_speed / t_s_s, the robot's published stop deceleration),
/// for every human point against every robot point; the cap is the largest v with S_p(v) <= S.
struct SsmParams {
  HumanSpeedModel human_speed{HumanSpeedModel::kConstant};
  double v_h_constant_mps{1.6};     ///< ISO 13855 approach speed (walking)
  double v_h_near_mps{2.0};         ///< ISO 13855 approach speed closer than v_h_near_distance_m
  double v_h_near_distance_m{0.5};  ///< below this separation v_h_near_mps applies
  double k_sigma{2.0};              ///< measured: v_h + k sigma_v; Z_d: + k sigma_pos (both models)
  std::int64_t new_track_ns{300'000'000};  ///< measured: a joint (re)initialised this recently uses the constant speed
  double v_h_min_mps{0.0};          ///< measured: floor on the human closing speed
  double t_r_s{0.05};       ///< reaction time: loop + link deadline + robot controller
  double t_s_s{0.5};        ///< robot stopping time from limits.max_tcp_speed_mps (datasheet)
  double a_stop_mps2{2.0};  ///< deceleration the robot guarantees in a protective stop
  double c_m{0.10};         ///< intrusion distance C
  double z_d_m{0.05};       ///< sensor position uncertainty Z_d (grows with horizon and covariance)
  double z_r_m{0.02};       ///< robot position uncertainty Z_r
  /// Human body radius around the tracked bones, per body part (head, arm, body): separation is
  /// measured from the body's surface, the tracker sees its axis (adult proportions).
  double radius_head_m{0.12};
  double radius_arm_m{0.06};
  double radius_body_m{0.15};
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

// ---- the tables (one per struct; a row per YAML key) -----------------------------------------

inline constexpr EnumName kProcessNoiseModelNameList[] = {
    {static_cast<std::int64_t>(ProcessNoiseModel::kConstant), "constant"},
    {static_cast<std::int64_t>(ProcessNoiseModel::kWhiteAcceleration), "white_acceleration"},
};
/// tracker.noise_model's names.
inline constexpr EnumNames kProcessNoiseModelNames{kProcessNoiseModelNameList};

inline constexpr Param kTrackerRows[] = {
    number<&TrackerParams::sigma0_m>("tracker.sigma0_m", 1e-4, 1.0, "m", "P(0) sigma (paper eq. 11: 10 mm)"),
    number<&TrackerParams::init_interval_s>("tracker.init_interval_s", 1e-3, 1.0, "s",
                                            "t in P(0): the nominal frame interval (paper eq. 11)"),
    choice<&TrackerParams::noise_model>("tracker.noise_model", kProcessNoiseModelNames,
                                        "process noise: the paper's constant Q0, or white acceleration (scales with dt)"),
    number<&TrackerParams::q_pos_m2>("tracker.q_pos_m2", 0.0, 1.0, "m^2", "constant model: Q0[0][0] (paper: 10 mm^2)"),
    number<&TrackerParams::q_vel_m2ps2>("tracker.q_vel_m2ps2", 0.0, 100.0, "m^2/s^2",
                                        "constant model: Q0[1][1] (paper: 10 (mm/s)^2)"),
    number<&TrackerParams::sigma_accel_mps2>("tracker.sigma_accel_mps2", 0.0, 100.0, "m/s^2",
                                             "white-acceleration model: sigma_a"),
    number<&TrackerParams::meas_sigma_m>("tracker.meas_sigma_m", 1e-4, 1.0, "m",
                                         "measurement noise R = sigma^2 per axis (Kinect v1: 10-30 mm)"),
    number<&TrackerParams::gate_chi2>("tracker.gate_chi2", 1.0, 1e6, "",
                                      "Mahalanobis gate over 3 axes (chi2(3), p = 0.999)"),
    number<&TrackerParams::reinit_after_rejects>("tracker.reinit_after_rejects", 1, 1000, "",
                                                 "consecutive gated measurements that re-initialise a joint"),
    duration_ms<&TrackerParams::joint_timeout_ns>("tracker.joint_timeout_ms", 1, 10'000,
                                                  "a joint unmeasured this long is not used"),
    duration_ms<&TrackerParams::track_timeout_ns>("tracker.track_timeout_ms", 1, 10'000,
                                                  "a person unmeasured this long is dropped"),
    number<&TrackerParams::max_update_dt_s>("tracker.max_update_dt_s", 1e-3, 10.0, "s",
                                            "a larger gap between measurements re-initialises instead of extrapolating"),
    number<&TrackerParams::association_gate_m>("tracker.association_gate_m", 0.01, 5.0, "m",
                                               "largest mean joint distance that keeps a person's identity"),
    number<&TrackerParams::min_confidence>("tracker.min_confidence", 0.0, 1.0, "",
                                           "joints below this confidence are not measurements"),
    duration_ms<&TrackerParams::max_prediction_ns>("tracker.max_prediction_ms", 0, 1'000,
                                                   "latency compensation horizon cap"),
    number<&TrackerParams::trigger_sigma_accel_mps2>("tracker.trigger_sigma_accel_mps2", 1e-3, 100.0, "m/s^2",
                                                     "the head's slow filter (sigma_a): tells a sustained lean-in from velocity noise (SR-04)"),
};
inline constexpr ParamTable kTrackerTable{kTrackerRows};

inline constexpr Param kDangerRows[] = {
    number<&DangerParams::rho_m>("danger.rho_m", 0.05, 10.0, "m",
                                 "safe detection distance rho: an obstacle within it is the danger signal"),
    number<&DangerParams::f_head_mps>("danger.f_head_mps", 1e-3, 10.0, "m/s", "F: head danger-index threshold"),
    number<&DangerParams::f_arm_mps>("danger.f_arm_mps", 1e-3, 10.0, "m/s", "F_h: arm danger-index threshold"),
    number<&DangerParams::classify_margin_m>("danger.classify_margin_m", 0.0, 1.0, "m",
                                             "obstacle rectangle growth when matching joints to it"),
    number<&DangerParams::di_exit_ratio>("danger.di_exit_ratio", 0.1, 1.0, "",
                                         "hysteresis: a DI-triggered mode ends below ratio x threshold"),
    number<&DangerParams::di_sigma_k>("danger.di_sigma_k", 0.0, 10.0, "",
                                      "head trigger: DI - k sigma_DI > F (noise-gated, SR-04)"),
    number<&DangerParams::robot_speed_sigma_mps>("danger.robot_speed_sigma_mps", 0.0, 1.0, "m/s",
                                                 "noise of the robot's measured TCP velocity (part of sigma_DI)"),
};
inline constexpr ParamTable kDangerTable{kDangerRows};

inline constexpr Param kStrategyRows[] = {
    number<&StrategyParams::escape_distance_m>("strategy.escape_distance_m", 0.0, 5.0, "m",
                                               "non-human: closer than this, retreat along -a (below danger.rho_m)"),
    number<&StrategyParams::escape_speed_ratio>("strategy.escape_speed_ratio", 0.0, 1.0, "",
                                                "retreat speed as a fraction of |V_r|"),
    number<&StrategyParams::escape_min_speed_mps>("strategy.escape_min_speed_mps", 0.0, 1.0, "m/s",
                                                  "retreat speed floor when V_r is ~0"),
    number<&StrategyParams::escape_hysteresis_m>("strategy.escape_hysteresis_m", 0.0, 1.0, "m",
                                                 "the escape ends this far beyond escape_distance_m"),
    number<&StrategyParams::head_k_shape>("strategy.head_k_shape", 0.1, 100.0, "", "eq. 30 shape factor k"),
    number<&StrategyParams::head_v0_mps>("strategy.head_v0_mps", 0.01, 10.0, "m/s",
                                         "eq. 30 reference speed v0 (SPEC §7): a head closing at v0 gets half the robot's speed as retreat"),
    duration_ms<&StrategyParams::head_retreat_min_ns>("strategy.head_retreat_min_ms", 0, 10'000,
                                                      "minimum dwell in head retreat"),
    duration_ms<&StrategyParams::arm_deflect_min_ns>("strategy.arm_deflect_min_ms", 0, 10'000,
                                                     "minimum dwell in arm deflection"),
    duration_ms<&StrategyParams::hold_off_ns>("strategy.hold_off_ms", 0, 60'000,
                                              "the movement area must be clear this long before resuming (SR-04)"),
    number<&StrategyParams::movement_area_margin_m>("strategy.movement_area_margin_m", 0.0, 5.0, "m",
                                                    "movement area: the remaining path grown by this"),
    number<&StrategyParams::arm_c>("strategy.arm_c", 0.1, 100.0, "", "arm deflection proportional constant c"),
    number<&StrategyParams::replan_margin_m>("strategy.replan_margin_m", 0.0, 2.0, "m",
                                             "clearance of a re-planned path around the arm box (> ssm.c_m + z_d_m + z_r_m)"),
    number<&StrategyParams::replan_reach_m>("strategy.replan_reach_m", 1e-3, 1.0, "m",
                                            "a via point counts as reached within this distance"),
    duration_ms<&StrategyParams::replan_timeout_ns>("strategy.replan_timeout_ms", 1, 600'000,
                                                    "a re-plan gives up after this long and falls back to the path"),
    number<&StrategyParams::replan_workspace_max_m>("strategy.replan_workspace_max_m", 0.05, 100.0, "m",
                                                    "re-planned way points lie within this radius of the robot base"),
    number<&StrategyParams::replan_workspace_min_m>("strategy.replan_workspace_min_m", 0.0, 10.0, "m",
                                                    "... and outside this square (half side) around it; no path: hold (SR-05)"),
};
inline constexpr ParamTable kStrategyTable{kStrategyRows};

inline constexpr EnumName kHumanSpeedModelNameList[] = {
    {static_cast<std::int64_t>(HumanSpeedModel::kConstant), "constant"},
    {static_cast<std::int64_t>(HumanSpeedModel::kMeasured), "measured"},
};
/// ssm.human_speed's names.
inline constexpr EnumNames kHumanSpeedModelNames{kHumanSpeedModelNameList};

inline constexpr Param kSsmRows[] = {
    choice<&SsmParams::human_speed>("ssm.human_speed", kHumanSpeedModelNames,
                                    "human speed v_h: constant (ISO 13855) or measured (closing speed + k_sigma sigma_v)"),
    number<&SsmParams::v_h_constant_mps>("ssm.v_h_constant_mps", 0.1, 5.0, "m/s", "ISO 13855 approach speed (walking)"),
    number<&SsmParams::v_h_near_mps>("ssm.v_h_near_mps", 0.1, 5.0, "m/s",
                                     "ISO 13855 approach speed closer than v_h_near_distance_m (>= v_h_constant_mps)"),
    number<&SsmParams::v_h_near_distance_m>("ssm.v_h_near_distance_m", 0.0, 5.0, "m",
                                            "below this separation v_h_near_mps applies"),
    number<&SsmParams::k_sigma>("ssm.k_sigma", 0.0, 10.0, "",
                                "measured: v_h + k sigma_v; Z_d: + k sigma_pos (both models)"),
    duration_ms<&SsmParams::new_track_ns>("ssm.new_track_ms", 0, 10'000,
                                          "measured: a joint (re)initialised this recently moves at the constant speed"),
    number<&SsmParams::v_h_min_mps>("ssm.v_h_min_mps", 0.0, 5.0, "m/s", "measured: floor on the human closing speed"),
    number<&SsmParams::t_r_s>("ssm.t_r_s", 0.0, 5.0, "s",
                              "reaction time T_r: loop + link deadline + robot controller (>= link.override_deadline_ms)"),
    number<&SsmParams::t_s_s>("ssm.t_s_s", 0.001, 10.0, "s",
                              "robot stopping time from limits.max_tcp_speed_mps (>= max speed / a_stop_mps2)"),
    number<&SsmParams::a_stop_mps2>("ssm.a_stop_mps2", 0.01, 100.0, "m/s^2",
                                    "deceleration the robot guarantees in a protective stop (T_s = v/a, B_s = v^2/2a)"),
    number<&SsmParams::c_m>("ssm.c_m", 0.0, 2.0, "m", "intrusion distance C"),
    number<&SsmParams::z_d_m>("ssm.z_d_m", 0.0, 1.0, "m",
                              "human position uncertainty Z_d (grows with the prediction horizon and covariance)"),
    number<&SsmParams::z_r_m>("ssm.z_r_m", 0.0, 1.0, "m", "robot position uncertainty Z_r"),
    number<&SsmParams::radius_head_m>("ssm.radius_head_m", 0.0, 1.0, "m", "body surface around the tracked head"),
    number<&SsmParams::radius_arm_m>("ssm.radius_arm_m", 0.0, 1.0, "m", "body surface around the tracked arm bones"),
    number<&SsmParams::radius_body_m>("ssm.radius_body_m", 0.0, 1.0, "m", "body surface around the tracked trunk and legs"),
};
inline constexpr ParamTable kSsmTable{kSsmRows};

inline constexpr Param kLimitRows[] = {
    number<&LimitParams::max_tcp_speed_mps>("limits.max_tcp_speed_mps", 1e-3, 10.0, "m/s",
                                            "override magnitude limit (SR-10); V_r is clamped to it"),
    number<&LimitParams::max_position_m>("limits.max_position_m", 0.1, 1000.0, "m",
                                         "a coordinate beyond this is invalid input"),
    number<&LimitParams::max_input_speed_mps>("limits.max_input_speed_mps", 0.1, 1000.0, "m/s",
                                              "a joint or TCP speed beyond this is invalid input"),
};
inline constexpr ParamTable kLimitTable{kLimitRows};

namespace params_detail {
constexpr auto kCam = static_cast<std::size_t>(StreamId::kCamera);
constexpr auto kKin = static_cast<std::size_t>(StreamId::kKinect);
constexpr auto kRob = static_cast<std::size_t>(StreamId::kRobot);
constexpr auto kExt = static_cast<std::size_t>(StreamId::kExternalSkeleton);
constexpr Param max_age(const char* key) noexcept {
  return duration_ms<&StreamParams::max_age_ns>(key, 0, 10'000,
                                                "the newest record older than this is stale (SR-01; >= 2 loop periods)");
}
constexpr Param required(const char* key) noexcept {
  return flag<&StreamParams::required>(key, "a required stream's fault stops the robot");
}
}  // namespace params_detail

inline constexpr Param kSupervisorRows[] = {
    duration_ms<&SupervisorParams::period_ns>("loop.period_ms", 0.1, 100, "control loop period (core and rt)",
                                              kParamSharedKey),
    element<&SupervisorParams::streams, params_detail::kCam, &StreamParams::max_age_ns>(
        params_detail::max_age("watchdog.camera.max_age_ms")),
    element<&SupervisorParams::streams, params_detail::kCam, &StreamParams::required>(
        params_detail::required("watchdog.camera.required")),
    element<&SupervisorParams::streams, params_detail::kKin, &StreamParams::max_age_ns>(
        params_detail::max_age("watchdog.kinect.max_age_ms")),
    element<&SupervisorParams::streams, params_detail::kKin, &StreamParams::required>(
        params_detail::required("watchdog.kinect.required")),
    element<&SupervisorParams::streams, params_detail::kRob, &StreamParams::max_age_ns>(
        params_detail::max_age("watchdog.robot.max_age_ms")),
    element<&SupervisorParams::streams, params_detail::kRob, &StreamParams::required>(
        params_detail::required("watchdog.robot.required")),
    element<&SupervisorParams::streams, params_detail::kExt, &StreamParams::max_age_ns>(
        params_detail::max_age("watchdog.external_skeleton.max_age_ms")),
    element<&SupervisorParams::streams, params_detail::kExt, &StreamParams::required>(
        params_detail::required("watchdog.external_skeleton.required")),
    duration_ms<&SupervisorParams::future_tolerance_ns>("watchdog.future_tolerance_ms", 0, 1'000,
                                                        "stamps further in the future are invalid"),
    duration_ms<&SupervisorParams::recovery_holdoff_ns>("watchdog.recovery_holdoff_ms", 0, 60'000,
                                                        "fresh valid data this long after a fault before resuming"),
    section<&SupervisorParams::tracker>("tracker", kTrackerTable),
    section<&SupervisorParams::danger>("danger", kDangerTable),
    section<&SupervisorParams::strategy>("strategy", kStrategyTable),
    section<&SupervisorParams::ssm>("ssm", kSsmTable),
    section<&SupervisorParams::limits>("limits", kLimitTable),
};
/// Every YAML key of the supervisor (SPEC §2): loop.period_ms, watchdog.*, tracker.*, danger.*,
/// strategy.*, ssm.*, limits.*.
inline constexpr ParamTable kSupervisorTable{kSupervisorRows};

/// Checks every row's range (kSupervisorTable), then the consistency between keys. Returns the
/// first problem; `field` is the YAML key (e.g. "danger.rho_m").
[[nodiscard]] Status validate(const SupervisorParams& p) noexcept;

}  // namespace cellguard::core
