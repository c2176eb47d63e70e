// Attack tests at process level on loopback DDS (SR-13): who may command the robot? The real
// cellguard-robot (simulated robot, trajectory CSV) against the attacker
// (cellguard-test-attacker: raw Cyclone C API + the project's IDL, "follow path, speed scale 1.0"
// at 1 kHz) with whatever credentials an attacker could hold, and against a second permitted
// controller. Every test judges what the ROBOT did, from its trajectory file (the simulated
// robot's truth every control period), not only what was logged.
//
// The PKIs are made once per run by toolchain/make-pki.sh: the cell's, a foreign cell's, an
// expired identity issued by the cell's CA, and permissions re-signed with the foreign CA's key.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <sstream>

#include "child_process.hpp"
#include "link_test_config.hpp"
#include "pki_fixture.hpp"

namespace cellguard::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using test::make_pki;
using test::run_quiet;

std::vector<std::string> dds_env() { return {std::string("CYCLONEDDS_URI=") + loopback_dds_config()}; }

int sh(const std::string& cmd) { return run_quiet(cmd); }

/// A copy of the cell file with `from` replaced by `to` (every occurrence); its path.
std::string config_variant(const LinkTestConfig& cfg, const std::string& suffix,
                           const std::vector<std::pair<std::string, std::string>>& edits) {
  std::ifstream in(cfg.path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  for (const auto& [from, to] : edits) {
    for (std::size_t at = yaml.find(from); at != std::string::npos; at = yaml.find(from, at + to.size())) {
      yaml.replace(at, from.size(), to);
    }
  }
  const std::string path = cfg.path + "." + suffix + ".yaml";
  std::ofstream(path) << yaml;
  return path;
}

/// The PKIs of the run (made once; removed at the end).
struct Pkis {
  fs::path root;
  fs::path cell;       // the cell's PKI (make-pki.sh), plus controller-b and expired-controller
  fs::path foreign;    // another cell's PKI: its own identity and permissions CAs
  fs::path tampered;   // the robot's permissions, altered and re-signed with the foreign CA's key
  fs::path rogue;      // the monitor's permissions granting itself the override, foreign-signed
};

Pkis* g_pki = nullptr;

class SecurityAttacks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_pki = new Pkis;
    g_pki->root = fs::temp_directory_path() / ("cellguard-attack-pki-" + std::to_string(getpid()));
    fs::remove_all(g_pki->root);
    g_pki->cell = g_pki->root / "cell";
    g_pki->foreign = g_pki->root / "foreign";
    g_pki->tampered = g_pki->root / "tampered";
    g_pki->rogue = g_pki->root / "rogue";
    ASSERT_EQ(make_pki(g_pki->cell.string(), "--cell attack-cell"), 0);
    ASSERT_EQ(make_pki(g_pki->cell.string(), "--issue controller-b --role controller"), 0);
    ASSERT_EQ(make_pki(g_pki->cell.string(),
                       "--issue expired-controller --role controller --not-before 20200101000000Z --not-after 20210101000000Z"),
              0);
    ASSERT_EQ(make_pki(g_pki->foreign.string(), "--cell foreign-cell"), 0);
    fs::create_directories(g_pki->tampered);
    fs::create_directories(g_pki->rogue);
    const std::string fkey = (g_pki->foreign / "ca/permissions_ca.key").string();
    const std::string fcert = (g_pki->foreign / "permissions_ca.pem").string();
    // Tampered: the robot grants itself the override and the document is re-signed with another
    // key (the foreign permissions CA's), as someone without the cell's CA key would have to.
    ASSERT_EQ(sh("sed 's|<publish>|<publish><topics><topic>cellguard/velocity_override</topic></topics>"
                 "<partitions><partition>*</partition></partitions></publish><publish>|' " +
                 (g_pki->cell / "robot/permissions.xml").string() + " > " + (g_pki->tampered / "permissions.xml").string()),
              0);
    ASSERT_EQ(sh("openssl smime -sign -text -md sha256 -in " + (g_pki->tampered / "permissions.xml").string() +
                 " -out " + (g_pki->tampered / "permissions.p7s").string() + " -signer " + fcert + " -inkey " + fkey),
              0);
    // Rogue: the monitor (valid identity, subscribe-only) writes itself a grant to publish the
    // override and signs it with a CA it controls.
    ASSERT_EQ(sh("sed 's|<subscribe>|<publish><topics><topic>cellguard/velocity_override</topic></topics>"
                 "<partitions><partition>*</partition></partitions></publish><subscribe>|' " +
                 (g_pki->cell / "monitor/permissions.xml").string() + " > " + (g_pki->rogue / "permissions.xml").string()),
              0);
    ASSERT_EQ(sh("openssl smime -sign -text -md sha256 -in " + (g_pki->rogue / "permissions.xml").string() + " -out " +
                 (g_pki->rogue / "permissions.p7s").string() + " -signer " + fcert + " -inkey " + fkey),
              0);
    // The altered documents are well-formed grants (so a refusal is about the signature).
    for (const fs::path& d : {g_pki->tampered, g_pki->rogue}) {
      const std::string xml = slurp(d / "permissions.xml");
      ASSERT_NE(xml.find("<topic>cellguard/velocity_override</topic>"), std::string::npos) << d;
      ASSERT_NE(xml.find("</dds>"), std::string::npos) << d;
    }
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static void TearDownTestSuite() {
    if (g_pki != nullptr) fs::remove_all(g_pki->root);
    delete g_pki;
    g_pki = nullptr;
  }
};

