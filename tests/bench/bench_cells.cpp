// Many cells on one machine (issue 13, SR-15): N complete cells -- the real controller
// (`cellguard run`), the real robot interface with its simulated robot (`cellguard-robot`) and
// synthetic sensors -- each in its own DDS partition of one domain, all on this host over
// loopback. For each N it reports what a plant needs to size its hosts:
//   - override latency, controller tick -> robot receipt (the tick's time from the controller's
//     record log, the receipt from the robot's trajectory log; one host, one clock), p50/p99;
//   - CPU per cell (controller + robot, fraction of one core over the measurement window, from
//     /proc/<pid>/stat) and memory per cell (PSS from /proc/<pid>/smaps_rollup: shared
//     libraries counted once across the cells);
//   - discovery: process start -> first override received by the robot, and -> robot running;
//   - robot protective stops and controller stop ticks during the window (saturation shows
//     here first: late overrides stop the robot, late robot states stop the controller);
//   - a check that no sample ever crossed cells: every sensor frame a controller consumed
//     carries its own cell's signature (sequence numbers (cell + 1) << 40 | k), no receiver
//     rejected a sample (another cell's stream would interleave sequence numbers), and no side
//     accepted more samples than its own peer sent.
//
//   cellguard-bench-cells [N|N1,N2,...] [--duration-s S] [--warmup-s S] [--sensors remote|local|none]
//                         [--config CELL.yaml] [--out DIR] [--json FILE]
//
// sensors: remote (default) -- this process publishes each cell's obstacle and skeleton frames
// at 30 Hz from one participant per cell (as a sensor node would; its own CPU is reported
// apart); local -- every controller runs its own synthetic camera and Kinect pipelines
// (rendering + detection on the controller host); none -- robot link only.
// Not a CI test: it loads the machine on purpose. Figures: tests/net/README.md.
#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellguard/config/config.hpp"
#include "cellguard/hil/cell_config.hpp"
#include "cellguard/hil/judge.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/hil/record_log.hpp"
#include "cellguard/hil/robot_log.hpp"
#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/dds_xml.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/writer.hpp"
#include "cellguard/rt/clock.hpp"

namespace {

namespace fs = std::filesystem;
using cellguard::rt::monotonic_now_ns;

constexpr std::uint64_t kSignatureShift = 40;

struct Options {
  std::vector<int> counts{1, 2, 4, 8, 16};
  double duration_s{15.0};
  double warmup_s{3.0};
  std::string sensors{"remote"};
  std::string config{CELLGUARD_SOURCE_DIR "/config/cell.yaml"};
  std::string out{};
  std::string json{};
  std::string controller{CELLGUARD_BENCH_CONTROLLER};
  std::string robot{CELLGUARD_BENCH_ROBOT};
};

struct ProcStat {
  double cpu_s{0.0};
  double pss_mb{0.0};
  double rss_mb{0.0};
};

ProcStat proc_stat(pid_t pid) {
  ProcStat s;
  {
    std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (std::getline(f, line)) {
      const auto close = line.rfind(')');
      std::istringstream rest(line.substr(close + 2));
      std::vector<std::string> fields;
      std::string w;
      while (rest >> w) fields.push_back(w);
      // After "(comm) ": state(0) ... utime(11) stime(12), in clock ticks.
      if (fields.size() > 12) {
        s.cpu_s = (std::stod(fields[11]) + std::stod(fields[12])) / static_cast<double>(sysconf(_SC_CLK_TCK));
      }
    }
  }
  std::ifstream m("/proc/" + std::to_string(pid) + "/smaps_rollup");
  std::string key;
  double kb = 0;
  std::string unit;
  std::string line;
  while (std::getline(m, line)) {
    std::istringstream l(line);
    l >> key >> kb >> unit;
    if (key == "Pss:") s.pss_mb = kb / 1024.0;
    if (key == "Rss:") s.rss_mb = kb / 1024.0;
  }
  return s;
}

/// Busy fraction of the whole machine between two /proc/stat readings.
struct CpuTotals {
  double busy{0};
  double total{0};
};
CpuTotals cpu_totals() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  f >> cpu;
  std::vector<double> v;
  double x;
  for (int i = 0; i < 8 && (f >> x); ++i) v.push_back(x);
  CpuTotals t;
  for (double a : v) t.total += a;
  t.busy = t.total - (v.size() > 4 ? v[3] + v[4] : 0.0);  // idle + iowait
  return t;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) ;
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream f(path);
  std::string l;
  while (std::getline(f, l)) out.push_back(l);
  return out;
}

