#pragma once
// The robot adapter interface: how the robot interface drives one kind of robot (STYLE 5).
// Implementations: SimRobot (kinematic simulation), LogOnlyRobot (dry run). A real robot's
// adapter (vendor SDK) implements the same two calls.
#include <cstdint>

#include "cellguard/core/records.hpp"

namespace cellguard::robot {

/// What the robot interface asks the robot to do this control period.
struct AppliedCommand {
  core::OverrideCommand command{core::OverrideCommand::kStop};
  core::Vec3 tcp_vel_mps{};
  double speed_scale{0.0};
  bool protective_stop{true};       ///< the interface's own stop (no/invalid overrides)
  std::uint64_t seq{0};             ///< override applied (0 = none yet)
  std::int64_t source_stamp_ns{0};  ///< its sensor capture stamp (end-to-end latency)
  std::int64_t rx_ns{0};            ///< when the interface received it (local clock)
  std::int64_t stamp_ns{0};         ///< the controller's stamp of it (the controller's clock)
  std::int64_t made_ns{0};          ///< earliest local time it can have been made (its age counts from here)
};

class RobotAdapter {
 public:
  RobotAdapter() = default;
  RobotAdapter(const RobotAdapter&) = delete;
  RobotAdapter& operator=(const RobotAdapter&) = delete;
  virtual ~RobotAdapter() = default;

  /// Advances the robot to now_ns (CLOCK_MONOTONIC) under cmd and returns its state (stamp,
  /// seq, flags and applied_override_seq filled). Called once per control period from the
  /// control thread. Must not block for long; allocation-free.
  virtual core::RobotState step(const AppliedCommand& cmd, std::int64_t now_ns) noexcept = 0;
  /// Short name for logs ("sim", "log").
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

}  // namespace cellguard::robot