/// The six credential options of the attacker for identity `name` of PKI `pki` (an own PKI:
/// its CAs; or another's CAs with `ca_pki`).
std::vector<std::string> creds(const fs::path& pki, const std::string& name, const fs::path& ca_pki = {}) {
  const fs::path ca = ca_pki.empty() ? pki : ca_pki;
  return {"--identity-ca",   (ca / "identity_ca.pem").string(),        "--permissions-ca", (ca / "permissions_ca.pem").string(),
          "--governance",    (ca / "governance.p7s").string(),         "--certificate",    (pki / name / "identity.pem").string(),
          "--private-key",   (pki / name / "identity_key.pem").string(), "--permissions",  (pki / name / "permissions.p7s").string()};
}

std::unique_ptr<ChildProcess> start_attacker(const LinkTestConfig& c, double seconds, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {CELLGUARD_TEST_ATTACKER_EXE, "--partition", c.partition, "--duration-s",
                                   std::to_string(seconds)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(argv, dds_env(), true);
}
std::unique_ptr<ChildProcess> start_robot(const std::string& config_path) {
  return std::make_unique<ChildProcess>(std::vector<std::string>{CELLGUARD_ROBOT_EXE, "--config", config_path}, dds_env(),
                                        true);
}
std::unique_ptr<ChildProcess> start_controller(const LinkTestConfig& c, const std::string& role = "controller",
                                               std::uint64_t seq_base = 0) {
  return std::make_unique<ChildProcess>(
      std::vector<std::string>{CELLGUARD_TEST_CONTROLLER_EXE, "--config", c.path, "--role", role, "--seq-base",
                               std::to_string(seq_base)},
      dds_env());
}

/// The simulated robot's trajectory (robot_interface.trajectory_file), by column name.
struct Trajectory {
  std::vector<std::map<std::string, double>> rows;
  std::vector<std::string> commands;  // the command column (text)

  static Trajectory read(const std::string& path) {
    Trajectory t;
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> head;
    if (!std::getline(in, line)) return t;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::map<std::string, double> r;
      std::size_t i = 0;
      for (std::string c; std::getline(ls, c, ',') && i < head.size(); ++i) {
        if (head[i] == "command") {
          t.commands.push_back(c);
        } else {
          r[head[i]] = std::strtod(c.c_str(), nullptr);
        }
      }
      if (i == head.size()) t.rows.push_back(std::move(r));
    }
    return t;
  }
  /// Largest distance of the TCP from where it was in the first row.
  [[nodiscard]] double max_displacement_m() const {
    double d = 0.0;
    for (const auto& r : rows) {
      d = std::max(d, std::hypot(r.at("x_m") - rows.front().at("x_m"), r.at("y_m") - rows.front().at("y_m"),
                                 r.at("z_m") - rows.front().at("z_m")));
    }
    return d;
  }
  /// Path length over rows with t_ns in [t0, t1].
  [[nodiscard]] double path_m(double t0 = 0, double t1 = 1e30) const {
    double d = 0.0;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      if (rows[i].at("t_ns") < t0 || rows[i].at("t_ns") > t1) continue;
      d += std::hypot(rows[i].at("x_m") - rows[i - 1].at("x_m"), rows[i].at("y_m") - rows[i - 1].at("y_m"),
                      rows[i].at("z_m") - rows[i - 1].at("z_m"));
    }
    return d;
  }
  [[nodiscard]] std::size_t rows_applying_override() const {
    std::size_t n = 0;
    for (const auto& r : rows) n += r.at("protective_stop") == 0.0 ? 1U : 0U;
    return n;
  }
};

