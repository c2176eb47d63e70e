// The invalid-input path end to end (SR-01, issue 15), at process level: `cellguard run` and
// `cellguard-robot` as separate processes on loopback DDS, every input stream coming in over DDS
// (obstacles and Kinect skeletons from "remote nodes", external skeletons, robot state), all
// four required. This process plays the sensor nodes (good frames at 30 Hz) and, at scripted
// instants, writes one bad sample on one stream: non-finite, out of range, over capacity, a bad
// code (the loop's marker bits in the flags) and an old sequence number. The verdict comes from
// the robot's own trajectory log (robot_trajectory.csv, every robot period): after each bad
// sample the robot must apply a protective stop within the tick budget of a good record (two
// loop periods + one robot period, plus the scheduling allowance of the link tests), and run
// again after the controller's recovery hold-off. The controller's diagnostics must count each
// (stream, reason) once. Before issue 15 a rejected sample was only counted: no stop at all.
// The good frames resume right after each bad one (often in the same loop tick): this found a
// defect the unit tests had missed — a good skeleton record in the same tick cleared the
// invalid one (fixed in core, tested in core_supervisor_test ...SameTickStillStops).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <algorithm>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <dds/dds.h>

#include "cellguard/config/config.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/link/writer.hpp"
#include "child_process.hpp"
#include "link_test_config.hpp"

namespace cellguard::test {
namespace {

using namespace std::chrono_literals;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSchedAllowanceNs = 30 * kMs;  // as test_link_processes / test_run_processes
constexpr int kHoldoffMs = 200;                        // watchdog.recovery_holdoff_ms in this cell

std::vector<std::string> dds_env() { return {std::string("CYCLONEDDS_URI=") + loopback_dds_config()}; }

/// The link test cell with every stream over DDS and required.
LinkTestConfig write_cell() {
  LinkTestConfig cfg = write_link_config("invalid", 20, 50, 50);
  // write_link_config disables the sensors and makes them optional: take them over DDS instead.
  std::ifstream in(cfg.path);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string optional = "watchdog: {camera: {required: false}, kinect: {required: false}}\n";
  const auto at = s.find(optional);
  EXPECT_NE(at, std::string::npos);
  s.replace(at, optional.size(),
            "watchdog: {camera: {required: true}, kinect: {required: true}, external_skeleton: {required: true}, "
            "recovery_holdoff_ms: " +
                std::to_string(kHoldoffMs) + "}\n");
  const auto link_at = s.find("link:\n");
  s.insert(link_at + 6,
           "  subscribe_obstacles: true\n  subscribe_skeletons: true\n  subscribe_external_skeletons: true\n"
           "  diagnostics_period_ms: 20\n"
           // Every process of this test runs on this host's clock; the injector answers no clock
           // probes (issue 13's ClockSync), so its samples keep their capture stamps.
           "  shared_clock: true\n");
  const std::filesystem::path dir = std::filesystem::path(cfg.path).parent_path();
  s += "evidence: {path: " + (dir / "evidence.json").string() + "}\n";
  std::ofstream out(cfg.path);
  out << s;
  return cfg;
}

struct Row {
  std::int64_t t_ns;
  bool stop;
};

std::vector<Row> read_trajectory(const std::string& path) {
  std::vector<Row> rows;
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);  // header: t_ns,...,command,protective_stop,...
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> c;
    while (std::getline(ss, cell, ',') && c.size() < 12) c.push_back(cell);
    if (c.size() < 12) continue;
    rows.push_back({std::stoll(c[0]), c[10] == "stop" || c[11] == "1"});
  }
  return rows;
}

enum class Stream : std::uint8_t { kObstacles, kSkeletons, kExternal, kRobot };
const char* name(Stream s) {
  switch (s) {
    case Stream::kObstacles: return "obstacles";
    case Stream::kSkeletons: return "skeletons";
    case Stream::kExternal: return "external_skeletons";
    case Stream::kRobot: return "robot_state";
  }
  return "?";
}
core::StreamId stream_id(Stream s) {
  switch (s) {
    case Stream::kObstacles: return core::StreamId::kCamera;
    case Stream::kSkeletons: return core::StreamId::kKinect;
    case Stream::kExternal: return core::StreamId::kExternalSkeleton;
    case Stream::kRobot: return core::StreamId::kRobot;
  }
  return core::StreamId::kCamera;
}

struct Injection {
  Stream stream;
  core::InvalidReason reason;
  std::int64_t t_ns{0};  // when it was written
};

