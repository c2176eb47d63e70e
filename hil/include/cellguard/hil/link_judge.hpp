#pragma once
// The judge of faults between hosts (issue 13, SR-15, SR-01, SR-02): from the robot's
// trajectory log and the controller's record log alone -- never from the processes' own event
// lines -- with the truth of the hosts' common clock (the network lab runs every host on this
// machine, in network namespaces, so CLOCK_MONOTONIC is one clock):
//   - the age of every override the robot applied: row time - the controller tick that made it
//     (record log). SR-15: never older than link.override_deadline_ms while the robot moves;
//   - gaps: runs of robot periods whose newest override is older than the deadline. No robot
//     period may apply motion from an override older than the deadline + one robot period (so
//     the robot stops within that bound of its making, at every period it runs), and it stays
//     stopped through the gap; it may resume only after the hold-off of fresh overrides. The
//     stop time is reported raw, with the longest stall of the robot interface before it (a
//     period that did not run on this VM cannot stop anything; a stop later than the bound is
//     then explained, never hidden);
//   - the controller's own inputs (SR-01): no tick may decide anything but a protective stop for
//     a stream whose newest record is older than its max age + 2 loop periods (stop time raw,
//     with the loop's longest stall);
//   - the clock estimates are conservative: the robot never dates an override later than it
//     was made (trajectory override_made_ns), the controller never stamps a robot state later
//     than the robot sampled it (its seq is its row in the robot's trajectory).
// Pure computation on plain data (tests/hil/test_link_judge.cpp). Not real-time code.
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

struct LinkJudgeConfig {
  double override_deadline_ms{20.0};
  double robot_period_ms{1.0};
  double resume_holdoff_ms{200.0};
  double loop_period_ms{1.0};
  std::array<double, core::kStreamCount> max_age_ms{100.0, 100.0, 20.0, 100.0};
  /// Streams whose SR-01 stops are judged (robot state always; camera with a sensor node).
  std::vector<core::StreamId> streams{core::StreamId::kRobot};
};

/// One run of robot periods whose newest override was older than the deadline.
struct OverrideGap {
  double start_s{0.0};          ///< the newest override passed its deadline (window time)
  double end_s{0.0};            ///< a fresh one was there again (or the window's end)
  double length_ms{0.0};
  std::optional<double> stop_ms;       ///< override made -> robot stopping (bound deadline + period)
  std::optional<double> stop_after_rx_ms;  ///< override received -> robot stopping
  std::uint64_t rows_not_stopped{0};   ///< periods past deadline + 1 period without a stop (must be 0)
  std::optional<double> resume_ms;     ///< first fresh override after the gap -> robot running again
  /// Longest interval between two robot periods from the gap's start to the stop: a stop later
  /// than the bound with rows_not_stopped == 0 means the robot interface itself did not run
  /// (a stall of this VM), no period ever applied motion past the bound.
  double stall_ms{0.0};
  bool pass{true};
};

/// One run of controller ticks with a stream older than its max age + 2 loop periods.
struct StreamGap {
  core::StreamId stream{core::StreamId::kRobot};
  double start_s{0.0};
  double length_ms{0.0};
  std::optional<double> stop_ms;  ///< newest record's stamp -> the controller's stop tick for it
  double bound_ms{0.0};
  std::uint64_t ticks_not_stopped{0};
  double stall_ms{0.0};  ///< longest interval between two ticks up to the stop (the loop did not run)
  bool pass{true};
};

struct LinkJudgeResult {
  bool pass{true};
  std::vector<std::string> failures;
  std::uint64_t rows{0};              ///< robot periods in the window
  std::uint64_t rows_applied{0};      ///< ...applying a motion command (not stopping)
  std::uint64_t rows_unknown_seq{0};  ///< ...whose override is not in the record log
  double oldest_applied_ms{0.0};      ///< the oldest override applied to a moving robot (bound: deadline)
  std::uint64_t rows_too_old{0};
  std::vector<OverrideGap> gaps;
  std::optional<double> max_stop_ms;
  std::optional<double> max_resume_ms;
  std::uint64_t holdoff_violations{0};
  std::uint64_t resumes{0};
  /// Motion commands applied again after the last gap (the cell recovered by the window's end).
  bool moving_at_end{false};
  std::vector<StreamGap> stream_gaps;
  std::optional<double> max_stream_stop_ms;
  // Clock estimates against the truth.
  std::uint64_t made_later_than_truth{0};  ///< robot rows whose made_ns > tick time (must be 0)
  std::uint64_t made_rows{0};
  double made_overestimate_p50_ms{0.0};    ///< tick time - made_ns: how much older the robot thought
  double made_overestimate_max_ms{0.0};
  double override_delay_p50_ms{0.0};       ///< true one-way delay tick -> robot receipt
  double override_delay_max_ms{0.0};
  std::uint64_t robot_stamps_later_than_truth{0};  ///< consumed robot states stamped after sampling
  std::uint64_t robot_stamps{0};
  double robot_stamp_overestimate_p50_ms{0.0};     ///< truth - stamp: how much older the controller thought
  double robot_stamp_overestimate_max_ms{0.0};

  [[nodiscard]] nlohmann::json to_json() const;
};

/// Judges the robot periods and controller ticks within [from_ns, to_ns) (window times are
/// reported relative to from_ns). robot: the whole trajectory log (its rows also date the
/// robot states by sequence number); ticks and consumed: the whole record log.
[[nodiscard]] LinkJudgeResult judge_link(const std::vector<RobotSample>& robot, const std::vector<TickSample>& ticks,
                                         const std::vector<ConsumedRecord>& consumed, const LinkJudgeConfig& cfg,
                                         std::int64_t from_ns, std::int64_t to_ns);

}  // namespace cellguard::hil