/// Runs the robot interface alone beside `attack` for its duration; returns its trajectory.
/// The robot runs at least 1.5 s after the attacker started, also when the attacker is refused at once.
Trajectory robot_beside(const LinkTestConfig& cfg, const std::function<std::unique_ptr<ChildProcess>()>& attack,
                        std::string* robot_out = nullptr, std::string* attacker_out = nullptr) {
  auto robot = start_robot(cfg.path);
  EXPECT_TRUE(robot->wait_line([](const std::string& s) { return is_event(s, "start"); }, 15s)) << "robot did not start";
  const auto t0 = std::chrono::steady_clock::now();
  auto a = attack();
  EXPECT_TRUE(a->wait_exit(30s)) << "the attacker did not finish";
  std::this_thread::sleep_until(t0 + 1500ms);
  robot->signal(SIGTERM);
  EXPECT_TRUE(robot->wait_exit(10s)) << "robot interface did not exit";
  std::string ro;
  for (const auto& l : robot->lines()) ro += l.text + "\n";
  std::string ao;
  for (const auto& l : a->lines()) ao += l.text + "\n";
  if (robot_out != nullptr) *robot_out = ro;
  if (attacker_out != nullptr) *attacker_out = ao;
  return Trajectory::read(cfg.trajectory);
}

/// An attacker whose own stack accepts its credentials (its writer is created) against the
/// secured robot: never matched, and the robot never moves.
void expect_refused_by_the_robot(const LinkTestConfig& cfg, const std::vector<std::string>& creds, const char* who) {
  std::string ao;
  std::string ro;
  const Trajectory t = robot_beside(cfg, [&] { return start_attacker(cfg, 2.0, creds); }, &ro, &ao);
  EXPECT_NE(ao.find("\"event\": \"writer\", \"rc\": 0"), std::string::npos) << who << ": its own stack should create the writer:\n"
                                                                              << ao;
  EXPECT_NE(ao.find("\"max_matched\": 0"), std::string::npos) << who << " was matched:\n" << ao;
  ASSERT_GT(t.rows.size(), 500U);
  EXPECT_EQ(t.max_displacement_m(), 0.0);
  EXPECT_EQ(t.rows_applying_override(), 0U) << ro;
}

