#include "cellguard/link/security.hpp"

#include <dds/dds.h>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>

#ifndef CELLGUARD_DDS_SECURITY_PLUGIN_DIR
#define CELLGUARD_DDS_SECURITY_PLUGIN_DIR ""
#endif
#ifndef CELLGUARD_MAKE_PKI_COMMAND
#define CELLGUARD_MAKE_PKI_COMMAND "toolchain/make-pki.sh"
#endif

namespace cellguard::link {

core::Status validate(const SecurityParams& p) noexcept {
  using core::Status;
  using core::StatusCode;
  if (!p.enabled) return Status::success();
  const std::pair<const std::string*, const char*> files[] = {
      {&p.identity_ca, "link.security.identity_ca"},
      {&p.permissions_ca, "link.security.permissions_ca"},
      {&p.governance, "link.security.governance"},
      {&p.identity_certificate, "link.security.identity_certificate"},
      {&p.private_key, "link.security.private_key"},
      {&p.permissions, "link.security.permissions"},
  };
  for (const auto& [path, field] : files) {
    if (path->empty()) return Status::error(StatusCode::kOutOfRange, field, "must name a file when link.security.enabled is true");
  }
  return Status::success();
}

const char* to_string(CryptoLevel c) noexcept { return core::enum_name(kCryptoLevelNames, c); }

namespace {

std::string replace_role(const std::string& path, std::string_view role) {
  std::string out = path;
  constexpr std::string_view kRole = "{role}";
  for (std::size_t at = out.find(kRole); at != std::string::npos; at = out.find(kRole, at + role.size())) {
    out.replace(at, kRole.size(), role);
  }
  return out;
}

// ---- OpenSSL handles --------------------------------------------------------------------------

struct BioFree {
  void operator()(BIO* b) const noexcept { BIO_free_all(b); }
};
struct X509Free {
  void operator()(X509* x) const noexcept { X509_free(x); }
};
struct PkeyFree {
  void operator()(EVP_PKEY* k) const noexcept { EVP_PKEY_free(k); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const noexcept { X509_STORE_free(s); }
};
struct StoreCtxFree {
  void operator()(X509_STORE_CTX* s) const noexcept { X509_STORE_CTX_free(s); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const noexcept { PKCS7_free(p); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;
using X509Ptr = std::unique_ptr<X509, X509Free>;
using PkeyPtr = std::unique_ptr<EVP_PKEY, PkeyFree>;
using StorePtr = std::unique_ptr<X509_STORE, StoreFree>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, StoreCtxFree>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Pkcs7Free>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

std::string asn1_time_text(const ASN1_TIME* t) {
  BioPtr b(BIO_new(BIO_s_mem()));
  if (!b || ASN1_TIME_print(b.get(), t) != 1) return "?";
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n > 0 ? n : 0));
}

/// Opens a file for reading, or says why not.
BioPtr open_file(const std::string& path, std::string& why) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    why = "file not found";
    return nullptr;
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    why = "not a regular file";
    return nullptr;
  }
  BioPtr b(BIO_new_file(path.c_str(), "rb"));
  if (!b) {
    why = std::string("cannot be read: ") + std::strerror(errno);
    ERR_clear_error();
  }
  return b;
}

struct Checker {
  std::int64_t now;
  std::vector<CredentialProblem>& out;

  void problem(const char* key, const std::string& file, const std::string& why) {
    out.push_back({std::string("link.security.") + key, file + ": " + why});
  }

  /// A PEM certificate within its validity at `now`.
  X509Ptr certificate(const char* key, const std::string& file) {
    std::string why;
    BioPtr b = open_file(file, why);
    if (!b) {
      problem(key, file, why);
      return nullptr;
    }
    X509Ptr c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
    if (!c) {
      ERR_clear_error();
      problem(key, file, "not a PEM X.509 certificate");
      return nullptr;
    }
    auto t = static_cast<time_t>(now);
    if (X509_cmp_time(X509_get0_notBefore(c.get()), &t) > 0) {
      problem(key, file, "certificate not valid before " + asn1_time_text(X509_get0_notBefore(c.get())));
    } else if (X509_cmp_time(X509_get0_notAfter(c.get()), &t) < 0) {
      problem(key, file, "certificate expired on " + asn1_time_text(X509_get0_notAfter(c.get())) +
                             " (issue a new one: make-pki.sh DIR --issue NAME --role ROLE)");
    }
    return c;
  }

