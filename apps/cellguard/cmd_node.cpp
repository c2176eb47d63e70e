// `cellguard node --config FILE [--camera] [--kinect]`: a remote sensor node (issue 13). Runs the
// cell's camera and/or Kinect driver on this host -- the same drivers, configured by the same
// camera: / kinect: sections of the same cell YAML as the controller -- and publishes their
// frames on cellguard/obstacles / cellguard/skeletons, with no control loop. The controller
// takes them with link.subscribe_obstacles / link.subscribe_skeletons (its remote-frame
// receivers), and its watchdogs cover them as local streams (stale, frozen, repeated, stamps).
// The node also:
//   - answers the controller's clock probes (its frames' stamps are its clock: the controller
//     dates them at their earliest local capture time and reports the one-way delay);
//   - reports its own health on cellguard/node_health every link.diagnostics_period_ms
//     (driver health and reason, frames, drops, errors, capture -> publish time), which the
//     controller folds into its diagnostics.
// Which streams: those the cell takes from DDS (link.subscribe_obstacles -> camera,
// link.subscribe_skeletons -> Kinect), or only --camera / --kinect (one node per sensor).
// --frame-log FILE: one CSV row per frame handed to the publisher (stream, seq, capture stamp,
// time handed over), for tests that judge against the node's truth.
// Exit: 0 clean (SIGINT/SIGTERM/--duration-s), 1 start-up failure, 2 invalid configuration.
#include <atomic>
#include <csignal>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"
#include "cellguard/kinect/kinect_driver.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/kinect/synthetic_source.hpp"
#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/doorbell.hpp"
#include "cellguard/link/node_health.hpp"
#include "cellguard/link/publisher.hpp"
#include "cellguard/rt/spsc_ring.hpp"
#include "cellguard/rt/clock.hpp"
#include "sensor_setup.hpp"

namespace cellguard::app {

namespace {

using rt::monotonic_now_ns;

struct NodeArgs {
  std::string config;
  bool camera{false};
  bool kinect{false};
  double duration_s{0.0};
  std::string frame_log;
};

/// One frame as handed to the publisher (for --frame-log).
struct FrameLogEntry {
  std::uint8_t stream{0};  // 0 camera, 1 Kinect
  std::uint64_t seq{0};
  std::int64_t capture_ns{0};
  std::int64_t handed_ns{0};
};
using FrameLogRing = rt::SpscRing<FrameLogEntry, 1024>;

/// The driver's sink on a node: the publisher's ring, then the doorbell; keeps the newest
/// frame's capture -> hand-over time and, optionally, a log entry.
template <class T, class Ring>
class NodeSink final : public driver_common::RecordSink<T> {
 public:
  NodeSink(Ring& ring, link::Doorbell& bell, FrameLogRing* log, std::uint8_t stream) noexcept
      : ring_(ring), bell_(bell), log_(log), stream_(stream) {}
  bool try_push(const T& r) noexcept override {
    const bool ok = ring_.try_push(r);
    const std::int64_t t = monotonic_now_ns();
    pipeline_ns_.store(t - r.stamp_ns, std::memory_order_relaxed);
    if (ok && log_ != nullptr) (void)log_->try_push({stream_, r.seq, r.stamp_ns, t});
    bell_.ring();
    return ok;
  }
  [[nodiscard]] std::int64_t pipeline_ns() const noexcept { return pipeline_ns_.load(std::memory_order_relaxed); }

