// DDS Security credential checks (SR-13): every problem a cell's files can have is named, with
// the key of the file at fault, before Cyclone sees them. The PKI is made by make-pki.sh; the
// faults are made from it with openssl (re-signing, altering, a foreign CA).
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/security.hpp"
#include "pki_fixture.hpp"

namespace cellguard::link {
namespace {

namespace fs = std::filesystem;

using test::make_pki;
using test::run_quiet;

fs::path g_root;

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_root = fs::temp_directory_path() / ("cellguard-security-unit-" + std::to_string(getpid()));
    fs::remove_all(g_root);
    ASSERT_EQ(make_pki((g_root / "cell").string(), "--cell unit-cell"), 0);
    ASSERT_EQ(make_pki((g_root / "foreign").string(), "--cell other"), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(g_root); }

  static SecurityParams cell(const std::string& pki = "cell") {
    SecurityParams p;
    const fs::path d = g_root / pki;
    p.identity_ca = (d / "identity_ca.pem").string();
    p.permissions_ca = (d / "permissions_ca.pem").string();
    p.governance = (d / "governance.p7s").string();
    p.identity_certificate = (d / "{role}/identity.pem").string();
    p.private_key = (d / "{role}/identity_key.pem").string();
    p.permissions = (d / "{role}/permissions.p7s").string();
    return p;
  }
  static std::int64_t now() { return static_cast<std::int64_t>(std::time(nullptr)); }
  static std::string all(const std::vector<CredentialProblem>& v) {
    std::string s;
    for (const auto& e : v) s += e.field + ": " + e.reason + "\n";
    return s;
  }
  /// A copy of the cell's PKI to damage.
  static fs::path copy(const std::string& name) {
    const fs::path d = g_root / name;
    fs::remove_all(d);
    fs::copy(g_root / "cell", d, fs::copy_options::recursive);
    return d;
  }
};

TEST_F(Security, EveryIdentityOfAFreshPkiIsValid) {
  for (const char* role : {"controller", "robot", "camera-node", "kinect-node", "tracker", "monitor", "hil-rig"}) {
    const auto v = check_credentials(cell(), role, now());
    EXPECT_TRUE(v.empty()) << role << ":\n" << all(v);
  }
  SecurityParams enc = cell();
  enc.governance = (g_root / "cell/governance_encrypt.p7s").string();
  enc.crypto = CryptoLevel::kEncrypt;
  EXPECT_TRUE(check_credentials(enc, "controller", now()).empty()) << all(check_credentials(enc, "controller", now()));
  SecurityParams off;
  off.enabled = false;
  off.identity_ca = "/nowhere";
  EXPECT_TRUE(check_credentials(off, "controller", now()).empty());
}

TEST_F(Security, MissingFilesAreNamedAtTheirKey) {
  SecurityParams p = cell();
  p.private_key = "/nonexistent/key.pem";
  const auto v = check_credentials(p, "robot", now());
  ASSERT_EQ(v.size(), 1U) << all(v);
  EXPECT_EQ(v[0].field, "link.security.private_key");
  EXPECT_NE(v[0].reason.find("/nonexistent/key.pem: file not found"), std::string::npos);
  const auto w = check_credentials(cell(), "nobody", now());  // an identity the PKI does not have
  EXPECT_GE(w.size(), 3U) << all(w);
  EXPECT_NE(all(w).find("nobody/identity.pem: file not found"), std::string::npos);
}

TEST_F(Security, ExpiredAndNotYetValidCertificatesAreRefused) {
  const std::int64_t far_future = now() + 40LL * 365 * 86400;  // beyond the 10-year CAs
  const auto v = check_credentials(cell(), "robot", far_future);
  const std::string s = all(v);
  EXPECT_NE(s.find("link.security.identity_ca: "), std::string::npos) << s;
  EXPECT_NE(s.find("link.security.identity_certificate: "), std::string::npos) << s;
  EXPECT_NE(s.find("certificate expired on"), std::string::npos) << s;
  const auto w = check_credentials(cell(), "robot", now() - 86400);
  EXPECT_NE(all(w).find("certificate not valid before"), std::string::npos) << all(w);
  // An identity issued expired by the cell's own CA.
  const fs::path d = copy("expired");
  ASSERT_EQ(make_pki(d.string(), "--issue old --role robot --not-before 20200101000000Z --not-after 20210101000000Z"), 0);
  SecurityParams p = cell("expired");
  const auto x = check_credentials(p, "old", now());
  EXPECT_NE(all(x).find("link.security.identity_certificate: "), std::string::npos) << all(x);
  EXPECT_NE(all(x).find("expired on Jan  1 00:00:00 2021 GMT"), std::string::npos) << all(x);
  EXPECT_NE(all(x).find("link.security.permissions: "), std::string::npos) << "the grant expired too:\n" << all(x);
}

TEST_F(Security, ACertificateOfAnotherCaIsRefused) {
  SecurityParams p = cell();
  p.identity_certificate = (g_root / "foreign/{role}/identity.pem").string();
  p.private_key = (g_root / "foreign/{role}/identity_key.pem").string();
  const auto v = check_credentials(p, "controller", now());
  EXPECT_NE(all(v).find("not issued by the cell's identity CA"), std::string::npos) << all(v);
}

TEST_F(Security, AKeyOfAnotherIdentityOrReadableByOthersIsRefused) {
  SecurityParams p = cell();
  p.private_key = (g_root / "cell/robot/identity_key.pem").string();
  const auto v = check_credentials(p, "controller", now());
  EXPECT_NE(all(v).find("does not belong to the identity certificate"), std::string::npos) << all(v);
  const fs::path d = copy("open-key");
  ASSERT_EQ(::chmod((d / "robot/identity_key.pem").c_str(), 0644), 0);
  const auto w = check_credentials(cell("open-key"), "robot", now());
  EXPECT_NE(all(w).find("readable by others or writable by its group (mode 0644)"), std::string::npos) << all(w);
  ASSERT_EQ(::chmod((d / "robot/identity_key.pem").c_str(), 0640), 0);  // root:cellguard 0640: fine
  EXPECT_TRUE(check_credentials(cell("open-key"), "robot", now()).empty()) << all(check_credentials(cell("open-key"), "robot", now()));
}

TEST_F(Security, GovernanceAndPermissionsSignedWithAnotherKeyOrAlteredAreRefused) {
  const fs::path d = copy("resigned");
  const std::string fk = (g_root / "foreign/ca/permissions_ca.key").string();
  const std::string fc = (g_root / "foreign/permissions_ca.pem").string();
  ASSERT_EQ(run_quiet("openssl smime -sign -text -md sha256 -in " + (d / "governance.xml").string() + " -out " +
               (d / "governance.p7s").string() + " -signer " + fc + " -inkey " + fk),
            0);
  ASSERT_EQ(run_quiet("openssl smime -sign -text -md sha256 -in " + (d / "robot/permissions.xml").string() + " -out " +
               (d / "robot/permissions.p7s").string() + " -signer " + fc + " -inkey " + fk),
            0);
  const auto v = check_credentials(cell("resigned"), "robot", now());
  const std::string s = all(v);
  EXPECT_NE(s.find("link.security.governance: "), std::string::npos) << s;
  EXPECT_NE(s.find("link.security.permissions: "), std::string::npos) << s;
  EXPECT_NE(s.find("signature does not verify against the permissions CA"), std::string::npos) << s;
  // Altered after signing: one character of the signed text changed (SIGN -> NONE somewhere).
  const fs::path a = copy("altered");
  ASSERT_EQ(run_quiet("sed -i '0,/<rtps_protection_kind>NONE/s//<rtps_protection_kind>SIGN/' " + (a / "governance.p7s").string()), 0);
  const auto w = check_credentials(cell("altered"), "robot", now());
  EXPECT_NE(all(w).find("link.security.governance: "), std::string::npos) << all(w);
  // Not S/MIME at all.
  SecurityParams p = cell();
  p.permissions = (g_root / "cell/robot/permissions.xml").string();
  EXPECT_NE(all(check_credentials(p, "robot", now())).find("not an S/MIME signed document"), std::string::npos);
}

TEST_F(Security, CryptoLevelMustMatchTheGovernance) {
  SecurityParams p = cell();
  p.crypto = CryptoLevel::kEncrypt;  // but governance.p7s only signs
  EXPECT_NE(all(check_credentials(p, "robot", now())).find("does not encrypt every topic"), std::string::npos);
  p = cell();
  p.governance = (g_root / "cell/governance_encrypt.p7s").string();  // crypto: sign
  EXPECT_NE(all(check_credentials(p, "robot", now())).find("not SIGN for every topic"), std::string::npos);
}

TEST_F(Security, PermissionsWithoutAGrantForTheCertificateAreRefused) {
  SecurityParams p = cell();
  p.permissions = (g_root / "cell/controller/permissions.p7s").string();  // the controller's grant
  const auto v = check_credentials(p, "robot", now());
  EXPECT_NE(all(v).find("no grant for the certificate's subject /O=cellguard/OU=unit-cell/CN=robot"), std::string::npos)
      << all(v);
}

TEST(SecurityDocuments, GovernanceSummary) {
  const std::string ok = R"(<dds><domain_access_rules><domain_rule>
    <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
    <enable_join_access_control>true</enable_join_access_control>
    <topic_access_rules><topic_rule><topic_expression>*</topic_expression>
      <enable_read_access_control>true</enable_read_access_control>
      <enable_write_access_control>TRUE</enable_write_access_control>
      <metadata_protection_kind>SIGN</metadata_protection_kind>
      <data_protection_kind>ENCRYPT</data_protection_kind></topic_rule></topic_access_rules>
    </domain_rule></domain_access_rules></dds>)";
  const GovernanceSummary g = summarize_governance(ok);
  EXPECT_TRUE(g.parsed);
  EXPECT_FALSE(g.allows_unauthenticated);
  EXPECT_TRUE(g.join_access_control);
  EXPECT_TRUE(g.all_topics_protected);
  EXPECT_TRUE(g.encrypts);
  EXPECT_FALSE(g.signs_only);
  std::string open = ok;
  open.replace(open.find("<allow_unauthenticated_participants>false"), 41, "<allow_unauthenticated_participants>true");
  EXPECT_TRUE(summarize_governance(open).allows_unauthenticated);
  std::string unprotected = ok;
  unprotected.replace(unprotected.find("ENCRYPT"), 7, "NONE");
  EXPECT_FALSE(summarize_governance(unprotected).all_topics_protected);
  // A rule hidden in a comment does not count; malformed text is not parsed.
  EXPECT_FALSE(summarize_governance("<!-- <domain_rule></domain_rule> -->").parsed);
  EXPECT_FALSE(summarize_governance("<domain_rule><topic_rule>").parsed);
  EXPECT_FALSE(summarize_governance("").parsed);
}