  /// A store that trusts exactly `ca`, verifying at `now`.
  [[nodiscard]] StorePtr store_of(X509* ca) const {
    StorePtr s(X509_STORE_new());
    if (!s || X509_STORE_add_cert(s.get(), ca) != 1) return nullptr;
    X509_VERIFY_PARAM* vp = X509_STORE_get0_param(s.get());
    X509_VERIFY_PARAM_set_time(vp, static_cast<time_t>(now));
    return s;
  }

  /// S/MIME signed by the CA; returns the signed content (empty on failure).
  std::string signed_text(const char* key, const std::string& file, X509* ca, const char* ca_file) {
    std::string why;
    BioPtr b = open_file(file, why);
    if (!b) {
      problem(key, file, why);
      return {};
    }
    BIO* content_raw = nullptr;
    Pkcs7Ptr p7(SMIME_read_PKCS7(b.get(), &content_raw));
    BioPtr content(content_raw);
    if (!p7) {
      ERR_clear_error();
      problem(key, file, "not an S/MIME signed document (sign it with the permissions CA: make-pki.sh)");
      return {};
    }
    if (ca == nullptr) return {};  // the CA's own problem is reported at its key
    StorePtr st = store_of(ca);
    BioPtr text(BIO_new(BIO_s_mem()));
    if (!st || !text) {
      problem(key, file, "out of memory");
      return {};
    }
    if (PKCS7_verify(p7.get(), nullptr, st.get(), content.get(), text.get(), PKCS7_TEXT) != 1) {
      const std::string detail = openssl_error();
      problem(key, file,
              std::string("signature does not verify against the permissions CA ") + ca_file +
                  " (signed with another key, or altered after signing): " + detail);
      return {};
    }
    char* data = nullptr;
    const long n = BIO_get_mem_data(text.get(), &data);
    return std::string(data, static_cast<std::size_t>(n > 0 ? n : 0));
  }
};

// ---- XML scanning (documents are small; only the elements cellguard relies on) ---------------

std::string strip_comments(std::string_view xml) {
  std::string out;
  out.reserve(xml.size());
  std::size_t i = 0;
  while (i < xml.size()) {
    const std::size_t c = xml.find("<!--", i);
    if (c == std::string_view::npos) {
      out.append(xml.substr(i));
      break;
    }
    out.append(xml.substr(i, c - i));
    const std::size_t e = xml.find("-->", c + 4);
    if (e == std::string_view::npos) break;  // unterminated comment: the rest is comment
    i = e + 3;
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.remove_suffix(1);
  return s;
}

/// One element: the attributes of its opening tag and its inner text.
struct Element {
  std::string_view attributes;
  std::string_view inner;
};

/// Every <tag ...>...</tag> in xml (not nested in itself), in order.
std::vector<Element> find_elements(std::string_view xml, std::string_view tag) {
  std::vector<Element> out;
  // Built by append: GCC 12 warns (-Wrestrict, a false positive) on "</" + std::string(tag).
  std::string open;
  open.append("<").append(tag);
  std::string close;
  close.append("</").append(tag).append(">");
  std::size_t i = 0;
  while (true) {
    const std::size_t s = xml.find(open, i);
    if (s == std::string_view::npos) break;
    const std::size_t after = s + open.size();
    if (after >= xml.size()) break;
    const char next = xml[after];
    if (next != '>' && next != ' ' && next != '\t' && next != '\n' && next != '\r' && next != '/') {
      i = after;  // a longer tag name with the same prefix
      continue;
    }
    const std::size_t gt = xml.find('>', after);
    if (gt == std::string_view::npos) break;
    if (xml[gt - 1] == '/') {  // <tag/>: empty
      out.push_back({xml.substr(after, gt - 1 - after), {}});
      i = gt + 1;
      continue;
    }
    const std::size_t e = xml.find(close, gt + 1);
    if (e == std::string_view::npos) break;
    out.push_back({xml.substr(after, gt - after), xml.substr(gt + 1, e - gt - 1)});
    i = e + close.size();
  }
  return out;
}

std::vector<std::string_view> elements(std::string_view xml, std::string_view tag) {
  std::vector<std::string_view> out;
  for (const Element& e : find_elements(xml, tag)) out.push_back(e.inner);
  return out;
}

/// Value of attribute `name` in an opening tag's attribute text (double quotes).
std::string attribute(std::string_view attrs, std::string_view name) {
  const std::string key = std::string(name) + "=\"";
  const std::size_t q = attrs.find(key);
  if (q == std::string_view::npos) return {};
  const std::size_t qe = attrs.find('"', q + key.size());
  if (qe == std::string_view::npos) return {};
  return std::string(attrs.substr(q + key.size(), qe - q - key.size()));
}

std::string_view first(std::string_view xml, std::string_view tag) {
  const auto v = elements(xml, tag);
  return v.empty() ? std::string_view{} : trim(v.front());
}

bool is_true(std::string_view v) { return v == "true" || v == "TRUE" || v == "True" || v == "1"; }

/// "2026-12-17T22:25:35" (optionally with fraction and Z) -> seconds since the epoch, UTC.
bool parse_datetime(std::string_view s, std::int64_t& out) {
  if (s.size() < 19) return false;
  auto num = [&s](std::size_t at, std::size_t n, int& v) {
    v = 0;
    for (std::size_t k = at; k < at + n; ++k) {
      if (std::isdigit(static_cast<unsigned char>(s[k])) == 0) return false;
      v = v * 10 + (s[k] - '0');
    }
    return true;
  };
  int y = 0;
  int mo = 0;
  int d = 0;
  int h = 0;
  int mi = 0;
  int se = 0;
  if (!num(0, 4, y) || s[4] != '-' || !num(5, 2, mo) || s[7] != '-' || !num(8, 2, d) || s[10] != 'T' ||
      !num(11, 2, h) || s[13] != ':' || !num(14, 2, mi) || s[16] != ':' || !num(17, 2, se)) {
    return false;
  }
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || se > 60) return false;
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = se;
  out = static_cast<std::int64_t>(timegm(&tm));
  return true;
}

/// "CN=a,OU=b" or "/O=x/CN=a" -> (key, value) pairs.
std::vector<std::pair<std::string, std::string>> dn_attributes(std::string_view dn) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  while (i <= dn.size()) {
    std::size_t e = dn.find_first_of(",/|", i);
    if (e == std::string_view::npos) e = dn.size();
    const std::string_view tok = trim(dn.substr(i, e - i));
    if (!tok.empty()) {
      const std::size_t eq = tok.find('=');
      if (eq == std::string_view::npos) {
        out.emplace_back(std::string(tok), std::string());
      } else {
        out.emplace_back(std::string(trim(tok.substr(0, eq))), std::string(trim(tok.substr(eq + 1))));
      }
    }
    i = e + 1;
  }
  return out;
}

std::string subject_of(X509* c) {
  char buf[512];
  const char* s = X509_NAME_oneline(X509_get_subject_name(c), buf, sizeof buf);
  return s == nullptr ? std::string() : std::string(s);
}

std::string utc_text(std::int64_t t) {
  const auto tt = static_cast<time_t>(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

}  // namespace

SecurityFiles resolve_files(const SecurityParams& p, std::string_view role) {
  return SecurityFiles{replace_role(p.identity_ca, role),          replace_role(p.permissions_ca, role),
                       replace_role(p.governance, role),           replace_role(p.identity_certificate, role),
                       replace_role(p.private_key, role),          replace_role(p.permissions, role)};
}

GovernanceSummary summarize_governance(std::string_view xml_in) noexcept {
  GovernanceSummary g;
  try {
    const std::string xml = strip_comments(xml_in);
    const auto rules = elements(xml, "domain_rule");
    if (rules.empty()) return g;
    g.parsed = true;
    g.allows_unauthenticated = false;
    g.join_access_control = true;
    bool any_topic = false;
    bool all_protected = true;
    bool all_encrypt = true;
    bool all_sign = true;
    for (const std::string_view r : rules) {
      if (is_true(first(r, "allow_unauthenticated_participants"))) g.allows_unauthenticated = true;
      if (!is_true(first(r, "enable_join_access_control"))) g.join_access_control = false;
      for (const std::string_view t : elements(r, "topic_rule")) {
        any_topic = true;
        const std::string_view data = first(t, "data_protection_kind");
        const std::string_view meta = first(t, "metadata_protection_kind");
        const bool protects = is_true(first(t, "enable_read_access_control")) &&
                              is_true(first(t, "enable_write_access_control")) && (data == "SIGN" || data == "ENCRYPT") &&
                              !meta.empty() && meta != "NONE";
        if (!protects) all_protected = false;
        if (data != "ENCRYPT") all_encrypt = false;
        if (data != "SIGN") all_sign = false;
      }
    }
    g.all_topics_protected = any_topic && all_protected;
    g.encrypts = any_topic && all_encrypt;
    g.signs_only = any_topic && all_sign;
  } catch (...) {
    g = GovernanceSummary{};
  }
  return g;
}

GrantSummary find_grant(std::string_view permissions_xml, std::string_view subject) noexcept {
  GrantSummary out;
  try {
    const std::string xml = strip_comments(permissions_xml);
    const auto want = dn_attributes(subject);
    if (want.empty()) return out;
    for (const Element& el : find_elements(xml, "grant")) {
      const std::string_view g = el.inner;
      const std::string name = attribute(el.attributes, "name");
      const auto have = dn_attributes(first(g, "subject_name"));
      bool match = true;
      for (const auto& [k, v] : want) {
        bool seen = false;
        for (const auto& [hk, hv] : have) {
          if (hk == k && hv == v) seen = true;
        }
        if (!seen) match = false;
      }
      if (!match) continue;
      out.found = true;
      out.name = name;
      std::int64_t nb = 0;
      std::int64_t na = 0;
      const std::string_view validity = first(g, "validity");
      out.validity_parsed = parse_datetime(first(validity, "not_before"), nb) && parse_datetime(first(validity, "not_after"), na);
      out.not_before_unix_s = nb;
      out.not_after_unix_s = na;
      return out;
    }
  } catch (...) {
    out = GrantSummary{};
  }
  return out;
}

std::vector<CredentialProblem> check_credentials(const SecurityParams& p, std::string_view role, std::int64_t now_unix_s) {
  std::vector<CredentialProblem> out;
  if (!p.enabled) return out;
  const SecurityFiles f = resolve_files(p, role);
  Checker ck{now_unix_s, out};

  X509Ptr id_ca = ck.certificate("identity_ca", f.identity_ca);
  X509Ptr perm_ca = ck.certificate("permissions_ca", f.permissions_ca);
  X509Ptr cert = ck.certificate("identity_certificate", f.identity_certificate);

  // The identity certificate must chain to the cell's identity CA.
  if (cert && id_ca) {
    StorePtr st = ck.store_of(id_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    if (st && ctx && X509_STORE_CTX_init(ctx.get(), st.get(), cert.get(), nullptr) == 1) {
      if (X509_verify_cert(ctx.get()) != 1) {
        const int err = X509_STORE_CTX_get_error(ctx.get());
        // Expiry is reported above with its date; here only a foreign issuer or a bad signature.
        if (err != X509_V_ERR_CERT_HAS_EXPIRED && err != X509_V_ERR_CERT_NOT_YET_VALID) {
          ck.problem("identity_certificate", f.identity_certificate,
                     std::string("not issued by the cell's identity CA ") + f.identity_ca + ": " +
                         X509_verify_cert_error_string(err));
        }
      }
    }
    ERR_clear_error();
  }

  // The private key: present, private, and the certificate's.
  {
    std::string why;
    BioPtr b = open_file(f.private_key, why);
    if (!b) {
      ck.problem("private_key", f.private_key, why);
    } else {
      // Others must not read it, nobody but the owner write it; the group may read (a service's
      // key root:cellguard 0640, as Debian keeps keys readable by the ssl-cert group).
      struct stat st{};
      if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 027) != 0) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 0777));
        ck.problem("private_key", f.private_key,
                   std::string("private key readable by others or writable by its group (mode ") + mode +
                       "): chmod 600 (or 640 with the service's group)");
      }
      PkeyPtr key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
      if (!key) {
        ERR_clear_error();
        ck.problem("private_key", f.private_key, "not a PEM private key (or protected by a password)");
      } else if (cert && X509_check_private_key(cert.get(), key.get()) != 1) {
        ERR_clear_error();
        ck.problem("private_key", f.private_key,
                   "does not belong to the identity certificate " + f.identity_certificate);
      }
    }
  }

  // Governance: signed by the permissions CA, closed to unauthenticated participants, and
  // protecting data as link.security.crypto says.
  const std::string gov = ck.signed_text("governance", f.governance, perm_ca.get(), f.permissions_ca.c_str());
  if (!gov.empty()) {
    const GovernanceSummary g = summarize_governance(gov);
    if (!g.parsed) {
      ck.problem("governance", f.governance, "no <domain_rule> in the signed document");
    } else {
      if (g.allows_unauthenticated) {
        ck.problem("governance", f.governance, "allows unauthenticated participants (allow_unauthenticated_participants)");
      }
      if (!g.join_access_control) ck.problem("governance", f.governance, "join access control is not enabled");
      if (!g.all_topics_protected) {
        ck.problem("governance", f.governance,
                   "a topic rule lacks read/write access control or data/metadata protection");
      }
      if (p.crypto == CryptoLevel::kEncrypt && !g.encrypts) {
        ck.problem("governance", f.governance,
                   "link.security.crypto is encrypt but the governance does not encrypt every topic "
                   "(use governance_encrypt.p7s)");
      }
      if (p.crypto == CryptoLevel::kSign && !g.signs_only) {
        ck.problem("governance", f.governance,
                   "link.security.crypto is sign but the governance's data protection is not SIGN for every topic "
                   "(use governance.p7s, or set crypto: encrypt)");
      }
    }
  }

  // Permissions: signed by the permissions CA, with a grant for this certificate, valid now.
  const std::string perm = ck.signed_text("permissions", f.permissions, perm_ca.get(), f.permissions_ca.c_str());
  if (!perm.empty() && cert) {
    const std::string subject = subject_of(cert.get());
    const GrantSummary g = find_grant(perm, subject);
    if (!g.found) {
      ck.problem("permissions", f.permissions, "no grant for the certificate's subject " + subject);
    } else if (!g.validity_parsed) {
      ck.problem("permissions", f.permissions, "grant '" + g.name + "': validity not readable");
    } else if (now_unix_s < g.not_before_unix_s) {
      ck.problem("permissions", f.permissions, "grant '" + g.name + "' not valid before " + utc_text(g.not_before_unix_s));
    } else if (now_unix_s > g.not_after_unix_s) {
      ck.problem("permissions", f.permissions, "grant '" + g.name + "' expired on " + utc_text(g.not_after_unix_s));
    }
  }
  return out;
}