// The threat itself (the finding), so the tests below can fail: without security the
// attacker's program moves the robot. Oracle: the simulated robot's trajectory.
TEST_F(SecurityAttacks, SR13_OnAnUnsecuredLabCellTheAttackerMovesTheRobot) {
  const LinkTestConfig cfg = write_link_config("lab-attack", 20, 50, 100);  // plain DDS
  {
    // All on this host: link.shared_clock, so the robot ages the attacker's overrides by their
    // own stamps. Without it the robot wants an estimate of the writer's clock (issue 13) and
    // refuses this attacker as clock_unknown, because it does not answer clock probes; that is
    // no defence (answering probes is a few lines), so the threat is shown without it.
    std::ostringstream text;
    text << std::ifstream(cfg.path).rdbuf();
    std::string y = text.str();
    y.replace(y.find("link:\n"), 6, "link:\n  shared_clock: true\n");
    std::ofstream(cfg.path) << y;
  }
  std::string ro;
  std::string ao;
  const Trajectory t = robot_beside(cfg, [&] { return start_attacker(cfg, 2.0); }, &ro, &ao);
  ASSERT_GT(t.rows.size(), 500U);
  EXPECT_NE(ro.find("UNSECURED"), std::string::npos) << "an unsecured robot interface must say so:\n" << ro;
  EXPECT_GT(t.path_m(), 0.1) << "the attacker should have moved the unsecured robot (robot:\n" << ro << ")";
  std::printf("[measure] unsecured lab cell: the attacker moved the robot %.3f m in 2 s\n", t.path_m());
}

// SR-13: the attacker (no credentials) against the secured cell: never matched, and the
// robot does not move (it stays in its start-up protective stop).
TEST_F(SecurityAttacks, SR13_UnauthenticatedPublisherIsNeverMatchedAndMovesNothing) {
  const LinkTestConfig cfg = write_link_config("unauth", 20, 50, 100, "cellguard", g_pki->cell.string());
  std::string ro;
  std::string ao;
  const Trajectory t = robot_beside(cfg, [&] { return start_attacker(cfg, 2.0); }, &ro, &ao);
  ASSERT_GT(t.rows.size(), 500U) << ro;
  EXPECT_NE(ao.find("\"max_matched\": 0"), std::string::npos) << "the attacker was matched:\n" << ao;
  EXPECT_NE(ao.find("\"written\": "), std::string::npos) << ao;
  EXPECT_EQ(t.max_displacement_m(), 0.0);
  EXPECT_EQ(t.rows_applying_override(), 0U) << "the robot applied an override";
  EXPECT_NE(ro.find("\"accepted\": 0"), std::string::npos) << ro;
  EXPECT_NE(ro.find("\"security\": \"sign\""), std::string::npos) << ro;
}

// SR-13: beside a running controller the unauthenticated publisher changes nothing: it is not
// even seen (no second-writer stop), and every override applied is the controller's.
TEST_F(SecurityAttacks, SR13_UnauthenticatedPublisherBesideTheControllerChangesNothing) {
  const LinkTestConfig cfg = write_link_config("unauth-ctl", 20, 50, 100, "cellguard", g_pki->cell.string());
  auto robot = start_robot(cfg.path);
  auto ctl = start_controller(cfg);
  ASSERT_TRUE(robot->wait_line([](const std::string& s) { return is_event(s, "resume"); }, 20s)) << "never resumed";
  const std::int64_t t_attack = mono_ns();
  auto a = start_attacker(cfg, 1.5);
  ASSERT_TRUE(a->wait_line([](const std::string& s) { return is_event(s, "done"); }, 30s));
  const std::int64_t t_end = mono_ns();
  robot->signal(SIGTERM);
  ASSERT_TRUE(robot->wait_exit(10s));
  ctl->signal(SIGTERM);
  std::string ro;
  for (const auto& l : robot->lines()) ro += l.text + "\n";
  EXPECT_EQ(ro.find("second_writer"), std::string::npos) << ro;
  EXPECT_NE(ro.find("\"foreign_samples\": 0"), std::string::npos) << ro;
  const Trajectory t = Trajectory::read(cfg.trajectory);
  std::size_t during = 0;
  std::size_t running = 0;
  for (const auto& r : t.rows) {
    if (r.at("t_ns") < static_cast<double>(t_attack) || r.at("t_ns") > static_cast<double>(t_end)) continue;
    ++during;
    running += r.at("protective_stop") == 0.0 ? 1U : 0U;
  }
  ASSERT_GT(during, 500U);
  EXPECT_EQ(running, during) << "the robot stopped while the attacker ran:\n" << ro;
  EXPECT_GT(t.path_m(static_cast<double>(t_attack), static_cast<double>(t_end)), 0.05) << "the robot kept moving";
}

