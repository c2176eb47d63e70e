#pragma once
// Warnings about a cell's clocks across hosts (issue 13), for `cellguard check-config`: a
// configuration that loads but whose time stamps cannot mean what it says.
//   - link.shared_clock: true while the DDS configuration reaches other hosts (an interface
//     other than loopback, or peers that are not this host): CLOCK_MONOTONIC is per host --
//     its zero is the host's boot -- and PTP (linuxptp) synchronises CLOCK_REALTIME/CLOCK_TAI,
//     not it. Stamps of another host would be taken as this host's: wrong ages either way.
//   - link.shared_clock: true with a remote sensor node (link.subscribe_obstacles/skeletons),
//     which usually runs on its own host.
//   - link.subscribe_external_skeletons without a shared clock: a third-party tracker that
//     does not answer clock probes is stamped on receipt, so its network delay is hidden from
//     the watchdog (the controller's diagnostics show its one-way delay as unknown, -1).
// Not real-time code.
#include <string>
#include <vector>

#include "cellguard/config/config.hpp"

namespace cellguard::app {

/// Where the DDS configuration lets this process talk (parsed from the XML).
struct DdsReach {
  std::vector<std::string> interfaces;  ///< NetworkInterface name or address attributes
  std::vector<std::string> peers;       ///< Peer address attributes
  bool known{false};                    ///< a configuration was found and read
  [[nodiscard]] bool other_hosts() const;
};

/// The reach of link.dds_config (inline XML or file:// URI), or of cyclonedds_uri (the
/// CYCLONEDDS_URI environment variable) when it is empty. ${VAR} and ${VAR:-default} are
/// expanded from the environment as Cyclone does.
[[nodiscard]] DdsReach network_reach(const std::string& dds_config, const char* cyclonedds_uri);

/// The warnings for a loaded cell (one sentence each, naming the keys).
[[nodiscard]] std::vector<std::string> clock_warnings(const config::CellConfig& c, const DdsReach& reach);

}  // namespace cellguard::app
