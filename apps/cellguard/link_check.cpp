#include "link_check.hpp"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace cellguard::app {

namespace {

std::string expand_env(const std::string& in) {
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)(:-([^}]*))?\})");
  std::string out;
  auto begin = std::sregex_iterator(in.begin(), in.end(), var);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out += in.substr(last, static_cast<std::size_t>(m.position(0)) - last);
    const char* v = std::getenv(m[1].str().c_str());
    out += (v != nullptr && *v != '\0') ? std::string(v) : (m[2].matched ? m[3].str() : std::string());
    last = static_cast<std::size_t>(m.position(0) + m.length(0));
  }
  return out + in.substr(last);
}

bool local_address(const std::string& a) {
  return a == "localhost" || a == "::1" || a.rfind("127.", 0) == 0 || a == "lo";
}

void collect(const std::string& xml, DdsReach& r) {
  static const std::regex iface(R"re(<NetworkInterface\b[^>]*\b(name|address)\s*=\s*"([^"]*)")re");
  static const std::regex peer(R"re(<Peer\b[^>]*\baddress\s*=\s*"([^"]*)")re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), iface); it != std::sregex_iterator(); ++it) {
    r.interfaces.push_back((*it)[2].str());
  }
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), peer); it != std::sregex_iterator(); ++it) {
    r.peers.push_back((*it)[1].str());
  }
}

}  // namespace

bool DdsReach::other_hosts() const {
  if (!known) return false;
  for (const auto& i : interfaces) {
    if (!local_address(i)) return true;
  }
  for (const auto& p : peers) {
    if (!local_address(p)) return true;
  }
  // No interface named and no peers: Cyclone's default picks a network interface and uses
  // multicast discovery, so other hosts are reachable.
  return interfaces.empty() && peers.empty();
}

DdsReach network_reach(const std::string& dds_config, const char* cyclonedds_uri) {
  DdsReach r;
  const std::string cfg = !dds_config.empty() ? dds_config : (cyclonedds_uri != nullptr ? cyclonedds_uri : "");
  if (cfg.empty()) {
    r.known = true;  // Cyclone's defaults: any interface, multicast
    return r;
  }
  // A list of file URIs and/or XML fragments, as Cyclone accepts it.
  std::stringstream parts(cfg);
  std::string part;
  while (std::getline(parts, part, ',')) {
    std::string text = part;
    const auto b = text.find_first_not_of(" \t\n");
    if (b == std::string::npos) continue;
    text = text.substr(b);
    if (text.rfind("file://", 0) == 0) {
      std::ifstream f(expand_env(text.substr(7)));
      if (!f) continue;
      std::stringstream ss;
      ss << f.rdbuf();
      text = ss.str();
    }
    collect(expand_env(text), r);
    r.known = true;
  }
  return r;
}

std::vector<std::string> clock_warnings(const config::CellConfig& c, const DdsReach& reach) {
  std::vector<std::string> w;
  const auto& l = c.link;
  if (l.shared_clock && reach.other_hosts()) {
    std::string where;
    for (const auto& i : reach.interfaces) where += (where.empty() ? "" : ", ") + std::string("interface ") + i;
    for (const auto& p : reach.peers) where += (where.empty() ? "" : ", ") + std::string("peer ") + p;
    if (where.empty()) where = "Cyclone's defaults (any interface, multicast)";
    w.push_back("link.shared_clock: true, but the DDS configuration reaches other hosts (" + where +
                "): CLOCK_MONOTONIC is per host (its zero is the host's boot) and PTP (linuxptp) synchronises "
                "CLOCK_REALTIME/CLOCK_TAI, not it, so another host's stamps would be taken as this host's. "
                "Set shared_clock: false: the clock probes then date remote stamps within half a round trip "
                "(drivers/dds/README.md, Clocks).");
  }
  if (l.shared_clock && (l.subscribe_obstacles || l.subscribe_skeletons)) {
    w.push_back(std::string("link.shared_clock: true with a remote sensor node (link.") +
                (l.subscribe_obstacles ? "subscribe_obstacles" : "subscribe_skeletons") +
                "): correct only if the node runs on this host (same kernel); a node on its own PC needs "
                "shared_clock: false.");
  }
  if (!l.shared_clock && l.subscribe_external_skeletons) {
    w.push_back("link.subscribe_external_skeletons without link.shared_clock: an external tracker that does not "
                "answer cellguard's clock probes is stamped on receipt, so its network and pipeline delay is "
                "hidden from watchdog.external_skeleton.max_age_ms (its one-way delay shows as -1 in the "
                "diagnostics).");
  }
  return w;
}

}  // namespace cellguard::app
