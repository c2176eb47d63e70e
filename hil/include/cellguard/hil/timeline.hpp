#pragma once
// What one scenario run leaves behind, as plain data for the judge: the robot's applied
// commands and motion (its trajectory log), the controller's decisions tick by tick (its record
// log), the sensor records it consumed, and the faults the rig injected with their reference
// times. All times are CLOCK_MONOTONIC ns of this host (the rig, the controller and the robot
// run on the same machine). Not real-time code.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/hil/scenario.hpp"

namespace cellguard::hil {

/// A robot link as the robot's trajectory log recorded it (convention 3): the truth of the link.
struct LinkSample {
  Eigen::Vector3d a_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d b_m{Eigen::Vector3d::Zero()};
  double radius_m{0.0};
};

/// One control period of the robot interface (a row of robot_interface.trajectory_file).
struct RobotSample {
  std::int64_t t_ns{0};  ///< when the robot applied `command` (its control step)
  Eigen::Vector3d pos_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d vel_mps{Eigen::Vector3d::Zero()};
  Eigen::Vector3d planned_mps{Eigen::Vector3d::Zero()};
  core::OverrideCommand command{core::OverrideCommand::kStop};
  bool protective_stop{true};     ///< the robot interface's own stop (no/invalid/late overrides)
  double speed_scale{0.0};
  std::uint64_t override_seq{0};  ///< newest override received (applied unless protective_stop)
  std::int64_t source_stamp_ns{0};
  std::int64_t rx_ns{0};
  std::int64_t override_stamp_ns{0};  ///< the override's stamp (controller's clock); 0 = not logged
  std::int64_t made_ns{0};  ///< the robot's earliest local time of its making; 0 = not logged
  std::array<LinkSample, core::kMaxCapsules> links{};  ///< cap<k>_* columns (convention 3)
  std::uint8_t link_count{0};
  /// True when the robot is being stopped: its own stop, or a stop override.
  [[nodiscard]] bool stopping() const noexcept { return protective_stop || command == core::OverrideCommand::kStop; }
};

/// One loop tick of the controller (record log).
struct TickSample {
  std::int64_t now_ns{0};
  std::uint64_t override_seq{0};
  core::SafetyMode mode{core::SafetyMode::kProtectiveStop};
  core::ObstacleClass dominant{core::ObstacleClass::kNone};
  std::uint64_t reasons{0};
  double min_separation_m{core::kNoSeparation};
  double danger_index_mps{0.0};
};

/// A sensor record the controller consumed (record log), with the override it first fed.
struct ConsumedRecord {
  core::StreamId stream{core::StreamId::kCamera};
  std::int64_t capture_ns{0};   ///< capture stamp of the sensor data
  std::int64_t tick_ns{0};      ///< tick that consumed it
  std::uint64_t override_seq{0};  ///< override computed in that tick
  std::uint32_t count{0};         ///< obstacles (camera) or persons (skeletons) in the record
  std::uint32_t flags{0};         ///< the record's flags
  std::uint64_t seq{0};           ///< the record's own sequence number (its source's counter)
  std::int64_t stamp_ns{0};       ///< the stamp the controller saw (capture_ns may be remapped)
  double area_px{0.0};            ///< camera: sum of the obstacles' contour areas (input px)
};

/// A fault as injected, with the reference time its bound counts from.
struct InjectedFault {
  FaultSpec spec{};
  std::int64_t t_ns{0};         ///< when the rig injected it
  std::int64_t end_ns{0};       ///< when it ended (0 = lasted to the end)
  /// Reference of the bound: the capture (or relay) time of the last good datum of the
  /// stream before the fault (stream faults), or the injection time (controller faults).
  std::int64_t reference_ns{0};
  bool injected{false};         ///< false when the rig could not inject it (reported)
  std::string note;
};

/// A raw skeleton measurement and the controller's Kalman estimate of the same joint at the
/// same capture time (from replaying the record log through core).
struct TrackingSample {
  std::int64_t capture_ns{0};
  core::JointId joint{core::JointId::kHead};
  Eigen::Vector3d measured_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d filtered_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d truth_m{Eigen::Vector3d::Zero()};  ///< scripted position at the capture time
  bool filtered_valid{false};
};

struct Timeline {
  std::int64_t t0_ns{0};       ///< scenario time 0 (controller first active)
  std::int64_t end_ns{0};      ///< scenario end
  std::vector<RobotSample> robot;   ///< in time order
  std::vector<TickSample> ticks;    ///< in time order (empty when no record log)
  std::vector<ConsumedRecord> consumed;
  std::vector<InjectedFault> faults;
  std::vector<TrackingSample> tracking;
  bool record_log_complete{false};
  std::string record_log_note;

  [[nodiscard]] double scenario_s(std::int64_t t_ns) const noexcept {
    return static_cast<double>(t_ns - t0_ns) * 1e-9;
  }
};

}  // namespace cellguard::hil
