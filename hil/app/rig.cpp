#include "rig.hpp"

#include <signal.h>
#include <sys/mman.h>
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
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <yaml-cpp/yaml.h>
#include <vector>

#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/hil/cell_config.hpp"
#include "cellguard/hil/dds_monitor.hpp"
#include "cellguard/hil/faults.hpp"
#include "cellguard/hil/judge.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/hil/record_log.hpp"
#include "cellguard/hil/reports.hpp"
#include "cellguard/hil/robot_log.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/sensors.hpp"
#include "cellguard/hil/world.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/security_params.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::hil::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

volatile sig_atomic_t g_signal = 0;

extern "C" void on_signal(int s) { g_signal = s; }

// The loopback-only Cyclone DDS configuration every process of the rig uses (DDS on loopback
// needs auto participant indices, the loopback peer and no multicast).
constexpr const char* kLoopbackDds =
    "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
    "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20"
    "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";

// Names of the rig's shared-memory segments: prefix + rig pid + scenario index, so a segment
// left by a rig killed with -9 is recognised (and removed) by the next rig.
constexpr const char* kShmPrefix = "cellguard_hil_";

constexpr std::int64_t kMainTickNs = 2'000'000;
constexpr std::int64_t kControllerGraceNs = 3'000'000'000;
constexpr std::int64_t kRobotGraceNs = 2'000'000'000;

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("cellguard-hil");
}

std::string tail(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  std::string l;
  while (std::getline(in, l)) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "    " + all[i] + "\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// One scenario
// ---------------------------------------------------------------------------------------------

using Outcome = ScenarioOutcome;

struct Shm {
  std::string camera;
  std::string kinect;
  ~Shm() {
    // The feeders unlink on close; this catches a feeder that never got to close.
    if (!camera.empty()) shm_unlink(("/" + camera).c_str());
    if (!kinect.empty()) shm_unlink(("/" + kinect).c_str());
  }
};

JudgeConfig judge_config(const config::CellConfig& c, const Scenario& s) {
  JudgeConfig j;
  j.rho_m = c.supervisor.danger.rho_m;
  j.loop_period_ms = static_cast<double>(c.supervisor.period_ns) * 1e-6;
  j.robot_period_ms = static_cast<double>(c.robot.period_ns) * 1e-6;
  j.override_deadline_ms = static_cast<double>(c.link.override_deadline_ns) * 1e-6;
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    j.max_age_ms[i] = static_cast<double>(c.supervisor.streams[i].max_age_ns) * 1e-6;
  }
  j.kinect_stream = s.kinect == KinectMode::kDepth ? core::StreamId::kKinect : core::StreamId::kExternalSkeleton;
  j.f_head_mps = c.supervisor.danger.f_head_mps;
  j.f_arm_mps = c.supervisor.danger.f_arm_mps;
  j.replan_margin_m = c.supervisor.strategy.replan_margin_m;
  // SSM against the truth: the cell's own terms; the deceleration the robot really brakes with
  // counts too (the simulated robot brakes at max(stop_decel, accel)).
  const core::SsmParams& m = c.supervisor.ssm;
  j.ssm.t_r_s = m.t_r_s;
  j.ssm.a_mps2 = std::min({m.a_stop_mps2, c.supervisor.limits.max_tcp_speed_mps / m.t_s_s,
                           std::max(c.robot.sim.stop_decel_mps2, c.robot.sim.accel_mps2)});
  j.ssm.c_m = m.c_m;
  j.ssm.z_d_m = m.z_d_m;
  j.ssm.z_r_m = m.z_r_m;
  j.ssm.v_h_constant_mps = m.v_h_constant_mps;
  j.ssm.v_h_near_mps = m.v_h_near_mps;
  j.ssm.v_h_near_distance_m = m.v_h_near_distance_m;
  j.ssm.floor_z_m = j.floor_z_m;
  j.ssm.tool_radius_m = s.robot.tool_radius_m;
  j.human_speed = m.human_speed == core::HumanSpeedModel::kConstant ? HumanSpeed::kConstant : HumanSpeed::kMeasured;
  return j;
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}
  void show(const std::string& text) {
    if (!enabled_) return;
    const std::int64_t now = rt::monotonic_now_ns();
    if (now < next_ns_) return;
    next_ns_ = now + (tty_ ? 250'000'000 : 2'000'000'000);
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s", text.c_str());
    } else {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
    std::fflush(stderr);
    dirty_ = tty_;
  }
  void done() {
    if (dirty_) std::fprintf(stderr, "\r\033[K");
    dirty_ = false;
    next_ns_ = 0;
  }

 private:
  bool enabled_;
  bool tty_;
  bool dirty_{false};
  std::int64_t next_ns_{0};
};

