// The link.security section (SR-13 with SR-09): read strictly, paths resolved against the cell
// file, secure by default, and the credentials of the identities a process runs as checked at
// load with file:line:column of the key at fault (missing, unreadable, expired, tampered).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cellguard/config/config.hpp"
#include "pki_fixture.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

fs::path g_dir;  // a cell folder: cell files written here, the PKI in g_dir/security

class ConfigSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_dir = fs::temp_directory_path() / ("cellguard-config-security-" + std::to_string(getpid()));
    fs::remove_all(g_dir);
    fs::create_directories(g_dir);
    ASSERT_EQ(test::make_pki((g_dir / "security").string()), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(g_dir); }

  static std::string write(const std::string& name, const std::string& text) {
    const fs::path p = g_dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
  static std::string all(const LoadResult& r) {
    std::string s;
    for (const auto& e : r.errors) s += e.format() + "\n";
    return s;
  }
};

const char* kBase =
    "cell: {name: t}\n"                                                    // 1
    "camera: {enabled: false}\n"                                           // 2
    "kinect: {enabled: false}\n"                                           // 3
    "watchdog: {camera: {required: false}, kinect: {required: false}}\n";  // 4

LoadOptions roles(std::vector<std::string> r) {
  LoadOptions o;
  o.credential_roles = std::move(r);
  return o;
}

TEST_F(ConfigSecurity, SR13_SecureByDefaultWithThePkiBesideTheFile) {
  const std::string path = write("default.yaml", kBase);  // no link.security at all
  const LoadResult r = load_file(path, roles({"controller", "robot"}));
  ASSERT_TRUE(r.ok()) << all(r);
  const link::SecurityParams& s = r.config->link.security;
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.crypto, link::CryptoLevel::kSign);
  EXPECT_EQ(s.identity_ca, (g_dir / "security/identity_ca.pem").string());
  EXPECT_EQ(s.identity_certificate, (g_dir / "security/{role}/identity.pem").string());
  EXPECT_EQ(s.permissions, (g_dir / "security/{role}/permissions.p7s").string());
}

TEST_F(ConfigSecurity, SR13_TheShippedCellIsSecuredAndTheLabCellIsNot) {
  const std::string src = std::getenv("CELLGUARD_SOURCE_DIR") != nullptr ? std::getenv("CELLGUARD_SOURCE_DIR") : "";
  ASSERT_FALSE(src.empty());
  const LoadResult shipped = load_file(src + "/config/cell.yaml");
  ASSERT_TRUE(shipped.ok()) << all(shipped);
  EXPECT_TRUE(shipped.config->link.security.enabled);
  EXPECT_EQ(shipped.config->link.security.identity_ca,
            (fs::path(src) / "config/security/identity_ca.pem").lexically_normal().string());
  const LoadResult embedded = load_default();
  ASSERT_TRUE(embedded.ok()) << all(embedded);
  EXPECT_TRUE(embedded.config->link.security.enabled);
  EXPECT_EQ(embedded.config->link.security.identity_ca,
            (fs::path(default_config_dir()) / "security/identity_ca.pem").lexically_normal().string());
  const LoadResult lab = load_file(src + "/config/lab-unsecured.yaml", roles({"controller", "robot"}));
  ASSERT_TRUE(lab.ok()) << all(lab);
  EXPECT_FALSE(lab.config->link.security.enabled);
}

TEST_F(ConfigSecurity, SR09_SectionIsReadStrictly) {
  LoadResult r = load_file(write("typo.yaml", std::string(kBase) +
                                                  "link:\n"                  // 5
                                                  "  security:\n"            // 6
                                                  "    enabled: true\n"      // 7
                                                  "    crypto: aes\n"        // 8
                                                  "    governence: g.p7s\n"  // 9
                                                  ));
  ASSERT_FALSE(r.ok());
  const std::string s = all(r);
  EXPECT_NE(s.find("typo.yaml:8:13: link.security.crypto: "), std::string::npos) << s;
  EXPECT_NE(s.find("typo.yaml:9:5: link.security.governence: "), std::string::npos) << s;
  r = load_file(write("empty.yaml", std::string(kBase) + "link:\n  security:\n    permissions: \"\"\n"));
  EXPECT_NE(all(r).find("empty.yaml:7:18: link.security.permissions: must name a file"), std::string::npos) << all(r);
  r = load_file(write("domain.yaml", std::string(kBase) + "link:\n  domain_id: 231\n"));
  EXPECT_NE(all(r).find("domain.yaml:6:14: link.domain_id: must be in [0, 230] when link.security.enabled"),
            std::string::npos)
      << all(r);
  r = load_file(write("domain-lab.yaml", std::string(kBase) + "link:\n  domain_id: 231\n  security: {enabled: false}\n"));
  EXPECT_TRUE(r.ok()) << all(r);
}

