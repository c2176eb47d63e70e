// The whole rig's no-orphan guarantee with the real processes: cellguard-hil runs a scenario
// (the real `cellguard run` controller and `cellguard-robot`), and is interrupted (SIGINT),
// terminated (SIGTERM) or killed (SIGKILL) mid-run. Afterwards none of its descendants may be
// alive, and none of its shared-memory segments may be left (after SIGKILL: until the next rig
// starts and sweeps them). The test is a child subreaper, so orphans would surface here.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellguard/hil/process.hpp"
#include "cellguard/rt/clock.hpp"

#ifndef CELLGUARD_HIL_EXE
#error "CELLGUARD_HIL_EXE must name the cellguard-hil executable"
#endif

namespace {

namespace fs = std::filesystem;
using cellguard::hil::ChildOptions;
using cellguard::hil::ChildProcess;
using cellguard::hil::descendants;
using cellguard::hil::process_alive;

std::string comm_of(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/comm");
  std::string s;
  std::getline(f, s);
  return s;
}

std::vector<std::string> segments_of(pid_t rig) {
  std::vector<std::string> out;
  const std::string prefix = "cellguard_hil_" + std::to_string(rig) + "_";
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0) out.push_back(n);
  }
  return out;
}

class HilRigOrphans : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
    ASSERT_NE(src, nullptr);
    src_ = src;
    dir_ = fs::temp_directory_path() / ("cellguard-hil-orphans-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "long.yaml") << "name: orphan_probe\nduration_s: 60\nkinect: skeleton\n"
                                         "robot: {start_m: [0.3, -0.5, 0.4], target_m: [0.3, 0.5, 0.4], repeat: true}\n"
                                         "expect: {hazard: none}\n";
  }
  void TearDown() override {
    while (waitpid(-1, nullptr, WNOHANG) > 0) {
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Starts the rig and waits until it runs the controller and the robot interface and has
  /// created its camera segment. Returns every descendant seen by then.
  /// True once the robot has applied an override outside its own stop: the controller is
  /// active and the scenario's timeline runs (not only the warm-up).
  bool scenario_running() const {
    std::ifstream f(dir_ / "out" / "orphan_probe" / "robot_trajectory.csv");
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::vector<std::string> cols;
      std::string c;
      std::istringstream in(line);
      while (std::getline(in, c, ',')) cols.push_back(c);
      if (cols.size() > 11 && cols[11] == "0") return true;
    }
    return false;
  }

  std::vector<pid_t> start_rig(ChildProcess& rig, bool wait_for_scenario) {
    ChildOptions o;
    o.argv = {CELLGUARD_HIL_EXE, "run", (dir_ / "long.yaml").string(), "--config", src_ + "/config/cell.yaml",
              "--out", (dir_ / "out").string(), "--no-plots", "--no-progress"};
    o.stdout_path = (dir_ / "rig.log").string();
    std::string err;
    EXPECT_TRUE(rig.start(o, err)) << err;
    std::vector<pid_t> seen;
    const std::int64_t end = cellguard::rt::monotonic_now_ns() + 60'000'000'000;
    bool controller = false;
    bool robot = false;
    while (cellguard::rt::monotonic_now_ns() < end && !(controller && robot && !segments_of(rig.pid()).empty())) {
      for (const pid_t p : descendants(rig.pid())) {
        if (std::find(seen.begin(), seen.end(), p) == seen.end()) seen.push_back(p);
        const std::string c = comm_of(p);
        controller = controller || c == "cellguard";
        robot = robot || c == "cellguard-robot";
      }
      if (!rig.running()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    while (wait_for_scenario && cellguard::rt::monotonic_now_ns() < end && rig.running() && !scenario_running()) {
      for (const pid_t p : descendants(rig.pid())) {
        if (std::find(seen.begin(), seen.end(), p) == seen.end()) seen.push_back(p);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (wait_for_scenario) {
      EXPECT_TRUE(scenario_running()) << "the scenario never started; rig log:\n" << log();
    }
    EXPECT_TRUE(controller) << "no controller child; rig log:\n" << log();
    EXPECT_TRUE(robot) << "no robot child";
    EXPECT_FALSE(segments_of(rig.pid()).empty()) << "no camera segment";
    return seen;
  }

  static bool all_gone(const std::vector<pid_t>& pids, double timeout_s) {
    const std::int64_t end = cellguard::rt::monotonic_now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
    for (;;) {
      while (waitpid(-1, nullptr, WNOHANG) > 0) {
      }
      bool any = false;
      for (const pid_t p : pids) any = any || process_alive(p);
      if (!any) return true;
      if (cellguard::rt::monotonic_now_ns() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  std::string log() const {
    std::ifstream f(dir_ / "rig.log");
    std::string all;
    std::string line;
    while (std::getline(f, line)) all += line + "\n";
    return all;
  }

  void interrupt_and_check(int sig, bool during_scenario) {
    ChildProcess rig;
    const std::vector<pid_t> kids = start_rig(rig, during_scenario);
    ASSERT_FALSE(kids.empty());
    const pid_t rig_pid = rig.pid();
    ASSERT_TRUE(rig.signal(sig));
    const auto status = rig.wait(30'000'000'000);
    ASSERT_TRUE(status.has_value()) << "the rig did not exit after signal " << sig;
    EXPECT_EQ(*status, 128 + sig) << log();
    EXPECT_TRUE(all_gone(kids, 2.0)) << "orphans after signal " << sig;
    EXPECT_TRUE(segments_of(rig_pid).empty()) << "segments left after signal " << sig;
    EXPECT_NE(log().find("ABORT"), std::string::npos) << log();  // the summary says so
  }

  std::string src_;
  fs::path dir_;
};

TEST_F(HilRigOrphans, SigintDuringWarmUpTearsEverythingDown) { interrupt_and_check(SIGINT, false); }

TEST_F(HilRigOrphans, SigintDuringTheScenarioTearsEverythingDown) { interrupt_and_check(SIGINT, true); }

TEST_F(HilRigOrphans, SigtermDuringTheScenarioTearsEverythingDown) { interrupt_and_check(SIGTERM, true); }

TEST_F(HilRigOrphans, SigkillLeavesNoProcessAndTheNextRigSweepsTheSegments) {
  ChildProcess rig;
  const std::vector<pid_t> kids = start_rig(rig, true);
  ASSERT_FALSE(kids.empty());
  const pid_t rig_pid = rig.pid();
  ASSERT_TRUE(rig.signal(SIGKILL));
  ASSERT_EQ(rig.wait(5'000'000'000), 128 + SIGKILL);
  // PR_SET_PDEATHSIG: the kernel kills the controller and the robot interface.
  EXPECT_TRUE(all_gone(kids, 3.0)) << "orphans after kill -9 of the rig";
  EXPECT_FALSE(segments_of(rig_pid).empty());  // nobody could unlink them...
  ChildProcess next;
  std::string err;
  ChildOptions o;
  o.argv = {CELLGUARD_HIL_EXE, "run", (dir_ / "missing.yaml").string(), "--config", src_ + "/config/cell.yaml",
            "--out", (dir_ / "out2").string()};
  o.stdout_path = (dir_ / "rig2.log").string();
  ASSERT_TRUE(next.start(o, err)) << err;
  EXPECT_EQ(next.wait(30'000'000'000), 2);          // the missing scenario file is invalid input...
  EXPECT_TRUE(segments_of(rig_pid).empty());         // ...but the dead rig's segments are swept first
}

}  // namespace