/// Everything one scenario run holds, from prepare() to tear_down().
struct Run {
  Run(const Scenario& scenario, const RigOptions& options, std::size_t i, std::size_t n)
      : s(scenario), opt(options), index(i), count(n) {}
  const Scenario& s;
  const RigOptions& opt;
  std::size_t index{0};
  std::size_t count{0};
  fs::path dir;
  std::string tag;  // rig pid + scenario index: names the segments and the partition
  Shm shm;
  bool relay{false};
  DeriveOptions derive;
  std::string controller_cfg;
  std::string robot_cfg;
  std::optional<config::CellConfig> cfg;
  JudgeConfig jcfg;
  core::CameraModel cam;
  std::unique_ptr<link::Participant> part;
  std::unique_ptr<Monitor> monitor;
  std::unique_ptr<RelayProcess> link_relay;
  WorldClock clock;
  std::unique_ptr<Feeder> camera;
  std::unique_ptr<Feeder> kinect;
  SkeletonFeeder* skel{nullptr};
  ChildProcess robot;
  ChildProcess controller;
  ChildProcess node;  // the sensor node (--sensor-node)
  std::unique_ptr<ProcessFaults> faults;
  std::int64_t t0{0};
  std::int64_t end_ns{0};
  std::string abort_reason;
  std::string head;  // "[i/n] name" of the progress line
};

/// What the run left when everything was stopped.
struct Teardown {
  bool controller_was_alive{false};
  int controller_status{0};
  int robot_status{0};
  std::vector<InjectedFault> camera_faults;
  std::vector<InjectedFault> kinect_faults;
  RunReport report;
  std::vector<std::pair<std::uint64_t, std::uint8_t>> dds_overrides;
};

std::string exited(const char* who, ChildProcess& p, const fs::path& log, const char* when) {
  return std::string("the ") + who + " exited" + when + " (status " + std::to_string(p.exit_status().value_or(-1)) +
         "); " + log.filename().string() + ":\n" + tail(log.string(), 15);
}

/// The output folder, the derived cell files (validated by the real loader) and the judge's
/// bounds from them.
bool prepare(Run& r, std::string& error) {
  std::error_code ec;
  r.dir = fs::absolute(fs::path(r.opt.out_dir) / r.s.name);
  fs::remove_all(r.dir, ec);
  fs::create_directories(r.dir, ec);
  if (ec) {
    error = "cannot create " + r.dir.string() + ": " + ec.message();
    return false;
  }
  r.tag = std::to_string(getpid()) + "_" + std::to_string(r.index);
  r.shm.camera = std::string(kShmPrefix) + r.tag + "_camera";
  if (r.s.kinect == KinectMode::kDepth) r.shm.kinect = std::string(kShmPrefix) + r.tag + "_kinect";
  r.relay = r.s.has_fault(FaultKind::kRobotStateLoss);
  const config::LoadResult base = config::load_file(r.opt.config);
  if (!base.ok()) {
    for (const auto& e : base.errors) error += e.format() + "\n";
    return false;
  }
  r.derive.camera_shm = r.shm.camera;
  r.derive.kinect_shm = r.shm.kinect;
  r.derive.partition = "cellguard-hil-" + r.tag;
  r.derive.robot_partition = r.relay ? r.derive.partition + "-robot" : "";
  r.derive.out_dir = r.dir.string();
  r.derive.sensor_node = r.opt.sensor_node;
  r.derive.cell_override_yaml = r.opt.cell_override_yaml;
  const DerivedConfig derived = derive_cell_config(r.opt.config, r.s, r.derive);
  if (!derived.ok()) {
    error = derived.error;
    return false;
  }
  r.controller_cfg = (r.dir / "cell.yaml").string();
  r.robot_cfg = r.relay ? (r.dir / "robot.yaml").string() : r.controller_cfg;
  std::ofstream(r.controller_cfg) << derived.controller_yaml;
  if (r.relay) std::ofstream(r.robot_cfg) << derived.robot_yaml;
  const config::LoadResult loaded = config::load_file(r.controller_cfg);
  if (!loaded.ok()) {
    error = "the derived cell configuration is invalid (scenario controller_config?):\n";
    for (const auto& e : loaded.errors) error += "  " + e.format() + "\n";
    return false;
  }
  r.cfg = *loaded.config;
  r.jcfg = judge_config(*r.cfg, r.s);
  const camera::Calibration& cal = r.cfg->camera_calibration;
  if (const core::Status st = r.cam.init(cal.intrinsics, cal.camera_from_world); !st.ok()) {
    error = std::string("camera calibration: ") + st.field + ": " + st.reason;
    return false;
  }
  r.jcfg.camera = &r.cam;
  return true;
}

