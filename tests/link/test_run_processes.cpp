// `cellguard run` and `cellguard-robot` together, as separate processes on loopback DDS
// (issue 5 "done when"): the robot runs under the real controller; SIGTERM ends the controller
// with a final stop override that reaches the robot side, a clean exit and the timing evidence
// (SR-12); kill -9 of the real controller stops the robot within the deadline (SR-02).
// Sensors are off in this cell (their drivers are tested in tests/drivers); the robot stream is
// the one the loop requires. Timing bounds carry kSchedAllowanceNs as in test_link_processes.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <dds/dds.h>

#include "cellguard/config/config.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/wire.hpp"
#include "child_process.hpp"
#include "link_test_config.hpp"

namespace cellguard::test {
namespace {

using namespace std::chrono_literals;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSchedAllowanceNs = 30 * kMs;

std::vector<std::string> dds_env() { return {std::string("CYCLONEDDS_URI=") + loopback_dds_config()}; }

std::string add_evidence(const LinkTestConfig& c) {
  const std::string evidence = (std::filesystem::path(c.path).parent_path() / "evidence.json").string();
  std::ofstream f(c.path, std::ios::app);
  f << "evidence: {path: " << evidence << "}\n";
  return evidence;
}

TEST(RunProcesses, ControllerDrivesRobotAndStopsItOnSigterm) {
  const LinkTestConfig cfg = write_link_config("run", 20, 50, 100);
  const std::string evidence = add_evidence(cfg);
  auto loaded = config::load_file(cfg.path);
  ASSERT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : loaded.errors[0].format());
  // A monitor in this process sees every override the controller publishes.
  link::Participant monitor(loaded.config->link);
  const link::QosPtr q = link::make_qos(link::Topic::kVelocityOverride, link::Role::kReader, monitor.params());
  link::Entity reader(
      dds_create_reader(monitor.subscriber(), monitor.topic(link::Topic::kVelocityOverride), q.get(), nullptr));
  ASSERT_TRUE(reader);

  ChildProcess robot({CELLGUARD_ROBOT_EXE, "--config", cfg.path, "--state-period-ms", "100"}, dds_env());
  ChildProcess ctl({CELLGUARD_EXE, "run", "--config", cfg.path}, dds_env());
  // The supervisor recovers (watchdog.recovery_holdoff_ms) and the robot interface resumes.
  const auto resume = robot.wait_line([](const std::string& s) { return is_event(s, "resume"); }, 20s);
  ASSERT_TRUE(resume) << "the robot never ran under the controller";
  // The robot moves along its program.
  const auto moving = robot.wait_line(
      [](const std::string& s) {
        return is_event(s, "state") && s.find("\"command\": \"follow_path\"") != std::string::npos &&
               s.find("\"protective_stop\": false") != std::string::npos;
      },
      10s);
  EXPECT_TRUE(moving) << "no state line with the robot following its path";

  // Drain the monitor while the controller runs, then SIGTERM it.
  link::wire::VelocityOverride buf[8];
  void* ptrs[8];
  dds_sample_info_t infos[8];
  link::wire::VelocityOverride last{};
  link::wire::VelocityOverride before_last{};
  std::uint64_t n_seen = 0;
  auto drain = [&] {
    while (true) {
      for (int i = 0; i < 8; ++i) ptrs[i] = &buf[i];
      const int n = dds_take(reader.get(), ptrs, infos, 8, 8);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        before_last = last;
        last = buf[i];
        ++n_seen;
      }
    }
  };
  drain();
  ctl.signal(SIGTERM);
  const auto t_end = std::chrono::steady_clock::now() + 10s;
  std::optional<int> rc;
  while (!rc && std::chrono::steady_clock::now() < t_end) {
    drain();
    rc = ctl.wait_exit(5ms);
  }
  drain();
  ASSERT_TRUE(rc) << "cellguard run did not exit after SIGTERM";
  EXPECT_EQ(*rc, 0);
  ASSERT_GE(n_seen, 2U);
  EXPECT_GT(last.seq, 100U) << "the controller published for a while before the stop";
  // The last two overrides: the loop's final stop and the publisher's, consecutive, both stops.
  EXPECT_EQ(last.command, static_cast<std::uint8_t>(core::OverrideCommand::kStop));
  EXPECT_EQ(last.mode, static_cast<std::uint8_t>(core::SafetyMode::kProtectiveStop));
  EXPECT_EQ(last.speed_scale, 0.0);
  EXPECT_EQ(before_last.command, static_cast<std::uint8_t>(core::OverrideCommand::kStop));
  EXPECT_EQ(last.seq, before_last.seq + 1);
  // The robot stops (it received the stop, then the stream ended).
  const auto stop = robot.wait_line([](const std::string& s) { return is_event(s, "protective_stop"); }, 5s);
  EXPECT_TRUE(stop);
  // Timing evidence written at exit (SR-12).
  std::ifstream ev(evidence);
  ASSERT_TRUE(ev.good()) << evidence;
  std::string text;
  for (std::string line; std::getline(ev, line);) text += line + "\n";
  EXPECT_NE(text.find("\"final\": true"), std::string::npos);
}

TEST(RunProcesses, SR02_KilledRealControllerStopsRobotWithinDeadline) {
  const LinkTestConfig cfg = write_link_config("runkill", 20, 50, 100);
  add_evidence(cfg);
  ChildProcess robot({CELLGUARD_ROBOT_EXE, "--config", cfg.path}, dds_env());
  ChildProcess ctl({CELLGUARD_EXE, "run", "--config", cfg.path}, dds_env());
  ASSERT_TRUE(robot.wait_line([](const std::string& s) { return is_event(s, "resume"); }, 20s));
  std::this_thread::sleep_for(300ms);
  const std::int64_t t_kill = mono_ns();
  ctl.signal(SIGKILL);
  const auto stop = robot.wait_line(
      [t_kill](const std::string& s) {
        return is_event(s, "protective_stop") && json_int(s, "t_ns").value_or(0) >= t_kill - 20 * kMs;
      },
      3s);
  ASSERT_TRUE(stop);
  const std::int64_t dt = *json_int(stop->text, "t_ns") - t_kill;
  EXPECT_LE(dt, 20 * kMs + 2 * kMs + kSchedAllowanceNs) << stop->text;
  EXPECT_GE(dt, 20 * kMs - 3 * kMs) << stop->text;
  std::printf("[measure] kill -9 cellguard run -> protective stop: %.2f ms\n", static_cast<double>(dt) / 1e6);
}

TEST(RunProcesses, SR09_InvalidConfigStartsNothing) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("cellguard-run-bad-" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  {
    std::ofstream f(d / "bad.yaml");
    f << "cell: {name: bad}\ndanger: {rho_m: 0.8, rho: 1}\n";
  }
  ChildProcess run({CELLGUARD_EXE, "run", "--config", (d / "bad.yaml").string()}, dds_env());
  const auto rc = run.wait_exit(10s);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 2);
  ChildProcess check({CELLGUARD_EXE, "check-config", (d / "bad.yaml").string()}, dds_env());
  const auto rc2 = check.wait_exit(10s);
  ASSERT_TRUE(rc2);
  EXPECT_EQ(*rc2, 2);
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "CELLGUARD_SOURCE_DIR is set by the test macro";
  ChildProcess good({CELLGUARD_EXE, "check-config", std::string(src) + "/config/cell.yaml"}, dds_env());
  const auto rc3 = good.wait_exit(10s);
  ASSERT_TRUE(rc3);
  EXPECT_EQ(*rc3, 0);
}

}  // namespace
}  // namespace cellguard::test