std::optional<long long> json_int(const std::string& line, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const auto p = line.find(k);
  if (p == std::string::npos) return std::nullopt;
  return std::stoll(line.substr(p + k.size()));
}

/// "name N" (a number after the words) in the controller's last log line.
std::optional<unsigned long long> after(const std::string& text, const std::string& words) {
  const auto p = text.rfind(words);
  if (p == std::string::npos) return std::nullopt;
  return std::strtoull(text.c_str() + p + words.size(), nullptr, 10);
}

struct Cell {
  int index{0};
  std::string dir;
  std::string partition;
  std::string config;
  cellguard::hil::ChildProcess robot;
  cellguard::hil::ChildProcess controller;
  std::int64_t launched_ns{0};
  ProcStat ctrl_a, ctrl_b, robot_a, robot_b;
  // Results
  std::vector<double> latency_ms;
  double discovery_ms{std::nan("")};
  double running_ms{std::nan("")};
  std::uint64_t robot_stops{0};
  std::uint64_t stop_ticks{0};
  std::uint64_t window_ticks{0};
  std::uint64_t deadline_misses{0};
  bool crossed{false};
  std::string cross_note;
  std::uint64_t unverified_overrides{0};  ///< received, in ticks the record log lost
  std::string error;
};

/// One cell's synthetic sensor node: obstacle and skeleton frames at 30 Hz in its partition,
/// signed with the cell's index in the high bits of the sequence number; it answers the
/// controller's clock probes as `cellguard node` does (the controller dates remote frames only
/// with an estimate of the node's clock).
class SensorNode {
 public:
  SensorNode(const cellguard::link::LinkParams& lp, int cell)
      : cell_(cell), part_(lp), clock_(part_, clock_options()) {
    auto o = std::make_unique<cellguard::link::wire::ObstacleFrame>();
    obstacles_ = cellguard::link::RegisteredWriter(part_, cellguard::link::Topic::kObstacles, o.get());
    auto s = std::make_unique<cellguard::link::wire::SkeletonFrame>();
    skeletons_ = cellguard::link::RegisteredWriter(part_, cellguard::link::Topic::kSkeletons, s.get());
    clock_.start();
  }
  SensorNode(const SensorNode&) = delete;
  SensorNode& operator=(const SensorNode&) = delete;
  ~SensorNode() { clock_.stop(); }
  void publish(std::int64_t now_ns) {
    ++k_;
    const std::uint64_t seq = (static_cast<std::uint64_t>(cell_ + 1) << kSignatureShift) | k_;
    cellguard::core::ObstacleFrame f{};
    f.stamp_ns = now_ns;
    f.seq = seq;
    f.threshold = 30.0;
    f.count = 1;  // a crate far outside the robot's reach: a real frame, no effect on the decision
    f.obstacles[0].center_m = {3.0, 3.0, 0.0};
    f.obstacles[0].length_m = 0.3;
    f.obstacles[0].width_m = 0.3;
    f.obstacles[0].px = {10, 10, 20, 20};
    f.obstacles[0].area_px = 400;
    cellguard::link::to_wire(f, *ow_);
    writes_ += obstacles_.write(ow_.get()) >= 0 ? 1U : 0U;
    cellguard::core::SkeletonFrame sk{};
    sk.stamp_ns = now_ns;
    sk.seq = seq;
    sk.count = 0;
    cellguard::link::to_wire(sk, *sw_);
    writes_ += skeletons_.write(sw_.get()) >= 0 ? 1U : 0U;
  }
  [[nodiscard]] std::uint64_t writes() const { return writes_; }

 private:
  int cell_;
  static cellguard::link::ClockSyncOptions clock_options() {
    cellguard::link::ClockSyncOptions o;
    o.own_streams = cellguard::link::kStreamBitObstacles | cellguard::link::kStreamBitSkeletons;
    return o;
  }
  cellguard::link::Participant part_;
  cellguard::link::ClockSync clock_;
  cellguard::link::RegisteredWriter obstacles_;
  cellguard::link::RegisteredWriter skeletons_;
  std::unique_ptr<cellguard::link::wire::ObstacleFrame> ow_ = std::make_unique<cellguard::link::wire::ObstacleFrame>();
  std::unique_ptr<cellguard::link::wire::SkeletonFrame> sw_ = std::make_unique<cellguard::link::wire::SkeletonFrame>();
  std::uint64_t k_{0};
  std::uint64_t writes_{0};
};

