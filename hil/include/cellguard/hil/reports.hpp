#pragma once
// The rig's outputs for people and plots (hil/README.md "What one scenario run does", step 7):
// per scenario the report (report.json), the CSVs the plot script reads (timeline, latency,
// tracking), the scripted world (world.json); over a run the summary table, the issue's
// targets on the raw figures and summary.json. Not real-time code.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "cellguard/hil/judge.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

/// What one scenario run came to (a row of the summary).
struct ScenarioOutcome {
  std::string name;
  std::string dir;
  std::string file;
  bool ran{false};
  bool pass{false};
  bool interrupted{false};
  std::string error;
  nlohmann::json report;
  double wall_s{0.0};
};

/// Figures of the run itself for report.json's "run" section.
struct RunReport {
  std::int64_t t0_ns{0};       ///< scenario time 0 (monotonic): `cellguard-hil judge DIR` reads it
  std::int64_t end_ns{0};      ///< scenario end
  std::string cell_override;   ///< the --cell-override file, if any
  int controller_status{0};
  int robot_status{0};
  bool record_log_complete{false};
  std::string record_log_note;
  std::uint64_t record_log_ticks{0};
  bool replay_consistent{true};
  std::size_t robot_samples{0};
  std::size_t robot_rows_skipped{0};
  std::uint64_t camera_frames{0};
  std::uint64_t camera_frames_late{0};
  std::int64_t camera_max_render_ns{0};
  std::uint64_t kinect_frames{0};
  std::uint64_t kinect_frames_late{0};
  bool link_relay{false};
  int sensor_priority{0};
  int robot_priority{0};
  int controller_nice{0};
  std::string partition;
  std::string error;
};

/// report.json of one scenario: the judge's figures, the scenario, the bounds and the run.
[[nodiscard]] nlohmann::json scenario_report(const Scenario& s, const JudgeResult& jr, const JudgeConfig& cfg,
                                             const RunReport& run);

/// The CSVs and world.json the plots are drawn from, into dir.
void write_plot_data(const std::string& dir, const Scenario& s, const Timeline& tl, const JudgeResult& jr,
                     double rho_m);

/// The summary table (one row per scenario).
[[nodiscard]] std::string summary_table(const std::vector<ScenarioOutcome>& outs);
/// The targets over the whole run on the raw figures; text gets the printed block.
[[nodiscard]] nlohmann::json targets(const std::vector<ScenarioOutcome>& outs, std::string& text);

}  // namespace cellguard::hil
