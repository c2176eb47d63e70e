#pragma once
// Per-scenario cell configuration, derived from the cell YAML the rig was given: the sensor
// sources switched to the rig's shared-memory segments (or the external-skeleton topic), a DDS
// partition of its own, the record log and evidence in the scenario's output folder, the
// simulated robot's programme from the scenario, then the scenario's controller_config merged
// over it. The result is an ordinary cell YAML file that `cellguard check-config` accepts.
// Not real-time code.
#include <string>

#include "cellguard/hil/scenario.hpp"

namespace cellguard::hil {

struct DeriveOptions {
  std::string camera_shm;       ///< segment name the rig writes camera frames to
  std::string kinect_shm;       ///< segment name for depth frames (depth mode)
  std::string partition;        ///< DDS partition of the controller (and of the robot, unless relayed)
  std::string robot_partition;  ///< "" = same as partition; else the robot's own (link relay)
  std::string out_dir;          ///< absolute scenario output folder
  /// The camera runs on a sensor node (`cellguard node`, same file): not in the controller,
  /// which takes its frames over DDS (link.subscribe_obstacles).
  bool sensor_node{false};
  /// A YAML mapping merged over the base before the scenario's controller_config (the rig's
  /// --cell-override: e.g. the other human-speed model for the second CI pass). "" = none.
  std::string cell_override_yaml;
};

struct DerivedConfig {
  std::string controller_yaml;  ///< text of the controller's cell file
  std::string robot_yaml;       ///< text of the robot interface's cell file
  std::string error;            ///< non-empty on failure (base file unreadable, bad merge)
  [[nodiscard]] bool ok() const noexcept { return error.empty(); }
};

/// Derives both files from the base cell YAML at base_path. Relative paths of the base file
/// (calibration files) are made absolute against its folder.
[[nodiscard]] DerivedConfig derive_cell_config(const std::string& base_path, const Scenario& s,
                                               const DeriveOptions& opt);

/// The base cell YAML with `overrides` (a YAML mapping, e.g. "link: {partition: p}") deep-merged
/// over it: maps key by key, anything else replaced; relative calibration paths made absolute.
/// The text is in controller_yaml (robot_yaml the same), headed by `header` (comment lines).
/// For the network tests and the many-cells bench, which run cells derived from config/cell.yaml.
[[nodiscard]] DerivedConfig merge_cell_config(const std::string& base_path, const std::string& overrides,
                                              const std::string& header);

}  // namespace cellguard::hil