/// The rig's DDS participant (monitor), the sensors, then the link relay (a process of its
/// own), the robot interface and the controller.
bool start(Run& r, std::string& error) {
  // The rig's own participant runs as the cell's "hil-rig" identity (monitor of everything,
  // publisher of the external tracker's skeletons); the link relay is a process carrying the
  // controller's and the robot's identities (dds_monitor.hpp, RelayProcess).
  link::LinkParams lp = r.cfg->link;
  lp.dds_config.clear();
  lp.security.role = "hil-rig";
  try {
    r.part = std::make_unique<link::Participant>(lp);
    r.monitor = std::make_unique<Monitor>(*r.part);
  } catch (const std::exception& e) {
    error = std::string("DDS: ") + e.what();
    return false;
  }
  r.camera = make_camera_feeder(r.s, r.clock, r.cam, r.shm.camera, r.opt.camera_noise);
  std::string err;
  if (r.s.kinect == KinectMode::kDepth) {
    r.kinect = make_depth_feeder(r.s, r.clock, r.cfg->kinect, r.shm.kinect, err);
    if (!r.kinect) {
      error = "kinect: depth: " + err;
      return false;
    }
  } else {
    r.kinect = make_skeleton_feeder(r.s, r.clock, r.cfg->kinect, *r.part, &r.skel);
  }
  r.camera->set_delivery_priority(r.opt.sensor_priority);
  r.kinect->set_delivery_priority(r.opt.sensor_priority);
  if (!r.camera->start(err) || !r.kinect->start(err)) {
    error = "sensors: " + err;
    return false;
  }
  const std::string dds_env =
      std::string("CYCLONEDDS_URI=") + (r.opt.dds_config.empty() ? kLoopbackDds : r.opt.dds_config);
  if (r.relay) {
    r.link_relay = std::make_unique<RelayProcess>();
    // The relay stands in for the network: scheduled like the robot interface.
    if (!r.link_relay->start(self_exe(), r.controller_cfg, r.robot_cfg, (r.dir / "relay.log").string(), {dds_env},
                             r.opt.robot_priority, err)) {
      error = "cannot start the link relay: " + err;
      return false;
    }
  }
  ChildOptions ro;
  ro.argv = {r.opt.robot_exe, "--config", r.robot_cfg};
  ro.env = {dds_env};
  ro.stdout_path = (r.dir / "robot.jsonl").string();
  ro.stderr_path = (r.dir / "robot.log").string();
  ro.fifo_priority = r.opt.robot_priority;
  ro.netns_path = r.opt.netns_robot;
  ChildOptions co;
  co.argv = {r.opt.controller_exe, "run", "--config", r.controller_cfg};
  co.env = {dds_env};
  co.stdout_path = (r.dir / "controller.log").string();
  co.nice = r.opt.controller_nice;
  co.netns_path = r.opt.netns_controller;
  // The sensor node: the camera pipeline on its own host, reading the rig's camera frames.
  ChildOptions no;
  no.argv = {r.opt.controller_exe, "node", "--config", r.controller_cfg};
  no.env = {dds_env};
  no.stdout_path = (r.dir / "node.log").string();
  no.netns_path = r.opt.netns_node;
  if (r.opt.sensor_node && !r.node.start(no, err)) {
    error = "cannot start the sensor node: " + err;
    return false;
  }
  if (!r.robot.start(ro, err) || !r.controller.start(co, err)) {
    error = "cannot start the processes: " + err;
    return false;
  }
  r.faults = std::make_unique<ProcessFaults>(r.s);
  return true;
}

/// The empty cell until the controller's first safety state that is not a protective stop
/// (the camera learns its background meanwhile): that instant is scenario time 0.
void warm_up(Run& r, Progress& progress) {
  const std::int64_t warm_end = rt::monotonic_now_ns() + static_cast<std::int64_t>(r.opt.warmup_timeout_s * 1e9);
  while (!r.monitor->first_active_ns && g_signal == 0) {
    r.monitor->poll();
    if (!r.controller.running()) {
      r.abort_reason = exited("controller", r.controller, r.dir / "controller.log", " during start-up");
      return;
    }
    if (!r.robot.running()) {
      r.abort_reason = exited("robot interface", r.robot, r.dir / "robot.log", " during start-up");
      return;
    }
    if (r.opt.sensor_node && !r.node.running()) {
      r.abort_reason = exited("sensor node", r.node, r.dir / "node.log", " during start-up");
      return;
    }
    if (rt::monotonic_now_ns() > warm_end) {
      char b[256];
      std::snprintf(b, sizeof b,
                    "the controller did not become active within %.0f s (safety states received: %" PRIu64
                    ", last reasons: ",
                    r.opt.warmup_timeout_s, r.monitor->safety_samples);
      r.abort_reason = b;
      for (const std::string& reason : reason_names(r.monitor->safety.reasons)) r.abort_reason += reason + " ";
      r.abort_reason += "); controller.log:\n" + tail((r.dir / "controller.log").string(), 15);
      return;
    }
    progress.show(r.head + "  warming up (camera learning its background, DDS discovery)");
    rt::sleep_for_ns(kMainTickNs);
  }
}

