// `cellguard check-config FILE`: validates a cell configuration (SR-09) exactly as `cellguard
// run` would load it (YAML, every key known, types, ranges, combinations, calibration files).
// Exit 0 when valid; exit 2 with one `file:line:column: key: reason` line per problem on stderr.
// `--print-default` writes the embedded default configuration to stdout.
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"

namespace cellguard::app {

namespace {

struct CheckArgs {
  std::string file;
  bool print_default{false};
  bool quiet{false};
};

int run_check(const CheckArgs& a) {
  if (a.print_default) {
    std::fputs(config::default_yaml().c_str(), stdout);
    return kExitOk;
  }
  if (a.file.empty()) {
    std::fputs("cellguard check-config: a FILE (or --print-default) is required\n", stderr);
    return kExitInvalid;
  }
  const config::LoadResult r = config::load_file(a.file);
  if (!r.ok()) {
    for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    std::fprintf(stderr, "cellguard check-config: %s: %zu problem%s, configuration rejected\n", a.file.c_str(),
                 r.errors.size(), r.errors.size() == 1 ? "" : "s");
    return kExitInvalid;
  }
  if (!a.quiet) {
    const config::CellConfig& c = *r.config;
    std::printf("%s: ok (cell '%s', loop %.3f ms, camera %s, kinect %s, link domain %u partition '%s')\n",
                a.file.c_str(), c.name.c_str(), static_cast<double>(c.supervisor.period_ns) / 1e6,
                c.camera_enabled ? c.camera.source.c_str() : "off", c.kinect.enabled ? "on" : "off",
                c.link.domain_id, c.link.partition.c_str());
  }
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<CheckArgs>();
  sub.add_option("file", args->file, "cell configuration YAML");
  sub.add_flag("--print-default", args->print_default, "print the embedded default configuration and exit");
  sub.add_flag("-q,--quiet", args->quiet, "print nothing when the file is valid");
  return [args] { return run_check(*args); };
}

}  // namespace

static const Registrar kReg{{"check-config", "validate a cell configuration file (exit 2 when invalid)", &setup}};

}  // namespace cellguard::app
