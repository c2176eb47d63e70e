#pragma once
// The `link.security` section of the cell YAML (SR-13): its file paths, and checking the
// credentials of the identities a process runs as (the keys are read by the parameter table,
// link::kSecurityTable). Internal to config/.
#include <string>

#include "cellguard/config/config.hpp"
#include "yaml_reader.hpp"

namespace cellguard::config::detail {

/// Makes the six file paths absolute against base_dir (the YAML file's folder).
void resolve_security_paths(link::SecurityParams& p, const std::string& base_dir);

/// Checks the credentials of every role in options (none when security is off), reporting each
/// problem at the key of the file at fault, and, when a file is missing, the command that makes
/// the cell's PKI.
void check_link_security(Context& ctx, const CellConfig& c, const LoadOptions& options);

}  // namespace cellguard::config::detail