/// The scenario's timeline: the world moves (the feeders render it), faults start and end,
/// both processes must stay alive (unless a fault took the controller).
void run_timeline(Run& r, Progress& progress) {
  r.t0 = *r.monitor->first_active_ns;
  r.clock.start_at(r.t0);
  r.end_ns = r.t0 + static_cast<std::int64_t>(r.s.duration_s * 1e9);
  while (rt::monotonic_now_ns() < r.end_ns && g_signal == 0) {
    r.monitor->poll();
    const double ts = r.clock.scenario_s(rt::monotonic_now_ns());
    r.faults->step(ts, r.t0, r.controller, r.link_relay.get());
    if (!r.faults->controller_faulted() && !r.faults->controller_paused() && !r.controller.running()) {
      r.abort_reason = exited("controller", r.controller, r.dir / "controller.log", " unexpectedly");
      return;
    }
    if (!r.robot.running()) {
      r.abort_reason = exited("robot interface", r.robot, r.dir / "robot.log", " unexpectedly");
      return;
    }
    if (r.opt.sensor_node && !r.node.running()) {
      r.abort_reason = exited("sensor node", r.node, r.dir / "node.log", " unexpectedly");
      return;
    }
    const core::RobotState& rs = r.monitor->robot;
    const double speed = std::sqrt(rs.tcp_vel_mps.x * rs.tcp_vel_mps.x + rs.tcp_vel_mps.y * rs.tcp_vel_mps.y +
                                   rs.tcp_vel_mps.z * rs.tcp_vel_mps.z);
    char line[256];
    std::snprintf(line, sizeof line, "%s  t=%5.1f/%.1f s  mode=%-15s tcp=(%+.2f,%+.2f,%+.2f) |v|=%.2f m/s",
                  r.head.c_str(), std::max(0.0, ts), r.s.duration_s, mode_name(r.monitor->safety.mode), rs.tcp_pos_m.x,
                  rs.tcp_pos_m.y, rs.tcp_pos_m.z, speed);
    progress.show(line);
    rt::sleep_for_ns(kMainTickNs);
  }
}

/// Controller first (SIGTERM: final stop, record log closed, final evidence), then the robot
/// interface, the relay, the sensors (segments unlinked).
Teardown tear_down(Run& r) {
  Teardown t;
  t.controller_was_alive = r.controller.running();
  t.controller_status = r.controller.stop(kControllerGraceNs);
  t.robot_status = r.robot.stop(kRobotGraceNs);
  if (r.opt.sensor_node) (void)r.node.stop(kRobotGraceNs);
  if (r.link_relay) r.link_relay->stop();
  r.link_relay.reset();
  if (r.camera) r.camera->stop();
  if (r.kinect) r.kinect->stop();
  if (r.camera) {
    t.camera_faults = r.camera->faults();
    t.report.camera_frames = r.camera->stats().frames.load();
    t.report.camera_frames_late = r.camera->stats().late.load();
    t.report.camera_max_render_ns = r.camera->stats().max_render_ns.load();
  }
  if (r.kinect) {
    t.kinect_faults = r.kinect->faults();
    t.report.kinect_frames = r.kinect->stats().frames.load();
    t.report.kinect_frames_late = r.kinect->stats().late.load();
  }
  if (r.monitor) t.dds_overrides = std::move(r.monitor->overrides);
  r.monitor.reset();
  t.report.controller_status = t.controller_status;
  t.report.robot_status = t.robot_status;
  t.report.link_relay = r.relay;
  t.report.sensor_priority = r.opt.sensor_priority;
  t.report.robot_priority = r.opt.robot_priority;
  t.report.controller_nice = r.opt.controller_nice;
  t.report.partition = r.derive.partition;
  t.report.t0_ns = r.t0;
  t.report.end_ns = r.end_ns;
  t.report.cell_override = r.opt.cell_override;
  return t;
}

/// The timeline from the robot's trajectory log and the controller's record log (replayed
/// through core for the tracking scenarios), judged and reported.
void judge_and_report(Run& r, Teardown& t, Outcome& out) {
  Timeline tl;
  tl.t0_ns = r.t0;
  tl.end_ns = r.end_ns;
  std::string rerr;
  if (!read_robot_trajectory((r.dir / "robot_trajectory.csv").string(), tl.robot, rerr, &t.report.robot_rows_skipped)) {
    if (out.error.empty()) out.error = "robot trajectory: " + rerr;
  }
  SkeletonFeeder* skel = r.skel;
  auto capture_of = [skel](std::uint64_t seq, std::int64_t stamp) {
    const std::int64_t c = skeleton_capture_of(skel, seq);
    return c != 0 ? c : stamp;
  };
  const Scenario& s = r.s;
  TrackingRequest treq;
  const PersonSpec* tperson = nullptr;
  if (s.expect.tracking.set) {
    tperson = &s.people.front();
    for (const PersonSpec& p : s.people) {
      if (p.name == s.expect.tracking.person) tperson = &p;
    }
    treq.stream = r.jcfg.kinect_stream;
    treq.joints = s.expect.tracking.joints;
    const std::int64_t t0 = r.t0;
    treq.truth = [tperson, t0](core::JointId j, std::int64_t capture) {
      return pose_at(*tperson, static_cast<double>(capture - t0) * 1e-9).joint[static_cast<std::size_t>(j)];
    };
    if (skel != nullptr) treq.capture_of = capture_of;
  }
  std::function<std::int64_t(std::uint64_t, std::int64_t)> ext_capture;
  if (skel != nullptr) ext_capture = capture_of;
  const RecordLogData rec = read_record_log((r.dir / "controller.rec").string(),
                                            s.expect.tracking.set ? &treq : nullptr, ext_capture);
  r.kinect.reset();  // after the log replay used its capture map
  r.part.reset();
  tl.ticks = rec.ticks;
  tl.consumed = rec.consumed;
  tl.tracking = rec.tracking;
  tl.record_log_complete = rec.complete;
  tl.record_log_note = rec.message;
  tl.faults = merge_faults(s, t.camera_faults, t.kinect_faults, r.faults ? r.faults->injected()
                                                                         : std::vector<InjectedFault>{});

  RunFacts facts;
  facts.controller_faulted = r.faults && r.faults->controller_faulted();
  facts.controller_was_alive = t.controller_was_alive;
  facts.controller_status = t.controller_status;
  facts.robot_status = t.robot_status;
  facts.abort_reason = r.abort_reason;
  facts.tracking_replayed = s.expect.tracking.set;
  facts.replay_consistent = rec.replay_consistent;
  facts.replay_first_mismatch_tick = rec.replay_first_mismatch_tick;
  facts.dds_overrides = std::move(t.dds_overrides);
  const JudgeResult jr = judge(s, tl, r.jcfg, facts);

  t.report.record_log_complete = rec.complete;
  t.report.record_log_note = rec.message;
  t.report.record_log_ticks = rec.ticks_read;
  t.report.replay_consistent = rec.replay_consistent;
  t.report.robot_samples = tl.robot.size();
  t.report.error = out.error;
  const json rep = scenario_report(s, jr, r.jcfg, t.report);
  std::ofstream(r.dir / "report.json") << rep.dump(2) << "\n";
  out.dir = r.dir.string();
  write_plot_data(out.dir, s, tl, jr, r.jcfg.rho_m);
  std::error_code ec;
  fs::copy_file(s.file, r.dir / "scenario.yaml", fs::copy_options::overwrite_existing, ec);  // for `judge DIR`
  out.report = rep;
  out.pass = jr.pass && out.error.empty();
}

