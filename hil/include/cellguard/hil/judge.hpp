#pragma once
// The judge: from a scenario, its ground truth and a run's timeline to the figures of the
// report (collisions, separation, reaction, end-to-end latency, stop after faults, target,
// tracking error) and a verdict. Pure computation on plain data, so every rule is unit-tested
// on synthetic timelines (tests/hil/test_judge.cpp). Definitions: hil/README.md "Judging".
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cellguard/core/camera_model.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/ssm_truth.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

/// Figures of the controller configuration the bounds are derived from.
struct JudgeConfig {
  double rho_m{0.8};
  double loop_period_ms{1.0};
  double camera_frame_ms{1000.0 / 30.0};
  double kinect_frame_ms{1000.0 / 30.0};
  double robot_period_ms{2.0};
  double override_deadline_ms{20.0};
  std::array<double, core::kStreamCount> max_age_ms{100.0, 100.0, 20.0, 100.0};
  double floor_z_m{0.0};  ///< primitives entirely below it are out of the robot's reach
  core::StreamId kinect_stream{core::StreamId::kExternalSkeleton};  ///< where "kinect" faults land
  double f_head_mps{0.10};  ///< F (danger.f_head_mps), for the danger-index onset
  double f_arm_mps{0.25};   ///< F_h (danger.f_arm_mps)
  double replan_margin_m{0.25};  ///< strategy.replan_margin_m: an arm blocks the path within it
  /// The overhead camera, for the in-view onset (nullptr: everything counts as seen).
  const core::CameraModel* camera{nullptr};
  /// SSM against the truth (SR-03): the run's terms and the human-speed model its cell used.
  SsmJudgeTerms ssm{};
  HumanSpeed human_speed{HumanSpeed::kConstant};
};

struct Check {
  std::string name;
  bool judged{true};   ///< false: reported only
  bool pass{true};
  double value{0.0};
  double bound{0.0};
  std::string detail;
};

struct Stats {
  std::size_t n{0};
  double p50_ms{0.0};
  double p99_ms{0.0};
  double max_ms{0.0};
  double mean_ms{0.0};
};

/// Nearest-rank percentiles of values in milliseconds.
[[nodiscard]] Stats stats_ms(std::vector<double> values_ms);

struct FaultResult {
  FaultSpec spec{};
  double t_s{0.0};            ///< injection, scenario time
  double reference_s{0.0};    ///< what the bound counts from
  std::optional<double> controller_stop_ms;  ///< reference -> first protective stop decided
  std::optional<double> robot_stop_ms;       ///< reference -> robot applies a stop
  std::optional<double> standstill_ms;       ///< reference -> TCP speed below 1 mm/s
  double bound_ms{0.0};
  double allowance_ms{0.0};
  std::string basis;          ///< how the bound was derived
  std::string measured;       ///< which figure the bound applies to
  bool judged{true};
  bool pass{true};
  std::string note;
};

struct Segment {
  double t_s{0.0};
  core::SafetyMode mode{core::SafetyMode::kProtectiveStop};
  core::ObstacleClass dominant{core::ObstacleClass::kNone};
  std::uint64_t reasons{0};  ///< union over the segment
};

struct TrackingResult {
  core::JointId joint{core::JointId::kHead};
  std::size_t n{0};
  double raw_rmse_axis_m{0.0};
  double filtered_rmse_axis_m{0.0};
  double raw_rmse_3d_m{0.0};
  double filtered_rmse_3d_m{0.0};
  double raw_max_abs_axis_m{0.0};
  double filtered_max_abs_axis_m{0.0};
};

/// One matched sensor record: capture -> tick -> applied by the robot.
struct LatencySample {
  core::StreamId stream{core::StreamId::kCamera};
  double t_s{0.0};        ///< capture, scenario time
  double e2e_ms{0.0};
  double ingest_ms{0.0};
  double link_ms{0.0};
};

