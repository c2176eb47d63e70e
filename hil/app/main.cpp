// cellguard-hil: the hardware-in-the-loop rig (issue 6). `run` plays scenario files against the
// real controller (`cellguard run`) and robot interface (`cellguard-robot`, simulated robot)
// over Cyclone DDS on loopback, with synthetic camera frames, depth frames or skeleton records,
// injects faults, judges each run and prints a summary table. `check` only validates scenario
// files (file:line:column errors). See hil/README.md.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cellguard/hil/scenario.hpp"
#include "relay.hpp"
#include "rig.hpp"

#ifndef CELLGUARD_HIL_CONTROLLER
#define CELLGUARD_HIL_CONTROLLER "cellguard"
#endif
#ifndef CELLGUARD_HIL_ROBOT
#define CELLGUARD_HIL_ROBOT "cellguard-robot"
#endif
#ifndef CELLGUARD_HIL_TOOLS
#define CELLGUARD_HIL_TOOLS ""
#endif
#ifndef CELLGUARD_HIL_RT_TOOLS
#define CELLGUARD_HIL_RT_TOOLS ""
#endif

namespace {
/// The build tree's path when it exists, else the installed layout (the Debian packages):
/// executables beside cellguard-hil, tools under ../share/<package>/tools.
std::string installed_or(const std::string& built, const std::string& relative_to_exe) {
  std::error_code ec;
  if (!built.empty() && std::filesystem::exists(built, ec)) return built;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return built;
  const std::filesystem::path alt = (self.parent_path() / relative_to_exe).lexically_normal();
  return std::filesystem::exists(alt, ec) ? alt.string() : built;
}
}  // namespace

int main(int argc, char** argv) {
  namespace app = cellguard::hil::app;
  CLI::App cli{"cellguard-hil: hardware-in-the-loop scenarios against the real controller and robot interface"};
  cli.require_subcommand(1);

  app::RigOptions opt;
  opt.controller_exe = installed_or(CELLGUARD_HIL_CONTROLLER, "cellguard");
  opt.robot_exe = installed_or(CELLGUARD_HIL_ROBOT, "cellguard-robot");
  opt.tools_dir = installed_or(CELLGUARD_HIL_TOOLS, "../share/cellguard-hil/tools");
  opt.rt_tools_dir = installed_or(CELLGUARD_HIL_RT_TOOLS, "../share/cellguard/tools");
  bool no_plots = false;
  bool no_progress = false;
  CLI::App* run = cli.add_subcommand("run", "run scenarios, judge them, print the summary table");
  run->add_option("scenarios", opt.scenarios, "scenario files (YAML)")->required();
  run->add_option("--config", opt.config, "base cell YAML the per-scenario configuration is derived from")->required();
  run->add_option("--cell-override", opt.cell_override,
                  "YAML mapping merged over the base cell before each scenario's controller_config "
                  "(e.g. config/variants/human-speed-measured.yaml)");
  run->add_option("--out", opt.out_dir, "output folder (one sub-folder per scenario, summary.json)")->required();
  run->add_option("--controller", opt.controller_exe, "controller executable (default: the build tree's cellguard)");
  run->add_option("--robot", opt.robot_exe, "robot interface executable (default: the build tree's cellguard-robot)");
  run->add_option("--python", opt.python, "Python with matplotlib for the plots");
  run->add_option("--warmup-timeout-s", opt.warmup_timeout_s, "longest wait for the controller to become active");
  run->add_option("--sensor-priority", opt.sensor_priority,
                  "SCHED_FIFO priority of the synthetic sensors' frame delivery (0 = normal)");
  run->add_option("--robot-priority", opt.robot_priority, "SCHED_FIFO priority of cellguard-robot (0 = normal)");
  run->add_option("--controller-nice", opt.controller_nice, "nice value of the controller process (0 = inherit)");
  run->add_option("--core-instructions", opt.core_instructions,
                  "callgrind figure of one core step (tests/bench/callgrind_core.sh): first entry of the timing evidence");
  run->add_option("--netns-controller", opt.netns_controller, "network namespace of the controller (/run/netns/NAME)");
  run->add_option("--netns-robot", opt.netns_robot, "network namespace of the robot interface");
  run->add_option("--netns-node", opt.netns_node, "network namespace of the sensor node (--sensor-node)");
  run->add_option("--dds-config", opt.dds_config, "Cyclone configuration of every process (default: loopback)");
  run->add_flag("--sensor-node", opt.sensor_node, "the camera on a sensor node (cellguard node) over DDS");
  run->add_flag("--no-plots", no_plots, "do not draw the PNG plots");
  run->add_flag("--no-progress", no_progress, "no progress line");

  std::vector<std::string> relay_cfgs;
  CLI::App* relay = cli.add_subcommand("relay", "internal: the link relay process of the robot_state_loss fault");
  relay->add_option("configs", relay_cfgs, "controller-side and robot-side cell files")->required()->expected(2);
  relay->group("");  // not for users: the rig starts it
  std::vector<std::string> judge_dirs;
  std::string judge_out;
  CLI::App* judge = cli.add_subcommand("judge", "re-judge finished run folders against the truth (SSM, collisions, target)");
  judge->add_option("dirs", judge_dirs, "run folders (DIR/<scenario>) with report.json, cell.yaml, robot_trajectory.csv")
      ->required();
  judge->add_option("--out", judge_out, "write the figures as JSON here");

  std::vector<std::string> check_files;
  CLI::App* check = cli.add_subcommand("check", "validate scenario files only");
  check->add_option("scenarios", check_files, "scenario files (YAML)")->required();

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (relay->parsed()) return app::run_relay(relay_cfgs[0], relay_cfgs[1]);
  if (check->parsed()) {
    int bad = 0;
    for (const std::string& f : check_files) {
      const cellguard::hil::ScenarioResult r = cellguard::hil::parse_scenario_file(f);
      for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
      if (r.ok()) {
        std::printf("%s: ok (%s, %.1f s, %zu faults)\n", f.c_str(), r.scenario->name.c_str(), r.scenario->duration_s,
                    r.scenario->faults.size());
      } else {
        ++bad;
      }
    }
    return bad == 0 ? 0 : 2;
  }
  if (judge->parsed()) {
    return app::judge_dirs(judge_dirs, judge_out);
  }
  opt.plots = !no_plots;
  opt.progress = !no_progress;
  app::install_signal_handlers();
  return app::run_rig(opt);
}