volatile sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

struct RunSummary {
  int n{0};
  bool ok{true};
  std::string error;
  double lat_p50_ms{0}, lat_p99_ms{0}, lat_max_ms{0}, worst_cell_p99_ms{0};
  double cpu_per_cell{0}, ctrl_cpu{0}, robot_cpu{0}, sensor_cpu_total{0};
  double pss_per_cell_mb{0}, rss_ctrl_mb{0}, rss_robot_mb{0};
  double discovery_p50_ms{0}, discovery_max_ms{0}, running_max_ms{0};
  std::uint64_t robot_stops{0};
  double stop_tick_fraction{0};
  std::uint64_t deadline_misses{0};
  double machine_busy{0};
  bool crossed{false};
  std::string cross_note;
  std::uint64_t unverified_overrides{0};  ///< received in ticks the record logs lost (not checked)
  std::map<std::string, std::uint64_t> stop_reasons;  ///< controller stop ticks by reason, all cells
};

RunSummary run_cells(int n, const Options& opt) {
  RunSummary sum;
  sum.n = n;
  const fs::path root = fs::path(opt.out) / ("n" + std::to_string(n));
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root);
  // Every process of every cell on this host: participant indices for all of them.
  cellguard::link::UnicastXml ux;
  ux.max_auto_participant_index = std::min(120, 3 * n + 4);
  const std::string xml = cellguard::link::unicast_dds_xml(ux);

  std::vector<std::unique_ptr<Cell>> cells;
  for (int i = 0; i < n; ++i) {
    auto c = std::make_unique<Cell>();
    c->index = i;
    c->dir = (root / ("cell" + std::to_string(i))).string();
    fs::create_directories(c->dir);
    c->partition = "cgbench-" + std::to_string(getpid()) + "-n" + std::to_string(n) + "-c" + std::to_string(i);
    std::ostringstream o;
    o << "cell: {name: bench-cell-" << i << "}\n"
      << "record: {path: " << c->dir << "/controller.rec}\n"
      << "evidence: {path: " << c->dir << "/evidence.json}\n"
      // Lab cells (no PKI per bench cell): the bench measures the link's load, not its security.
      << "link: {security: {enabled: false}, partition: " << c->partition << ", dds_config: '" << xml << "'";
    if (opt.sensors == "remote") {
      o << ", subscribe_obstacles: true, subscribe_skeletons: true}\n"
        << "camera: {enabled: false}\nkinect: {enabled: false}\n";
    } else if (opt.sensors == "none") {
      o << "}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
        << "watchdog: {camera: {required: false}, kinect: {required: false}}\n";
    } else {
      o << "}\n";
    }
    o << "robot_interface: {trajectory_file: " << c->dir << "/robot_trajectory.csv}\n";
    const auto d = cellguard::hil::merge_cell_config(opt.config, o.str(), "# cellguard-bench-cells, cell " + std::to_string(i) + "\n");
    if (!d.ok()) {
      sum.ok = false;
      sum.error = d.error;
      return sum;
    }
    c->config = c->dir + "/cell.yaml";
    std::ofstream(c->config) << d.controller_yaml;
    cells.push_back(std::move(c));
  }

  // Sensor nodes (remote): one participant per cell in this process.
  std::vector<std::unique_ptr<SensorNode>> nodes;
  if (opt.sensors == "remote") {
    for (auto& c : cells) {
      const auto loaded = cellguard::config::load_file(c->config);
      if (!loaded.ok()) {
        sum.ok = false;
        sum.error = c->config + ": " + loaded.errors.front().format();
        return sum;
      }
      nodes.push_back(std::make_unique<SensorNode>(loaded.config->link, c->index));
    }
  }
  std::atomic<bool> stop_sensors{false};
  std::thread sensor_thread;
  if (!nodes.empty()) {
    sensor_thread = std::thread([&] {
      std::int64_t next = monotonic_now_ns();
      while (!stop_sensors.load()) {
        for (auto& s : nodes) s->publish(monotonic_now_ns());
        next += 33'333'333;
        timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      }
    });
  }

  // Launch every cell at once: discovery under the storm of all of them.
  for (auto& c : cells) {
    std::string err;
    cellguard::hil::ChildOptions ro;
    ro.argv = {opt.robot, "--config", c->config};
    ro.stdout_path = c->dir + "/robot.jsonl";
    ro.stderr_path = c->dir + "/robot.log";
    cellguard::hil::ChildOptions co;
    co.argv = {opt.controller, "run", "--config", c->config};
    co.stdout_path = c->dir + "/controller.log";
    c->launched_ns = monotonic_now_ns();
    if (!c->robot.start(ro, err) || !c->controller.start(co, err)) {
      c->error = err;
      sum.ok = false;
    }
  }
  // Until every robot runs (resumed after its hold-off), at most 60 s.
  const std::int64_t give_up = monotonic_now_ns() + 60'000'000'000;
  for (;;) {
    bool all = true;
    for (auto& c : cells) {
      if (read_text(c->dir + "/robot.jsonl").find("\"event\": \"resume\"") == std::string::npos) all = false;
    }
    if (all || monotonic_now_ns() > give_up || g_signal != 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(opt.warmup_s * 1000)));
  // Measurement window.
  const std::int64_t w0 = monotonic_now_ns();
  const CpuTotals m0 = cpu_totals();
  const ProcStat self0 = proc_stat(getpid());
  for (auto& c : cells) {
    c->ctrl_a = proc_stat(c->controller.pid());
    c->robot_a = proc_stat(c->robot.pid());
  }
  const std::int64_t w_end = w0 + static_cast<std::int64_t>(opt.duration_s * 1e9);
  while (monotonic_now_ns() < w_end && g_signal == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::int64_t w1 = monotonic_now_ns();
  const CpuTotals m1 = cpu_totals();
  const ProcStat self1 = proc_stat(getpid());
  for (auto& c : cells) {
    c->ctrl_b = proc_stat(c->controller.pid());
    c->robot_b = proc_stat(c->robot.pid());
  }
  // Teardown: controllers first (final stop, record log closed), then robots, then sensors.
  for (auto& c : cells) c->controller.signal_group(SIGTERM);
  for (auto& c : cells) (void)c->controller.stop(5'000'000'000);
  for (auto& c : cells) (void)c->robot.stop(3'000'000'000);
  stop_sensors = true;
  if (sensor_thread.joinable()) sensor_thread.join();
  std::vector<std::uint64_t> node_writes;
  for (auto& s : nodes) node_writes.push_back(s->writes());
  nodes.clear();

  const double window_s = static_cast<double>(w1 - w0) * 1e-9;
  sum.machine_busy = m1.total > m0.total ? (m1.busy - m0.busy) / (m1.total - m0.total) : 0.0;
  sum.sensor_cpu_total = (self1.cpu_s - self0.cpu_s) / window_s;
  std::vector<double> all_lat;
  std::vector<double> disc;
  std::vector<double> cell_cpu;
  std::vector<double> ctrl_cpu;
  std::vector<double> robot_cpu;
  std::vector<double> pss;
  std::vector<double> rss_c;
  std::vector<double> rss_r;
  std::uint64_t stop_ticks = 0;
  std::uint64_t window_ticks = 0;
  for (auto& c : cells) {
    const double cc = (c->ctrl_b.cpu_s - c->ctrl_a.cpu_s) / window_s;
    const double rc = (c->robot_b.cpu_s - c->robot_a.cpu_s) / window_s;
    ctrl_cpu.push_back(cc);
    robot_cpu.push_back(rc);
    cell_cpu.push_back(cc + rc);
    pss.push_back(c->ctrl_b.pss_mb + c->robot_b.pss_mb);
    rss_c.push_back(c->ctrl_b.rss_mb);
    rss_r.push_back(c->robot_b.rss_mb);

    const cellguard::hil::RecordLogData rl = cellguard::hil::read_record_log(c->dir + "/controller.rec");
    std::vector<cellguard::hil::RobotSample> traj;
    std::string err;
    if (!rl.opened || !cellguard::hil::read_robot_trajectory(c->dir + "/robot_trajectory.csv", traj, err)) {
      c->error = rl.opened ? err : rl.message;
      sum.ok = false;
      continue;
    }
    std::map<std::uint64_t, std::int64_t> tick_of;  // override seq -> tick time
    for (const auto& t : rl.ticks) {
      tick_of[t.override_seq] = t.now_ns;
      if (t.now_ns >= w0 && t.now_ns < w1) {
        ++window_ticks;
        if (t.mode == cellguard::core::SafetyMode::kProtectiveStop) {
          ++stop_ticks;
          for (const std::string& name : cellguard::hil::reason_names(t.reasons)) ++sum.stop_reasons[name];
        }
      }
    }
    std::uint64_t last_seq = 0;
    for (const auto& r : traj) {
      if (r.override_seq != 0 && std::isnan(c->discovery_ms)) {
        c->discovery_ms = static_cast<double>(r.rx_ns - c->launched_ns) * 1e-6;
      }
      if (!r.protective_stop && std::isnan(c->running_ms)) c->running_ms = static_cast<double>(r.t_ns - c->launched_ns) * 1e-6;
      if (r.override_seq == last_seq || r.t_ns < w0 || r.t_ns >= w1) {
        last_seq = r.override_seq;
        continue;
      }
      last_seq = r.override_seq;
      const auto it = tick_of.find(r.override_seq);
      if (it == tick_of.end()) {
        // Not in the log: a tick the log lost (the record ring overflowed: the log's seqs jump
        // over it, or it ends before it when the controller was killed on its grace timeout)
        // cannot be checked; one between two consecutive logged ticks was never made by this
        // controller: another cell's.
        const auto above = tick_of.upper_bound(r.override_seq);
        const bool lost = above == tick_of.end() || above == tick_of.begin() ||
                          above->first - std::prev(above)->first > 1;
        if (lost) {
          ++c->unverified_overrides;
        } else {
          c->crossed = true;
          c->cross_note += "override seq " + std::to_string(r.override_seq) + " never made by its controller; ";
        }
        continue;
      }
      if (r.rx_ns < it->second) {
        c->crossed = true;
        c->cross_note += "override seq " + std::to_string(r.override_seq) + " received before its tick; ";
        continue;
      }
      c->latency_ms.push_back(static_cast<double>(r.rx_ns - it->second) * 1e-6);
    }
    for (const auto& rec : rl.consumed) {
      const bool sensor = rec.stream == cellguard::core::StreamId::kCamera || rec.stream == cellguard::core::StreamId::kKinect;
      if (sensor && opt.sensors == "remote" &&
          (rec.seq >> kSignatureShift) != static_cast<std::uint64_t>(c->index + 1)) {
        c->crossed = true;
        c->cross_note += "a sensor frame signed by cell " + std::to_string((rec.seq >> kSignatureShift) - 1) + "; ";
        break;
      }
    }
    // Receivers: nothing rejected, nothing accepted beyond what the peer sent.
    const std::string clog = read_text(c->dir + "/controller.log");
    // Another cell's robot states would interleave sequence numbers: rejected as "sequence".
    const auto seq_rejected = after(clog, "(sequence ");
    const auto published = after(clog, "overrides published ");
    if (seq_rejected.value_or(1) != 0) {
      c->crossed = true;
      c->cross_note += "controller rejected " + std::to_string(seq_rejected.value_or(0)) +
                       " robot states for their sequence; ";
    }
    for (const auto& l : read_lines(c->dir + "/robot.jsonl")) {
      if (l.find("\"event\": \"protective_stop\"") != std::string::npos && l.find("\"shutdown\"") == std::string::npos) {
        const long long t = json_int(l, "t_ns").value_or(0);
        if (t >= w0 && t < w1) ++c->robot_stops;
        if (l.find("sequence_backwards") != std::string::npos || l.find("second_writer") != std::string::npos) {
          c->crossed = true;
          c->cross_note += "robot: " + l + "; ";
        }
      }
      if (l.find("\"event\": \"exit\"") != std::string::npos) {
        const long long acc = json_int(l, "accepted").value_or(-1);
        const long long rej = json_int(l, "rejected").value_or(-1);
        // (Rejections themselves are not crossings: overrides are rejected until the clock
        // probe dates them at start-up; another cell's stream would show as sequence faults.)
        (void)rej;
        if (!published || acc > static_cast<long long>(*published) + 1) {
          c->crossed = true;
          c->cross_note += "robot accepted " + std::to_string(acc) + " rejected " + std::to_string(rej) +
                           " of " + std::to_string(published.value_or(0)) + " published; ";
        }
      }
    }
    // The loop's own timing counters (timing evidence, written at exit).
    {
      const nlohmann::json ev = nlohmann::json::parse(read_text(c->dir + "/evidence.json"), nullptr, false);
      if (!ev.is_discarded() && ev.contains("timing")) {
        c->deadline_misses = ev["timing"].value("deadline_misses", std::uint64_t{0});
      }
    }
    sum.deadline_misses += c->deadline_misses;
    disc.push_back(c->discovery_ms);
    sum.running_max_ms = std::max(sum.running_max_ms, c->running_ms);
    sum.robot_stops += c->robot_stops;
    sum.worst_cell_p99_ms = std::max(sum.worst_cell_p99_ms, percentile(c->latency_ms, 0.99));
    all_lat.insert(all_lat.end(), c->latency_ms.begin(), c->latency_ms.end());
    sum.unverified_overrides += c->unverified_overrides;
    if (c->crossed) {
      sum.crossed = true;
      sum.cross_note += "cell " + std::to_string(c->index) + ": " + c->cross_note;
    }
    if (!c->error.empty()) sum.error += "cell " + std::to_string(c->index) + ": " + c->error + "; ";
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  sum.lat_p50_ms = percentile(all_lat, 0.50);
  sum.lat_p99_ms = percentile(all_lat, 0.99);
  sum.lat_max_ms = percentile(all_lat, 1.0);
  sum.cpu_per_cell = mean(cell_cpu);
  sum.ctrl_cpu = mean(ctrl_cpu);
  sum.robot_cpu = mean(robot_cpu);
  sum.pss_per_cell_mb = mean(pss);
  sum.rss_ctrl_mb = mean(rss_c);
  sum.rss_robot_mb = mean(rss_r);
  sum.discovery_p50_ms = percentile(disc, 0.5);
  sum.discovery_max_ms = percentile(disc, 1.0);
  sum.stop_tick_fraction = window_ticks > 0 ? static_cast<double>(stop_ticks) / static_cast<double>(window_ticks) : 0.0;
  if (all_lat.empty()) {
    sum.ok = false;
    sum.error += "no override reached a robot in the window; ";
  }
  return sum;
}

void print_table(const std::vector<RunSummary>& rs, const Options& opt) {
  std::printf("\ncellguard-bench-cells: sensors %s, window %.0f s per N, this host: %ld CPUs\n", opt.sensors.c_str(),
              opt.duration_s, sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%3s | %9s %9s %9s %9s | %8s %8s %8s %8s | %8s %8s %8s | %9s %9s | %6s %7s %7s | %5s | %s\n", "N",
              "lat p50", "lat p99", "lat max", "cell p99", "cpu/cell", "ctrl", "robot", "sensors", "PSS/cell",
              "RSS ctl", "RSS rob", "disc p50", "disc max", "stops", "stop tk", "misses", "busy", "cross-cell");
  std::printf("%3s | %9s %9s %9s %9s | %8s %8s %8s %8s | %8s %8s %8s | %9s %9s | %6s %7s %7s | %5s |\n", "", "ms",
              "ms", "ms", "ms", "core", "core", "core", "core", "MB", "MB", "MB", "ms", "ms", "robot", "ctrl", "loops",
              "host");
  for (const auto& r : rs) {
    std::printf("%3d | %9.3f %9.3f %9.2f %9.3f | %8.3f %8.3f %8.3f %8.3f | %8.1f %8.1f %8.1f | %9.0f %9.0f | %6" PRIu64
                " %6.2f%% %7" PRIu64 " | %4.0f%% | %s%s\n",
                r.n, r.lat_p50_ms, r.lat_p99_ms, r.lat_max_ms, r.worst_cell_p99_ms, r.cpu_per_cell, r.ctrl_cpu,
                r.robot_cpu, r.sensor_cpu_total, r.pss_per_cell_mb, r.rss_ctrl_mb, r.rss_robot_mb, r.discovery_p50_ms,
                r.discovery_max_ms, r.robot_stops, 100.0 * r.stop_tick_fraction, r.deadline_misses,
                100.0 * r.machine_busy, r.crossed ? "CROSSED: " : "none", r.crossed ? r.cross_note.c_str() : "");
    if (!r.stop_reasons.empty()) {
      std::printf("    controller stop ticks by reason:");
      for (const auto& [name, count] : r.stop_reasons) std::printf(" %s %" PRIu64, name.c_str(), count);
      std::printf("\n");
    }
    if (r.unverified_overrides > 0) {
      std::printf("    overrides received in ticks the record logs lost (not checked for crossing): %" PRIu64 "\n",
                  r.unverified_overrides);
    }
    if (!r.ok) std::printf("    error: %s\n", r.error.c_str());
  }
  std::fflush(stdout);
}

/// A JSON number, or null for a figure that was not measured (NaN: no cell got that far).
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o << v;
  return o.str();
}

void write_json(const std::vector<RunSummary>& rs, const Options& opt, const std::string& path) {
  std::ofstream f(path);
  f << "{\"sensors\": \"" << opt.sensors << "\", \"window_s\": " << opt.duration_s << ", \"runs\": [\n";
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const auto& r = rs[i];
    f << "  {\"n\": " << r.n << ", \"ok\": " << (r.ok ? "true" : "false") << ", \"latency_p50_ms\": " << num(r.lat_p50_ms)
      << ", \"latency_p99_ms\": " << num(r.lat_p99_ms) << ", \"latency_max_ms\": " << num(r.lat_max_ms)
      << ", \"worst_cell_p99_ms\": " << num(r.worst_cell_p99_ms) << ", \"cpu_per_cell_cores\": " << num(r.cpu_per_cell)
      << ", \"controller_cpu_cores\": " << num(r.ctrl_cpu) << ", \"robot_cpu_cores\": " << num(r.robot_cpu)
      << ", \"sensor_publisher_cpu_cores\": " << num(r.sensor_cpu_total) << ", \"pss_per_cell_mb\": " << num(r.pss_per_cell_mb)
      << ", \"rss_controller_mb\": " << num(r.rss_ctrl_mb) << ", \"rss_robot_mb\": " << num(r.rss_robot_mb)
      << ", \"discovery_p50_ms\": " << num(r.discovery_p50_ms) << ", \"discovery_max_ms\": " << num(r.discovery_max_ms)
      << ", \"robot_running_max_ms\": " << num(r.running_max_ms) << ", \"robot_stops\": " << r.robot_stops
      << ", \"controller_stop_tick_fraction\": " << num(r.stop_tick_fraction) << ", \"loop_deadline_misses\": " << r.deadline_misses
      << ", \"machine_busy\": " << num(r.machine_busy) << ", \"unverified_overrides\": " << r.unverified_overrides
      << ", \"crossed\": " << (r.crossed ? "true" : "false") << "}" << (i + 1 < rs.size() ? "," : "") << "\n";
  }
  f << "]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "cellguard-bench-cells: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--duration-s") {
      opt.duration_s = std::stod(next());
    } else if (a == "--warmup-s") {
      opt.warmup_s = std::stod(next());
    } else if (a == "--sensors") {
      opt.sensors = next();
    } else if (a == "--config") {
      opt.config = next();
    } else if (a == "--out") {
      opt.out = next();
    } else if (a == "--json") {
      opt.json = next();
    } else if (a == "--controller") {
      opt.controller = next();
    } else if (a == "--robot") {
      opt.robot = next();
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: cellguard-bench-cells [N|N1,N2,...] [--duration-s S] [--warmup-s S] "
                  "[--sensors remote|local|none] [--config CELL.yaml] [--out DIR] [--json FILE]\n");
      return 0;
    } else if (!a.empty() && a[0] != '-') {
      opt.counts.clear();
      std::stringstream ss(a);
      std::string t;
      while (std::getline(ss, t, ',')) opt.counts.push_back(std::stoi(t));
    } else {
      std::fprintf(stderr, "cellguard-bench-cells: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (opt.sensors != "remote" && opt.sensors != "local" && opt.sensors != "none") {
    std::fprintf(stderr, "cellguard-bench-cells: --sensors remote|local|none\n");
    return 2;
  }
  for (const int n : opt.counts) {
    if (n < 1 || n > 32) {
      std::fprintf(stderr, "cellguard-bench-cells: N must be in [1, 32]\n");
      return 2;
    }
  }
  if (opt.out.empty()) opt.out = (fs::temp_directory_path() / ("cellguard-bench-cells-" + std::to_string(getpid()))).string();
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  std::vector<RunSummary> results;
  bool ok = true;
  for (const int n : opt.counts) {
    std::fprintf(stderr, "cellguard-bench-cells: N = %d ...\n", n);
    results.push_back(run_cells(n, opt));
    ok = ok && results.back().ok && !results.back().crossed;
    if (g_signal != 0) break;
  }
  print_table(results, opt);
  std::printf("output: %s\n", opt.out.c_str());
  if (!opt.json.empty()) write_json(results, opt, opt.json);
  return ok ? 0 : 1;
}
