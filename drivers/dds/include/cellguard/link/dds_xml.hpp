#pragma once
// The Cyclone DDS configuration fragments cellguard hands to Cyclone (link.dds_config or
// CYCLONEDDS_URI), generated in one place: unicast discovery to a list of peers, no multicast,
// one network interface, participant indices chosen automatically. Used for loopback (tests,
// the HIL rig) and for hosts on a cell network (tests/net, config/dds/). Start-up code.
#include <string>
#include <vector>

namespace cellguard::link {

struct UnicastXml {
  /// Network interface by name ("lo", "eth0") or by address ("10.42.0.1").
  std::string interface{"lo"};
  /// Unicast peers discovery is sent to (addresses or host names): every host of the cell,
  /// this one included (two processes on one host find each other through it).
  std::vector<std::string> peers{"127.0.0.1"};
  /// Highest participant index `ParticipantIndex auto` may pick on a host; discovery probes
  /// the ports of indices 0..max on each peer, so it bounds both cost and processes per host.
  int max_auto_participant_index{20};
};

/// The configuration fragment for `x` (what Cyclone accepts as the contents of CYCLONEDDS_URI
/// or dds_create_domain's config). Empty when a name contains characters that cannot appear
/// in an interface or host name (the fragment is XML: <, >, &, quotes, whitespace), or the
/// index is outside [0, 120].
[[nodiscard]] std::string unicast_dds_xml(const UnicastXml& x);

/// Loopback only (every process on this host): interface "lo", peer 127.0.0.1, indices 0..20.
[[nodiscard]] std::string loopback_dds_xml();

}  // namespace cellguard::link