/// One scenario: prepare -> start -> warm up -> run -> tear down, then judge and report.
Outcome run_scenario(const Scenario& s, const RigOptions& opt, std::size_t index, std::size_t count) {
  Outcome out;
  out.name = s.name;
  out.file = s.file;
  const std::int64_t wall0 = rt::monotonic_now_ns();
  Run r(s, opt, index, count);
  char head[96];
  std::snprintf(head, sizeof head, "[%zu/%zu] %s", index + 1, count, s.name.c_str());
  r.head = head;
  if (!prepare(r, out.error)) return out;
  const bool started = start(r, out.error);
  if (started) {
    out.ran = true;
    Progress progress(opt.progress);
    warm_up(r, progress);
    if (r.abort_reason.empty() && g_signal == 0) run_timeline(r, progress);
    progress.done();
  }
  if (g_signal != 0) out.interrupted = true;
  Teardown t = tear_down(r);
  if (!started) return out;
  if (out.interrupted) {
    out.error = "interrupted by signal " + std::to_string(static_cast<int>(g_signal));
    return out;
  }
  out.error = r.abort_reason;
  judge_and_report(r, t, out);
  out.wall_s = static_cast<double>(rt::monotonic_now_ns() - wall0) * 1e-9;
  return out;
}

}  // namespace

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: sleeps end early, the loops notice the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