TEST_F(ConfigSecurity, SR13_CredentialProblemsAreReportedAtTheirKey) {
  const std::string pki = (g_dir / "security").string();
  auto cell = [&pki](const std::string& cert, const std::string& perm, const std::string& crypto = "sign") {
    return std::string(kBase) +
           "link:\n"                                                          // 5
           "  security:\n"                                                    // 6
           "    identity_ca: " + pki + "/identity_ca.pem\n"                   // 7
           "    permissions_ca: " + pki + "/permissions_ca.pem\n"             // 8
           "    governance: " + pki + "/governance.p7s\n"                     // 9
           "    identity_certificate: " + cert + "\n"                         // 10
           "    private_key: " + pki + "/{role}/identity_key.pem\n"           // 11
           "    permissions: " + perm + "\n"                                  // 12
           "    crypto: " + crypto + "\n";                                    // 13
  };
  const std::string good_cert = pki + "/{role}/identity.pem";
  const std::string good_perm = pki + "/{role}/permissions.p7s";
  // Good: both identities.
  LoadResult r = load_file(write("good.yaml", cell(good_cert, good_perm)), roles({"controller", "robot"}));
  EXPECT_TRUE(r.ok()) << all(r);
  // Without roles the files are not looked at (tools that start no participant).
  r = load_file(write("unchecked.yaml", cell("/nowhere/{role}.pem", good_perm)));
  EXPECT_TRUE(r.ok()) << all(r);
  // Missing certificate: its key, and the command that makes the PKI.
  r = load_file(write("missing.yaml", cell("/nowhere/{role}.pem", good_perm)), roles({"robot"}));
  std::string s = all(r);
  EXPECT_NE(s.find("missing.yaml:10:27: link.security.identity_certificate: identity 'robot': /nowhere/robot.pem: "
                   "file not found"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("missing.yaml:7:5: link.security: credentials missing: make the cell's PKI with: "), std::string::npos)
      << s;
  EXPECT_NE(s.find("make-pki.sh " + pki), std::string::npos) << s;
  // Unreadable permissions (a directory).
  r = load_file(write("dir.yaml", cell(good_cert, pki)), roles({"controller"}));
  EXPECT_NE(all(r).find("dir.yaml:12:18: link.security.permissions: identity 'controller': " + pki + ": not a regular file"),
            std::string::npos)
      << all(r);
  // Expired: the check's clock 50 years on.
  LoadOptions later = roles({"controller"});
  later.now_unix_s = static_cast<std::int64_t>(std::time(nullptr)) + 50LL * 365 * 86400;
  r = load_file(write("expired.yaml", cell(good_cert, good_perm)), later);
  s = all(r);
  EXPECT_NE(s.find("expired.yaml:10:27: link.security.identity_certificate: identity 'controller': "), std::string::npos)
      << s;
  EXPECT_NE(s.find("certificate expired on"), std::string::npos) << s;
  // Another identity's permissions: no grant for this certificate.
  r = load_file(write("grant.yaml", cell(good_cert, pki + "/monitor/permissions.p7s")), roles({"controller"}));
  EXPECT_NE(all(r).find("grant.yaml:12:18: link.security.permissions: identity 'controller': "), std::string::npos)
      << all(r);
  EXPECT_NE(all(r).find("no grant for the certificate's subject"), std::string::npos) << all(r);
  // Crypto level that the governance does not implement.
  r = load_file(write("crypto.yaml", cell(good_cert, good_perm, "encrypt")), roles({"robot"}));
  EXPECT_NE(all(r).find("crypto.yaml:9:17: link.security.governance: "), std::string::npos) << all(r);
}

}  // namespace
}  // namespace cellguard::config
