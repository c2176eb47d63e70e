#include "cell_lab.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cellguard/hil/cell_config.hpp"
#include "cellguard/hil/robot_log.hpp"

namespace cellguard::net {

namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

std::unique_ptr<CellLab> CellLab::start(const CellLabOptions& o, std::string& error) {
  std::unique_ptr<CellLab> c(new CellLab());
  c->lab_ = NetLab::create(cell_hosts(), error);
  if (!c->lab_) return nullptr;
  c->dir_ = (fs::absolute(o.out_dir) / o.name).string();
  std::error_code ec;
  fs::remove_all(c->dir_, ec);
  fs::create_directories(c->dir_, ec);
  if (ec) {
    error = "cannot create " + c->dir_ + ": " + ec.message();
    return nullptr;
  }
  const std::string src = CELLGUARD_SOURCE_DIR;
  std::ostringstream y;
  y << "cell: {name: net-" << o.name << "}\n"
    << "record: {path: " << c->dir_ << "/controller.rec}\n"
    << "evidence: {path: " << c->dir_ << "/evidence.json}\n"
    << "link:\n"
    << "  partition: cgnet-" << getpid() << "-" << o.name << "\n"
    << "  dds_config: 'file://" << src << "/config/dds/cell-network.xml'\n"
    // A lab cell: these tests are about the network's faults, not the link's security (issue 11's
    // tests are; the shipped cell is secured, the HIL test across the lab runs it so).
    << "  security: {enabled: false}\n";
  if (o.sensor_node) {
    y << "  subscribe_obstacles: true\n"
      << "camera: {enabled: false}\n"
      << "kinect: {enabled: false}\n"
      << "watchdog: {camera: {required: true}, kinect: {required: false}}\n";
  } else {
    y << "camera: {enabled: false}\n"
      << "kinect: {enabled: false}\n"
      << "watchdog: {camera: {required: false}, kinect: {required: false}}\n";
  }
  y << "robot_interface: {trajectory_file: " << c->dir_ << "/robot_trajectory.csv}\n";
  hil::DerivedConfig d = hil::merge_cell_config(src + "/config/cell.yaml", y.str(),
                                                "# tests/net cell '" + o.name + "' (derived from config/cell.yaml)\n");
  if (d.ok() && !o.overrides.empty()) {
    const std::string base = c->dir_ + "/base.yaml";
    std::ofstream(base) << d.controller_yaml;
    d = hil::merge_cell_config(base, o.overrides, "# tests/net cell '" + o.name + "' with overrides\n");
  }
  if (!d.ok()) {
    error = d.error;
    return nullptr;
  }
  const std::string cfg_path = c->dir_ + "/cell.yaml";
  std::ofstream(cfg_path) << d.controller_yaml;
  config::LoadResult loaded = config::load_file(cfg_path);
  if (!loaded.ok()) {
    error = cfg_path + ": " + loaded.errors.front().format();
    return nullptr;
  }
  c->config_ = std::move(*loaded.config);

  hil::ChildOptions ro;
  ro.argv = {CELLGUARD_ROBOT_EXE, "--config", cfg_path};
  ro.netns_path = c->lab_->ns_path("robot");
  ro.stdout_path = c->dir_ + "/robot.jsonl";
  ro.stderr_path = c->dir_ + "/robot.log";
  // As in the HIL rig: the robot stands in for a robot controller with its own real-time
  // cycle, so on a loaded machine it must not be what stalls (below the controller's loop, 80).
  ro.fifo_priority = 70;
  if (!c->robot_.start(ro, error)) return nullptr;
  if (o.sensor_node) {
    hil::ChildOptions no;
    no.argv = {CELLGUARD_EXE, "node", "--config", cfg_path};
    no.netns_path = c->lab_->ns_path("sensor");
    no.stdout_path = c->dir_ + "/node.log";
    // The node stands for another PC: on this shared machine its image processing must not take
    // the CPU from the controller's link threads.
    no.nice = 10;
    if (!c->node_.start(no, error)) return nullptr;
    c->has_node_ = true;
  }
  hil::ChildOptions co;
  co.argv = {CELLGUARD_EXE, "run", "--config", cfg_path};
  co.netns_path = c->lab_->ns_path("controller");
  co.stdout_path = c->dir_ + "/controller.log";
  co.nice = -10;  // as the HIL rig: its non-real-time threads (publisher, receivers) ahead of the rest
  if (!c->controller_.start(co, error)) return nullptr;
  return c;
}

CellLab::~CellLab() { stop(); }

bool CellLab::wait_running(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < end) {
    // Synchronisation only (when to start a fault); the verdicts come from the logs.
    if (read_text(dir_ + "/robot.jsonl").find("\"event\": \"resume\"") != std::string::npos) return true;
    if (!dead_process().empty()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string CellLab::dead_process() {
  if (!controller_.running() && controller_.pid() > 0) return "controller";
  if (!robot_.running() && robot_.pid() > 0) return "robot";
  if (has_node_ && !node_.running() && node_.pid() > 0) return "node";
  return "";
}

void CellLab::stop() {
  (void)controller_.stop(5'000'000'000);
  (void)robot_.stop(3'000'000'000);
  if (has_node_) (void)node_.stop(3'000'000'000);
}

CellLogs CellLab::read() const {
  CellLogs l;
  std::string err;
  if (!hil::read_robot_trajectory(dir_ + "/robot_trajectory.csv", l.robot, err)) l.error = err;
  l.record = hil::read_record_log(dir_ + "/controller.rec");
  if (!l.record.opened) l.error += (l.error.empty() ? "" : "; ") + l.record.message;
  return l;
}

hil::LinkJudgeConfig CellLab::judge_config() const {
  hil::LinkJudgeConfig j;
  const config::CellConfig& c = *config_;
  j.override_deadline_ms = static_cast<double>(c.link.override_deadline_ns) * 1e-6;
  j.robot_period_ms = static_cast<double>(c.robot.period_ns) * 1e-6;
  j.resume_holdoff_ms = static_cast<double>(c.robot.resume_holdoff_ns) * 1e-6;
  j.loop_period_ms = static_cast<double>(c.supervisor.period_ns) * 1e-6;
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    j.max_age_ms[i] = static_cast<double>(c.supervisor.streams[i].max_age_ns) * 1e-6;
  }
  j.streams = {core::StreamId::kRobot};
  if (c.link.subscribe_obstacles) j.streams.push_back(core::StreamId::kCamera);
  return j;
}

}  // namespace cellguard::net