int run_rig(const RigOptions& options) {
  RigOptions opt = options;
  if (!opt.cell_override.empty()) {
    std::ifstream in(opt.cell_override);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) {
      std::fprintf(stderr, "cellguard-hil: --cell-override %s: cannot be read\n", opt.cell_override.c_str());
      return 2;
    }
    opt.cell_override_yaml = text.str();
  }
  // Segments of a rig that died with -9 (PDEATHSIG took its children, nothing took these).
  const int swept = sweep_stale_segments(kShmPrefix);
  if (swept > 0) std::fprintf(stderr, "cellguard-hil: removed %d shared-memory segments of a dead rig\n", swept);
  // Every scenario file first: a typo in the tenth must not be found after nine runs.
  std::vector<Scenario> scenarios;
  bool bad = false;
  for (const std::string& f : opt.scenarios) {
    ScenarioResult r = parse_scenario_file(f);
    for (const ScenarioError& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    if (r.ok()) {
      scenarios.push_back(std::move(*r.scenario));
    } else {
      bad = true;
    }
  }
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (scenarios[i].name == scenarios[k].name) {
        std::fprintf(stderr, "%s: scenario name '%s' also used by %s (names are output folders)\n",
                     scenarios[i].file.c_str(), scenarios[i].name.c_str(), scenarios[k].file.c_str());
        bad = true;
      }
    }
  }
  for (const std::string& exe : {opt.controller_exe, opt.robot_exe}) {
    if (access(exe.c_str(), X_OK) != 0) {
      std::fprintf(stderr, "cellguard-hil: %s is not an executable (build it, or pass --controller/--robot)\n",
                   exe.c_str());
      bad = true;
    }
  }
  // Every identity the rig's processes run as must have its credentials (a secured cell).
  config::LoadOptions credentials;
  credentials.credential_roles = {"controller", "robot", "hil-rig"};
  if (const config::LoadResult base = config::load_file(opt.config, credentials); !base.ok()) {
    for (const auto& e : base.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    bad = true;
  }
  // The callgrind figure of one core step, the timing evidence's first entry (optional).
  json core_instructions;
  if (!opt.core_instructions.empty()) {
    std::ifstream in(opt.core_instructions);
    core_instructions = json::parse(in, nullptr, /*allow_exceptions=*/false);
    const json* n = core_instructions.is_object() && core_instructions.contains("core_step_instructions")
                        ? &core_instructions["core_step_instructions"]
                        : nullptr;
    if (!in.good() && !in.eof()) {
      std::fprintf(stderr, "cellguard-hil: --core-instructions %s: cannot be read\n", opt.core_instructions.c_str());
      bad = true;
    } else if (n == nullptr || !n->is_number_integer() || n->get<std::int64_t>() <= 0) {
      std::fprintf(stderr,
                   "cellguard-hil: --core-instructions %s: not a callgrind_core.sh result (needs a positive integer "
                   "core_step_instructions)\n",
                   opt.core_instructions.c_str());
      bad = true;
    }
  }
  if (bad) return 2;

  // Every process of the rig on loopback only (the rig's own participants included), unless the
  // run spans the hosts of a network lab (--dds-config).
  setenv("CYCLONEDDS_URI", opt.dds_config.empty() ? kLoopbackDds : opt.dds_config.c_str(), 1);
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);

  const std::int64_t t_start = rt::monotonic_now_ns();
  std::vector<Outcome> outs;
  for (std::size_t i = 0; i < scenarios.size() && g_signal == 0; ++i) {
    Outcome o = run_scenario(scenarios[i], opt, i, scenarios.size());
    std::fprintf(stderr, "[%zu/%zu] %-26s %s  (%.1f s)\n", i + 1, scenarios.size(), o.name.c_str(),
                 o.interrupted ? "ABORTED" : (o.pass ? "pass" : "FAIL"), o.wall_s);
    if (!o.error.empty() && !o.interrupted) std::fprintf(stderr, "    %s\n", o.error.c_str());
    outs.push_back(std::move(o));
  }
  const double run_s = static_cast<double>(rt::monotonic_now_ns() - t_start) * 1e-9;
  // Plots after the runs (never beside one: this is a 2-core machine and the runs are timed),
  // one Python process for every folder, drawing them on every core (plot_scenario.py).
  std::string plot_note;
  if (opt.plots && g_signal == 0) {
    ChildOptions po;
    po.argv = {opt.python, opt.tools_dir + "/plot_scenario.py"};
    for (const Outcome& o : outs) {
      if (!o.dir.empty()) po.argv.push_back(o.dir);
    }
    if (!opt.rt_tools_dir.empty()) po.argv.push_back("--rt-tools=" + opt.rt_tools_dir);
    if (!opt.core_instructions.empty()) {
      po.argv.push_back("--core-instructions=" + fs::absolute(opt.core_instructions).string());
    }
    po.stdout_path = (fs::path(opt.out_dir) / "plots.log").string();
    ChildProcess plot;
    std::string perr;
    if (po.argv.size() > 2 && plot.start(po, perr)) {
      std::fprintf(stderr, "cellguard-hil: drawing plots ...\n");
      std::optional<int> rc;
      const std::int64_t plot_end = rt::monotonic_now_ns() + 600'000'000'000;
      while (!rc && g_signal == 0 && rt::monotonic_now_ns() < plot_end) rc = plot.wait(100'000'000);
      if (!rc) plot.stop(1'000'000'000);
      plot_note = (rc && *rc == 0) ? "plots: <scenario>/trajectory.png, speed_mode.png, latency.png, timing/"
                                   : "plotting FAILED, see " + po.stdout_path;
    } else if (po.argv.size() > 2) {
      plot_note = "plotting not started: " + perr;
    }
  }
  const double total_s = static_cast<double>(rt::monotonic_now_ns() - t_start) * 1e-9;
  const std::string table = summary_table(outs);
  if (core_instructions.is_object()) {
    std::printf("\nTiming evidence, first entry: one full core step = %" PRId64
                " instructions (callgrind; 16 obstacles, 2 persons x 15 joints)\n",
                core_instructions["core_step_instructions"].get<std::int64_t>());
  }
  std::printf("\n%s", table.c_str());
  std::string targets_text;
  const json targets_json = targets(outs, targets_text);
  std::printf("\n%s", targets_text.c_str());
  std::size_t passed = 0;
  for (const Outcome& o : outs) passed += o.pass ? 1 : 0;
  std::printf("\n%zu of %zu scenarios passed (runs %.0f s, total %.0f s)%s. Reports: %s/<scenario>/report.json, "
              "summary: %s/summary.json\n",
              passed, scenarios.size(), run_s, total_s, g_signal != 0 ? " (INTERRUPTED)" : "", opt.out_dir.c_str(),
              opt.out_dir.c_str());
  if (!plot_note.empty()) std::printf("%s\n", plot_note.c_str());
  std::fflush(stdout);

  json sum;
  sum["passed"] = passed;
  sum["scenarios"] = scenarios.size();
  sum["run"] = outs.size();
  sum["interrupted"] = g_signal != 0;
  sum["wall_s"] = total_s;
  sum["config"] = fs::absolute(opt.config).string();
  sum["cell_override"] = opt.cell_override.empty() ? "" : fs::absolute(opt.cell_override).string();
  if (core_instructions.is_object()) sum["core_step_instructions"] = core_instructions;
  json list = json::array();
  for (const Outcome& o : outs) {
    json e;
    e["scenario"] = o.name;
    e["file"] = o.file;
    e["verdict"] = o.pass ? "pass" : "fail";
    e["error"] = o.error;
    e["wall_s"] = o.wall_s;
    if (!o.report.is_null()) {
      for (const char* k : {"collisions", "min_separation_m", "reaction_ms", "e2e_latency_ms", "stop_after_fault_ms",
                            "reached_target", "reached_target_s", "kinect_path", "requirements",
                            "ssm_violation_ms", "ssm_worst_deficit_m", "ssm"}) {
        e[k] = o.report[k];
      }
      json failed = json::array();
      for (const json& c : o.report["checks"]) {
        if (c["judged"].get<bool>() && !c["pass"].get<bool>()) failed.push_back(c["name"]);
      }
      e["failed_checks"] = failed;
    }
    list.push_back(e);
  }
  sum["results"] = list;
  {
    // How the link of every scenario ran (SR-13): the secured cell or a lab cell.
    const config::LoadResult base = config::load_file(opt.config);
    const link::SecurityParams sp = base.ok() ? base.config->link.security : link::SecurityParams{};
    sum["link_security"] = sp.enabled ? link::to_string(sp.crypto) : "UNSECURED";
  }
  sum["table"] = table;
  sum["targets"] = targets_json;
  sum["targets_text"] = targets_text;
  std::ofstream(fs::path(opt.out_dir) / "summary.json") << sum.dump(2) << "\n";

  if (g_signal != 0) return 128 + static_cast<int>(g_signal);
  return passed == scenarios.size() ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// Re-judging finished runs
// ---------------------------------------------------------------------------------------------

namespace {

/// The judge's figures from a cell file that today's loader may reject (a folder written by an
/// older build): only the keys the truth checks need, with the documented defaults.
std::optional<JudgeConfig> lenient_judge_config(const std::string& cell_path, const Scenario& s, std::string& error) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(cell_path);
  } catch (const YAML::Exception& e) {
    error = cell_path + ": " + e.what();
    return std::nullopt;
  }
  auto num = [&](const char* sec, const char* key, double dflt) {
    const YAML::Node n = root[sec][key];
    return n.IsDefined() && n.IsScalar() ? n.as<double>() : dflt;
  };
  auto num2 = [&](const char* sec, const char* sub, const char* key, double dflt) {
    const YAML::Node n = root[sec][sub][key];
    return n.IsDefined() && n.IsScalar() ? n.as<double>() : dflt;
  };
  const core::SupervisorParams d;
  JudgeConfig j;
  try {
    j.rho_m = num("danger", "rho_m", d.danger.rho_m);
    j.f_head_mps = num("danger", "f_head_mps", d.danger.f_head_mps);
    j.f_arm_mps = num("danger", "f_arm_mps", d.danger.f_arm_mps);
    j.replan_margin_m = num("strategy", "replan_margin_m", d.strategy.replan_margin_m);
    j.loop_period_ms = num("loop", "period_ms", 1.0);
    j.robot_period_ms = num("robot_interface", "period_ms", 2.0);
    const double v_max = num("limits", "max_tcp_speed_mps", d.limits.max_tcp_speed_mps);
    const double t_s = num("ssm", "t_s_s", d.ssm.t_s_s);
    j.ssm.t_r_s = num("ssm", "t_r_s", d.ssm.t_r_s);
    j.ssm.a_mps2 = std::min({num("ssm", "a_stop_mps2", d.ssm.a_stop_mps2), v_max / t_s,
                             std::max(num2("robot_interface", "sim", "stop_decel_mps2", 2.0),
                                      num2("robot_interface", "sim", "accel_mps2", 1.0))});
    j.ssm.c_m = num("ssm", "c_m", d.ssm.c_m);
    j.ssm.z_d_m = num("ssm", "z_d_m", d.ssm.z_d_m);
    j.ssm.z_r_m = num("ssm", "z_r_m", d.ssm.z_r_m);
    j.ssm.v_h_constant_mps = num("ssm", "v_h_constant_mps", d.ssm.v_h_constant_mps);
    j.ssm.v_h_near_mps = num("ssm", "v_h_near_mps", d.ssm.v_h_near_mps);
    j.ssm.v_h_near_distance_m = num("ssm", "v_h_near_distance_m", d.ssm.v_h_near_distance_m);
    const YAML::Node hs = root["ssm"]["human_speed"];
    // A cell without the key predates it: it used the measured closing speed.
    j.human_speed = hs.IsDefined() && hs.as<std::string>() == "constant" ? HumanSpeed::kConstant : HumanSpeed::kMeasured;
  } catch (const YAML::Exception& e) {
    error = cell_path + ": " + e.what();
    return std::nullopt;
  }
  j.ssm.tool_radius_m = s.robot.tool_radius_m;
  j.kinect_stream = s.kinect == KinectMode::kDepth ? core::StreamId::kKinect : core::StreamId::kExternalSkeleton;
  return j;
}

