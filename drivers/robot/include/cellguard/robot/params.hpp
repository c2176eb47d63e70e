#pragma once
// Parameters of the robot interface process (cellguard-robot) and its adapters, mapped from the
// `robot_interface:` section of the cell YAML by config/. Durations in ns (YAML in ms). Every
// key has a row in kRobotInterfaceTable below (core/param_table.hpp), which drives validate()'s
// range checks, the loader and config/REFERENCE.md.
#include <cstdint>
#include <string>

#include "cellguard/core/param_table.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::robot {

enum class AdapterKind : std::uint8_t {
  kSim = 0,      ///< "sim": simulated kinematic robot (HIL, demos)
  kLogOnly = 1,  ///< "log": applies nothing, logs what it would apply (dry runs)
};

/// Simulated kinematic robot: a TCP point running a straight-line program start -> target.
struct SimParams {
  core::Vec3 start_m{0.3, -0.3, 0.4};   ///< robot_interface.sim.start_m [x, y, z]
  core::Vec3 target_m{0.6, 0.3, 0.4};   ///< robot_interface.sim.target_m [x, y, z]
  double nominal_speed_mps{0.25};       ///< robot_interface.sim.nominal_speed_mps: programmed speed
  double accel_mps2{1.0};               ///< robot_interface.sim.accel_mps2: acceleration limit
  double stop_decel_mps2{2.0};          ///< robot_interface.sim.stop_decel_mps2: braking on a stop
  bool repeat{true};                    ///< robot_interface.sim.repeat: shuttle start <-> target
  std::int64_t dwell_ns{500'000'000};   ///< robot_interface.sim.dwell_ms: pause at each end
  bool velocity_capable{true};          ///< robot_interface.sim.velocity_capable
  core::Vec3 base_m{0.0, 0.0, 0.0};     ///< robot_interface.sim.base_m: base of the link capsule
  double link_radius_m{0.0};            ///< robot_interface.sim.link_radius_m: 0 = TCP point only
  double tool_radius_m{0.05};           ///< robot_interface.sim.tool_radius_m (with link capsules)
};

/// Log-only adapter: reports a fixed, stationary robot.
struct LogParams {
  core::Vec3 tcp_pos_m{0.5, 0.0, 0.4};  ///< robot_interface.log.tcp_pos_m
  bool velocity_capable{false};         ///< robot_interface.log.velocity_capable
};

struct RobotInterfaceParams {
  AdapterKind adapter{AdapterKind::kSim};     ///< robot_interface.adapter: sim|log
  std::int64_t period_ns{2'000'000};          ///< robot_interface.period_ms: control/publish rate
  /// robot_interface.resume_holdoff_ms: valid overrides without a gap for this long before a
  /// protective stop is lifted.
  std::int64_t resume_holdoff_ns{200'000'000};
  /// robot_interface.max_tcp_speed_mps: the robot's own limit; an override above it is invalid.
  double max_tcp_speed_mps{1.0};
  std::int64_t state_period_ns{0};            ///< robot_interface.state_period_ms: JSON state lines, 0 = off
  std::string trajectory_file{};              ///< robot_interface.trajectory_file: CSV log, "" = off
  SimParams sim{};
  LogParams log{};
};

inline constexpr core::EnumName kAdapterKindNameList[] = {
    {static_cast<std::int64_t>(AdapterKind::kSim), "sim"},
    {static_cast<std::int64_t>(AdapterKind::kLogOnly), "log"},
};
/// robot_interface.adapter's names.
inline constexpr core::EnumNames kAdapterKindNames{kAdapterKindNameList};

/// Coordinates of the simulated robot beyond this are a typo (the same plausibility bound as
/// core's limits.max_position_m default).
inline constexpr double kMaxCoordM = 10.0;