 private:
  Ring& ring_;
  link::Doorbell& bell_;
  FrameLogRing* log_;
  std::uint8_t stream_;
  std::atomic<std::int64_t> pipeline_ns_{-1};
};

using ObstacleRing = rt::SpscRing<core::ObstacleFrame, 8>;
using SkeletonRing = rt::SpscRing<core::SkeletonFrame, 8>;

link::NodeDriverReport report_of(const driver_common::DriverStatus& s, std::int64_t pipeline_ns) {
  link::NodeDriverReport r;
  r.health = static_cast<std::uint8_t>(s.health());
  r.reason = static_cast<std::uint16_t>(s.reason());
  r.frames = s.frames();
  r.drops = s.drops();
  r.errors = s.errors();
  r.pipeline_ns = pipeline_ns;
  return r;
}

int run_node(const NodeArgs& a) {
  config::LoadResult loaded = a.config.empty() ? config::load_default() : config::load_file(a.config);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    std::fprintf(stderr, "cellguard node: configuration rejected, nothing started\n");
    return kExitInvalid;
  }
  const config::CellConfig& cfg = *loaded.config;
  const bool any_flag = a.camera || a.kinect;
  const bool camera_on = any_flag ? a.camera : cfg.link.subscribe_obstacles;
  const bool kinect_on = any_flag ? a.kinect : cfg.link.subscribe_skeletons;
  if (!camera_on && !kinect_on) {
    std::fprintf(stderr,
                 "cellguard node: this cell takes no stream from a sensor node (link.subscribe_obstacles and "
                 "link.subscribe_skeletons are false); name one with --camera or --kinect\n");
    return kExitInvalid;
  }
  // The loader checks the camera and Kinect sections only when the controller runs them.
  if (camera_on) {
    if (const core::Status s = cfg.camera.validate(); !s.ok()) {
      std::fprintf(stderr, "%s: %s: %s\n", cfg.source_file.c_str(), s.field, s.reason);
      return kExitInvalid;
    }
  }
  if (kinect_on) {
    if (const core::Status s = kinect::validate(cfg.kinect); !s.ok()) {
      std::fprintf(stderr, "%s: %s: %s\n", cfg.source_file.c_str(), s.field, s.reason);
      return kExitInvalid;
    }
  }
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  // This process publishes the frames (the controller subscribes): the node's view of the link.
  link::LinkParams lp = cfg.link;
  // Its identity on a secured cell (make-pki.sh): camera-node publishes obstacles, kinect-node
  // skeletons; no identity may publish both, so a secured cell runs one node per sensor.
  if (lp.security.enabled && camera_on && kinect_on) {
    std::fprintf(stderr,
                 "cellguard node: on a secured cell a node publishes one sensor (identity camera-node or "
                 "kinect-node): name it with --camera or --kinect\n");
    return kExitInvalid;
  }
  lp.security.role = camera_on ? "camera-node" : "kinect-node";
  lp.subscribe_obstacles = false;
  lp.subscribe_skeletons = false;
  lp.subscribe_external_skeletons = false;
  lp.publish_safety_state = false;
  lp.publish_obstacles = camera_on;
  lp.publish_skeletons = kinect_on;
  std::optional<link::Participant> participant;
  try {
    participant.emplace(lp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellguard node: DDS: %s\n", e.what());
    return kExitFailure;
  }
  link::ClockSyncOptions co;
  co.own_streams = (camera_on ? link::kStreamBitObstacles : 0U) | (kinect_on ? link::kStreamBitSkeletons : 0U);
  link::ClockSync clock(*participant, co);
  link::NodeHealthWriter health_writer(*participant);

  std::FILE* log_file = nullptr;
  auto frame_log = std::make_unique<FrameLogRing>();
  if (!a.frame_log.empty()) {
    log_file = std::fopen(a.frame_log.c_str(), "w");
    if (log_file == nullptr) {
      std::fprintf(stderr, "cellguard node: cannot write %s\n", a.frame_log.c_str());
      return kExitFailure;
    }
    std::fputs("stream,seq,capture_ns,handed_ns\n", log_file);
  }
  link::Doorbell bell;
  auto obstacle_ring = std::make_unique<ObstacleRing>();
  auto skeleton_ring = std::make_unique<SkeletonRing>();
  NodeSink<core::ObstacleFrame, ObstacleRing> camera_sink(*obstacle_ring, bell, log_file ? frame_log.get() : nullptr, 0);
  NodeSink<core::SkeletonFrame, SkeletonRing> kinect_sink(*skeleton_ring, bell, log_file ? frame_log.get() : nullptr, 1);

  driver_common::DriverStatus camera_status;
  core::CameraModel camera_model;
  camera::CameraDriver camera_driver;
  if (camera_on) {
    std::string error;
    if (!init_camera(cfg, camera_model, camera_driver, camera_sink, camera_status, error)) {
      std::fprintf(stderr, "cellguard node: %s\n", error.c_str());
      return kExitInvalid;
    }
  }
  kinect::LatestSceneProvider scenes;
  kinect::KinectDriver kinect_driver;
  if (kinect_on) {
    std::string error;
    std::unique_ptr<kinect::DepthSource> depth = kinect::make_cell_depth_source(cfg.kinect, scenes, error);
    if (!depth) {
      std::fprintf(stderr, "cellguard node: %s\n", error.c_str());
      return kExitInvalid;
    }
    if (const core::Status s = kinect_driver.init(cfg.kinect, std::move(depth), kinect_sink); !s.ok()) {
      std::fprintf(stderr, "cellguard node: %s: %s\n", s.field, s.reason);
      return kExitInvalid;
    }
  }
  link::RingSource<core::ObstacleFrame, ObstacleRing> obstacle_src(*obstacle_ring);
  link::RingSource<core::SkeletonFrame, SkeletonRing> skeleton_src(*skeleton_ring);
  link::OutputPublisher::Sources ps;
  ps.obstacles = camera_on ? &obstacle_src : nullptr;
  ps.skeletons = kinect_on ? &skeleton_src : nullptr;
  ps.doorbell = &bell;
  link::OutputPublisher publisher(*participant, std::move(ps));

  clock.start();
  publisher.start();
  if (camera_on && !camera_driver.start()) {
    std::fprintf(stderr, "cellguard node: the camera driver did not start\n");
    return kExitFailure;
  }
  if (kinect_on && !kinect_driver.start()) {
    std::fprintf(stderr, "cellguard node: the Kinect driver did not start\n");
    camera_driver.stop();
    return kExitFailure;
  }
  std::fprintf(stderr, "cellguard node: cell '%s' (%s, domain %u, partition '%s'): publishing%s%s; SIGINT/SIGTERM stops\n",
               cfg.name.c_str(), cfg.source_file.c_str(), cfg.link.domain_id, cfg.link.partition.c_str(),
               camera_on ? " obstacles" : "", kinect_on ? " skeletons" : "");

  const std::int64_t period = cfg.link.diagnostics_period_ns > 0 ? cfg.link.diagnostics_period_ns : 100'000'000;
  const std::int64_t end_ns = a.duration_s > 0.0 ? monotonic_now_ns() + static_cast<std::int64_t>(a.duration_s * 1e9) : 0;
  std::int64_t next_health = monotonic_now_ns();
  std::uint64_t health_errors = 0;
  int sig = 0;
  FrameLogEntry e;
  while (true) {
    const timespec wait{0, 20'000'000};
    sig = sigtimedwait(&sigs, nullptr, &wait);
    if (log_file != nullptr) {
      while (frame_log->try_pop(e)) {
        std::fprintf(log_file, "%s,%" PRIu64 ",%" PRId64 ",%" PRId64 "\n", e.stream == 0 ? "camera" : "kinect", e.seq,
                     e.capture_ns, e.handed_ns);
      }
      std::fflush(log_file);
    }
    const std::int64_t t = monotonic_now_ns();
    if (t >= next_health) {
      link::NodeHealthReport r;
      r.stamp_ns = t;
      r.streams = co.own_streams;
      if (camera_on) r.camera = report_of(camera_status, camera_sink.pipeline_ns());
      if (kinect_on) r.kinect = report_of(kinect_driver.status(), kinect_sink.pipeline_ns());
      r.frames_published = publisher.counters().frames.load(std::memory_order_relaxed);
      r.publish_errors = publisher.counters().write_errors.load(std::memory_order_relaxed);
      if (!health_writer.write(r)) ++health_errors;
      next_health = t + period;
    }
    if (sig == SIGINT || sig == SIGTERM) break;
    if (end_ns != 0 && t >= end_ns) break;
  }
  camera_driver.stop();
  scenes.finish();
  kinect_driver.stop();
  publisher.stop();
  clock.stop();
  if (log_file != nullptr) {
    while (frame_log->try_pop(e)) {
      std::fprintf(log_file, "%s,%" PRIu64 ",%" PRId64 ",%" PRId64 "\n", e.stream == 0 ? "camera" : "kinect", e.seq,
                   e.capture_ns, e.handed_ns);
    }
    std::fclose(log_file);
  }
  std::fprintf(stderr,
               "cellguard node: stopped (%s); frames published %llu, write errors %llu, health reports failed %llu\n",
               sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "duration",
               static_cast<unsigned long long>(publisher.counters().frames.load()),
               static_cast<unsigned long long>(publisher.counters().write_errors.load()),
               static_cast<unsigned long long>(health_errors));
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<NodeArgs>();
  sub.add_option("--config", args->config, "cell configuration YAML (the controller's, the same file)");
  sub.add_flag("--camera", args->camera, "run the camera only (default: every stream the cell takes from DDS)");
  sub.add_flag("--kinect", args->kinect, "run the Kinect only");
  sub.add_option("--duration-s", args->duration_s, "stop after this long (0 = until a signal)");
  sub.add_option("--frame-log", args->frame_log, "CSV of every frame handed to the publisher (tests)");
  return [args] { return run_node(*args); };
}

}  // namespace

static const Registrar kReg{{"node", "run a remote sensor node: the cell's camera and/or Kinect, published over DDS",
                             &setup}};

}  // namespace cellguard::app