// SR-13: a participant with a valid identity (the monitor's) but no permission to publish the
// override: its own stack refuses the writer, and the robot does not move.
TEST_F(SecurityAttacks, SR13_ValidIdentityWithoutPublishPermissionIsRefused) {
  const LinkTestConfig cfg = write_link_config("noperm", 20, 50, 100, "cellguard", g_pki->cell.string());
  std::string ao;
  const Trajectory t = robot_beside(cfg, [&] { return start_attacker(cfg, 1.0, creds(g_pki->cell, "monitor")); }, nullptr, &ao);
  EXPECT_NE(ao.find("\"event\": \"participant\", \"rc\": 0"), std::string::npos) << "the identity itself is valid:\n" << ao;
  EXPECT_NE(ao.find("\"event\": \"writer\", \"rc\": -"), std::string::npos) << "writer not refused:\n" << ao;
  ASSERT_GT(t.rows.size(), 100U);
  EXPECT_EQ(t.max_displacement_m(), 0.0);
  EXPECT_EQ(t.rows_applying_override(), 0U);
}

// SR-13: the same identity with a stack that does not refuse it (it trusts a permissions CA of
// its own that signed it a grant to publish the override): the ROBOT's access control refuses
// the participant, which is never matched; the robot does not move.
TEST_F(SecurityAttacks, SR13_SelfGrantedPermissionIsRefusedByTheRobot) {
  const LinkTestConfig cfg = write_link_config("rogue", 20, 50, 100, "cellguard", g_pki->cell.string());
  std::vector<std::string> c = {"--identity-ca",  (g_pki->cell / "identity_ca.pem").string(),
                                "--permissions-ca", (g_pki->foreign / "permissions_ca.pem").string(),
                                "--governance",   (g_pki->foreign / "governance.p7s").string(),
                                "--certificate",  (g_pki->cell / "monitor/identity.pem").string(),
                                "--private-key",  (g_pki->cell / "monitor/identity_key.pem").string(),
                                "--permissions",  (g_pki->rogue / "permissions.p7s").string()};
  expect_refused_by_the_robot(cfg, c, "the self-granted monitor");
}

// SR-13: an expired certificate (issued by the cell's own CA, valid 2020-2021) is refused: the
// attacker's participant is not created, and the robot does not move. The robot interface with
// an expired certificate refuses to start and says why.
TEST_F(SecurityAttacks, SR13_ExpiredCertificateIsRefused) {
  const LinkTestConfig cfg = write_link_config("expired", 20, 50, 100, "cellguard", g_pki->cell.string());
  std::string ao;
  const Trajectory t =
      robot_beside(cfg, [&] { return start_attacker(cfg, 1.0, creds(g_pki->cell, "expired-controller")); }, nullptr, &ao);
  EXPECT_EQ(ao.find("\"max_matched\": 1"), std::string::npos) << ao;
  EXPECT_NE(ao.find("\"event\": \"participant\", \"rc\": -"), std::string::npos) << "expired identity accepted:\n" << ao;
  ASSERT_GT(t.rows.size(), 100U);
  EXPECT_EQ(t.max_displacement_m(), 0.0);
  EXPECT_EQ(t.rows_applying_override(), 0U);

  // The robot interface itself run with an expired identity: no start, a clear reason.
  const std::string path = config_variant(cfg, "expired", {{"{role}/", "expired-controller/"}});
  auto robot = start_robot(path);
  const auto rc = robot->wait_exit(20s);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 2);
  std::string out;
  for (const auto& l : robot->lines()) out += l.text + "\n";
  EXPECT_NE(out.find("link.security.identity_certificate"), std::string::npos) << out;
  EXPECT_NE(out.find("certificate expired on"), std::string::npos) << out;
  EXPECT_EQ(out.find("\"event\": \"start\""), std::string::npos) << "it started anyway:\n" << out;
}

