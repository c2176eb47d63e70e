// `cellguard rt-check` on this machine and `cellguard run` in enforce mode (SR-16). The oracle
// for this host's kernel is read here independently (/sys/kernel/realtime, uname); the rest of
// the check logic is proven on fake trees (test_host_audit.cpp). Enforce mode must refuse before
// anything starts (exit 3, no evidence file, no DDS) and name every failed check.
#include <gtest/gtest.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code{-1};
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path scratch() {
  static int n = 0;
  const fs::path d = fs::temp_directory_path() / ("cellguard-rtcheck-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
  fs::create_directories(d);
  return d;
}

CliRun run(const std::string& args, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && '" CELLGUARD_EXE "' " + args + " >'" + (cwd / "out.txt").string() +
                          "' 2>'" + (cwd / "err.txt").string() + "'";
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(cwd / "out.txt");
  r.err = slurp(cwd / "err.txt");
  return r;
}

bool host_is_preempt_rt() {
  std::ifstream f("/sys/kernel/realtime");
  int v = 0;
  if (f >> v && v == 1) return true;
  utsname u{};
  return uname(&u) == 0 && std::string(u.version).find("PREEMPT_RT") != std::string::npos;
}

fs::path write_cell(const fs::path& dir, const std::string& mode, int cpu) {
  const fs::path p = dir / "cell.yaml";
  std::ofstream(p) << "cell: {name: rtcheck}\n"
                   << "loop: {realtime_mode: " << mode << ", cpu: " << cpu << "}\n"
                   << "evidence: {path: " << (dir / "evidence.json").string() << "}\n"
                   << "camera: {enabled: false}\nkinect: {enabled: false}\n"
                   << "watchdog: {camera: {required: false}, kinect: {required: false}}\n"
                   // a lab cell: these tests are about the real-time checks, not the link's security
                   << "link: {partition: rtcheck-" << ::getpid() << ", security: {enabled: false}}\n";
  return p;
}

TEST(RtCheckCli, JsonNamesEveryCheckAndTheKernelVerdictMatchesThisHost) {
  const fs::path d = scratch();
  const CliRun r = run("rt-check --json --config '" + write_cell(d, "permissive", -1).string() + "'", d);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["checks"].size(), 16U) << r.out;
  std::size_t fails = 0;
  for (const auto& c : j["checks"]) {
    const std::string s = c["status"];
    EXPECT_TRUE(s == "pass" || s == "fail" || s == "unknown") << c.dump();
    EXPECT_FALSE(c["why"].get<std::string>().empty()) << c.dump();
    if (s != "pass") {
      EXPECT_FALSE(c["fix"].get<std::string>().empty()) << c.dump();
    }
    if (s == "fail") ++fails;
    if (c["name"] == "preempt_rt") {
      EXPECT_EQ(s == "pass", host_is_preempt_rt()) << c.dump();
    }
    if (c["name"] == "loop_cpu") {
      EXPECT_EQ(s, "fail") << "loop.cpu is -1";
    }
  }
  EXPECT_EQ(j["fail"].get<std::size_t>(), fails);
  EXPECT_EQ(r.code, fails == 0 ? 0 : 1);
  EXPECT_EQ(j["passed"].get<bool>(), fails == 0);
}

TEST(RtCheckCli, EnforceModeRefusesOnThisHostNamingEachFailedCheckAndStartsNothing) {
  const fs::path d = scratch();
  const fs::path cell = write_cell(d, "enforce", 1);
  const CliRun audit = run("rt-check --json --config '" + cell.string() + "'", d);
  const nlohmann::json j = nlohmann::json::parse(audit.out);
  std::vector<std::string> failed;
  for (const auto& c : j["checks"]) {
    if (c["status"] == "fail") failed.push_back(c["name"]);
  }
  if (failed.empty()) GTEST_SKIP() << "this host passes every real-time check: nothing to refuse";
  const CliRun r = run("run --config '" + cell.string() + "' --duration-s 5", d);
  EXPECT_EQ(r.code, 3) << r.err;
  for (const auto& f : failed) {
    EXPECT_NE(r.err.find("real-time host check " + f + " failed"), std::string::npos) << f << "\n" << r.err;
  }
  EXPECT_NE(r.err.find("nothing started"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "evidence.json")) << "the runtime was started";
  EXPECT_EQ(r.err.find("running ("), std::string::npos) << r.err;
}

TEST(RtCheckCli, PermissiveModeRunsAndWarnsOnce) {
  const fs::path d = scratch();
  const CliRun r = run("run --config '" + write_cell(d, "permissive", -1).string() + "' --duration-s 0.3", d);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("loop.realtime_mode is permissive and the host fails the real-time checks"), std::string::npos)
      << r.err;
}

TEST(RtCheckCli, MeasureRunsTheLoopRunnerAndCyclictestSideBySide) {
  const fs::path d = scratch();
  const CliRun r = run("rt-check --json --measure 1 --config '" + write_cell(d, "permissive", -1).string() + "'", d);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("measure")) << r.out;
  const auto& m = j["measure"];
  ASSERT_TRUE(m["loop_runner"]["ok"].get<bool>()) << m.dump();
  ASSERT_TRUE(m["cyclictest"]["ok"].get<bool>()) << m.dump() << "\n(toolchain/setup.sh installs rt-tests)";
  // 1 s at 1 kHz, both at once: about 1000 wake-ups each (the VM may skip some).
  EXPECT_GT(m["loop_runner"]["samples"].get<std::uint64_t>(), 500U);
  EXPECT_GT(m["cyclictest"]["samples"].get<std::uint64_t>(), 500U);
  for (const char* who : {"loop_runner", "cyclictest"}) {
    const auto& l = m[who];
    EXPECT_LE(l["min_us"].get<double>(), l["p50_us"].get<double>()) << who;
    EXPECT_LE(l["p50_us"].get<double>(), l["p99_us"].get<double>()) << who;
    EXPECT_LE(l["p99_us"].get<double>(), l["max_us"].get<double>() + 1.0) << who;
  }
  EXPECT_NE(m["cyclictest_command"].get<std::string>().find("-i 1000"), std::string::npos);
  // A missing cyclictest is an error, not a silent half measurement.
  const CliRun missing = run("rt-check --measure 1 --cyclictest /nonexistent/cyclictest --config '" +
                              write_cell(d, "permissive", -1).string() + "'",
                          d);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("apt-get install rt-tests"), std::string::npos) << missing.out;
}

TEST(RtCheckCli, BadArgumentsAreRejected) {
  const fs::path d = scratch();
  EXPECT_EQ(run("rt-check --config /nonexistent.yaml", d).code, 2);
  EXPECT_EQ(run("rt-check --measure -1", d).code, 2);
}

}  // namespace
