#include "cellguard/link/dds_xml.hpp"

namespace cellguard::link {

namespace {

// Interface and host names, IPv4/IPv6 literals: letters, digits and . - _ : % only.
bool plain_name(const std::string& s) {
  if (s.empty() || s.size() > 253) return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '-' || c == '_' || c == ':' || c == '%';
    if (!ok) return false;
  }
  return true;
}

bool is_address(const std::string& s) {
  // A literal address (digits and dots, or an IPv6 literal) selects the interface by address.
  bool digits_dots = true;
  for (const char c : s) digits_dots = digits_dots && ((c >= '0' && c <= '9') || c == '.');
  return digits_dots || s.find(':') != std::string::npos;
}

}  // namespace

std::string unicast_dds_xml(const UnicastXml& x) {
  if (!plain_name(x.interface) || x.peers.empty()) return {};
  if (x.max_auto_participant_index < 0 || x.max_auto_participant_index > 120) return {};
  std::string xml = "<General><Interfaces><NetworkInterface ";
  xml += is_address(x.interface) ? "address=\"" : "name=\"";
  xml += x.interface + "\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>";
  xml += "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>";
  xml += std::to_string(x.max_auto_participant_index) + "</MaxAutoParticipantIndex><Peers>";
  for (const std::string& p : x.peers) {
    if (!plain_name(p)) return {};
    xml += "<Peer address=\"" + p + "\"/>";
  }
  xml += "</Peers></Discovery>";
  return xml;
}

std::string loopback_dds_xml() { return unicast_dds_xml(UnicastXml{}); }

}  // namespace cellguard::link
