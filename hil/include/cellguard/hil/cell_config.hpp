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

}  // namespace cellguard::hil
