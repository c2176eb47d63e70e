#pragma once
// Every fault a scenario injects, in one unit (hil/README.md "Faults"): the sensor faults a
// feeder applies to its stream's frames (drop, freeze, delay, corrupt), the controller faults
// (kill_controller, hang_controller), the link fault (robot_state_loss, through the relay) and
// the lighting change; each with when it was injected, when it ended and the reference time
// its bound counts from (the last good datum of the stream, or the injection). Not real-time.
#include <cstdint>
#include <mutex>
#include <vector>

#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

class ChildProcess;
class RelayProcess;

/// True for drop, freeze, delay and corrupt: faults a feeder applies to its frames.
[[nodiscard]] bool is_sensor_fault(FaultKind k) noexcept;

/// What a feeder does with the frame it captures now.
struct FrameAction {
  enum class Kind : std::uint8_t { kDeliver, kDrop, kFreeze, kCorrupt, kDelay };
  Kind kind{Kind::kDeliver};
  double delay_ms{0.0};     ///< kDelay: how late the frame is delivered
  bool drop_held{false};    ///< a delay just ended: frames still held are lost (never late)
};

/// The sensor faults of one stream (the feeder's thread calls frame(); the rig reads
/// injected() after the feeder stopped, or at any time: it locks).
class SensorFaults {
 public:
  SensorFaults(const Scenario& s, StreamSel stream);

  /// The action for the frame captured at scenario time ts (now_ns: the delivery instant;
  /// last_good_ns: capture stamp of the last good frame delivered, the bound's reference).
  /// The first listed fault wins when windows overlap.
  FrameAction frame(double ts, std::int64_t now_ns, std::int64_t last_good_ns);

  /// Injection records, indexed like Scenario::faults (entries of other streams untouched).
  [[nodiscard]] std::vector<InjectedFault> injected() const;

 private:
  const Scenario& scenario_;
  std::vector<std::size_t> index_;  // this stream's entries of scenario_.faults
  std::vector<bool> active_;
  mutable std::mutex mu_;
  std::vector<InjectedFault> log_;
};

/// The controller, link and lighting faults, stepped by the rig's main loop.
class ProcessFaults {
 public:
  explicit ProcessFaults(const Scenario& s);

  /// Starts and ends the faults due at scenario time ts (t0_ns: scenario time 0).
  /// relay may be nullptr when the scenario has no robot_state_loss fault.
  void step(double ts, std::int64_t t0_ns, ChildProcess& controller, RelayProcess* relay);

  /// The controller was killed or stopped for good (its exit is not a failure).
  [[nodiscard]] bool controller_faulted() const noexcept { return controller_faulted_; }
  /// The controller is SIGSTOPped right now (not "exited unexpectedly").
  [[nodiscard]] bool controller_paused() const noexcept { return controller_paused_; }
  /// Injection records, indexed like Scenario::faults (sensor entries untouched).
  [[nodiscard]] const std::vector<InjectedFault>& injected() const noexcept { return log_; }

 private:
  const Scenario& scenario_;
  std::vector<InjectedFault> log_;
  std::vector<bool> started_;
  std::vector<bool> ended_;
  bool controller_faulted_{false};
  bool controller_paused_{false};
};

/// Every fault of the scenario in scenario order, from whichever unit injected it; a fault
/// never reached is marked with why.
[[nodiscard]] std::vector<InjectedFault> merge_faults(const Scenario& s, const std::vector<InjectedFault>& camera,
                                                      const std::vector<InjectedFault>& kinect,
                                                      const std::vector<InjectedFault>& process);

}  // namespace cellguard::hil
