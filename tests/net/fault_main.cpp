// cellguard-net-faults: faults between hosts, judged (issue 13, SR-15, SR-01, SR-02). Each case
// runs one cell on the network lab (controller, robot interface and, for the sensor path, a
// sensor node, each on its own host), lets the robot move, applies one fault to one link
// direction (or both) for a while, removes it, lets the cell recover, then judges the run from
// the robot's trajectory log and the controller's record log (hil/link_judge.hpp) -- never from
// event lines. Prints a table per path and writes every figure to JSON.
//
//   cellguard-net-faults [--matrix ci|full] [--only NAME[,NAME...]] [--out DIR] [--json FILE] [--list]
//
// --matrix ci: the set CTest runs (one case per fault kind and path, about 2.5 minutes); full: every case, longer faults and more
// variants (outside CI; figures in tests/net/README.md). Exit 0 when every verdict passed.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cell_lab.hpp"
#include "netem_stage.hpp"
#include "cellguard/rt/clock.hpp"

namespace {

using cellguard::rt::monotonic_now_ns;
using cellguard::net::CellLab;
using nlohmann::json;

enum class Path { kOverride, kRobotState, kLink, kSensor };
enum class Kind { kLoss, kPartition, kStage };
enum class Expect { kStop, kRun, kAny };

struct FaultCase {
  std::string name;
  Path path;
  Kind kind;
  double loss_pct{0.0};
  std::string stage;  // cellguard-netem parameters while the fault is on
  double duration_s{2.0};
  Expect expect{Expect::kAny};
  bool ci{true};
  std::string what;  // for the table
};

const char* path_name(Path p) {
  switch (p) {
    case Path::kOverride: return "override (controller -> robot)";
    case Path::kRobotState: return "robot state (robot -> controller)";
    case Path::kLink: return "controller <-> robot, both directions";
    case Path::kSensor: return "sensor (sensor node -> controller)";
  }
  return "?";
}

std::vector<std::pair<std::string, std::string>> directions(Path p) {
  switch (p) {
    case Path::kOverride: return {{"controller", "robot"}};
    case Path::kRobotState: return {{"robot", "controller"}};
    case Path::kLink: return {{"controller", "robot"}, {"robot", "controller"}};
    case Path::kSensor: return {{"sensor", "controller"}};
  }
  return {};
}

std::vector<FaultCase> matrix() {
  using P = Path;
  using K = Kind;
  using E = Expect;
  std::vector<FaultCase> m = {
      // Override path.
      {"override_loss_1", P::kOverride, K::kLoss, 1.0, "", 3.0, E::kAny, false, "loss 1 %"},
      {"override_loss_10", P::kOverride, K::kLoss, 10.0, "", 3.0, E::kAny, true, "loss 10 %"},
      {"override_loss_50", P::kOverride, K::kLoss, 50.0, "", 3.0, E::kAny, true, "loss 50 %"},
      {"override_bursts", P::kOverride, K::kStage, 0.0, "burst_rate_hz=4 burst_mean_ms=25", 4.0, E::kStop, true,
       "loss bursts 4/s, mean 25 ms"},
      {"override_partition_100ms", P::kOverride, K::kPartition, 0.0, "", 0.1, E::kStop, true, "partition 100 ms"},
      {"override_partition_2s", P::kOverride, K::kPartition, 0.0, "", 2.0, E::kStop, true, "partition 2 s"},
      {"override_delay_5ms", P::kOverride, K::kStage, 0.0, "delay_ms=5", 3.0, E::kRun, false, "delay 5 ms"},
      {"override_delay_30ms", P::kOverride, K::kStage, 0.0, "delay_ms=30", 3.0, E::kStop, true, "delay 30 ms"},
      {"override_jitter", P::kOverride, K::kStage, 0.0, "delay_ms=8 jitter_ms=6", 3.0, E::kAny, true,
       "delay 8 +- 6 ms"},
      {"override_reorder", P::kOverride, K::kStage, 0.0, "reorder_pct=20 reorder_gap_ms=5", 3.0, E::kAny, true,
       "reorder 20 %, held 5 ms"},
      {"override_duplicate", P::kOverride, K::kStage, 0.0, "duplicate_pct=20", 3.0, E::kRun, true, "duplicate 20 %"},
      // Robot state path (the controller's SR-01 stop, then its stop command to the robot).
      {"robot_state_partition_2s", P::kRobotState, K::kPartition, 0.0, "", 2.0, E::kStop, true,
       "partition 2 s (asymmetric)"},
      {"robot_state_delay_30ms", P::kRobotState, K::kStage, 0.0, "delay_ms=30", 3.0, E::kStop, false, "delay 30 ms"},
      {"robot_state_loss_50", P::kRobotState, K::kLoss, 50.0, "", 3.0, E::kAny, false, "loss 50 %"},
      // Both directions.
      {"link_partition_100ms", P::kLink, K::kPartition, 0.0, "", 0.1, E::kStop, false, "partition 100 ms"},
      {"link_partition_2s", P::kLink, K::kPartition, 0.0, "", 2.0, E::kStop, true, "partition 2 s"},
      {"link_loss_10", P::kLink, K::kLoss, 10.0, "", 5.0, E::kAny, false, "loss 10 %"},
      // Sensor path: the camera on the sensor node (its watchdog: max age 100 ms, SR-01).
      {"sensor_loss_1", P::kSensor, K::kLoss, 1.0, "", 5.0, E::kAny, false, "loss 1 %"},
      {"sensor_loss_10", P::kSensor, K::kLoss, 10.0, "", 5.0, E::kAny, false, "loss 10 %"},
      {"sensor_loss_50", P::kSensor, K::kLoss, 50.0, "", 3.0, E::kAny, true, "loss 50 %"},
      {"sensor_partition_100ms", P::kSensor, K::kPartition, 0.0, "", 0.1, E::kStop, false, "partition 100 ms"},
      {"sensor_partition_2s", P::kSensor, K::kPartition, 0.0, "", 2.0, E::kStop, true, "partition 2 s"},
      {"sensor_delay_150ms", P::kSensor, K::kStage, 0.0, "delay_ms=150", 3.0, E::kStop, true,
       "delay 150 ms (restamping would hide it)"},
      {"sensor_jitter", P::kSensor, K::kStage, 0.0, "delay_ms=30 jitter_ms=20", 3.0, E::kAny, false, "delay 30 +- 20 ms"},
      // Longer and further variants (outside CI).
      {"override_loss_1_long", P::kOverride, K::kLoss, 1.0, "", 30.0, E::kAny, false, "loss 1 %, 30 s"},
      {"override_loss_10_long", P::kOverride, K::kLoss, 10.0, "", 30.0, E::kAny, false, "loss 10 %, 30 s"},
      {"override_loss_50_long", P::kOverride, K::kLoss, 50.0, "", 30.0, E::kAny, false, "loss 50 %, 30 s"},
      {"override_bursts_long", P::kOverride, K::kStage, 0.0, "burst_rate_hz=2 burst_mean_ms=10", 30.0, E::kAny, false,
       "loss bursts 2/s, mean 10 ms, 30 s"},
      {"override_delay_15ms", P::kOverride, K::kStage, 0.0, "delay_ms=15", 5.0, E::kAny, false, "delay 15 ms"},
      {"override_delay_19ms", P::kOverride, K::kStage, 0.0, "delay_ms=19", 5.0, E::kAny, false, "delay 19 ms"},
      {"override_delay_21ms", P::kOverride, K::kStage, 0.0, "delay_ms=21", 5.0, E::kStop, false, "delay 21 ms"},
      {"override_jitter_wide", P::kOverride, K::kStage, 0.0, "delay_ms=15 jitter_ms=10 jitter_fifo=false", 10.0,
       E::kAny, false, "delay 15 +- 10 ms, reordering"},
      {"override_reorder_wide", P::kOverride, K::kStage, 0.0, "reorder_pct=50 reorder_gap_ms=15", 10.0, E::kAny, false,
       "reorder 50 %, held 15 ms"},
      {"override_duplicate_all", P::kOverride, K::kStage, 0.0, "duplicate_pct=100", 10.0, E::kRun, false,
       "duplicate 100 %"},
      {"override_partition_10s", P::kOverride, K::kPartition, 0.0, "", 10.0, E::kStop, false, "partition 10 s"},
      {"robot_state_delay_5ms", P::kRobotState, K::kStage, 0.0, "delay_ms=5", 5.0, E::kAny, false, "delay 5 ms"},
      {"robot_state_loss_10", P::kRobotState, K::kLoss, 10.0, "", 10.0, E::kAny, false, "loss 10 %"},
      {"link_delay_30ms", P::kLink, K::kStage, 0.0, "delay_ms=30", 3.0, E::kStop, false, "delay 30 ms both ways"},
      {"link_loss_50", P::kLink, K::kLoss, 50.0, "", 10.0, E::kAny, false, "loss 50 % both ways"},
      {"sensor_bursts", P::kSensor, K::kStage, 0.0, "burst_rate_hz=2 burst_mean_ms=60", 10.0, E::kAny, false,
       "loss bursts 2/s, mean 60 ms"},
      {"sensor_delay_80ms", P::kSensor, K::kStage, 0.0, "delay_ms=80", 5.0, E::kAny, false, "delay 80 ms"},
      {"sensor_reorder", P::kSensor, K::kStage, 0.0, "reorder_pct=30 reorder_gap_ms=40", 5.0, E::kAny, false,
       "reorder 30 %, held 40 ms"},
      {"sensor_duplicate", P::kSensor, K::kStage, 0.0, "duplicate_pct=50", 5.0, E::kRun, false, "duplicate 50 %"},
  };
  return m;
}

volatile sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

void sleep_s(double s) {
  const std::int64_t end = monotonic_now_ns() + static_cast<std::int64_t>(s * 1e9);
  while (monotonic_now_ns() < end && g_signal == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

/// Waits until the robot applies motion (the controller is active): synchronisation only.
bool wait_moving(CellLab& cell, double timeout_s) {
  const std::int64_t end = monotonic_now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  const std::string path = cell.dir() + "/robot_trajectory.csv";
  while (monotonic_now_ns() < end && g_signal == 0) {
    std::ifstream f(path);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<long long>(f.tellg());
    f.seekg(std::max(0LL, size - 4000));
    std::string line;
    std::string last;
    while (std::getline(f, line)) {
      if (!line.empty()) last = line;
    }
    if (last.find(",follow_path,0,") != std::string::npos || last.find(",velocity,0,") != std::string::npos) return true;
    if (!cell.dead_process().empty()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

struct CaseResult {
  FaultCase c;
  bool ran{false};
  bool pass{false};
  std::string error;
  std::int64_t on_ns{0};
  std::int64_t off_ns{0};
  std::uint64_t dropped{0};
  std::vector<std::string> stage_stats;
  cellguard::hil::LinkJudgeResult judge;
  std::vector<std::string> expectation_failures;
  std::optional<double> recovery_ms;  ///< fault removed -> the robot applies motion again
  double wall_s{0.0};
};

CaseResult run_case(const FaultCase& fc, const std::string& out_dir) {
  CaseResult res;
  res.c = fc;
  const std::int64_t wall0 = monotonic_now_ns();
  std::string err;
  cellguard::net::CellLabOptions o;
  o.name = fc.name;
  o.out_dir = out_dir;
  o.sensor_node = fc.path == Path::kSensor;
  std::unique_ptr<CellLab> cell = CellLab::start(o, err);
  if (!cell) {
    res.error = err;
    return res;
  }
  if (!cell->wait_running(30.0) || !wait_moving(*cell, 30.0)) {
    res.error = "the cell did not start moving (" + cell->dead_process() + " exited?); see " + cell->dir();
    return res;
  }
  const auto dirs = directions(fc.path);
  std::vector<std::unique_ptr<cellguard::net::NetemStage>> stages;
  if (fc.kind == Kind::kStage) {
    int q = 20;
    for (const auto& [from, to] : dirs) {
      auto st = std::make_unique<cellguard::net::NetemStage>();
      if (!st->start(cell->lab(), CELLGUARD_NETEM_EXE, from, to, q++, "", 13, cell->dir() + "/netem_" + from + "_" + to + ".jsonl", err)) {
        res.error = err;
        return res;
      }
      stages.push_back(std::move(st));
    }
  }
  sleep_s(0.6);
  const std::int64_t t_fault = monotonic_now_ns();
  bool ok = true;
  for (std::size_t k = 0; k < dirs.size() && ok; ++k) {
    const auto& [from, to] = dirs[k];
    switch (fc.kind) {
      case Kind::kLoss: ok = cell->lab().set_loss(from, to, fc.loss_pct, err); break;
      case Kind::kPartition: ok = cell->lab().set_partition(from, to, true, err); break;
      case Kind::kStage: {
        const auto t = stages[k]->set(fc.stage);
        ok = t.has_value();
        if (!ok) err = "the impairment stage did not take '" + fc.stage + "'";
        break;
      }
    }
  }
  res.on_ns = monotonic_now_ns();
  if (!ok) {
    res.error = err;
    return res;
  }
  sleep_s(fc.duration_s - static_cast<double>(res.on_ns - t_fault) * 1e-9);
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const auto& [from, to] = dirs[k];
    switch (fc.kind) {
      case Kind::kLoss:
        res.dropped += cell->lab().dropped(from, to);
        (void)cell->lab().set_loss(from, to, 0.0, err);
        break;
      case Kind::kPartition:
        res.dropped += cell->lab().dropped(from, to);
        (void)cell->lab().set_partition(from, to, false, err);
        break;
      case Kind::kStage:
        (void)stages[k]->clear();
        res.stage_stats.push_back(stages[k]->stats());
        break;
    }
  }
  res.off_ns = monotonic_now_ns();
  // Recovery: the robot's hold-off, the controller's recovery hold-off, and some margin.
  const auto& cfg = cell->config();
  const double recover_s = static_cast<double>(cfg.robot.resume_holdoff_ns + cfg.supervisor.recovery_holdoff_ns) * 1e-9 + 1.0;
  sleep_s(recover_s);
  const std::int64_t t_end = monotonic_now_ns();
  const std::string dead = cell->dead_process();
  for (auto& st : stages) st->stop();
  cell->stop();
  res.ran = true;
  if (!dead.empty()) {
    res.error = "the " + dead + " exited during the run";
    return res;
  }
  const cellguard::net::CellLogs logs = cell->read();
  if (!logs.error.empty()) {
    res.error = logs.error;
    return res;
  }
  res.judge = cellguard::hil::judge_link(logs.robot, logs.record.ticks, logs.record.consumed, cell->judge_config(),
                                         t_fault - 500'000'000, t_end - 100'000'000);
  // The fault must have been real, and where it must bite, it must have bitten.
  if ((fc.kind == Kind::kLoss || fc.kind == Kind::kPartition) && res.dropped == 0) {
    res.expectation_failures.push_back("the link filter dropped nothing: the fault was not applied");
  }
  for (const std::string& s : res.stage_stats) {
    if (cellguard::net::NetemStage::field(s, "packets").value_or(0) == 0) {
      res.expectation_failures.push_back("the impairment stage saw no packet: " + s);
    }
  }
  const bool override_stopped = !res.judge.gaps.empty();
  const bool controller_stopped = !res.judge.stream_gaps.empty();
  if (fc.expect == Expect::kStop && !override_stopped && !controller_stopped) {
    res.expectation_failures.push_back("a fault longer than the deadline / max age caused no gap and no stop");
  }
  // Recovery: motion applied again after the fault ended (the first period of it).
  for (const auto& row : logs.robot) {
    if (row.t_ns > res.off_ns && !row.stopping() && row.override_seq != 0) {
      res.recovery_ms = static_cast<double>(row.t_ns - res.off_ns) * 1e-6;
      break;
    }
  }
  if (!res.recovery_ms) res.expectation_failures.push_back("the robot did not move again after the fault");
  res.pass = res.judge.pass && res.expectation_failures.empty();
  res.wall_s = static_cast<double>(monotonic_now_ns() - wall0) * 1e-9;
  std::ofstream(cell->dir() + "/judge.json") << res.judge.to_json().dump(1);
  return res;
}

std::string fmt(const std::optional<double>& v, int decimals = 1) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, *v);
  return b;
}

void print_tables(const std::vector<CaseResult>& rs, double deadline_ms, double period_ms, double holdoff_ms) {
  for (const Path p : {Path::kOverride, Path::kRobotState, Path::kLink, Path::kSensor}) {
    bool any = false;
    for (const auto& r : rs) any = any || r.c.path == p;
    if (!any) continue;
    std::printf("\n%s -- bounds: override age <= %.0f ms, stop after a gap <= %.0f ms, resume >= %.0f ms hold-off\n",
                path_name(p), deadline_ms, deadline_ms + period_ms, holdoff_ms);
    std::printf("%-26s %-30s %8s | %9s %5s %9s %7s %9s %7s | %6s %9s %7s %6s | %7s %7s | %s\n", "case", "fault",
                "applied", "oldest", "gaps", "stop max", "stall", "resume", "holdoff", "ctl", "ctl stop", "stall",
                "bound", "clk bad", "moving", "verdict");
    std::printf("%-26s %-30s %8s | %9s %5s %9s %7s %9s %7s | %6s %9s %7s %6s | %7s %7s |\n", "", "", "", "ms", "", "ms",
                "ms", "ms max", "viol.", "gaps", "ms max", "ms", "ms", "", "again ms");
    for (const auto& r : rs) {
      if (r.c.path != p) continue;
      std::string applied = "-";
      if (r.c.kind != Kind::kStage) {
        applied = std::to_string(r.dropped) + " dr";
      } else if (!r.stage_stats.empty()) {
        applied = std::to_string(cellguard::net::NetemStage::field(r.stage_stats[0], "packets").value_or(0)) + " pk";
      }
      if (!r.ran || !r.error.empty()) {
        std::printf("%-26s %-30s  ERROR: %s\n", r.c.name.c_str(), r.c.what.c_str(), r.error.c_str());
        continue;
      }
      const auto& j = r.judge;
      double bound = 0.0;
      // The longest stall of the robot interface / the loop before a stop that came after its
      // bound (the process did not run: this VM), 0 when every stop was within it.
      double stall = 0.0;
      double ctl_stall = 0.0;
      for (const auto& g : j.gaps) {
        if (g.stop_ms && *g.stop_ms > deadline_ms + period_ms) stall = std::max(stall, g.stall_ms);
      }
      for (const auto& g : j.stream_gaps) {
        bound = g.bound_ms;
        if (g.stop_ms && *g.stop_ms > g.bound_ms) ctl_stall = std::max(ctl_stall, g.stall_ms);
      }
      std::printf("%-26s %-30s %8s | %9.2f %5zu %9s %7.1f %9s %7" PRIu64 " | %6zu %9s %7.1f %6s | %7" PRIu64
                  " %7s | %s\n",
                  r.c.name.c_str(), r.c.what.c_str(), applied.c_str(), j.oldest_applied_ms, j.gaps.size(),
                  fmt(j.max_stop_ms).c_str(), stall, fmt(j.max_resume_ms).c_str(), j.holdoff_violations,
                  j.stream_gaps.size(), fmt(j.max_stream_stop_ms).c_str(), ctl_stall,
                  j.stream_gaps.empty() ? "-" : fmt(bound, 0).c_str(),
                  j.made_later_than_truth + j.robot_stamps_later_than_truth, r.recovery_ms ? fmt(r.recovery_ms, 0).c_str() : "NO",
                  r.pass ? "PASS" : "FAIL");
      for (const auto& f : j.failures) std::printf("    judge: %s\n", f.c_str());
      for (const auto& f : r.expectation_failures) std::printf("    run: %s\n", f.c_str());
    }
  }
  std::printf("\nclock estimates (truth: one clock): the robot's override age overestimate p50/max, the controller's "
              "robot-state age overestimate p50/max, true override delay p50/max (ms)\n");
  for (const auto& r : rs) {
    if (!r.ran || !r.error.empty()) continue;
    const auto& j = r.judge;
    std::printf("  %-26s robot %.3f / %.3f   controller %.3f / %.3f   delay %.3f / %.3f\n", r.c.name.c_str(),
                j.made_overestimate_p50_ms, j.made_overestimate_max_ms, j.robot_stamp_overestimate_p50_ms,
                j.robot_stamp_overestimate_max_ms, j.override_delay_p50_ms, j.override_delay_max_ms);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string which = "ci";
  std::vector<std::string> only;
  std::string out = (std::filesystem::temp_directory_path() / ("cellguard-net-faults-" + std::to_string(getpid()))).string();
  std::string json_path;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--matrix" && i + 1 < argc) {
      which = argv[++i];
    } else if (a == "--only" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string t;
      while (std::getline(ss, t, ',')) only.push_back(t);
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--list") {
      list = true;
    } else {
      std::fprintf(stderr, "usage: cellguard-net-faults [--matrix ci|full] [--only NAME,...] [--out DIR] [--json FILE] [--list]\n");
      return 2;
    }
  }
  if (which != "ci" && which != "full") {
    std::fprintf(stderr, "cellguard-net-faults: --matrix ci|full\n");
    return 2;
  }
  std::vector<FaultCase> cases;
  for (const FaultCase& c : matrix()) {
    if (!only.empty()) {
      if (std::find(only.begin(), only.end(), c.name) != only.end()) cases.push_back(c);
    } else if (which == "full" || c.ci) {
      cases.push_back(c);
    }
  }
  if (list || cases.empty()) {
    for (const FaultCase& c : matrix()) std::printf("%-28s %s%s\n", c.name.c_str(), c.what.c_str(), c.ci ? "  [ci]" : "");
    return cases.empty() ? 2 : 0;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  std::filesystem::create_directories(out);
  std::vector<CaseResult> results;
  bool all = true;
  double deadline_ms = 20.0;
  double period_ms = 1.0;
  double holdoff_ms = 200.0;
  for (const FaultCase& c : cases) {
    if (g_signal != 0) break;
    std::fprintf(stderr, "cellguard-net-faults: %s (%s, %.1f s) ...\n", c.name.c_str(), c.what.c_str(), c.duration_s);
    results.push_back(run_case(c, out));
    const CaseResult& r = results.back();
    all = all && r.pass;
    std::fprintf(stderr, "  %s in %.1f s%s%s\n", r.pass ? "PASS" : "FAIL", r.wall_s, r.error.empty() ? "" : ": ",
                 r.error.c_str());
  }
  {
    // Bounds as configured (every case derives its cell from config/cell.yaml).
    const auto loaded = cellguard::config::load_file(std::string(CELLGUARD_SOURCE_DIR) + "/config/cell.yaml");
    if (loaded.ok()) {
      deadline_ms = static_cast<double>(loaded.config->link.override_deadline_ns) * 1e-6;
      period_ms = static_cast<double>(loaded.config->robot.period_ns) * 1e-6;
      holdoff_ms = static_cast<double>(loaded.config->robot.resume_holdoff_ns) * 1e-6;
    }
  }
  print_tables(results, deadline_ms, period_ms, holdoff_ms);
  json j = json::array();
  for (const auto& r : results) {
    j.push_back({{"case", r.c.name}, {"fault", r.c.what}, {"path", path_name(r.c.path)}, {"duration_s", r.c.duration_s},
                 {"pass", r.pass}, {"error", r.error}, {"dropped", r.dropped}, {"stage_stats", r.stage_stats},
                 {"expectation_failures", r.expectation_failures}, {"wall_s", r.wall_s},
                 {"recovery_ms", r.recovery_ms ? json(*r.recovery_ms) : json(nullptr)},
                 {"judge", r.ran && r.error.empty() ? r.judge.to_json() : json(nullptr)}});
  }
  const std::string jp = json_path.empty() ? out + "/summary.json" : json_path;
  std::ofstream(jp) << j.dump(1);
  std::printf("output: %s (summary %s)\n", out.c_str(), jp.c_str());
  if (g_signal != 0) return 128 + g_signal;
  return all && results.size() == cases.size() ? 0 : 1;
}