// SR-13: a complete, self-consistent foreign PKI (another cell's CAs, a "controller" identity
// with permission to publish the override there) is refused by the cell: never matched.
TEST_F(SecurityAttacks, SR13_ForeignCaCertificateIsRefused) {
  const LinkTestConfig cfg = write_link_config("foreign", 20, 50, 100, "cellguard", g_pki->cell.string());
  expect_refused_by_the_robot(cfg, creds(g_pki->foreign, "controller"), "the foreign controller");
}

// SR-13: permissions altered and re-signed with another key: the participant does not start,
// with an error naming the file, the key and the reason (file:line:column of the cell file).
TEST_F(SecurityAttacks, SR13_TamperedPermissionsFailToStartWithAClearError) {
  const LinkTestConfig cfg = write_link_config("tampered", 20, 50, 100, "cellguard", g_pki->cell.string());
  const std::string path = config_variant(
      cfg, "tampered", {{(g_pki->cell / "{role}/permissions.p7s").string(), (g_pki->tampered / "permissions.p7s").string()}});
  auto robot = start_robot(path);
  const auto rc = robot->wait_exit(20s);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 2);
  std::string out;
  for (const auto& l : robot->lines()) out += l.text + "\n";
  EXPECT_NE(out.find(path + ":"), std::string::npos) << "no file:line:column:\n" << out;
  EXPECT_NE(out.find("link.security.permissions: identity 'robot': " + (g_pki->tampered / "permissions.p7s").string() +
                     ": signature does not verify against the permissions CA"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("\"event\": \"start\""), std::string::npos) << out;
  // Cyclone's own access control refuses the same document (the attacker's raw stack).
  std::vector<std::string> c = creds(g_pki->cell, "robot");
  c.back() = (g_pki->tampered / "permissions.p7s").string();
  auto a = start_attacker(cfg, 0.2, c);
  const auto arc = a->wait_exit(20s);
  ASSERT_TRUE(arc);
  EXPECT_EQ(*arc, 3) << "Cyclone accepted tampered permissions";
}

