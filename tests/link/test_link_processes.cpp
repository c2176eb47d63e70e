// Controller side and robot interface as separate processes on loopback DDS (SR-02, SR-10).
// Each fault is measured (local CLOCK_MONOTONIC of this host, shared by all processes) and
// asserted against its bound plus kSchedAllowanceNs: this VM shows scheduling stalls of several
// milliseconds even at real-time priority (rt/README.md "This VM"), and these processes run at normal priority
// beside parallel builds, so a 30 ms allowance is documented here rather than hidden.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include <dds/dds.h>

#include "cellguard/config/config.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/receiver.hpp"
#include "cellguard/link/wire.hpp"
#include "child_process.hpp"
#include "link_test_config.hpp"
#include "override_pattern.hpp"

namespace cellguard::test {
namespace {

using namespace std::chrono_literals;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSchedAllowanceNs = 30 * kMs;
constexpr std::int64_t kDeadlineNs = 20 * kMs;
constexpr std::int64_t kRobotPeriodNs = 2 * kMs;

std::vector<std::string> dds_env() { return {std::string("CYCLONEDDS_URI=") + loopback_dds_config()}; }

std::unique_ptr<ChildProcess> start_robot(const LinkTestConfig& c) {
  return std::make_unique<ChildProcess>(std::vector<std::string>{CELLGUARD_ROBOT_EXE, "--config", c.path}, dds_env());
}
std::unique_ptr<ChildProcess> start_controller(const LinkTestConfig& c, const std::string& mode = "normal",
                                               int after = 0, const std::string& command = "follow") {
  return std::make_unique<ChildProcess>(
      std::vector<std::string>{CELLGUARD_TEST_CONTROLLER_EXE, "--config", c.path, "--mode", mode, "--after",
                               std::to_string(after), "--command", command},
      dds_env());
}

// Waits for the robot interface to run (resume after its hold-off) under a healthy controller.
Line wait_running(ChildProcess& robot) {
  const auto l = robot.wait_line([](const std::string& s) { return is_event(s, "resume"); }, 15s);
  if (!l) ADD_FAILURE() << "robot interface never resumed";
  return l.value_or(Line{0, ""});
}

std::optional<Line> first_stop_after(ChildProcess& robot, std::int64_t t_ns, std::chrono::milliseconds timeout) {
  return robot.wait_line(
      [t_ns](const std::string& s) { return is_event(s, "protective_stop") && json_int(s, "t_ns").value_or(0) >= t_ns; },
      timeout);
}

// SR-02: kill -9 of the controller -> the robot interface stops within its override deadline.
TEST(LinkProcesses, SR02_KilledControllerStopsRobotWithinDeadline) {
  const LinkTestConfig cfg = write_link_config("kill");
  auto robot = start_robot(cfg);
  auto ctl = start_controller(cfg);
  wait_running(*robot);
  std::this_thread::sleep_for(200ms);  // running steadily
  const std::int64_t t_kill = mono_ns();
  ctl->signal(SIGKILL);
  const auto stop = first_stop_after(*robot, t_kill - kDeadlineNs, 3s);
  ASSERT_TRUE(stop) << "no protective stop after kill -9";
  const std::int64_t dt = *json_int(stop->text, "t_ns") - t_kill;
  const std::string reason = json_str(stop->text, "reason").value_or("");
  EXPECT_TRUE(reason == "override_timeout" || reason == "deadline_missed" || reason == "liveliness_lost") << reason;
  // Not before the deadline could have expired (the last override left <= 2 ms before the kill)...
  EXPECT_GE(dt, kDeadlineNs - 3 * kMs) << stop->text;
  // ...and within the deadline plus one robot period plus the documented scheduling allowance.
  EXPECT_LE(dt, kDeadlineNs + kRobotPeriodNs + kSchedAllowanceNs) << stop->text;
  std::printf("[measure] kill -9 -> protective stop: %.2f ms (reason %s, bound %.0f ms + %.0f ms allowance)\n",
              static_cast<double>(dt) / 1e6, reason.c_str(), static_cast<double>(kDeadlineNs + kRobotPeriodNs) / 1e6,
              static_cast<double>(kSchedAllowanceNs) / 1e6);
}

// SR-02: a hung controller (SIGSTOP: process alive, no writes) -> stop within the deadline; after
// SIGCONT it resumes only once valid overrides have flowed for the hold-off.
TEST(LinkProcesses, SR02_HungControllerStopsRobotWithinDeadlineAndResumesAfterHoldoff) {
  const LinkTestConfig cfg = write_link_config("hang", 20, 50, 100);
  auto robot = start_robot(cfg);
  auto ctl = start_controller(cfg);
  wait_running(*robot);
  std::this_thread::sleep_for(200ms);
  const std::int64_t t_stop_sig = mono_ns();
  ctl->signal(SIGSTOP);
  const auto stop = first_stop_after(*robot, t_stop_sig - kDeadlineNs, 3s);
  ASSERT_TRUE(stop) << "no protective stop after SIGSTOP";
  const std::int64_t dt = *json_int(stop->text, "t_ns") - t_stop_sig;
  EXPECT_GE(dt, kDeadlineNs - 3 * kMs) << stop->text;
  EXPECT_LE(dt, kDeadlineNs + kRobotPeriodNs + kSchedAllowanceNs) << stop->text;
  std::printf("[measure] SIGSTOP -> protective stop: %.2f ms (reason %s)\n", static_cast<double>(dt) / 1e6,
              json_str(stop->text, "reason").value_or("?").c_str());

  std::this_thread::sleep_for(300ms);  // hung for a while (liveliness lost too)
  const std::int64_t t_cont = mono_ns();
  ctl->signal(SIGCONT);
  const auto resume = robot->wait_line(
      [t_cont](const std::string& s) { return is_event(s, "resume") && json_int(s, "t_ns").value_or(0) >= t_cont; }, 5s);
  ASSERT_TRUE(resume) << "robot interface did not resume after SIGCONT";
  const std::int64_t dr = *json_int(resume->text, "t_ns") - t_cont;
  EXPECT_GE(dr, 100 * kMs) << "resumed before the hold-off";
  ctl->signal(SIGKILL);
}

struct InvalidCase {
  const char* mode;
  const char* reason;
};

class LinkInvalidOverride : public ::testing::TestWithParam<InvalidCase> {};

// SR-10: a publisher sending non-finite, over-limit, out-of-range or backwards overrides ->
// protective stop on the first such sample, with the matching reason.
TEST_P(LinkInvalidOverride, SR10_InvalidOverrideStopsRobot) {
  const InvalidCase c = GetParam();
  const LinkTestConfig cfg = write_link_config(c.mode);
  auto robot = start_robot(cfg);
  // Inject once the robot runs: 1500 overrides = 1.5 s after start, well after the hold-off.
  auto ctl = start_controller(cfg, c.mode, 1500);
  wait_running(*robot);
  const auto fault = ctl->wait_line([](const std::string& s) { return is_event(s, "fault"); }, 10s);
  ASSERT_TRUE(fault);
  const std::int64_t t_fault = *json_int(fault->text, "t_ns");
  const auto stop = robot->wait_line(
      [t_fault](const std::string& s) {
        return is_event(s, "protective_stop") && json_int(s, "t_ns").value_or(0) >= t_fault;
      },
      3s);
  ASSERT_TRUE(stop) << "no protective stop after the invalid override";
  EXPECT_EQ(json_str(stop->text, "reason").value_or(""), c.reason) << stop->text;
  const std::int64_t dt = *json_int(stop->text, "t_ns") - t_fault;
  // The stop is taken on receipt, long before the deadline would expire.
  EXPECT_LE(dt, kSchedAllowanceNs) << stop->text;
  std::printf("[measure] %s override -> protective stop: %.3f ms\n", c.mode, static_cast<double>(dt) / 1e6);
  if (std::string(c.mode) == "backwards") {
    // A backwards jump is a single event: the stream then counts up from the new baseline and
    // the robot resumes after its hold-off.
    const auto resume = robot->wait_line(
        [t_fault](const std::string& s) { return is_event(s, "resume") && json_int(s, "t_ns").value_or(0) > t_fault; },
        5s);
    EXPECT_TRUE(resume) << "no resume after the sequence was re-established";
  } else {
    // Every following sample is invalid too: no resume.
    std::this_thread::sleep_for(400ms);
    for (const auto& l : robot->lines()) {
      if (is_event(l.text, "resume")) {
        EXPECT_LT(json_int(l.text, "t_ns").value_or(0), t_fault) << l.text;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Faults, LinkInvalidOverride,
                         ::testing::Values(InvalidCase{"nan", "invalid_non_finite"},
                                           InvalidCase{"overspeed", "invalid_out_of_range"},
                                           InvalidCase{"scale", "invalid_out_of_range"},
                                           InvalidCase{"backwards", "sequence_backwards"}),
                         [](const auto& param_info) { return std::string(param_info.param.mode); });

// Overrides from another process arrive intact (every field = f(seq)) and in order.
TEST(LinkProcesses, OverridesArriveIntactAndInOrder) {
  const LinkTestConfig cfg = write_link_config("intact");
  auto loaded = config::load_file(cfg.path);
  ASSERT_TRUE(loaded.ok());
  link::Participant participant(loaded.config->link);
  const link::QosPtr q = link::make_qos(link::Topic::kVelocityOverride, link::Role::kReader, participant.params());
  link::Entity reader(dds_create_reader(participant.subscriber(), participant.topic(link::Topic::kVelocityOverride),
                                        q.get(), nullptr));
  ASSERT_TRUE(reader);
  auto ctl = std::make_unique<ChildProcess>(
      std::vector<std::string>{CELLGUARD_TEST_CONTROLLER_EXE, "--config", cfg.path, "--count", "3000"}, dds_env());
  std::uint64_t last = 0;
  std::uint64_t received = 0;
  std::uint64_t bad = 0;
  const auto end = std::chrono::steady_clock::now() + 20s;
  link::wire::VelocityOverride samples[8];
  void* ptrs[8];
  dds_sample_info_t infos[8];
  while (std::chrono::steady_clock::now() < end && last < 3000) {
    for (int i = 0; i < 8; ++i) ptrs[i] = &samples[i];
    const dds_return_t n = dds_take(reader.get(), ptrs, infos, 8, 8);
    if (n <= 0) {
      std::this_thread::sleep_for(500us);
      continue;
    }
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto& s = samples[i];
      ++received;
      EXPECT_GT(s.seq, last) << "out of order";
      last = s.seq;
      const core::Vec3 v = pattern_velocity(s.seq);
      if (s.tcp_vel_mps.x != v.x || s.tcp_vel_mps.y != v.y || s.tcp_vel_mps.z != v.z ||
          s.speed_scale != pattern_scale(s.seq) || s.source_stamp_ns != pattern_source_stamp(s.seq) ||
          s.command != static_cast<std::uint8_t>(core::OverrideCommand::kFollowPath)) {
        ++bad;
      }
    }
  }
  EXPECT_EQ(bad, 0U);
  EXPECT_EQ(last, 3000U) << "the last override never arrived";
  // Reliable with a KEEP_LAST(1) writer: a sample may be superseded before delivery only when
  // the reader falls behind; on loopback that is rare. Require 99 % (the rest is measured).
  EXPECT_GE(received, 2970U);
  std::printf("[measure] overrides received %llu of 3000 (first samples before matching excluded)\n",
              static_cast<unsigned long long>(received));
}

struct RobotSink final : driver_common::RecordSink<core::RobotState> {
  std::mutex mu;
  std::vector<core::RobotState> got;
  bool try_push(const core::RobotState& r) noexcept override {
    const std::lock_guard<std::mutex> lock(mu);
    if (got.size() >= 10000) return false;
    got.push_back(r);
    return true;
  }
};

// Robot state from the robot-interface process reaches the loop's ring through the receiver,
// stamped with this host's receive time, in order, with the simulated robot's content.
TEST(LinkProcesses, RobotStateReachesLoopRing) {
  const LinkTestConfig cfg = write_link_config("state");
  auto loaded = config::load_file(cfg.path);
  ASSERT_TRUE(loaded.ok());
  link::Participant participant(loaded.config->link);
  RobotSink sink;
  driver_common::DriverStatus status;
  link::Receiver rx(participant, link::RxStream::kRobotState, link::InputLimits{}, &status);
  rx.set_sink(&sink);
  rx.start();
  const std::int64_t t0 = mono_ns();
  auto robot = start_robot(cfg);
  const auto end = std::chrono::steady_clock::now() + 15s;
  while (std::chrono::steady_clock::now() < end) {
    {
      const std::lock_guard<std::mutex> lock(sink.mu);
      if (sink.got.size() >= 200) break;
    }
    std::this_thread::sleep_for(10ms);
  }
  rx.stop();
  const std::int64_t t1 = mono_ns();
  const std::lock_guard<std::mutex> lock(sink.mu);
  ASSERT_GE(sink.got.size(), 200U);
  std::uint64_t last_seq = 0;
  for (const auto& s : sink.got) {
    EXPECT_GT(s.seq, last_seq);
    last_seq = s.seq;
    EXPECT_GE(s.stamp_ns, t0);  // local receive time, not the robot's
    EXPECT_LE(s.stamp_ns, t1);
    EXPECT_DOUBLE_EQ(s.tcp_pos_m.x, loaded.config->robot.sim.start_m.x);  // stopped at start: no overrides
    EXPECT_NE(s.flags & core::kRobotStopped, 0U);
    EXPECT_NE(s.flags & core::kRobotVelocityCapable, 0U);
  }
  EXPECT_EQ(rx.counters().rejected_total(), 0U);
  EXPECT_GT(status.heartbeat_ns(), t0);
}

}  // namespace
}  // namespace cellguard::test
