#pragma once
// Parameters of the link's DDS Security (SR-13), the `link.security` section of the cell YAML.
// Kept apart from params.hpp so the security set-up stays one unit (security.hpp/.cpp).
#include <cstdint>
#include <string>

#include "cellguard/core/param_table.hpp"
#include "cellguard/core/status.hpp"

namespace cellguard::link {

/// How the cell's topics are protected on the wire. Must match the signed governance document
/// (make-pki.sh writes governance.p7s for kSign and governance_encrypt.p7s for kEncrypt).
enum class CryptoLevel : std::uint8_t {
  kSign = 0,     ///< every sample and submessage authenticated (AES-GMAC), readable on the wire
  kEncrypt = 1,  ///< authenticated and encrypted (AES-GCM)
};

/// The six files of a participant's DDS Security configuration (OMG DDS Security 1.1, the
/// built-in plugins Debian's Cyclone DDS ships). Paths may hold "{role}", replaced by the
/// identity the process runs as (`role`), so one cell file serves every process of the cell.
/// The loader makes relative paths absolute against the YAML file's folder.
struct SecurityParams {
  /// Secure by default: a cell runs plain DDS only when its file says `enabled: false`.
  bool enabled{true};
  std::string identity_ca{"security/identity_ca.pem"};            ///< signs every identity certificate
  std::string permissions_ca{"security/permissions_ca.pem"};      ///< signs governance and permissions
  std::string governance{"security/governance.p7s"};              ///< S/MIME signed domain rules
  std::string identity_certificate{"security/{role}/identity.pem"};
  std::string private_key{"security/{role}/identity_key.pem"};
  std::string permissions{"security/{role}/permissions.p7s"};     ///< S/MIME signed grant of the identity
  CryptoLevel crypto{CryptoLevel::kSign};
  /// The identity this process runs as ("controller", "robot", "hil-rig", ...): set by the
  /// process, not read from the YAML. Empty with security enabled: the participant refuses.
  std::string role{};
};

inline constexpr core::EnumName kCryptoLevelNameList[] = {
    {static_cast<std::int64_t>(CryptoLevel::kSign), "sign"},
    {static_cast<std::int64_t>(CryptoLevel::kEncrypt), "encrypt"},
};
/// link.security.crypto's names.
inline constexpr core::EnumNames kCryptoLevelNames{kCryptoLevelNameList};

inline constexpr core::Param kSecurityRows[] = {
    core::flag<&SecurityParams::enabled>("link.security.enabled",
                                         "DDS Security (SR-13); false only in a lab cell: the link then runs UNSECURED"),
    core::text<&SecurityParams::identity_ca>("link.security.identity_ca", "identity CA certificate (PEM)"),
    core::text<&SecurityParams::permissions_ca>("link.security.permissions_ca",
                                                "permissions CA certificate (PEM): signs governance and permissions"),
    core::text<&SecurityParams::governance>("link.security.governance", "signed governance document (S/MIME)"),
    core::text<&SecurityParams::identity_certificate>("link.security.identity_certificate",
                                                      "this identity's certificate (PEM; {role} = the process's identity)"),
    core::text<&SecurityParams::private_key>("link.security.private_key",
                                             "this identity's private key (PEM, mode 0600 or 0640; {role})"),
    core::text<&SecurityParams::permissions>("link.security.permissions",
                                             "this identity's signed permissions document (S/MIME; {role})"),
    core::choice<&SecurityParams::crypto>("link.security.crypto", kCryptoLevelNames,
                                          "sign (AES-GMAC) or encrypt (AES-GCM); must match the governance"),
};
/// Every YAML key under link.security (paths relative to the YAML file's folder).
inline constexpr core::ParamTable kSecurityTable{kSecurityRows};

/// Range checks on their own (files are checked by check_credentials). field = YAML key path.
[[nodiscard]] core::Status validate(const SecurityParams& p) noexcept;

/// "sign" | "encrypt" (static storage).
[[nodiscard]] const char* to_string(CryptoLevel c) noexcept;

}  // namespace cellguard::link