TEST(SecurityDocuments, GrantLookupFollowsThePluginsSubjectRule) {
  const std::string xml = R"(<dds><permissions>
    <grant name="a"><subject_name>CN=robot,OU=cell,O=cellguard</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2030-06-30T12:00:00</not_after></validity></grant>
    <grant name="b"><subject_name>CN=monitor,OU=cell,O=cellguard</subject_name>
      <validity><not_before>2020-01-01T00:00:00Z</not_before><not_after>bad</not_after></validity></grant>
  </permissions></dds>)";
  const GrantSummary a = find_grant(xml, "/O=cellguard/OU=cell/CN=robot");
  ASSERT_TRUE(a.found);
  EXPECT_EQ(a.name, "a");
  EXPECT_TRUE(a.validity_parsed);
  EXPECT_EQ(a.not_before_unix_s, 1577836800);
  EXPECT_EQ(a.not_after_unix_s, 1909051200);  // date -u -d 2030-06-30T12:00:00Z +%s
  EXPECT_FALSE(find_grant(xml, "/O=cellguard/OU=other/CN=robot").found);
  EXPECT_FALSE(find_grant(xml, "/O=cellguard/OU=cell/CN=rob").found);
  const GrantSummary b = find_grant(xml, "CN=monitor,O=cellguard");
  ASSERT_TRUE(b.found);
  EXPECT_FALSE(b.validity_parsed);
  EXPECT_FALSE(find_grant("", "CN=x").found);
  EXPECT_FALSE(find_grant(xml, "").found);
}

