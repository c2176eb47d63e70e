// `cellguard audit` (issue 14) on inputs written here, whose verdict is known by construction:
// a SPEC with three requirements, CTest's test list and JUnit files, a HIL summary, budgets and
// their measurement. Every failure path of the verdict is provoked once: an untraced
// requirement, a failing test, a test that never ran, an unknown SR label, a failed scenario, an
// exceeded and an unmeasured budget, and a missing SPEC (a clear error, exit 2).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Dir {
  fs::path p;
  Dir() {
    static int n = 0;
    p = fs::temp_directory_path() / ("cellguard-audit-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~Dir() { fs::remove_all(p); }
  [[nodiscard]] std::string put(const std::string& name, const std::string& text) const {
    fs::create_directories((p / name).parent_path());
    std::ofstream(p / name) << text;
    return (p / name).string();
  }
};

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(const std::string& args, const Dir& d, std::string* out = nullptr, std::string* err = nullptr) {
  const std::string cmd = "cd '" + d.p.string() + "' && '" CELLGUARD_EXE "' audit " + args + " >out.txt 2>err.txt";
  const int rc = std::system(cmd.c_str());
  if (out != nullptr) *out = slurp(d.p / "out.txt");
  if (err != nullptr) *err = slurp(d.p / "err.txt");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

const char* kSpec =
    "# spec\n\n## 10. Requirements\n| ID | requirement |\n| --- | --- |\n"
    "| SR-01 | Stale input stops. |\n| SR-02 | Controller crash stops the robot. |\n| SR-03 | Separation kept. |\n";

std::string ctest_json(const std::vector<std::pair<std::string, std::vector<std::string>>>& tests) {
  json t = json::array();
  for (const auto& [name, labels] : tests) {
    t.push_back({{"name", name}, {"properties", json::array({{{"name", "LABELS"}, {"value", labels}}})}});
  }
  return json{{"kind", "ctestInfo"}, {"tests", t}}.dump();
}

std::string junit(const std::vector<std::pair<std::string, std::string>>& cases) {
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"x\" tests=\"" +
                  std::to_string(cases.size()) + "\">\n";
  for (const auto& [name, status] : cases) {
    x += "\t<testcase name=\"" + name + "\" classname=\"" + name + "\" time=\"0.5\" status=\"" + status + "\">\n";
    if (status == "fail") x += "\t\t<failure message=\"\"/>\n";
    x += "\t\t<system-out>a &lt;b&gt;</system-out>\n\t</testcase>\n";
  }
  return x + "</testsuite>\n";
}

std::string hil_summary(const std::string& verdict) {
  json r = {{"scenario", "stale_camera"}, {"file", "hil/scenarios/08_stale_camera.yaml"}, {"verdict", verdict},
            {"requirements", {"SR-01"}}, {"collisions", 0}, {"min_separation_m", 0.5}, {"reaction_ms", nullptr},
            {"e2e_latency_ms", {{"p99", 4.2}}}, {"stop_after_fault_ms", 101.2}, {"failed_checks", json::array()}};
  return json{{"results", {r}}, {"targets_text", "Targets: ...\n"}}.dump();
}

const char* kBudgets = "stages:\n  core_step: {budget: 1000, headroom: \"20 %\"}\n  dds_mapping: {budget: 500, headroom: \"20 %\"}\n";

std::string counts(long core, long mapping) {
  json s = {{"core_step", {{"instructions", core}, {"unit", "one step"}}}};
  if (mapping >= 0) s["dds_mapping"] = {{"instructions", mapping}, {"unit", "one tick"}};
  return json{{"stages", s}}.dump();
}

struct Inputs {
  std::string spec, tests, junit_a, junit_b, hil, budgets, counts;
};

std::string args(const Dir& d, const Inputs& in) {
  std::string a = "--out '" + (d.p / "report").string() + "' --spec '" + in.spec + "' --ctest-json '" + in.tests +
                  "' --junit release='" + in.junit_a + "'";
  if (!in.junit_b.empty()) a += " --junit asan='" + in.junit_b + "'";
  a += " --hil '" + fs::path(in.hil).parent_path().string() + "' --budgets '" + in.budgets + "' --instructions '" +
       in.counts + "'";
  return a;
}

Inputs good(const Dir& d) {
  Inputs in;
  in.spec = d.put("shared/SPEC.md", kSpec);
  in.tests = d.put("tests.json", ctest_json({{"t_watchdog", {"unit", "SR-01"}}, {"t_link", {"SR-02", "SR-01"}},
                                              {"t_ssm", {"SR-03"}}, {"t_tooling", {"lint"}}}));
  in.junit_a = d.put("junit-release.xml", junit({{"t_watchdog", "run"}, {"t_link", "run"}, {"t_ssm", "run"},
                                                {"t_tooling", "run"}}));
  in.junit_b = d.put("junit-asan.xml", junit({{"t_watchdog", "run"}, {"t_ssm", "run"}}));
  in.hil = d.put("hil/summary.json", hil_summary("pass"));
  in.budgets = d.put("budgets.yaml", kBudgets);
  in.counts = d.put("counts.json", counts(900, 400));
  return in;
}

json audit_json(const Dir& d) { return json::parse(slurp(d.p / "report" / "audit.json")); }

bool has_failure(const json& a, const std::string& kind, const std::string& subject) {
  for (const auto& f : a["failures"]) {
    if (f["kind"] == kind && f["subject"] == subject) return true;
  }
  return false;
}

TEST(AuditCli, EverythingTracedAndPassingIsAPassWithTheFullReport) {
  Dir d;
  std::string out;
  ASSERT_EQ(run(args(d, good(d)), d, &out), 0) << out << slurp(d.p / "err.txt");
  const json a = audit_json(d);
  EXPECT_EQ(a["verdict"], "pass");
  EXPECT_TRUE(a["failures"].empty()) << a["failures"].dump();
  ASSERT_EQ(a["requirements"].size(), 3U);
  EXPECT_EQ(a["requirements"][0]["id"], "SR-01");
  EXPECT_EQ(a["requirements"][0]["tests"].size(), 2U);
  EXPECT_EQ(a["requirements"][0]["scenarios"][0]["name"], "stale_camera");
  EXPECT_EQ(a["requirements"][1]["tests"][0]["runs"]["release"], "pass");
  // The tooling test traces nothing: a warning, not a failure.
  bool warned = false;
  for (const auto& w : a["warnings"]) warned = warned || (w["kind"] == "no_requirement" && w["subject"] == "t_tooling");
  EXPECT_TRUE(warned);
  // The embedded cell's fingerprint, versions of the linked libraries.
  EXPECT_EQ(a["config"]["sha256"].get<std::string>().size(), 64U);
  bool have_opencv = false;
  for (const auto& l : a["libraries"]) have_opencv = have_opencv || l["library"].get<std::string>().find("libopencv_core") == 0;
  EXPECT_TRUE(have_opencv) << a["libraries"].dump();
  const std::string html = slurp(d.p / "report" / "audit.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos) << "the page must be self-contained";
  EXPECT_NE(slurp(d.p / "report" / "audit.md").find("| **SR-03** Separation kept."), std::string::npos);
  EXPECT_TRUE(fs::exists(d.p / "report" / "plots" / "requirements.svg"));
}

TEST(AuditCli, OneBuildsResultsInTwoJUnitFilesCountOnceWithEveryTest) {
  // toolchain/test.sh runs a build's "cpu" tests in a pass of their own: two JUnit files, one build.
  Dir d;
  Inputs in = good(d);
  in.junit_a = d.put("junit-release-cpu.xml", junit({{"t_watchdog", "run"}, {"t_ssm", "run"}}));
  const std::string second = d.put("junit-release-rest.xml", junit({{"t_link", "run"}, {"t_tooling", "run"}}));
  std::string out;
  ASSERT_EQ(run(args(d, in) + " --junit release='" + second + "'", d, &out), 0) << out << slurp(d.p / "err.txt");
  const json a = audit_json(d);
  EXPECT_EQ(a["verdict"], "pass") << a["failures"].dump();
  EXPECT_EQ(a["builds"], json::array({"release", "asan"}));
  EXPECT_EQ(a["requirements"][1]["id"], "SR-02");
  EXPECT_EQ(a["requirements"][1]["tests"][0]["runs"]["release"], "pass");  // t_link: from the second file
  EXPECT_EQ(a["requirements"][2]["tests"][0]["runs"]["release"], "pass");  // t_ssm: from the first
  // A failure in either file fails the audit.
  Dir d2;
  Inputs in2 = good(d2);
  const std::string failing = d2.put("junit-release-rest.xml", junit({{"t_link", "fail"}}));
  EXPECT_EQ(run(args(d2, in2) + " --junit release='" + failing + "'", d2), 1);
  EXPECT_TRUE(has_failure(audit_json(d2), "failing", "t_link"));
}

TEST(AuditCli, EachFailurePathFailsTheAuditAndIsNamed) {
  {
    Dir d;  // SR-03 has no test
    Inputs in = good(d);
    in.tests = d.put("tests.json", ctest_json({{"t_watchdog", {"SR-01"}}, {"t_link", {"SR-02"}}}));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "untraced", "SR-03"));
    EXPECT_EQ(audit_json(d)["verdict"], "fail");
  }
  {
    Dir d;  // a test tracing SR-02 failed in one build
    Inputs in = good(d);
    in.junit_b = d.put("junit-asan.xml", junit({{"t_link", "fail"}}));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "failing", "t_link"));
  }
  {
    Dir d;  // SR-03's only test never ran
    Inputs in = good(d);
    in.junit_a = d.put("junit-release.xml", junit({{"t_watchdog", "run"}, {"t_link", "run"}}));
    in.junit_b = d.put("junit-asan.xml", junit({{"t_watchdog", "run"}}));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "not_run", "SR-03"));
  }
  {
    Dir d;  // a label naming no SPEC requirement
    Inputs in = good(d);
    in.tests = d.put("tests.json", ctest_json({{"t_watchdog", {"SR-01", "SR-42"}}, {"t_link", {"SR-02"}}, {"t_ssm", {"SR-03"}}}));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "unknown_requirement", "t_watchdog"));
  }
  {
    Dir d;  // a failed HIL scenario
    Inputs in = good(d);
    in.hil = d.put("hil/summary.json", hil_summary("fail"));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "hil", "stale_camera"));
  }
  {
    Dir d;  // budgets: exceeded, and unmeasured
    Inputs in = good(d);
    in.counts = d.put("counts.json", counts(1001, -1));
    EXPECT_EQ(run(args(d, in), d), 1);
    EXPECT_TRUE(has_failure(audit_json(d), "budget", "core_step"));
    EXPECT_TRUE(has_failure(audit_json(d), "budget", "dds_mapping"));
  }
}

