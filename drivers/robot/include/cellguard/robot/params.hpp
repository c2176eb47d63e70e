#pragma once
// Parameters of the robot interface process (cellguard-robot) and its adapters, mapped from the
// `robot_interface:` section of the cell YAML by config/. Durations in ns (YAML in ms).
// validate() names fields by their YAML key path.
#include <cstdint>
#include <string>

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

/// Range and consistency checks; field = YAML key path of the first problem. Not RT.
[[nodiscard]] core::Status validate(const RobotInterfaceParams& p) noexcept;

/// "sim" / "log" <-> enum; parse returns false for an unknown name.
[[nodiscard]] bool parse_adapter_kind(const std::string& name, AdapterKind& out) noexcept;
[[nodiscard]] const char* to_string(AdapterKind k) noexcept;

}  // namespace cellguard::robot
