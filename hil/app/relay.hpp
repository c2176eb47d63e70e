#pragma once
// `cellguard-hil relay CTRL_CFG ROBOT_CFG`: the link relay of the robot_state_loss fault as a
// process of its own (why: cellguard/hil/dds_monitor.hpp, LinkRelay and RelayProcess). Not
// real-time code.
#include <string>

namespace cellguard::hil::app {

/// Runs until SIGTERM/SIGINT; SIGUSR1 stops forwarding robot states, SIGUSR2 resumes; each
/// change prints {"event": "drop", "on": true|false, "last_forward_ns": N}. Prints
/// {"event": "ready"} once both sides exist. Exit 0, 1 on a DDS failure, 2 on invalid
/// configuration.
int run_relay(const std::string& ctrl_cfg, const std::string& robot_cfg);

}  // namespace cellguard::hil::app