struct JudgeResult {
  bool pass{false};
  int collisions{0};
  std::optional<double> first_collision_s;
  std::string first_collision_with;
  /// Contacts with the robot at standstill (Expectations::contact_at_rest): counted apart.
  int contacts_at_rest{0};
  std::optional<double> first_contact_at_rest_s;
  std::string first_contact_at_rest_with;
  double min_separation_m{1e9};
  double min_separation_human_m{1e9};
  double min_separation_obstacle_m{1e9};
  std::optional<double> min_separation_s;
  std::optional<double> hazard_onset_s;
  std::optional<double> reaction_ms;
  std::string reaction_mode;
  Stats e2e;     ///< sensor capture -> override applied by the robot
  Stats ingest;  ///< sensor capture -> tick that consumed it
  Stats link;    ///< tick -> override applied by the robot
  std::size_t e2e_unapplied{0};  ///< consumed records whose override the robot never applied
  std::size_t e2e_fault_excluded{0};  ///< records captured inside an injected fault of their stream
  std::size_t camera_frames{0};       ///< camera records consumed during the scenario
  std::size_t camera_frames_in_range{0};  ///< ...with an obstacle count within expect.camera_obstacles
  std::size_t camera_phantom_frames{0};   ///< trusted camera frames whose blob area exceeds the truth's (expect.camera_phantom)
  std::size_t camera_blind_frames{0};     ///< camera frames flagged learning / lighting unknown in the scenario
  double camera_worst_area_ratio{0.0};    ///< max over trusted frames of blob area / (truth area + margin)
  std::vector<LatencySample> latency_samples;
  std::vector<FaultResult> faults;
  bool reached_target{false};
  std::optional<double> reached_s;
  double final_distance_to_target_m{0.0};
  std::vector<core::SafetyMode> modes_seen;
  std::vector<TrackingResult> tracking;
  std::vector<Segment> timeline;
  std::vector<Check> checks;
  std::uint64_t protective_stop_ticks{0};
  double max_speed_mps{0.0};
  SsmTruthResult ssm;               ///< both human-speed models, judged against the truth
  HumanSpeed ssm_model{HumanSpeed::kConstant};  ///< the one the verdict uses (the cell's)
  std::size_t dds_overrides_seen{0};     ///< overrides the rig saw on DDS (with RunFacts)
  std::size_t dds_overrides_matched{0};  ///< ...found in the record log by sequence number

  [[nodiscard]] nlohmann::json to_json() const;
};

/// How the run itself went: the processes' exits, the record log, what the rig saw on DDS.
struct RunFacts {
  bool controller_faulted{false};   ///< killed (or stopped for good) by the scenario
  bool controller_was_alive{true};  ///< still running at the end of the scenario
  int controller_status{0};         ///< exit status after SIGTERM (or of its death)
  int robot_status{0};
  std::string abort_reason;         ///< why the rig stopped the scenario early ("" = it ran)
  bool tracking_replayed{false};    ///< the record log was replayed through core (tracking)
  bool replay_consistent{true};
  std::uint64_t replay_first_mismatch_tick{0};
  /// (seq, mode) of every override the rig saw on DDS.
  std::vector<std::pair<std::uint64_t, std::uint8_t>> dds_overrides;
};

/// Judges a run. The scenario provides the ground truth (world_at) and the expectations.
[[nodiscard]] JudgeResult judge(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg);
/// The same, with the checks of the run itself: the controller exits 0 on SIGTERM unless the
/// scenario killed or stopped it, the robot interface exits 0, the scenario ran to its end,
/// the record log is complete (unless the controller was killed) and replays consistently,
/// and the overrides on DDS say what the record log says (same seq -> same mode).
[[nodiscard]] JudgeResult judge(const Scenario& s, const Timeline& tl, const JudgeConfig& cfg, const RunFacts& run);

/// Human-readable names of reason bits ("camera_stale", "head_danger", ...).
[[nodiscard]] std::vector<std::string> reason_names(std::uint64_t reasons);
[[nodiscard]] const char* class_name(core::ObstacleClass c) noexcept;

}  // namespace cellguard::hil
