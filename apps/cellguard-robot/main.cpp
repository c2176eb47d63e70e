// cellguard-robot: the robot interface process (SPEC §1, SR-02, SR-10). Subscribes to the
// velocity override, applies it through a robot adapter (simulated kinematic robot or log-only),
// stops the robot on its own when overrides stop, go stale or are invalid, and publishes the
// robot state. One JSON line per event on stdout. Configuration: the `link:` and
// `robot_interface:` sections of the cell YAML (the same file the controller uses).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <exception>
#include <string>

#include "cellguard/config/config.hpp"
#include "cellguard/link/security.hpp"
#include "cellguard/robot/robot_interface.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/service/systemd.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitInvalid = 2;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellguard-robot: robot interface (override watchdog, robot adapter, robot state)"};
  std::string config_path;
  std::string adapter;
  double state_period_ms = -1.0;
  std::string trajectory;
  double duration_s = 0.0;
  app.add_option("--config", config_path, "cell YAML (default: the embedded default cell)");
  app.add_option("--adapter", adapter, "override robot_interface.adapter: sim | log");
  app.add_option("--state-period-ms", state_period_ms, "override robot_interface.state_period_ms (0 = off)");
  app.add_option("--trajectory", trajectory, "override robot_interface.trajectory_file (CSV)");
  app.add_option("--duration-s", duration_s, "exit after this long (0 = until SIGINT/SIGTERM)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitInvalid;
  }

  // The robot interface runs as the cell's "robot" identity (credentials checked with the file).
  cellguard::config::LoadOptions lopt;
  lopt.credential_roles = {"robot"};
  cellguard::config::LoadResult loaded =
      config_path.empty() ? cellguard::config::load_default(lopt) : cellguard::config::load_file(config_path, lopt);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    std::fprintf(stderr, "cellguard-robot: configuration rejected, nothing started\n");
    return kExitInvalid;
  }
  cellguard::config::CellConfig cfg = std::move(*loaded.config);
  cfg.link.security.role = "robot";
  std::fprintf(stderr, "cellguard-robot: %s\n", cellguard::link::security_summary(cfg.link.security).c_str());
  if (!adapter.empty() && !cellguard::robot::parse_adapter_kind(adapter, cfg.robot.adapter)) {
    std::fprintf(stderr, "cellguard-robot: --adapter must be sim or log\n");
    return kExitInvalid;
  }
  if (state_period_ms >= 0.0) cfg.robot.state_period_ns = static_cast<std::int64_t>(state_period_ms * 1e6);
  if (!trajectory.empty()) cfg.robot.trajectory_file = trajectory;
  if (const auto s = cellguard::robot::validate(cfg.robot); !s.ok()) {
    std::fprintf(stderr, "cellguard-robot: %s: %s\n", s.field, s.reason);
    return kExitInvalid;
  }

  // SIGINT/SIGTERM are taken synchronously by the main thread only.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  try {
    cellguard::link::Participant participant(cfg.link);
    cellguard::robot::RobotInterface ri(participant, cfg.robot, stdout);
    ri.start();
    // systemd (a no-op outside it): READY once the robot cycle runs; the watchdog is fed from
    // the robot cycle's own progress (this is the main thread, not the robot's control thread).
    const std::int64_t wd_ns = cellguard::service::watchdog_period_ns();
    std::uint64_t pinged_steps = 0;
    std::int64_t last_ping_ns = 0;
    bool ready = false;
    const std::int64_t end_ns = duration_s > 0.0 ? cellguard::rt::monotonic_now_ns() + static_cast<std::int64_t>(duration_s * 1e9) : 0;
    int sig = 0;
    while (true) {
      const timespec wait{0, 5'000'000};
      sig = sigtimedwait(&sigs, nullptr, &wait);
      ri.drain_events(cellguard::rt::monotonic_now_ns());
      const std::uint64_t steps = ri.counters().steps.load(std::memory_order_relaxed);
      if (!ready && steps > 0) {
        cellguard::service::notify_ready("robot cycle running, adapter " +
                                         std::string(cfg.robot.adapter == cellguard::robot::AdapterKind::kSim ? "sim" : "log"));
        ready = true;
      }
      if (wd_ns > 0 && steps > pinged_steps && cellguard::rt::monotonic_now_ns() - last_ping_ns >= wd_ns / 2) {
        cellguard::service::notify_watchdog();
        pinged_steps = steps;
        last_ping_ns = cellguard::rt::monotonic_now_ns();
      }
      if (sig == SIGINT || sig == SIGTERM) break;
      if (end_ns != 0 && cellguard::rt::monotonic_now_ns() >= end_ns) break;
    }
    cellguard::service::notify_stopping("stopping");
    ri.stop();
    const auto c = ri.monitor().counters();
    std::printf("{\"event\": \"exit\", \"t_ns\": %lld, \"signal\": %d, \"accepted\": %llu, \"rejected\": %llu, "
                "\"protective_stops\": %llu, \"resumes\": %llu, \"foreign_samples\": %llu, \"writer_conflicts\": %llu}\n",
                static_cast<long long>(cellguard::rt::monotonic_now_ns()), sig > 0 ? sig : 0,
                static_cast<unsigned long long>(c.accepted),
                static_cast<unsigned long long>(c.rejected), static_cast<unsigned long long>(c.protective_stops),
                static_cast<unsigned long long>(c.resumes),
                static_cast<unsigned long long>(ri.counters().foreign_samples.load()),
                static_cast<unsigned long long>(ri.counters().writer_conflicts.load()));
    std::fflush(stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellguard-robot: error: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}
