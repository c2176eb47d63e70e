// Fuzz target: the DDS Security documents as cellguard reads them after their signature was
// verified (link::summarize_governance, link::find_grant: comments, elements, attributes,
// subject names, xsd:dateTime validity). Input: the subject on the first line, then the XML.
// Property: never a crash; a grant's validity is reported only when both dates parsed.
#include "cellguard/link/security.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t nl = text.find('\n');
  const std::string subject = nl == std::string::npos ? text : text.substr(0, nl);
  const std::string xml = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  const cellguard::link::GovernanceSummary g = cellguard::link::summarize_governance(xml);
  if (!g.parsed) CELLGUARD_FUZZ_CHECK(!g.all_topics_protected && !g.encrypts && !g.signs_only);
  CELLGUARD_FUZZ_CHECK(!(g.encrypts && g.signs_only));
  const cellguard::link::GrantSummary a = cellguard::link::find_grant(xml, subject);
  if (!a.found) CELLGUARD_FUZZ_CHECK(!a.validity_parsed);
  (void)cellguard::link::summarize_governance(text);
  return 0;
}
