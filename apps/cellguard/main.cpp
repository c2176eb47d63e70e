// `cellguard`: the controller (`run`) and its offline tools (`check-config`, `detect`,
// `convert`, `replay`, ...). Subcommands register themselves (command.hpp).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cellguard/command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cellguard: collision-avoidance safety controller for a robot cell"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("cellguard 0.1.0"));

  std::vector<const cellguard::app::Command*> cmds;
  for (const auto& c : cellguard::app::commands()) {
    cmds.push_back(&c);
  }
  std::sort(cmds.begin(), cmds.end(), [](auto* a, auto* b) { return std::string(a->name) < b->name; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> runs;
  for (const auto* c : cmds) {
    CLI::App* sub = app.add_subcommand(c->name, c->help);
    runs.emplace_back(sub, c->setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : cellguard::app::kExitInvalid;
  }
  for (auto& [sub, run] : runs) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "cellguard %s: error: %s\n", sub->get_name().c_str(), e.what());
        return cellguard::app::kExitFailure;
      }
    }
  }
  return cellguard::app::kExitInvalid;
}
