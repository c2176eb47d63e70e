// `cellguard monitor [--config CELL] [--duration-s S] [--interval-ms MS]`: watches a running cell
// over DDS from any host of its domain — the controller's safety state and the robot's state —
// and prints one JSON line per interval:
//   {"t_s": .., "safety_states": n, "mode": "normal", "reasons": "...", "robot_states": n,
//    "robot_stopped": bool, "robot_speed_mps": .., "robot_seq": ..}
// counts are samples received in that interval; mode / robot fields are the newest sample's
// (null when none arrived yet). Exit 0 at the end of --duration-s or on SIGINT/SIGTERM, 1 when
// DDS cannot be set up, 2 on a bad config. Not part of the control path (SR-16's deployment test
// uses it to watch the installed services from outside their container). It runs as the cell's
// `monitor` identity (SR-13: subscribes to everything, publishes nothing; --role another).
#include <csignal>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/security.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/names.hpp"

namespace cellguard::app {

namespace {

struct MonitorArgs {
  std::string config;
  double duration_s{0.0};
  int interval_ms{1000};
  std::string role{"monitor"};
};

int run_monitor(const MonitorArgs& a) {
  config::LoadOptions lopt;
  lopt.credential_roles = {a.role};
  config::LoadResult loaded = a.config.empty() ? config::load_default(lopt) : config::load_file(a.config, lopt);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    return kExitInvalid;
  }
  if (a.interval_ms < 10 || a.interval_ms > 60000 || a.duration_s < 0.0) {
    std::fprintf(stderr, "cellguard monitor: --interval-ms must be 10..60000 and --duration-s >= 0\n");
    return kExitInvalid;
  }
  loaded.config->link.security.role = a.role;
  const config::CellConfig& cfg = *loaded.config;
  std::fprintf(stderr, "cellguard monitor: %s\n", link::security_summary(cfg.link.security).c_str());
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  link::Participant participant(cfg.link);
  std::optional<link::TypedReader<link::wire::SafetyState>> safety;
  std::optional<link::TypedReader<link::wire::RobotState>> robot;
  try {
    safety.emplace(participant, link::Topic::kSafetyState);
    robot.emplace(participant, link::Topic::kRobotState);
  } catch (const link::LinkError& e) {
    std::fprintf(stderr, "cellguard monitor: cannot create the DDS readers: %s\n", e.what());
    return kExitFailure;
  }
  const link::InputLimits lim{cfg.supervisor.limits.max_position_m, cfg.supervisor.limits.max_input_speed_mps, true};
  const std::int64_t start = rt::monotonic_now_ns();
  const std::int64_t end = a.duration_s > 0.0 ? start + static_cast<std::int64_t>(a.duration_s * 1e9) : 0;
  std::int64_t next = start + static_cast<std::int64_t>(a.interval_ms) * 1'000'000;
  std::uint64_t n_safety = 0;
  std::uint64_t n_robot = 0;
  std::optional<core::SafetyState> last_safety;
  std::optional<core::RobotState> last_robot;
  char rbuf[512];
  while (true) {
    const timespec wait{0, 5'000'000};
    const int sig = sigtimedwait(&sigs, nullptr, &wait);
    // Drain both readers.
    safety->take_each([&](const link::wire::SafetyState& ws) {
      core::SafetyState s;
      if (link::from_wire(ws, s) == link::RxError::kNone) {
        ++n_safety;
        last_safety = s;
      }
    });
    robot->take_each([&](const link::wire::RobotState& wr) {
      core::RobotState r;
      if (link::from_wire(wr, lim, r) == link::RxError::kNone) {
        ++n_robot;
        last_robot = r;
      }
    });
    const std::int64_t now = rt::monotonic_now_ns();
    const bool finish = sig == SIGINT || sig == SIGTERM || (end != 0 && now >= end);
    if (now >= next || finish) {
      nlohmann::json j;
      j["t_s"] = static_cast<double>(now - start) / 1e9;
      j["safety_states"] = n_safety;
      j["mode"] = last_safety ? nlohmann::json(rt::to_string(last_safety->mode)) : nlohmann::json(nullptr);
      j["reasons"] = last_safety ? nlohmann::json(rt::format_reasons(last_safety->reasons, rbuf, sizeof rbuf))
                                 : nlohmann::json(nullptr);
      j["robot_states"] = n_robot;
      if (last_robot) {
        const auto& v = last_robot->tcp_vel_mps;
        j["robot_stopped"] = (last_robot->flags & core::kRobotStopped) != 0;
        j["robot_speed_mps"] = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
        j["robot_seq"] = last_robot->seq;
      } else {
        j["robot_stopped"] = nullptr;
        j["robot_speed_mps"] = nullptr;
        j["robot_seq"] = nullptr;
      }
      std::printf("%s\n", j.dump().c_str());
      std::fflush(stdout);
      n_safety = 0;
      n_robot = 0;
      next += static_cast<std::int64_t>(a.interval_ms) * 1'000'000;
    }
    if (finish) break;
  }
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<MonitorArgs>();
  sub.add_option("--config", args->config, "cell configuration (its link: section; default: the embedded cell)");
  sub.add_option("--duration-s", args->duration_s, "stop after this long (0 = until SIGINT/SIGTERM)");
  sub.add_option("--interval-ms", args->interval_ms, "one JSON line per interval (default 1000)");
  sub.add_option("--role", args->role, "DDS Security identity to run as (default monitor: subscribes only)");
  return [args] { return run_monitor(*args); };
}

}  // namespace

static const Registrar kReg{{"monitor", "watch a running cell's safety state and robot state over DDS (JSON lines)",
                             &setup}};

}  // namespace cellguard::app