std::string make_pki_command(const SecurityParams& p) {
  std::filesystem::path dir = std::filesystem::path(p.identity_ca).parent_path();
  if (dir.empty()) dir = ".";
  // The build's script, or the one the Debian package installs (a packaged binary's build tree
  // is not on the host).
  std::string cmd = CELLGUARD_MAKE_PKI_COMMAND;
  std::error_code ec;
  constexpr const char* kInstalled = "/usr/share/cellguard/tools/make-pki.sh";
  if (!std::filesystem::exists(cmd, ec) && std::filesystem::exists(kInstalled, ec)) cmd = kInstalled;
  return cmd + " " + dir.string();
}

std::string security_summary(const SecurityParams& p) {
  if (!p.enabled) {
    return "WARNING: link.security.enabled is false: DDS runs UNSECURED. Any program on this network can "
           "command the robot and spoof the safety state. Lab use only; a real cell runs secured "
           "(config/cell.yaml with its PKI).";
  }
  return std::string("DDS Security on (") + to_string(p.crypto) + "), identity '" + p.role + "' (" +
         resolve_files(p, p.role).identity_certificate + ")";
}

std::string security_plugin_dir() {
  if (const char* env = std::getenv("CELLGUARD_DDS_SECURITY_PLUGIN_DIR"); env != nullptr && *env != '\0') return env;
  return CELLGUARD_DDS_SECURITY_PLUGIN_DIR;
}

void set_security_qos(dds_qos* qos, const SecurityFiles& f) {
  const std::string dir = security_plugin_dir();
  auto lib = [&dir](const char* name) { return dir.empty() ? std::string(name) : dir + "/lib" + name + ".so"; };
  auto uri = [](const std::string& path) {
    return "file:" + std::filesystem::absolute(std::filesystem::path(path)).lexically_normal().string();
  };
  dds_qset_prop(qos, "dds.sec.auth.library.path", lib("dds_security_auth").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.access.library.path", lib("dds_security_ac").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", lib("dds_security_crypto").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", uri(f.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", uri(f.identity_certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", uri(f.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", uri(f.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", uri(f.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", uri(f.permissions).c_str());
}

}  // namespace cellguard::link