/// Every valid sample waiting in `reader`, oldest first, handed to `on` (N at a time).
template <typename T, std::uint32_t N, typename F>
void take_all(dds_entity_t reader, F&& on) {
  T buf[N];
  void* ptrs[N];
  dds_sample_info_t infos[N];
  for (;;) {
    for (std::uint32_t i = 0; i < N; ++i) ptrs[i] = &buf[i];
    const int n = dds_take(reader, ptrs, infos, N, N);
    if (n <= 0) return;
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(n); ++i) {
      if (infos[i].valid_data) on(buf[i]);
    }
  }
}

TEST(InvalidInputProcesses, SR01_EveryRejectedSampleStopsTheRobotPerStreamAndReason) {
  const LinkTestConfig cfg = write_cell();
  auto loaded = config::load_file(cfg.path);
  ASSERT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : loaded.errors[0].format());
  link::Participant node(loaded.config->link);
  link::wire::ObstacleFrame obstacles{};
  link::wire::SkeletonFrame skeletons{};
  link::wire::RobotState robot_bad{};
  link::RegisteredWriter w_obs(node, link::Topic::kObstacles, &obstacles);
  link::RegisteredWriter w_sk(node, link::Topic::kSkeletons, &skeletons);
  link::RegisteredWriter w_ext(node, link::Topic::kExternalSkeletons, &skeletons);
  link::RegisteredWriter w_rob(node, link::Topic::kRobotState, &robot_bad);
  const link::QosPtr dq = link::make_qos(link::Topic::kDiagnostics, link::Role::kReader, node.params());
  link::Entity diag(dds_create_reader(node.subscriber(), node.topic(link::Topic::kDiagnostics), dq.get(), nullptr));
  ASSERT_TRUE(diag);

  link::QosPtr oq = link::make_qos(link::Topic::kVelocityOverride, link::Role::kReader, node.params());
  dds_qset_history(oq.get(), DDS_HISTORY_KEEP_LAST, 512);  // every override between two polls (1 kHz, 50 ms)
  link::Entity ovr(dds_create_reader(node.subscriber(), node.topic(link::Topic::kVelocityOverride), oq.get(), nullptr));
  ASSERT_TRUE(ovr);

  ChildProcess robot({CELLGUARD_ROBOT_EXE, "--config", cfg.path}, dds_env());
  ChildProcess ctl({CELLGUARD_EXE, "run", "--config", cfg.path}, dds_env());

  // The sensor nodes: empty frames at 30 Hz with increasing sequence numbers and stamps.
  std::uint64_t seq_obs = 0;
  std::uint64_t seq_sk = 0;
  std::uint64_t seq_ext = 0;
  auto good_frames = [&] {
    const std::int64_t t = mono_ns();
    core::ObstacleFrame o{};
    o.stamp_ns = t;
    o.seq = ++seq_obs;
    o.threshold = 30.0;
    link::to_wire(o, obstacles);
    w_obs.write(&obstacles);
    core::SkeletonFrame k{};
    k.stamp_ns = t;
    k.seq = ++seq_sk;
    link::to_wire(k, skeletons);
    w_sk.write(&skeletons);
    k.seq = ++seq_ext;
    link::to_wire(k, skeletons);
    w_ext.write(&skeletons);
  };
  auto run_for = [&](std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      good_frames();
      std::this_thread::sleep_for(33ms);
    }
  };
  // One bad sample of the stream, written now.
  auto inject = [&](Injection& inj) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::int64_t t = mono_ns();
    core::ObstacleFrame o{};
    o.stamp_ns = t;
    o.threshold = 30.0;
    core::SkeletonFrame k{};
    k.stamp_ns = t;
    k.count = 1;
    k.persons[0].joints[0] = core::Joint{{1.5, 1.5, 1.0}, 0.0F, 0.0F, 0.9F, 1, {}};
    core::RobotState r{};
    r.stamp_ns = t;
    r.seq = 1;  // content is checked first; an old number is the sequence case
    r.tcp_pos_m = {0.3, 0.0, 0.4};
    r.path_target_m = {0.3, 0.5, 0.4};
    r.flags = core::kRobotVelocityCapable;
    switch (inj.reason) {
      case core::InvalidReason::kNonFinite:
        o.threshold = nan;
        k.persons[0].joints[0].pos_m.x = nan;
        r.tcp_pos_m.y = nan;
        break;
      case core::InvalidReason::kOutOfRange:
        o.count = 1;
        o.obstacles[0].center_m = {1e6, 0.0, 0.0};
        k.persons[0].joints[0].pos_m.x = 1e6;
        r.tcp_pos_m.y = 1e6;
        break;
      case core::InvalidReason::kCapacity:
        break;  // set on the wire sample below (to_wire clamps counts)
      case core::InvalidReason::kBadCode:
        o.flags = core::kRecordRejected;  // the loop's own marker bits are not a peer's to send
        k.flags = core::kRecordRejected;
        r.flags |= core::kRecordRejected;
        break;
      default:
        break;  // kSequence: a valid sample under an old sequence number (below)
    }
    const bool seq_case = inj.reason == core::InvalidReason::kSequence;
    switch (inj.stream) {
      case Stream::kObstacles:
        o.seq = seq_case ? seq_obs - 3 : ++seq_obs;
        link::to_wire(o, obstacles);
        if (inj.reason == core::InvalidReason::kCapacity) obstacles.count = core::kMaxObstacles + 1;  // to_wire clamps
        inj.t_ns = mono_ns();
        w_obs.write(&obstacles);
        break;
      case Stream::kSkeletons:
        k.seq = seq_case ? seq_sk - 3 : ++seq_sk;
        if (seq_case) k.count = 0;
        link::to_wire(k, skeletons);
        if (inj.reason == core::InvalidReason::kCapacity) skeletons.count = core::kMaxPersons + 1;
        inj.t_ns = mono_ns();
        w_sk.write(&skeletons);
        break;
      case Stream::kExternal:
        k.seq = seq_case ? seq_ext - 3 : ++seq_ext;
        if (seq_case) k.count = 0;
        link::to_wire(k, skeletons);
        if (inj.reason == core::InvalidReason::kCapacity) skeletons.count = core::kMaxPersons + 1;
        inj.t_ns = mono_ns();
        w_ext.write(&skeletons);
        break;
      case Stream::kRobot:
        link::to_wire(r, robot_bad);
        if (inj.reason == core::InvalidReason::kCapacity) robot_bad.capsule_count = core::kMaxCapsules + 1;  // to_wire clamps
        inj.t_ns = mono_ns();
        w_rob.write(&robot_bad);
        break;
    }
  };

  // Whether the robot runs, from two sources: the controller's overrides (every one: a stop
  // command is the controller's protective stop) and the robot interface's own stop / resume
  // events (its link faults). Each transition to a stop is kept with its time and cause.
  struct StopSeen {
    std::int64_t t_ns;
    std::string why;
  };
  std::vector<StopSeen> stops;
  bool commanded_run = false;
  std::int64_t commanded_since_ns = 0;
  std::size_t seen = 0;
  bool robot_running = false;
  std::int64_t robot_since_ns = 0;
  auto poll_robot = [&] {
    take_all<link::wire::VelocityOverride, 64>(ovr.get(), [&](const link::wire::VelocityOverride& o) {
      const bool run = o.command != static_cast<std::uint8_t>(core::OverrideCommand::kStop);
      if (run == commanded_run) return;
      commanded_run = run;
      commanded_since_ns = o.stamp_ns;
      if (!run) stops.push_back({o.stamp_ns, "controller stop, mode " + std::to_string(o.mode)});
    });
    const std::vector<Line> lines = robot.lines();
    for (; seen < lines.size(); ++seen) {
      const std::string& l = lines[seen].text;
      const bool resume = is_event(l, "resume");
      if (!resume && !is_event(l, "protective_stop")) continue;
      robot_running = resume;
      robot_since_ns = json_int(l, "t_ns").value_or(0);
      if (!resume) stops.push_back({robot_since_ns, "robot interface stop, " + json_str(l, "reason").value_or("?")});
    }
  };
  auto running_since = [&]() -> std::optional<std::int64_t> {
    if (!commanded_run || !robot_running) return std::nullopt;
    return std::max(commanded_since_ns, robot_since_ns);
  };
  // Good frames until the robot has run without a stop for `steady`, at most `limit`.
  auto run_until_steady = [&](std::chrono::milliseconds steady, std::chrono::seconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      run_for(50ms);
      poll_robot();
      const std::optional<std::int64_t> since = running_since();
      if (since && mono_ns() - *since >= steady.count() * kMs) return true;
    }
    return false;
  };

  // Warm up: the controller sees every stream fresh, recovers, the robot runs.
  ASSERT_TRUE(run_until_steady(1000ms, 20s)) << "the robot never ran under the controller";

  std::vector<Injection> plan;
  for (const Stream s : {Stream::kObstacles, Stream::kSkeletons, Stream::kExternal, Stream::kRobot}) {
    for (const core::InvalidReason r : {core::InvalidReason::kNonFinite, core::InvalidReason::kOutOfRange,
                                        core::InvalidReason::kCapacity, core::InvalidReason::kBadCode,
                                        core::InvalidReason::kSequence}) {
      plan.push_back({s, r});
    }
  }
  // Each case is injected into a running robot: after the previous case's stop, the controller
  // must command motion again and the robot interface be running, for 300 ms without a stop.
  // (Before, a fixed wait of hold-off + 450 ms was used, and a "resume" event the robot had
  // printed at start-up was taken for this case's: when the VM stalled a recovery, CI found the
  // robot still stopped at the next case.) A stop the test did not cause (a VM stall that lets a
  // stream go stale) is told apart by its time: one that began before the bad sample is reported,
  // and the case is injected again (at most 3 times; the controller counts every attempt).
  constexpr int kAttempts = 3;
  std::vector<int> attempts(plan.size(), 0);
  for (std::size_t c = 0; c < plan.size(); ++c) {
    Injection& inj = plan[c];
    const std::string what = std::string(name(inj.stream)) + " " + core::to_string(inj.reason);
    for (;;) {
      ASSERT_TRUE(run_until_steady(300ms, 5s))
          << what << ": the robot did not run again within 5 s (last stop: " << (stops.empty() ? "none" : stops.back().why)
          << ")";
      const std::size_t from = stops.size();
      inject(inj);
      ++attempts[c];
      // Its stop: the first one seen after the check above.
      const auto end = std::chrono::steady_clock::now() + 2s;
      while (stops.size() == from && std::chrono::steady_clock::now() < end) {
        run_for(50ms);
        poll_robot();
      }
      ASSERT_GT(stops.size(), from) << what << ": the robot never stopped";
      const StopSeen& first = stops[from];
      if (first.t_ns >= inj.t_ns) break;  // the stop came after the bad sample: measured below
      std::printf("[measure] %-32s attempt %d not measured: %s %.1f ms before the bad sample\n", what.c_str(),
                  attempts[c], first.why.c_str(), static_cast<double>(inj.t_ns - first.t_ns) / 1e6);
      ASSERT_LT(attempts[c], kAttempts) << what << ": the robot was stopped before the bad sample in every attempt";
    }
  }
  ASSERT_TRUE(run_until_steady(200ms, 5s)) << "the robot did not run again after the last case";
  run_for(200ms);
  // The controller's counts, from its newest diagnostics sample.
  link::wire::Diagnostics d{};
  take_all<link::wire::Diagnostics, 4>(diag.get(), [&](const link::wire::Diagnostics& x) { d = x; });
  ctl.signal(SIGTERM);
  ASSERT_TRUE(ctl.wait_exit(10s));
  robot.signal(SIGTERM);
  ASSERT_TRUE(robot.wait_exit(10s));

  const std::vector<Row> rows = read_trajectory(cfg.trajectory);
  ASSERT_GT(rows.size(), 1000U) << cfg.trajectory;
  const std::int64_t loop_ns = loaded.config->supervisor.period_ns;
  const std::int64_t robot_ns = loaded.config->robot.period_ns;
  const std::int64_t bound = 2 * loop_ns + robot_ns + kSchedAllowanceNs;
  double worst_ms = 0.0;
  for (std::size_t c = 0; c < plan.size(); ++c) {
    const Injection& inj = plan[c];
    const std::string what = std::string(name(inj.stream)) + " " + core::to_string(inj.reason);
    // Running just before, stopped within the bound, running again after the hold-off.
    std::size_t i = 0;
    while (i < rows.size() && rows[i].t_ns < inj.t_ns) ++i;
    ASSERT_LT(i, rows.size()) << what;
    ASSERT_GT(i, 0U) << what;
    EXPECT_FALSE(rows[i - 1].stop) << what << ": the robot was not running before the bad sample";
    std::size_t k = i;
    while (k < rows.size() && !rows[k].stop) ++k;
    ASSERT_LT(k, rows.size()) << what << ": never stopped";
    const std::int64_t dt = rows[k].t_ns - inj.t_ns;
    worst_ms = std::max(worst_ms, static_cast<double>(dt) / 1e6);
    std::printf("[measure] %-32s bad sample -> robot applies the stop: %.2f ms\n", what.c_str(),
                static_cast<double>(dt) / 1e6);
    EXPECT_LE(dt, bound) << what;
    std::size_t m = k;
    while (m < rows.size() && rows[m].stop) ++m;
    ASSERT_LT(m, rows.size()) << what << ": never ran again";
    EXPECT_GE(rows[m].t_ns - rows[k].t_ns, static_cast<std::int64_t>(kHoldoffMs) * kMs - 2 * robot_ns)
        << what << ": resumed before the recovery hold-off";
    // Counted under its stream and reason.
    const std::size_t idx = static_cast<std::size_t>(stream_id(inj.stream)) * core::kInvalidReasonCount +
                            static_cast<std::size_t>(inj.reason);
    EXPECT_EQ(d.invalid_by_reason[idx], static_cast<std::uint64_t>(attempts[c])) << what;
  }
  std::printf("[measure] worst bad sample -> robot stop: %.2f ms (bound %.1f ms)\n", worst_ms,
              static_cast<double>(bound) / 1e6);
}

}  // namespace
}  // namespace cellguard::test
