#pragma once
// DDS Security set-up of a participant (SR-13): the credential check done before Cyclone sees
// them (so a missing, expired, foreign or tampered file is named with a reason a person can act
// on, instead of Cyclone's "validating local permissions failed"), and the participant QoS
// properties (dds.sec.*) that load the built-in authentication, access-control and
// cryptography plugins with this process's identity. Start-up code: allocates, never on a
// link thread's steady state.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cellguard/link/security_params.hpp"

struct dds_qos;  // Cyclone's dds_qos_t

namespace cellguard::link {

/// The six files with "{role}" replaced (paths as given, relative or absolute).
struct SecurityFiles {
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  std::string identity_certificate;
  std::string private_key;
  std::string permissions;
};

/// `p`'s paths for identity `role`.
[[nodiscard]] SecurityFiles resolve_files(const SecurityParams& p, std::string_view role);

/// One problem with a participant's credentials. field: the YAML key of the file at fault
/// ("link.security.identity_certificate"); reason: what is wrong, naming the file.
struct CredentialProblem {
  std::string field;
  std::string reason;
};

/// Checks the credentials of identity `role` at time now_unix_s (seconds since the epoch; a
/// parameter, so expiry is testable): every file present and readable, the private key not
/// readable by others nor writable by its group (0600, or 0640 with a service group); both CA certificates and the identity certificate within their
/// validity; the certificate issued by the identity CA and matching the private key; governance
/// and permissions S/MIME-signed by the permissions CA; the governance admitting no
/// unauthenticated participant and protecting data as `p.crypto` says; a grant in the
/// permissions for the certificate's subject, valid now. Empty: all good.
[[nodiscard]] std::vector<CredentialProblem> check_credentials(const SecurityParams& p, std::string_view role,
                                                               std::int64_t now_unix_s);

/// The folder the cell's PKI lives in (the identity CA's folder) and the command that makes it
/// ("toolchain/make-pki.sh /abs/security"), for the error a process prints when credentials are missing.
[[nodiscard]] std::string make_pki_command(const SecurityParams& p);

/// What a process says about its link at start-up: "DDS Security on (sign), identity
/// 'controller'", or, for a lab cell, a loud warning that the link runs UNSECURED.
[[nodiscard]] std::string security_summary(const SecurityParams& p);
/// True when the summary is the unsecured warning (processes print it on stderr, always).
[[nodiscard]] inline bool unsecured(const SecurityParams& p) noexcept { return !p.enabled; }

/// Adds the dds.sec.* properties (plugins, the six files as file: URIs) to a participant QoS.
void set_security_qos(dds_qos* qos, const SecurityFiles& files);

/// Folder of Cyclone's built-in security plugins used by set_security_qos (found at build time;
/// the environment variable CELLGUARD_DDS_SECURITY_PLUGIN_DIR overrides it).
[[nodiscard]] std::string security_plugin_dir();

// ---- the document checks, exposed for the fuzz targets and unit tests ----------------------

/// What the governance document says, as far as cellguard relies on it.
struct GovernanceSummary {
  bool parsed{false};                      ///< a <domain_rule> was found
  bool allows_unauthenticated{true};       ///< any rule with allow_unauthenticated_participants true
  bool join_access_control{false};         ///< every rule enables join access control
  bool all_topics_protected{false};        ///< every topic rule: read+write access control, data SIGN or ENCRYPT
  bool encrypts{false};                    ///< every topic rule's data protection is ENCRYPT
  bool signs_only{false};                  ///< every topic rule's data protection is SIGN
};
/// Reads the (verified) governance XML text. Never throws; malformed text gives parsed = false.
[[nodiscard]] GovernanceSummary summarize_governance(std::string_view xml) noexcept;

/// The grant of a permissions XML text for a subject (e.g. "/O=cellguard/OU=cell/CN=robot" as
/// OpenSSL prints it, or "CN=robot,OU=cell,O=cellguard"): found when every attribute of the
/// subject appears in the grant's subject_name with the same value (the built-in access control
/// plugin's rule). Validity as written (xsd:dateTime, UTC) converted to seconds since the epoch.
struct GrantSummary {
  bool found{false};
  std::string name;
  bool validity_parsed{false};
  std::int64_t not_before_unix_s{0};
  std::int64_t not_after_unix_s{0};
};
[[nodiscard]] GrantSummary find_grant(std::string_view permissions_xml, std::string_view subject) noexcept;

}  // namespace cellguard::link