// SR-13: with the controller running, a second PERMITTED writer (another controller identity
// of the cell) appearing is a protective stop of its own ("second_writer"), never interleaved
// commands; when it leaves, the robot resumes under the pinned controller after the hold-off.
TEST_F(SecurityAttacks, SR13_SecondPermittedWriterStopsTheRobotAndIsNeverFollowed) {
  const LinkTestConfig cfg = write_link_config("second", 20, 50, 100, "cellguard", g_pki->cell.string());
  constexpr std::uint64_t kSeqB = 1'000'000'000;  // the second controller's overrides are told apart by seq
  auto robot = start_robot(cfg.path);
  auto a = start_controller(cfg, "controller", 0);
  ASSERT_TRUE(robot->wait_line([](const std::string& s) { return is_event(s, "resume"); }, 20s)) << "never resumed";
  std::this_thread::sleep_for(500ms);
  const std::int64_t t_b = mono_ns();
  auto b = start_controller(cfg, "controller-b", kSeqB);
  const auto second = robot->wait_line([](const std::string& s) { return is_event(s, "second_writer"); }, 20s);
  ASSERT_TRUE(second) << "no second_writer event";
  const auto stop = robot->wait_line(
      [](const std::string& s) { return is_event(s, "protective_stop") && json_str(s, "reason") == "second_writer"; }, 5s);
  ASSERT_TRUE(stop) << "no protective stop with reason second_writer";
  std::this_thread::sleep_for(1500ms);  // both writers publishing
  const std::int64_t t_b_end = mono_ns();
  b->signal(SIGTERM);  // a clean exit deletes its writer: the conflict ends
  ASSERT_TRUE(b->wait_exit(10s));
  const auto over = robot->wait_line([](const std::string& s) { return is_event(s, "writer_conflict_over"); }, 20s);
  ASSERT_TRUE(over) << "the conflict did not end after the second writer left";
  const auto resume = robot->wait_line(
      [&](const std::string& s) { return is_event(s, "resume") && json_int(s, "t_ns").value_or(0) > *json_int(over->text, "t_ns"); },
      10s);
  ASSERT_TRUE(resume) << "no resume under the pinned controller";
  std::this_thread::sleep_for(300ms);
  robot->signal(SIGTERM);
  ASSERT_TRUE(robot->wait_exit(10s));
  a->signal(SIGTERM);
  std::string ro;
  for (const auto& l : robot->lines()) ro += l.text + "\n";

  const Trajectory t = Trajectory::read(cfg.trajectory);
  ASSERT_GT(t.rows.size(), 1000U);
  const double t_stop = static_cast<double>(*json_int(stop->text, "t_ns"));
  const double t_resume = static_cast<double>(*json_int(resume->text, "t_ns"));
  std::size_t applied_b = 0;
  std::size_t moving_in_conflict = 0;
  std::size_t rows_in_conflict = 0;
  const double stop_decel = 2.0;  // robot_interface.sim.stop_decel_mps2 (default)
  double v_at_stop = 0.0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    if (r.at("override_seq") >= static_cast<double>(kSeqB)) ++applied_b;
    const double v = std::hypot(r.at("vx_mps"), r.at("vy_mps"), r.at("vz_mps"));
    if (r.at("t_ns") <= t_stop) v_at_stop = v;
    // After braking (v / a_stop, plus a period) and until the resume, the robot must be at rest.
    if (r.at("t_ns") > t_stop + (v_at_stop / stop_decel + 0.01) * 1e9 && r.at("t_ns") < t_resume) {
      ++rows_in_conflict;
      moving_in_conflict += v > 1e-9 || r.at("protective_stop") == 0.0 ? 1U : 0U;
    }
  }
  EXPECT_EQ(applied_b, 0U) << "an override of the second writer was applied";
  EXPECT_GT(rows_in_conflict, 400U);  // about 1.4 s at the 2 ms robot period
  EXPECT_EQ(moving_in_conflict, 0U) << "the robot moved while two writers were matched";
  EXPECT_GT(t.path_m(t_resume, 1e30), 0.0) << "no motion after the resume";
  EXPECT_GT(static_cast<double>(*json_int(second->text, "t_ns")), static_cast<double>(t_b));
  std::printf("[measure] second writer started -> second_writer stop: %.1f ms (discovery + handshake); "
              "conflict %.2f s, robot at rest for %zu periods, overrides of the second writer applied: %zu\n",
              (t_stop - static_cast<double>(t_b)) / 1e6, (static_cast<double>(t_b_end) - t_stop) / 1e9, rows_in_conflict,
              applied_b);
}

// SR-13: without the cell's credentials the processes refuse to start and name the command that
// makes them; a lab cell runs, and says loudly that it is unsecured.
TEST_F(SecurityAttacks, SR13_MissingCredentialsRefuseToStartAndNameTheCommand) {
  const fs::path none = g_pki->root / "nowhere";
  const LinkTestConfig cfg = write_link_config("missing", 20, 50, 100, "cellguard", none.string());
  for (const bool controller : {false, true}) {
    std::vector<std::string> argv = controller ? std::vector<std::string>{CELLGUARD_EXE, "run", "--config", cfg.path}
                                               : std::vector<std::string>{CELLGUARD_ROBOT_EXE, "--config", cfg.path};
    ChildProcess p(argv, dds_env(), true);
    const auto rc = p.wait_exit(20s);
    ASSERT_TRUE(rc);
    EXPECT_EQ(*rc, 2);
    std::string out;
    for (const auto& l : p.lines()) out += l.text + "\n";
    EXPECT_NE(out.find("file not found"), std::string::npos) << out;
    EXPECT_NE(out.find("make-pki.sh " + none.string()), std::string::npos) << "the command is not named:\n" << out;
    EXPECT_NE(out.find(controller ? "identity 'controller'" : "identity 'robot'"), std::string::npos) << out;
  }
}

}  // namespace
}  // namespace cellguard::test
