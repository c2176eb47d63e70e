// Cyclone DDS between the lab's hosts with the shipped configuration (config/dds/cell-network.xml):
// the real controller and robot interface on their own hosts find each other by unicast, the
// robot moves under the controller's overrides, the clock probes date every override and robot
// state conservatively; and nothing of it leaks out of the lab (a robot interface on this
// machine's own network, same partition, sees none of it). Judged from the logs (as root; where
// the lab cannot be built the test fails).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cell_lab.hpp"
#include "cellguard/hil/robot_log.hpp"
#include "cellguard/link/dds_xml.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::net {
namespace {

std::string out_dir() {
  const auto d = std::filesystem::temp_directory_path() / ("cellguard-net-dds-" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

TEST(NetDds, ControllerAndRobotOnTheirOwnHostsWithTheShippedConfiguration_SR15) {
  std::string error;
  CellLabOptions o;
  o.name = "dds";
  o.out_dir = out_dir();
  auto cell = CellLab::start(o, error);
  ASSERT_NE(cell, nullptr) << "the network lab could not be built (this test needs root): " << error;
  EXPECT_NE(cell->config().link.dds_config.find("config/dds/cell-network.xml"), std::string::npos);

  // A robot interface on this machine's own network (loopback), in the same partition: if any
  // traffic left the lab, it would receive overrides.
  const std::string outside_dir = o.out_dir + "/outside";
  std::filesystem::create_directories(outside_dir);
  {
    std::ifstream in(cell->dir() + "/cell.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string y = ss.str();
    const auto p = y.find("dds_config:");
    const auto e = y.find('\n', p);
    y.replace(p, e - p, "dds_config: '" + link::loopback_dds_xml() + "'");
    const auto t = y.find("trajectory_file:");
    const auto te = y.find('\n', t);
    y.replace(t, te - t, "trajectory_file: " + outside_dir + "/trajectory.csv");
    std::ofstream(outside_dir + "/cell.yaml") << y;
  }
  hil::ChildProcess outside;
  hil::ChildOptions oo;
  oo.argv = {CELLGUARD_ROBOT_EXE, "--config", outside_dir + "/cell.yaml"};
  oo.stdout_path = outside_dir + "/robot.jsonl";
  ASSERT_TRUE(outside.start(oo, error)) << error;

  ASSERT_TRUE(cell->wait_running(30.0)) << "no override reached the robot host; see " << cell->dir();
  // A monitor on the controller host: this thread enters its namespace before Cyclone starts
  // in this process (its sockets and threads are then that host's), and reads the controller's
  // diagnostics: the robot stream's one-way delay estimate (issue 13, item 4).
  link::wire::Diagnostics diag{};
  int diag_samples = 0;
  std::string diag_error;
  std::thread monitor([&] {
    const int fd = open(cell->lab().ns_path("controller").c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) {
      diag_error = "setns failed";
      return;
    }
    close(fd);
    try {
      link::LinkParams lp = cell->config().link;
      link::Participant part(lp);
      link::TypedReader<link::wire::Diagnostics, 4> rd(part, link::Topic::kDiagnostics);
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
      while (std::chrono::steady_clock::now() < end) {
        (void)rd.wait(10'000'000);
        rd.take_each([&](const link::wire::Diagnostics& d) {
          diag = d;
          ++diag_samples;
        });
      }
    } catch (const std::exception& e) {
      diag_error = e.what();
    }
  });
  monitor.join();
  const std::int64_t t_end = cellguard::rt::monotonic_now_ns();
  ASSERT_EQ(cell->dead_process(), "");
  cell->stop();
  outside.stop(2'000'000'000);

  const CellLogs logs = cell->read();
  ASSERT_TRUE(logs.error.empty()) << logs.error;
  // Judge the last 2 s of steady running.
  const hil::LinkJudgeResult j = hil::judge_link(logs.robot, logs.record.ticks, logs.record.consumed,
                                                 cell->judge_config(), t_end - 2'000'000'000, t_end);
  EXPECT_TRUE(j.pass) << j.to_json().dump(1);
  // The simulated robot shuttles with a 0.5 s dwell at each end: at least half of the periods move.
  EXPECT_GT(j.rows_applied, 1000u) << "the robot moved under the controller's overrides";
  double travelled = 0.0;
  for (std::size_t k = 1; k < logs.robot.size(); ++k) {
    if (logs.robot[k].t_ns >= t_end - 2'000'000'000) travelled += (logs.robot[k].pos_m - logs.robot[k - 1].pos_m).norm();
  }
  EXPECT_GT(travelled, 0.2) << "metres in the last 2 s";
  EXPECT_TRUE(j.gaps.empty()) << j.to_json().dump(1);
  EXPECT_LE(j.oldest_applied_ms, cell->judge_config().override_deadline_ms);
  // The clock probes dated everything, conservatively (one clock: the truth is known).
  EXPECT_GT(j.made_rows, 1500u);
  EXPECT_EQ(j.made_later_than_truth, 0u);
  EXPECT_GT(j.robot_stamps, 1500u);
  EXPECT_EQ(j.robot_stamps_later_than_truth, 0u);
  std::printf("[measure] lab link, 2 s: override delay p50 %.3f max %.3f ms; the robot dated overrides older by "
              "p50 %.3f max %.3f ms; the controller dated robot states older by p50 %.3f max %.3f ms\n",
              j.override_delay_p50_ms, j.override_delay_max_ms, j.made_overestimate_p50_ms, j.made_overestimate_max_ms,
              j.robot_stamp_overestimate_p50_ms, j.robot_stamp_overestimate_max_ms);

  ASSERT_TRUE(diag_error.empty()) << diag_error;
  ASSERT_GT(diag_samples, 10) << "diagnostics at 10 Hz";
  const auto robot = static_cast<std::size_t>(core::StreamId::kRobot);
  std::printf("[measure] controller diagnostics: robot state one-way delay %.3f ms +- %.3f ms (max %.3f ms)\n",
              static_cast<double>(diag.stream_delay_ns[robot]) * 1e-6,
              static_cast<double>(diag.stream_delay_bound_ns[robot]) * 1e-6,
              static_cast<double>(diag.stream_delay_max_ns[robot]) * 1e-6);
  EXPECT_GE(diag.stream_delay_ns[robot], -diag.stream_delay_bound_ns[robot]) << "known, and not below its bound";
  EXPECT_LT(diag.stream_delay_ns[robot], 20'000'000);
  EXPECT_GE(diag.stream_delay_bound_ns[robot], 0);
  EXPECT_LT(diag.stream_delay_bound_ns[robot], 10'000'000);
  EXPECT_EQ(diag.stream_delay_ns[static_cast<std::size_t>(core::StreamId::kCamera)], -1) << "no camera stream";

  std::vector<hil::RobotSample> out_rows;
  ASSERT_TRUE(hil::read_robot_trajectory(outside_dir + "/trajectory.csv", out_rows, error)) << error;
  ASSERT_GT(out_rows.size(), 1000u) << "the outside robot interface ran";
  for (const auto& r : out_rows) {
    ASSERT_EQ(r.override_seq, 0u) << "an override crossed out of the lab";
    ASSERT_TRUE(r.protective_stop);
  }
}

}  // namespace
}  // namespace cellguard::net
