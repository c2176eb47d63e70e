#pragma once
// The rig's DDS side (hil/README.md "What one scenario run does"): a Monitor that watches the
// controller's safety state, its overrides and the robot's state (the warm-up waits for the
// first safety state that is not a protective stop; the overrides seen are checked against
// the record log), and a LinkRelay that forwards robot state and overrides between the
// robot's side and the controller's so that one direction can be cut (the robot_state_loss
// fault). Both read through link::TypedReader. Not real-time.
// The relay stands in for the network and so carries both ends' identities on a secured cell:
// the robot's towards the controller (it republishes the robot state), the controller's towards
// the robot (the override). Cyclone 0.10.2's access-control plugin keeps one permission set per
// domain in a process (ACCESS_CONTROL_USE_ONE_PERMISSION), so the two sides are two domains and
// the relay runs as a process of its own (`cellguard-hil relay`, RelayProcess is the rig's handle
// on it), never as a participant of the rig process (whose identity is hil-rig).
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/link/writer.hpp"

namespace cellguard::hil {

class Monitor {
 public:
  /// Readers of safety state, robot state and overrides on p. Throws link::LinkError.
  explicit Monitor(link::Participant& p);

  /// Takes whatever arrived (the rig's main loop calls it every tick).
  void poll();

  core::SafetyState safety{};
  std::int64_t safety_rx_ns{0};
  std::uint64_t safety_samples{0};
  core::RobotState robot{};
  std::uint64_t robot_samples{0};
  /// Receipt time of the first safety state that is not a protective stop (scenario time 0).
  std::optional<std::int64_t> first_active_ns;
  /// (seq, mode) of every override seen on DDS: cross-checked against the record log.
  std::vector<std::pair<std::uint64_t, std::uint8_t>> overrides;

 private:
  static constexpr std::size_t kBatch = 32;
  link::TypedReader<link::wire::SafetyState, kBatch> safety_;
  link::TypedReader<link::wire::RobotState, kBatch> robot_;
  link::TypedReader<link::wire::VelocityOverride, kBatch> override_;
};

/// Forwards robot state (robot side -> controller side) and overrides (back) on its own
/// thread, so that one direction can be cut. Only used by scenarios with a robot_state_loss
/// fault (it adds one hop to both directions); runs inside `cellguard-hil relay`.
class LinkRelay {
 public:
  /// ctrl: the controller's side, robot: the robot interface's. Throws link::LinkError.
  LinkRelay(link::Participant& ctrl, link::Participant& robot);
  ~LinkRelay();
  LinkRelay(const LinkRelay&) = delete;
  LinkRelay& operator=(const LinkRelay&) = delete;

  /// Stops (true) or resumes forwarding robot states.
  void drop_robot_state(bool on) { drop_.store(on); }
  /// CLOCK_MONOTONIC time of the last robot state forwarded (0: none yet).
  [[nodiscard]] std::int64_t last_state_forwarded_ns() const { return last_forward_ns_.load(); }

 private:
  void run();

  link::TypedReader<link::wire::RobotState> state_in_;
  link::TypedReader<link::wire::VelocityOverride> override_in_;
  link::RegisteredWriter state_out_;
  link::RegisteredWriter override_out_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> drop_{false};
  std::atomic<std::int64_t> last_forward_ns_{0};
  std::thread thread_;
};

/// `cellguard-hil relay CTRL_CFG ROBOT_CFG` (hil/app/relay.cpp) runs a LinkRelay between the
/// controller's cell file (as the robot identity) and the robot's (as the controller identity,
/// on its own domain) until SIGTERM/SIGINT; SIGUSR1 stops forwarding robot states, SIGUSR2
/// resumes; each change prints {"event": "drop", "on": true|false, "last_forward_ns": N}; it
/// prints {"event": "ready"} once both sides exist. This is the rig's handle on that process.
class RelayProcess {
 public:
  /// Starts `exe relay ctrl_cfg robot_cfg` with stdout/stderr to log_path and waits for its
  /// ready line. False with a reason. fifo_priority: SCHED_FIFO of the relay (0 = normal).
  bool start(const std::string& exe, const std::string& ctrl_cfg, const std::string& robot_cfg,
             const std::string& log_path, const std::vector<std::string>& env, int fifo_priority, std::string& error);
  /// Stops (on) or resumes forwarding the robot state; waits (up to 1 s) for the relay to say so.
  void drop_robot_state(bool on);
  /// CLOCK_MONOTONIC time of the last robot state forwarded before the drop (0: none, or unknown).
  [[nodiscard]] std::int64_t last_state_forwarded_ns() const noexcept { return last_forward_ns_; }
  void stop();
  [[nodiscard]] bool running() { return child_.running(); }

 private:
  bool wait_line(const std::string& event, std::int64_t timeout_ns, std::string* line);

  ChildProcess child_;
  std::string log_;
  std::size_t lines_seen_{0};
  std::int64_t last_forward_ns_{0};
};

}  // namespace cellguard::hil