/// Scenario time 0 of a finished run: the report's (new runs), else from timeline.csv, whose
/// first row is the robot's first sample with its scenario time.
std::optional<std::int64_t> run_t0(const json& report, const fs::path& dir, const std::vector<RobotSample>& robot) {
  if (report.contains("run") && report["run"].contains("t0_ns")) return report["run"]["t0_ns"].get<std::int64_t>();
  std::ifstream in(dir / "timeline.csv");
  std::string line;
  if (!std::getline(in, line) || !std::getline(in, line) || robot.empty()) return std::nullopt;
  const double t_s = std::strtod(line.c_str(), nullptr);
  return robot.front().t_ns - static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

}  // namespace

int judge_dirs(const std::vector<std::string>& dirs, const std::string& out_json) {
  json all = json::array();
  int rc = 0;
  std::printf("%-26s %-8s %5s %9s %-10s %10s %10s %10s %10s %8s\n", "scenario", "model", "coll", "minsep_m", "target_s",
              "const_ms", "const_def", "meas_ms", "meas_def", "verdict");
  for (const std::string& d : dirs) {
    const fs::path dir(d);
    json report;
    {
      std::ifstream in(dir / "report.json");
      report = json::parse(in, nullptr, false);
    }
    if (!report.is_object()) {
      std::fprintf(stderr, "%s: no readable report.json\n", d.c_str());
      rc = 2;
      continue;
    }
    const std::string scen_file =
        fs::exists(dir / "scenario.yaml") ? (dir / "scenario.yaml").string() : report.value("file", std::string());
    ScenarioResult sr = parse_scenario_file(scen_file);
    if (!sr.ok()) {
      for (const ScenarioError& e : sr.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
      rc = 2;
      continue;
    }
    const Scenario& s = *sr.scenario;
    std::string err;
    std::optional<JudgeConfig> jcfg;
    std::string config_basis = "strict";
    core::CameraModel cam;
    const config::LoadResult loaded = config::load_file((dir / "cell.yaml").string());
    if (loaded.ok()) {
      jcfg = judge_config(*loaded.config, s);
      if (cam.init(loaded.config->camera_calibration.intrinsics, loaded.config->camera_calibration.camera_from_world).ok()) {
        jcfg->camera = &cam;
      }
    } else {
      config_basis = "lenient (the cell file predates this build: " + loaded.errors.front().format() + ")";
      jcfg = lenient_judge_config((dir / "cell.yaml").string(), s, err);
    }
    if (!jcfg) {
      std::fprintf(stderr, "%s: %s\n", d.c_str(), err.c_str());
      rc = 2;
      continue;
    }
    Timeline tl;
    if (!read_robot_trajectory((dir / "robot_trajectory.csv").string(), tl.robot, err)) {
      std::fprintf(stderr, "%s: %s\n", d.c_str(), err.c_str());
      rc = 2;
      continue;
    }
    const std::optional<std::int64_t> t0 = run_t0(report, dir, tl.robot);
    if (!t0) {
      std::fprintf(stderr, "%s: cannot find scenario time 0 (report.json run.t0_ns, timeline.csv)\n", d.c_str());
      rc = 2;
      continue;
    }
    tl.t0_ns = *t0;
    tl.end_ns = *t0 + static_cast<std::int64_t>(s.duration_s * 1e9);
    const RecordLogData rec = read_record_log((dir / "controller.rec").string(), nullptr, {});
    tl.ticks = rec.ticks;
    const JudgeResult jr = judge(s, tl, *jcfg);
    const char* model = jcfg->human_speed == HumanSpeed::kConstant ? "constant" : "measured";
    const bool ssm_ok = !jr.ssm.people || (jcfg->human_speed == HumanSpeed::kConstant ? jr.ssm.constant : jr.ssm.measured)
                                                  .violation_ms <= s.expect.ssm.max_violation_ms;
    char target[32];
    std::snprintf(target, sizeof target, "%s", jr.reached_s ? std::to_string(*jr.reached_s).substr(0, 6).c_str() : "-");
    std::printf("%-26s %-8s %5d %9.3f %-10s %10.1f %10.3f %10.1f %10.3f %8s\n", s.name.c_str(), model, jr.collisions,
                jr.min_separation_human_m < 1e8 ? jr.min_separation_human_m : -1.0, target, jr.ssm.constant.violation_ms,
                jr.ssm.constant.worst_deficit_m, jr.ssm.measured.violation_ms, jr.ssm.measured.worst_deficit_m,
                !jr.ssm.people ? "no-people" : (ssm_ok && jr.collisions == 0 ? "ssm-ok" : "SSM-FAIL"));
    json j = jr.to_json();
    json e;
    e["dir"] = fs::absolute(dir).string();
    e["scenario"] = s.name;
    e["config_basis"] = config_basis;
    e["record_log_version"] = rec.version;
    e["note"] = "re-judged from the folder: truth checks (SSM, collisions, separation, target, modes, hazard onset "
                "and reaction); latency and fault checks need the run's live data: the original report's hold";
    for (const char* k : {"collisions", "min_separation_m", "min_separation_human_m", "reached_target",
                          "reached_target_s", "modes_seen", "hazard_onset_s", "reaction_ms", "reaction_mode", "ssm",
                          "ssm_violation_ms", "ssm_worst_deficit_m", "verdict", "checks"}) {
      e[k] = j[k];
    }
    all.push_back(e);
  }
  if (!out_json.empty()) std::ofstream(out_json) << all.dump(2) << "\n";
  return rc;
}

}  // namespace cellguard::hil::app