TEST(AuditCli, BudgetsAloneForTheBudgetTest) {
  Dir d;
  const Inputs in = good(d);
  std::string out;
  EXPECT_EQ(run("--only budgets --budgets '" + in.budgets + "' --instructions '" + in.counts + "'", d, &out), 0);
  EXPECT_NE(out.find("core_step"), std::string::npos);
  EXPECT_NE(out.find("within"), std::string::npos);
  const std::string over = d.put("over.json", counts(1000, 501));
  std::string err;
  EXPECT_EQ(run("--only budgets --budgets '" + in.budgets + "' --instructions '" + over + "'", d, &out, &err), 1);
  EXPECT_NE(err.find("501 instructions exceed the budget of 500"), std::string::npos) << err;
}

TEST(AuditCli, MissingOrBadInputsAreClearErrors) {
  Dir d;
  Inputs in = good(d);
  std::string err;
  in.spec = (d.p / "nowhere" / "SPEC.md").string();
  EXPECT_EQ(run(args(d, in), d, nullptr, &err), 2);
  EXPECT_NE(err.find("SPEC.md not found"), std::string::npos) << err;
  EXPECT_NE(err.find("--spec"), std::string::npos) << err;
  in = good(d);
  in.junit_a = d.put("bad.xml", "not xml");
  EXPECT_EQ(run(args(d, in), d, nullptr, &err), 2);
  EXPECT_NE(err.find("not a JUnit file"), std::string::npos) << err;
  in = good(d);
  in.tests = d.put("bad.json", "{");
  EXPECT_EQ(run(args(d, in), d, nullptr, &err), 2);
  EXPECT_NE(err.find("not JSON"), std::string::npos) << err;
  EXPECT_EQ(run("--spec '" + good(d).spec + "'", d, nullptr, &err), 2);  // no --out
}

TEST(AuditCli, Sha256MatchesTheReferenceValue) {
  // The cell fingerprint against coreutils' sha256sum of the same bytes.
  Dir d;
  Inputs in = good(d);
  const std::string cell = d.put("cell.yaml",
                                 "cell: {name: audit-test}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
                                 "watchdog: {camera: {required: false}, kinect: {required: false}}\n");
  ASSERT_EQ(run(args(d, in) + " --config '" + cell + "'", d), 0);
  const int rc = std::system(("sha256sum '" + cell + "' | cut -c1-64 > '" + (d.p / "sum.txt").string() + "'").c_str());
  ASSERT_EQ(rc, 0);
  std::string want = slurp(d.p / "sum.txt");
  want.erase(want.find_last_not_of("\n ") + 1);
  EXPECT_EQ(audit_json(d)["config"]["sha256"], want);
  EXPECT_EQ(audit_json(d)["config"]["cell"], "audit-test");
}

}  // namespace
