// `cellguard run [--config FILE]`: the controller (SPEC §1). Loads and validates the cell
// configuration (the embedded default without --config), then assembles
//   drivers / DDS receivers -> SPSC rings -> rt::Runtime (fixed-rate loop, watchdogs, record,
//   evidence) -> output ring -> link::OutputPublisher thread -> DDS
// and runs until SIGINT or SIGTERM (or --duration-s). Shutdown: the loop's final stop override
// (operator stop) is published, then one more stop with the next sequence number, both waited
// for the robot interface's acknowledgement; the timing evidence is written (SR-12).
// Exit: 0 clean, 1 start-up failure (device, DDS, real-time refused), 2 invalid configuration,
// 3 enforce mode on a host that fails the real-time audit (each failed check named, SR-16).
#include <csignal>
#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/camera/synthetic_source.hpp"
#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"
#include "cellguard/host_check.hpp"
#include "cellguard/service_monitor.hpp"
#include "cellguard/kinect/kinect_driver.hpp"
#include "cellguard/kinect/synthetic_source.hpp"
#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/doorbell.hpp"
#include "cellguard/link/node_health.hpp"
#include "cellguard/link/publisher.hpp"
#include "cellguard/link/receiver.hpp"
#include "cellguard/link/security.hpp"
#include "cellguard/rt/channels.hpp"
#include "cellguard/rt/heartbeat.hpp"
#include "cellguard/rt/runtime.hpp"
#include "cellguard/rt/clock.hpp"
#include "sensor_setup.hpp"

namespace cellguard::app {

namespace {

/// The loop's output notification as the publisher's doorbell (one atomic add, a FUTEX_WAKE
/// only when the publisher sleeps: real-time safe).
class DoorbellNotifier final : public rt::OutputNotifier {
 public:
  explicit DoorbellNotifier(link::Doorbell& bell) noexcept : bell_(bell) {}
  void outputs_ready() noexcept override { bell_.ring(); }

 private:
  link::Doorbell& bell_;
};

/// A driver's status block as the loop's heartbeat (rt watches silence and failure).
class StatusHeartbeat final : public rt::HeartbeatSource {
 public:
  explicit StatusHeartbeat(const driver_common::DriverStatus& s) noexcept : s_(s) {}
  [[nodiscard]] rt::HeartbeatSample sample() const noexcept override {
    rt::HeartbeatSample h;
    h.last_beat_ns = s_.heartbeat_ns();
    switch (s_.health()) {
      case driver_common::DriverHealth::kOk: h.state = rt::HeartbeatState::kRunning; break;
      case driver_common::DriverHealth::kNotReady: h.state = rt::HeartbeatState::kStarting; break;
      case driver_common::DriverHealth::kUnhealthy:
        h.state = s_.reason() == driver_common::DriverReason::kStopped ? rt::HeartbeatState::kStopped
                                                                       : rt::HeartbeatState::kFailed;
        break;
    }
    return h;
  }

 private:
  const driver_common::DriverStatus& s_;
};

/// Pushes into the loop's ring and, best effort, into a monitoring ring for the publisher.
template <class T, class LoopRing, class MonitorRing>
class TeeSink final : public driver_common::RecordSink<T> {
 public:
  TeeSink(LoopRing& loop, MonitorRing* monitor) noexcept : loop_(loop), monitor_(monitor) {}
  bool try_push(const T& r) noexcept override {
    // A full ring counts its own drop (SpscRing::try_push): counting here again would double it.
    if (monitor_ != nullptr) (void)monitor_->try_push(r);
    return loop_.try_push(r);
  }

