// `cellguard check-config FILE`: validates a cell configuration (SR-09) exactly as `cellguard
// run` would load it (YAML, every key known, types, ranges, combinations, calibration files).
// Exit 0 when valid; exit 2 with one `file:line:column: key: reason` line per problem on stderr.
// A valid file whose clocks cannot be what it says (link.shared_clock across hosts, a tracker
// whose delay is not bounded: link_check.hpp) gets `file: warning: ...` lines, still exit 0.
// `--print-default` writes the embedded default configuration to stdout, `--print-reference`
// the key reference generated from the parameter tables (config/REFERENCE.md). With link.security
// enabled, the credentials of the identities named by --role (default: controller and robot, the
// two processes that read a cell file) are checked too: files present and readable, certificates
// valid now and issued by the cell's CA, governance and permissions signed by its permissions CA
// (`--get` reads one value and checks no credentials: the generator runs before they matter).
// `--get loop.cpu|loop.priority|cell.name` prints that validated value (the systemd generator).
// `--service` (the units' ExecStartPre) also checks that this process's CPU affinity, set by the
// generator from loop.cpu, keeps the service's threads off the loop CPU: a stale one means the
// config changed without `systemctl daemon-reload`.
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"
#include "link_check.hpp"
#include "cellguard/link/security_params.hpp"

namespace cellguard::app {

namespace {

struct CheckArgs {
  std::string file;
  bool print_default{false};
  bool print_reference{false};
  bool quiet{false};
  std::string get;
  bool service{false};
  std::vector<std::string> roles{"controller", "robot"};
};

/// The service's threads must start off the loop CPU (the generator's CPUAffinity=); the loop
/// thread pins itself there. Returns "" or the problem.
std::string stale_affinity(const config::CellConfig& c) {
  if (c.loop.cpu < 0) return "";
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "";
  if (!CPU_ISSET(static_cast<std::size_t>(c.loop.cpu), &set)) return "";
  return "loop.cpu " + std::to_string(c.loop.cpu) +
         " is in this service's CPU affinity: the unit's CPU settings are stale (run `systemctl daemon-reload`, "
         "which re-runs the cellguard generator, then restart)";
}

int run_check(const CheckArgs& a) {
  if (a.print_default) {
    std::fputs(config::default_yaml().c_str(), stdout);
    return kExitOk;
  }
  if (a.print_reference) {
    std::fputs(config::reference_markdown().c_str(), stdout);
    return kExitOk;
  }
  if (a.file.empty()) {
    std::fputs("cellguard check-config: a FILE (or --print-default) is required\n", stderr);
    return kExitInvalid;
  }
  config::LoadOptions opt;
  if (a.get.empty()) {
    for (const std::string& role : a.roles) {
      if (role != "none") opt.credential_roles.push_back(role);
    }
  }
  const config::LoadResult r = config::load_file(a.file, opt);
  if (!r.ok()) {
    for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    std::fprintf(stderr, "cellguard check-config: %s: %zu problem%s, configuration rejected\n", a.file.c_str(),
                 r.errors.size(), r.errors.size() == 1 ? "" : "s");
    return kExitInvalid;
  }
  const config::CellConfig& c = *r.config;
  if (!a.get.empty()) {
    if (a.get == "loop.cpu") {
      std::printf("%d\n", c.loop.cpu);
    } else if (a.get == "loop.priority") {
      std::printf("%d\n", c.loop.priority);
    } else if (a.get == "cell.name") {
      std::printf("%s\n", c.name.c_str());
    } else {
      std::fprintf(stderr, "cellguard check-config: --get: unknown key '%s' (loop.cpu, loop.priority, cell.name)\n",
                   a.get.c_str());
      return kExitInvalid;
    }
    return kExitOk;
  }
  if (a.service) {
    if (const std::string p = stale_affinity(c); !p.empty()) {
      std::fprintf(stderr, "%s: %s\n", a.file.c_str(), p.c_str());
      return kExitInvalid;
    }
  }
  // Clocks across hosts (issue 13): valid, but stamps that cannot mean what the file says.
  for (const std::string& w : clock_warnings(c, network_reach(c.link.dds_config, std::getenv("CYCLONEDDS_URI")))) {
    std::fprintf(stderr, "%s: warning: %s\n", a.file.c_str(), w.c_str());
  }
  if (!a.quiet) {
    std::string sec = "UNSECURED (lab cell)";
    if (c.link.security.enabled) {
      sec = std::string("secured, ") + link::to_string(c.link.security.crypto) + ", credentials checked:";
      for (const auto& role : opt.credential_roles) sec += " " + role;
      if (opt.credential_roles.empty()) sec += " none";
    }
    std::printf("%s: ok (cell '%s', loop %.3f ms, camera %s, kinect %s, link domain %u partition '%s', %s)\n",
                a.file.c_str(), c.name.c_str(), static_cast<double>(c.supervisor.period_ns) / 1e6,
                c.camera_enabled ? c.camera.source.c_str() : "off", c.kinect.enabled ? "on" : "off",
                c.link.domain_id, c.link.partition.c_str(), sec.c_str());
  }
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<CheckArgs>();
  sub.add_option("file", args->file, "cell configuration YAML");
  sub.add_flag("--print-default", args->print_default, "print the embedded default configuration and exit");
  sub.add_flag("--print-reference", args->print_reference,
               "print the key reference generated from the parameter tables (config/REFERENCE.md) and exit");
  sub.add_flag("-q,--quiet", args->quiet, "print nothing when the file is valid");
  sub.add_option("--get", args->get, "print one validated value: loop.cpu, loop.priority or cell.name");
  sub.add_flag("--service", args->service,
               "as the systemd unit's ExecStartPre: also check the unit's CPU affinity matches loop.cpu");
  sub.add_option("--role", args->roles,
                 "identities whose link.security credentials are checked (default: controller robot; none = skip)")
      ->allow_extra_args(false)  // one (comma-separated) value per --role: `--role none FILE` leaves FILE the file
      ->delimiter(',');
  return [args] { return run_check(*args); };
}

}  // namespace

static const Registrar kReg{{"check-config", "validate a cell configuration file (exit 2 when invalid)", &setup}};

}  // namespace cellguard::app
