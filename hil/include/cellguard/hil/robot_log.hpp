#pragma once
// Reader of the robot interface's trajectory log (robot_interface.trajectory_file, CSV): one
// row per robot control period with the TCP state and the applied override. Columns are found
// by their header names, so added columns do not break the rig. Not real-time code.
#include <string>
#include <vector>

#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

/// Reads the CSV at path into out (appending). Returns false with a reason when the file is
/// missing or its header lacks a needed column; malformed rows (a cut last line) are skipped
/// and counted in *skipped.
bool read_robot_trajectory(const std::string& path, std::vector<RobotSample>& out, std::string& error,
                           std::size_t* skipped = nullptr);

}  // namespace cellguard::hil
