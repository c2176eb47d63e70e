#include "security_section.hpp"

#include <ctime>
#include <filesystem>
#include <set>

#include "cellguard/link/security.hpp"

namespace cellguard::config::detail {

namespace {

void absolute(std::string& path, const std::string& base_dir) {
  if (path.empty() || base_dir.empty()) return;
  const std::filesystem::path p(path);
  if (p.is_relative()) path = (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

}  // namespace

void resolve_security_paths(link::SecurityParams& p, const std::string& base_dir) {
  for (std::string* f : {&p.identity_ca, &p.permissions_ca, &p.governance, &p.identity_certificate, &p.private_key,
                         &p.permissions}) {
    absolute(*f, base_dir);
  }
}

void check_link_security(Context& ctx, const CellConfig& c, const LoadOptions& options) {
  const link::SecurityParams& p = c.link.security;
  if (!p.enabled || options.credential_roles.empty()) return;
  const std::int64_t now = options.now_unix_s != 0 ? options.now_unix_s : static_cast<std::int64_t>(std::time(nullptr));
  bool missing = false;
  std::set<std::string> seen;  // a file shared by the roles (the CAs, the governance) is reported once
  for (const std::string& role : options.credential_roles) {
    for (const link::CredentialProblem& e : link::check_credentials(p, role, now)) {
      if (!seen.insert(e.field + e.reason).second) continue;
      ctx.error(ctx.position_of(e.field), e.field, "identity '" + role + "': " + e.reason);
      if (e.reason.find("file not found") != std::string::npos) missing = true;
    }
  }
  if (missing) {
    ctx.error(ctx.position_of("link.security"), "link.security",
              "credentials missing: make the cell's PKI with: " + link::make_pki_command(p) +
                  " (or run a lab cell with link.security.enabled: false, unsecured)");
  }
}

}  // namespace cellguard::config::detail
