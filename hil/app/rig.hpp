#pragma once
// The HIL rig's orchestration (cellguard-hil run): per scenario, derive the cell files, start
// the synthetic sensors, the controller and the robot interface, run the scenario's timeline
// with its faults, tear everything down, judge, report. See hil/README.md.
#include <string>
#include <vector>

namespace cellguard::hil::app {

struct RigOptions {
  std::vector<std::string> scenarios;  ///< scenario files, run in this order
  std::string config;                  ///< base cell YAML
  std::string cell_override;           ///< a YAML mapping merged over it (e.g. the other human-speed model)
  std::string cell_override_yaml;      ///< its text (read by run_rig)
  std::string out_dir;
  std::string controller_exe;
  std::string robot_exe;
  std::string python{"/usr/bin/python3"};
  std::string tools_dir;               ///< hil/tools (plot scripts)
  std::string rt_tools_dir;            ///< rt/tools (evidence_report.py)
  std::string core_instructions;       ///< callgrind_core.sh output: first entry of the timing evidence
  bool plots{true};
  bool progress{true};
  double warmup_timeout_s{30.0};
  double camera_noise{2.0};            ///< grey levels of sensor noise in the rendered frames
  // Scheduling that stands in for dedicated hardware on a shared machine (README "Rig
  // scheduling"); best effort, 0 = normal scheduling.
  int sensor_priority{60};             ///< SCHED_FIFO of the feeders' frame delivery
  int robot_priority{70};              ///< SCHED_FIFO of the robot interface process
  int controller_nice{-10};            ///< nice of the controller's non-real-time threads
  // Several hosts (issue 13, tests/net): the controller, the robot interface and the sensor node
  // each in a network namespace (paths /run/netns/<name>; "" = the rig's own), all processes with
  // this Cyclone configuration instead of loopback (e.g. file://.../config/dds/cell-network.xml).
  std::string netns_controller;
  std::string netns_robot;
  std::string netns_node;
  std::string dds_config;
  /// The overhead camera on a sensor node: `cellguard node` reads the rig's camera frames and
  /// publishes them over DDS; the controller subscribes (link.subscribe_obstacles).
  bool sensor_node{false};
};

/// Runs every scenario; returns the process exit code (0 all pass, 1 a verdict failed or a
/// scenario could not run, 2 invalid input, 128 + signal when interrupted).
int run_rig(const RigOptions& options);

/// Re-judges finished run folders (cellguard-hil judge DIR...): the truth checks (SSM for both
/// human-speed models, collisions, separation, target, modes) from each folder's scenario,
/// cell file, robot trajectory and record log; writes out_json and prints a table. Returns 0,
/// or 2 when a folder cannot be judged.
int judge_dirs(const std::vector<std::string>& dirs, const std::string& out_json);

/// Installs the SIGINT/SIGTERM/SIGHUP handlers (flag only; the loops tear down and exit).
void install_signal_handlers();

}  // namespace cellguard::hil::app