 private:
  LoopRing& loop_;
  MonitorRing* monitor_;
};

using ObstacleMonitorRing = rt::SpscRing<core::ObstacleFrame, 8>;
using SkeletonMonitorRing = rt::SpscRing<core::SkeletonFrame, 8>;

struct RunArgs {
  std::string config;
  double duration_s{0.0};
};

void print_errors(const config::LoadResult& r) {
  for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
}

int run_controller(const RunArgs& a) {
  // The controller runs as the cell's "controller" identity: its credentials are checked with
  // the file (missing or invalid ones: rejected at their key, with the command that makes them).
  config::LoadOptions lopt;
  lopt.credential_roles = {"controller"};
  config::LoadResult loaded = a.config.empty() ? config::load_default(lopt) : config::load_file(a.config, lopt);
  if (!loaded.ok()) {
    print_errors(loaded);
    std::fprintf(stderr, "cellguard run: configuration rejected, nothing started\n");
    return kExitInvalid;
  }
  loaded.config->link.security.role = "controller";
  const config::CellConfig& cfg = *loaded.config;
  std::fprintf(stderr, "cellguard run: %s\n", link::security_summary(cfg.link.security).c_str());
  // SR-16: in enforce mode a host that fails the real-time audit runs nothing (each check named).
  if (!host_fit_to_run(cfg)) return kExitHostNotFit;
  // SIGINT/SIGTERM are taken synchronously by this thread; every thread created below inherits
  // the blocked mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  // Rings (heap, once, at start-up).
  auto camera_ring = std::make_unique<rt::CameraRing>();
  auto kinect_ring = std::make_unique<rt::SkeletonRing>();
  auto external_ring = std::make_unique<rt::SkeletonRing>();
  auto robot_ring = std::make_unique<rt::RobotRing>();
  auto obstacle_monitor = std::make_unique<ObstacleMonitorRing>();
  auto skeleton_monitor = std::make_unique<SkeletonMonitorRing>();

  link::Participant participant(cfg.link);
  // Clock probes (issue 13): answers the robot interface's (it ages the overrides by them) and,
  // unless every peer shares this clock, probes the robot interface and sensor nodes so their
  // stamps are dated on this host's clock within a known bound.
  link::ClockSyncOptions clock_options;
  clock_options.own_streams = link::kStreamBitOverride;
  clock_options.probe = !cfg.link.shared_clock;
  link::ClockSync clock(participant, clock_options);
  const link::InputLimits limits{cfg.supervisor.limits.max_position_m, cfg.supervisor.limits.max_input_speed_mps,
                                 cfg.link.shared_clock};
  rt::LoopInputs inputs;

  // Robot state: always from DDS.
  driver_common::DriverStatus robot_status;
  driver_common::RingSink<core::RobotState, rt::RobotRing> robot_sink(*robot_ring);
  link::Receiver robot_rx(participant, link::RxStream::kRobotState, limits, &robot_status);
  robot_rx.set_sink(&robot_sink);
  robot_rx.set_clock(&clock, link::kStreamBitRobotState, true);
  StatusHeartbeat robot_hb(robot_status);
  inputs.robot = robot_ring.get();
  inputs.link_heartbeat = &robot_hb;

  // Camera stream: local driver or a remote camera node over DDS.
  driver_common::DriverStatus camera_status;
  StatusHeartbeat camera_hb(camera_status);
  TeeSink<core::ObstacleFrame, rt::CameraRing, ObstacleMonitorRing> camera_sink(
      *camera_ring, cfg.link.publish_obstacles ? obstacle_monitor.get() : nullptr);
  driver_common::RingSink<core::ObstacleFrame, rt::CameraRing> remote_camera_sink(*camera_ring);
  camera::CameraDriver camera_driver;
  core::CameraModel camera_model;
  std::optional<link::Receiver> camera_rx;
  if (cfg.camera_enabled) {
    std::string error;
    if (!init_camera(cfg, camera_model, camera_driver, camera_sink, camera_status, error)) {
      std::fprintf(stderr, "cellguard run: %s\n", error.c_str());
      return kExitInvalid;
    }
    inputs.camera = camera_ring.get();
    inputs.camera_heartbeat = &camera_hb;
  } else if (cfg.link.subscribe_obstacles) {
    camera_rx.emplace(participant, link::RxStream::kObstacles, limits, &camera_status);
    camera_rx->set_sink(&remote_camera_sink);
    camera_rx->set_clock(&clock, link::kStreamBitObstacles, true);
    inputs.camera = camera_ring.get();
    inputs.camera_heartbeat = &camera_hb;
  }

  // Kinect stream: the built-in depth pipeline, or a remote Kinect node over DDS.
  driver_common::DriverStatus kinect_status;
  StatusHeartbeat kinect_hb(kinect_status);
  driver_common::RingSink<core::SkeletonFrame, rt::SkeletonRing> kinect_sink(*kinect_ring);
  TeeSink<core::SkeletonFrame, rt::SkeletonRing, SkeletonMonitorRing> kinect_local_sink(
      *kinect_ring, cfg.link.publish_skeletons ? skeleton_monitor.get() : nullptr);
  std::optional<link::Receiver> kinect_rx;
  kinect::LatestSceneProvider kinect_scene;  // the synthetic cell: empty until the HIL sets scenes
  kinect::KinectDriver kinect_driver;
  std::optional<StatusHeartbeat> kinect_driver_hb;
  if (cfg.kinect.enabled) {
    std::string error;
    std::unique_ptr<kinect::DepthSource> depth = kinect::make_cell_depth_source(cfg.kinect, kinect_scene, error);
    if (!depth) {
      std::fprintf(stderr, "cellguard run: %s\n", error.c_str());
      return kExitInvalid;
    }
    if (const core::Status s = kinect_driver.init(cfg.kinect, std::move(depth), kinect_local_sink); !s.ok()) {
      std::fprintf(stderr, "cellguard run: %s: %s\n", s.field, s.reason);
      return kExitInvalid;
    }
    kinect_driver_hb.emplace(kinect_driver.status());
    inputs.kinect = kinect_ring.get();
    inputs.kinect_heartbeat = &*kinect_driver_hb;
  } else if (cfg.link.subscribe_skeletons) {
    kinect_rx.emplace(participant, link::RxStream::kSkeletons, limits, &kinect_status);
    kinect_rx->set_sink(&kinect_sink);
    kinect_rx->set_clock(&clock, link::kStreamBitSkeletons, true);
    inputs.kinect = kinect_ring.get();
    inputs.kinect_heartbeat = &kinect_hb;
  }
  driver_common::DriverStatus external_status;
  StatusHeartbeat external_hb(external_status);
  driver_common::RingSink<core::SkeletonFrame, rt::SkeletonRing> external_sink(*external_ring);
  std::optional<link::Receiver> external_rx;
  if (cfg.link.subscribe_external_skeletons) {
    external_rx.emplace(participant, link::RxStream::kExternalSkeletons, limits, &external_status);
    external_rx->set_sink(&external_sink);
    // A third-party tracker may not answer probes: its records are then stamped on receipt.
    external_rx->set_clock(&clock, link::kStreamBitExternalSkeletons, false);
    inputs.external = external_ring.get();
    inputs.external_heartbeat = &external_hb;
  }

  // The loop rings the publisher's doorbell after each output push: the publisher sleeps on a
  // futex instead of polling the ring (lower hand-off latency, no idle wake-ups).
  link::Doorbell output_bell;
  DoorbellNotifier notifier(output_bell);
  rt::RuntimeOptions rt_options;
  rt_options.output_notifier = &notifier;
  rt::Runtime runtime;
  if (const core::Status s = runtime.init(cfg.supervisor, cfg.loop, inputs, rt_options); !s.ok()) {
    std::fprintf(stderr, "cellguard run: %s: %s\n", s.field, s.reason);
    return kExitInvalid;
  }

  // The remote sensor nodes' own health reports, folded into the diagnostics.
  std::optional<link::NodeHealthReader> node_health;
  if (cfg.link.subscribe_obstacles || cfg.link.subscribe_skeletons) node_health.emplace(participant);
  link::RingSource<core::TickOutputs, rt::OutputRing> outputs(runtime.outputs());
  link::RingSource<core::ObstacleFrame, ObstacleMonitorRing> obstacle_src(*obstacle_monitor);
  link::RingSource<core::SkeletonFrame, SkeletonMonitorRing> skeleton_src(*skeleton_monitor);
  link::OutputPublisher::Sources ps;
  ps.outputs = &outputs;
  ps.obstacles = cfg.link.publish_obstacles ? &obstacle_src : nullptr;
  ps.skeletons = cfg.link.publish_skeletons ? &skeleton_src : nullptr;
  ps.doorbell = &output_bell;
  ps.diagnostics = [&runtime, &robot_rx, &camera_rx, &kinect_rx, &external_rx, &node_health,
                    period = cfg.link.diagnostics_period_ns](link::Diagnostics& d) {
    rt::LoopStatus st;
    if (!runtime.loop().read_status(st)) return false;
    d.stamp_ns = st.now_ns;
    d.supervisor_state = st.supervisor_state;
    d.health = st.health;
    d.ticks = st.tick;
    d.protective_stops = st.supervisor.protective_stops;
    d.invalid_records = st.supervisor.invalid_records;
    d.invalid_by_reason = st.supervisor.invalid_by_reason;
    d.output_rejected = st.supervisor.output_rejected;
    d.robot_rx_accepted = robot_rx.counters().accepted.load(std::memory_order_relaxed);
    d.robot_rx_rejected = robot_rx.counters().rejected_total();
    d.robot_remote_stamp_ns = robot_rx.counters().last_remote_stamp_ns.load(std::memory_order_relaxed);
    const rt::RingDrops drops = runtime.loop().ring_drops();
    d.ring_drops = drops.camera + drops.kinect + drops.external + drops.robot + drops.outputs;
    // The loop runner's own timing counters (written by the loop thread, relaxed atomics).
    const rt::TimingEvidence& ev = runtime.runner().evidence();
    d.deadline_misses = ev.counters.deadline_misses.load(std::memory_order_relaxed);
    d.overruns = ev.counters.missed_periods.load(std::memory_order_relaxed);
    d.worst_cycle_ns = ev.stage(rt::Stage::kTickTotal).max_ns();
    // One-way delay of each remote stream (issue 13): network and the peer's own pipeline.
    const std::pair<core::StreamId, const link::Receiver*> rxs[] = {
        {core::StreamId::kRobot, &robot_rx},
        {core::StreamId::kCamera, camera_rx ? &*camera_rx : nullptr},
        {core::StreamId::kKinect, kinect_rx ? &*kinect_rx : nullptr},
        {core::StreamId::kExternalSkeleton, external_rx ? &*external_rx : nullptr}};
    for (const auto& [id, rx] : rxs) {
      if (rx == nullptr) continue;
      const auto i = static_cast<std::size_t>(id);
      d.stream_delay_ns[i] = rx->counters().last_delay_ns.load(std::memory_order_relaxed);
      d.stream_delay_bound_ns[i] = rx->counters().delay_bound_ns.load(std::memory_order_relaxed);
      d.stream_delay_max_ns[i] = rx->counters().max_delay_ns.load(std::memory_order_relaxed);
    }
    if (node_health) {
      node_health->poll(st.now_ns);
      link::NodeHealthReport n;
      if (node_health->latest(link::kStreamBitObstacles, st.now_ns, 3 * period, n)) {
        d.node_driver_health[static_cast<std::size_t>(core::StreamId::kCamera)] = n.camera.health;
        d.node_pipeline_ns[static_cast<std::size_t>(core::StreamId::kCamera)] = n.camera.pipeline_ns;
      }
      if (node_health->latest(link::kStreamBitSkeletons, st.now_ns, 3 * period, n)) {
        d.node_driver_health[static_cast<std::size_t>(core::StreamId::kKinect)] = n.kinect.health;
        d.node_pipeline_ns[static_cast<std::size_t>(core::StreamId::kKinect)] = n.kinect.pipeline_ns;
      }
    }
    return true;
  };
  link::OutputPublisher publisher(participant, std::move(ps));

  // Start: consumers first, then producers, then the loop.
  clock.start();
  publisher.start();
  robot_rx.start();
  if (camera_rx) camera_rx->start();
  if (kinect_rx) kinect_rx->start();
  if (external_rx) external_rx->start();
  if (cfg.camera_enabled && !camera_driver.start()) {
    std::fprintf(stderr, "cellguard run: the camera driver did not start\n");
    return kExitFailure;
  }
  if (cfg.kinect.enabled && !kinect_driver.start()) {
    std::fprintf(stderr, "cellguard run: the Kinect driver did not start\n");
    camera_driver.stop();
    return kExitFailure;
  }
  const rt::StartResult started = runtime.start();
  if (!started.ok) {
    std::fprintf(stderr, "cellguard run: the control loop did not start: %s\n", started.error);
    camera_driver.stop();
    kinect_driver.stop();
    return kExitFailure;
  }
  std::fprintf(stderr, "cellguard run: cell '%s' running (%s, domain %u, partition '%s', %s); SIGINT/SIGTERM stops\n",
               cfg.name.c_str(), cfg.source_file.c_str(), cfg.link.domain_id, cfg.link.partition.c_str(),
               cfg.link.security.enabled ? link::to_string(cfg.link.security.crypto) : "UNSECURED");
  // systemd: READY once the loop ticks, the watchdog fed from the loop's progress, stop reasons
  // as structured journal fields; its own thread (a no-op outside systemd).
  ServiceMonitor service_monitor(runtime, cfg.name);
  service_monitor.start();

  const std::int64_t end_ns = a.duration_s > 0.0 ? rt::monotonic_now_ns() + static_cast<std::int64_t>(a.duration_s * 1e9) : 0;
  int sig = 0;
  while (true) {
    const timespec wait{0, 50'000'000};
    sig = sigtimedwait(&sigs, nullptr, &wait);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (end_ns != 0 && rt::monotonic_now_ns() >= end_ns) break;
  }

  // Orderly end: final stop from the loop, then one more from the publisher, both acknowledged.
  service_monitor.stop(sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "duration");
  const bool loop_final = runtime.shutdown();
  publisher.stop();
  const bool acked = publisher.publish_final_stop(rt::monotonic_now_ns(), 200'000'000);
  camera_driver.stop();
  kinect_scene.finish();
  kinect_driver.stop();
  robot_rx.stop();
  if (camera_rx) camera_rx->stop();
  if (kinect_rx) kinect_rx->stop();
  if (external_rx) external_rx->stop();
  clock.stop();
  std::fprintf(stderr,
               "cellguard run: stopped (%s); final stop from the loop %s, final stop acknowledged %s; "
               "overrides published %llu, write errors %llu; robot states accepted %llu rejected %llu (sequence %llu, "
               "no clock %llu)\n",
               sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "duration", loop_final ? "sent" : "NOT sent",
               acked ? "yes" : "no (no robot interface?)",
               static_cast<unsigned long long>(publisher.counters().overrides.load()),
               static_cast<unsigned long long>(publisher.counters().write_errors.load()),
               static_cast<unsigned long long>(robot_rx.counters().accepted.load()),
               static_cast<unsigned long long>(robot_rx.counters().rejected_total()),
               static_cast<unsigned long long>(
                   robot_rx.counters().rejected[static_cast<std::size_t>(link::RxError::kSequence)].load()),
               static_cast<unsigned long long>(
                   robot_rx.counters().rejected[static_cast<std::size_t>(link::RxError::kNoClock)].load()));
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<RunArgs>();
  sub.add_option("--config", args->config, "cell configuration YAML (default: the embedded default cell)");
  sub.add_option("--duration-s", args->duration_s, "stop after this long as on SIGTERM (0 = until a signal)");
  return [args] { return run_controller(*args); };
}

}  // namespace

static const Registrar kReg{{"run", "run the controller for a cell (until SIGINT/SIGTERM)", &setup}};

}  // namespace cellguard::app