TEST(SecurityDocuments, RolePlaceholderAndPkiCommand) {
  SecurityParams p;
  p.identity_ca = "/etc/cellguard/security/identity_ca.pem";
  p.identity_certificate = "/etc/cellguard/security/{role}/identity.pem";
  p.permissions = "/x/{role}/{role}.p7s";
  const SecurityFiles f = resolve_files(p, "robot");
  EXPECT_EQ(f.identity_certificate, "/etc/cellguard/security/robot/identity.pem");
  EXPECT_EQ(f.permissions, "/x/robot/robot.p7s");
  EXPECT_EQ(f.identity_ca, "/etc/cellguard/security/identity_ca.pem");
  EXPECT_NE(make_pki_command(p).find("make-pki.sh /etc/cellguard/security"), std::string::npos) << make_pki_command(p);
  EXPECT_NE(security_summary(SecurityParams{false}).find("UNSECURED"), std::string::npos);
}

}  // namespace
}  // namespace cellguard::link

namespace cellguard::link {
namespace {

// Cyclone 0.10.2's access-control plugin keeps ONE permission set per domain in a process
// (ACCESS_CONTROL_USE_ONE_PERMISSION in its source): a second participant of the same domain
// gets the first one's permissions whatever its own document says. The HIL rig's link relay
// therefore puts its two identities on two domains (hil/app/relay.hpp), where each participant
// writes what its own permissions allow and is refused what they do not. If a Cyclone update
// changes the first half, this test says so.
TEST_F(Security, OnePermissionSetPerDomainInAProcessSoTwoIdentitiesNeedTwoDomains) {
  LinkParams p;
  p.partition = "unit-two-ids-" + std::to_string(getpid());
  p.dds_config =
      "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
      "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20"
      "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";
  p.security = cell();
  auto writer = [](Participant& part, Topic t) {
    const QosPtr q = make_qos(t, Role::kWriter, part.params());
    return dds_create_writer(part.publisher(), part.topic(t), q.get(), nullptr);
  };
  LinkParams c = p;
  c.domain_id = 7;
  c.security.role = "controller";
  LinkParams same = c;
  same.security.role = "robot";
  LinkParams other = same;
  other.domain_id = 8;
  Participant pc(c);
  {
    Participant pr(same);  // same domain: the controller's permissions apply to it
    EXPECT_EQ(writer(pr, Topic::kRobotState), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
    EXPECT_GT(writer(pr, Topic::kVelocityOverride), 0);
  }
  Participant po(other);  // another domain: its own (robot) permissions
  EXPECT_GT(writer(po, Topic::kRobotState), 0);
  EXPECT_EQ(writer(po, Topic::kVelocityOverride), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
  EXPECT_GT(writer(pc, Topic::kVelocityOverride), 0);
  EXPECT_EQ(writer(pc, Topic::kRobotState), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
}

}  // namespace
}  // namespace cellguard::link
