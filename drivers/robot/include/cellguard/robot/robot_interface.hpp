#pragma once
// The robot interface process's machinery (cellguard-robot): subscribes to the velocity
// override (deadline + liveliness QoS), feeds the OverrideMonitor, applies its verdict through
// a RobotAdapter at a fixed rate and publishes the robot state. Three threads:
//   receiver: waitset on the override reader (data, deadline missed, liveliness changed,
//             writers matched: one pinned writer, a second one is a protective stop, SR-13);
//   control:  absolute-time loop at period_ns: monitor.tick -> adapter.step -> robot state;
//   caller:   the owner drains events (JSON lines) with drain_events().
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/link/writer.hpp"
#include "cellguard/robot/adapter.hpp"
#include "cellguard/robot/override_monitor.hpp"
#include "cellguard/robot/params.hpp"
#include "cellguard/robot/writer_pin.hpp"

namespace cellguard::robot {

/// Counters readable from any thread.
struct InterfaceCounters {
  std::atomic<std::uint64_t> steps{0};
  std::atomic<std::uint64_t> states_published{0};
  std::atomic<std::uint64_t> write_errors{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
  std::atomic<std::uint64_t> incompatible_qos{0};
  std::atomic<std::uint64_t> late_steps{0};  ///< control periods started more than a period late
  std::atomic<std::uint64_t> foreign_samples{0};  ///< override samples of a writer other than the pinned one (dropped)
  std::atomic<std::uint64_t> writer_conflicts{0};  ///< times a second override writer appeared
};

class RobotInterface {
 public:
  /// Creates the reader, the robot-state writer and the adapter. Start-up; throws LinkError.
  /// `out` receives the JSON lines (one per event; stdout in the process). The trajectory file
  /// (params.trajectory_file) is opened here.
  RobotInterface(link::Participant& participant, const RobotInterfaceParams& params, std::FILE* out);
  RobotInterface(const RobotInterface&) = delete;
  RobotInterface& operator=(const RobotInterface&) = delete;
  ~RobotInterface();

  void start();
  /// Stops both threads; the adapter's last command is a protective stop ("shutdown").
  void stop();

  /// Prints pending events and, if enabled, a periodic state line. Caller's thread.
  void drain_events(std::int64_t now_ns);

  [[nodiscard]] const OverrideMonitor& monitor() const noexcept { return monitor_; }
  [[nodiscard]] const InterfaceCounters& counters() const noexcept { return counters_; }
  /// Newest state the adapter reported (copy; thread-safe).
  [[nodiscard]] core::RobotState last_state() const noexcept;
  /// The estimate of the controller's clock the overrides are aged by (invalid with a shared
  /// clock, where none is needed, or before the first exchange).
  [[nodiscard]] link::ClockEstimate controller_clock() const noexcept;

 private:
  using OverrideReader =
      link::TypedReader<link::wire::VelocityOverride, static_cast<std::size_t>(link::kOverrideReaderDepth)>;
  void receive_loop() noexcept;
  /// Re-reads the matched override writers into pin_ (receiver thread; allocates only for the
  /// event line of a change, which is rare).
  void refresh_writers(std::int64_t now_ns) noexcept;
  void control_loop() noexcept;
  void emit(const char* line) noexcept;
  /// One row of the trajectory log (the header with the first row; convention 3).
  void write_trajectory_row(std::int64_t t, const core::RobotState& s, const AppliedCommand& cmd) noexcept;

  link::Participant& participant_;
  RobotInterfaceParams params_;
  std::FILE* out_;
  std::FILE* trajectory_{nullptr};
  int trajectory_caps_{-1};  ///< capsule columns of the trajectory log (-1: header not written yet)
  OverrideMonitor monitor_;
  std::unique_ptr<RobotAdapter> adapter_;
  std::unique_ptr<OverrideReader> reader_;
  link::RegisteredWriter state_writer_;
  // Answers the controller's probes (robot state stamps) and, unless the cell declares a shared
  // clock, probes the controller to age its overrides (issue 13, SR-15).
  link::ClockSync clock_;
  InterfaceCounters counters_;
  WriterPin pin_;  // receiver thread only
  std::atomic<bool> stop_{false};
  std::thread rx_thread_;
  std::thread ctl_thread_;
  mutable std::mutex state_mu_;
  core::RobotState last_state_{};
  AppliedCommand last_cmd_{};
  std::mutex out_mu_;
  std::int64_t next_state_line_ns_{0};
};

}  // namespace cellguard::robot