inline constexpr core::Param kSimRows[] = {
    core::number<&SimParams::start_m>("robot_interface.sim.start_m", -kMaxCoordM, kMaxCoordM, "m",
                                      "programme start [x, y, z]", core::kParamPerAxis),
    core::number<&SimParams::target_m>("robot_interface.sim.target_m", -kMaxCoordM, kMaxCoordM, "m",
                                       "programme target [x, y, z] (>= 1 mm from start)", core::kParamPerAxis),
    core::number<&SimParams::nominal_speed_mps>("robot_interface.sim.nominal_speed_mps", 1e-3, 10.0, "m/s",
                                                "programmed speed (<= robot_interface.max_tcp_speed_mps)"),
    core::number<&SimParams::accel_mps2>("robot_interface.sim.accel_mps2", 1e-2, 100.0, "m/s^2", "acceleration limit"),
    core::number<&SimParams::stop_decel_mps2>("robot_interface.sim.stop_decel_mps2", 1e-2, 100.0, "m/s^2",
                                              "braking on a stop (>= ssm.a_stop_mps2)"),
    core::flag<&SimParams::repeat>("robot_interface.sim.repeat", "shuttle start <-> target"),
    core::duration_ms<&SimParams::dwell_ns>("robot_interface.sim.dwell_ms", 0, 60'000, "pause at each end"),
    core::flag<&SimParams::velocity_capable>("robot_interface.sim.velocity_capable",
                                             "takes a velocity reference (else only the speed ratio)"),
    core::number<&SimParams::base_m>("robot_interface.sim.base_m", -kMaxCoordM, kMaxCoordM, "m",
                                     "base of the link capsule [x, y, z]", core::kParamPerAxis),
    core::number<&SimParams::link_radius_m>("robot_interface.sim.link_radius_m", 0.0, 1.0, "m",
                                            "link capsule radius; 0 = TCP point only"),
    core::number<&SimParams::tool_radius_m>("robot_interface.sim.tool_radius_m", 0.0, 1.0, "m",
                                            "tool ball radius (with link capsules)"),
};
inline constexpr core::ParamTable kSimTable{kSimRows};

inline constexpr core::Param kLogRows[] = {
    core::number<&LogParams::tcp_pos_m>("robot_interface.log.tcp_pos_m", -kMaxCoordM, kMaxCoordM, "m",
                                        "the fixed pose it reports [x, y, z]", core::kParamPerAxis),
    core::flag<&LogParams::velocity_capable>("robot_interface.log.velocity_capable", "reports velocity capability"),
};
inline constexpr core::ParamTable kLogTable{kLogRows};

inline constexpr core::Param kRobotInterfaceRows[] = {
    core::choice<&RobotInterfaceParams::adapter>("robot_interface.adapter", kAdapterKindNames,
                                                 "sim: simulated kinematic robot; log: applies nothing, logs"),
    core::duration_ms<&RobotInterfaceParams::period_ns>("robot_interface.period_ms", 0.1, 100,
                                                        "control and robot-state period"),
    core::duration_ms<&RobotInterfaceParams::resume_holdoff_ns>("robot_interface.resume_holdoff_ms", 0, 60'000,
                                                                "valid overrides this long before a stop is lifted"),
    core::number<&RobotInterfaceParams::max_tcp_speed_mps>("robot_interface.max_tcp_speed_mps", 1e-3, 10.0, "m/s",
                                                           "the robot's own limit; an override above it is invalid"),
    core::duration_ms<&RobotInterfaceParams::state_period_ns>("robot_interface.state_period_ms", 0, 60'000,
                                                              "JSON state lines (>= period_ms); 0 = off"),
    core::text<&RobotInterfaceParams::trajectory_file>("robot_interface.trajectory_file",
                                                       "CSV trajectory log (relative to the YAML file); \"\" = off"),
    core::section<&RobotInterfaceParams::sim>("robot_interface.sim", kSimTable),
    core::section<&RobotInterfaceParams::log>("robot_interface.log", kLogTable),
};
/// Every YAML key under robot_interface.
inline constexpr core::ParamTable kRobotInterfaceTable{kRobotInterfaceRows};

/// Checks every row's range (kRobotInterfaceTable), then the consistency between keys; field =
/// YAML key path of the first problem. Not RT.
[[nodiscard]] core::Status validate(const RobotInterfaceParams& p) noexcept;

/// "sim" / "log" <-> enum (kAdapterKindNames); parse returns false for an unknown name.
[[nodiscard]] inline bool parse_adapter_kind(const std::string& name, AdapterKind& out) noexcept {
  return core::parse_enum(kAdapterKindNames, name.c_str(), out);
}
[[nodiscard]] inline const char* to_string(AdapterKind k) noexcept { return core::enum_name(kAdapterKindNames, k); }

}  // namespace cellguard::robot
