#pragma once
// Internal to core: the decision of one active tick (SPEC §7), split by concern.
//   build_views()      what the tick sees (views.cpp)
//   build_ssm()        ISO/TS 15066 constraints for every human point x robot point (ssm_monitor.cpp)
//   propose_*()        one proposal per strategy (propose_*.cpp)
//   arbitrate()        SPEC §7's priority, the constraints, the override (arbitrate.cpp)
// All real-time safe: bounded loops over fixed capacities, no allocation.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/strategy.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/core/tick_view.hpp"
#include "cellguard/core/tracker.hpp"

namespace cellguard::core::detail {

inline Eigen::Vector2d xy(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y()}; }
inline Eigen::Vector2d xy(const Vec3& v) noexcept { return {v.x, v.y}; }

/// One strategy's proposal: whether it wants the robot, the mode and the velocity it proposes.
struct Proposal {
  bool active{false};
  SafetyMode mode{SafetyMode::kNormal};
  ObstacleClass dominant{ObstacleClass::kNone};
  Eigen::Vector3d v{Eigen::Vector3d::Zero()};
  std::uint64_t reasons{0};
};

/// The hold latch's proposal, with what arbitration needs to name the dominant class.
struct HoldProposal {
  Proposal p{};
  bool head_in_area{false};
  bool head_blocking{false};
};

/// SsmSummary::speed_limit_mps when nothing limits the command's speed.
inline constexpr double kNoSpeedLimitMps = 1.0e9;

/// SSM's verdict for the tick (the constraints themselves go into the tick's ConstraintSet).
struct SsmSummary {
  double min_separation_m{kNoSeparation};  ///< nearest human surface to the robot surface
  double cap_at_min_mps{0.0};              ///< the cap of that pair
  bool distance_stop{false};  ///< a pair closer than its C + Z_d + Z_r: stand still
  bool speed_stop{false};     ///< the robot's measured speed towards a human above the cap
  bool any_pair{false};
  /// The most the TCP command's speed may be: where even motion across a human does not fit S_p
  /// at the speed the constraints were taken for (kNoSpeedLimitMps: no such limit).
  double speed_limit_mps{kNoSpeedLimitMps};
  std::size_t first_constraint{0};  ///< SSM's constraints start here in the set
  std::uint64_t reasons{0};
};

struct ViewInputs {
  const RobotState& robot;
  const ObstacleFrame& camera;
  std::int64_t camera_stamp_ns;
  const PersonTracker& tracker;
  const std::array<UnknownPerson, kMaxUnknownPersons>& unknown;
};

/// The arm strategy's phase changes that the robot's programme causes (target changed, via
/// point reached, timeout), then V_r and the leg the robot is on (propose_arm.cpp).
void plan_leg(TickView& tv, const RobotState& robot, const SupervisorParams& p, StrategyMemory& mem,
              std::int64_t now_ns) noexcept;

/// Persons, primitives, obstacles and danger indices at the tick time. plan_leg() first.
void build_views(TickView& tv, const ViewInputs& in, const SupervisorParams& p, const StrategyMemory& mem,
                 std::uint64_t& reasons) noexcept;

/// Adds the constraints of every (human primitive, robot primitive) pair that can bind (its
/// closing direction, and that direction tilted by its uncertainty towards v_proposed's motion
/// across it), and checks the robot's measured speed against each pair's S_p.
[[nodiscard]] SsmSummary build_ssm(const TickView& tv, const SupervisorParams& p, const Eigen::Vector3d& v_proposed,
                                   ConstraintSet& set) noexcept;

/// Non-human avoidance (eq. 24-28, SR-06): "no approach" constraints for every non-human
/// obstacle within rho, escape inside the escape distance.
[[nodiscard]] Proposal propose_non_human(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem,
                                         ConstraintSet& set) noexcept;

/// Arm deflection and re-plan (eq. 32-38, SR-05), an explicit ArmPhase state machine.
[[nodiscard]] Proposal propose_arm(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept;

/// Head retreat (eq. 29-30, SR-04).
[[nodiscard]] Proposal propose_head(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept;

/// The hold latch (eq. 31, SR-04) and the lost-person hold (SPEC §5, §7).
[[nodiscard]] HoldProposal propose_hold(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept;

/// The winner of SPEC §7's priority among the strategies' proposals, before any constraint.
struct Selection {
  SafetyMode mode{SafetyMode::kNormal};
  ObstacleClass dominant{ObstacleClass::kNone};
  Eigen::Vector3d v{Eigen::Vector3d::Zero()};
};
[[nodiscard]] Selection select(const TickView& tv, const Proposal& non_human, const Proposal& arm,
                               const Proposal& head, const HoldProposal& hold) noexcept;

/// SPEC §7's priority over the proposals, the constraints over the winner, the override.
[[nodiscard]] TickOutputs arbitrate(const TickView& tv, const SupervisorParams& p, const StrategyMemory& mem,
                                    const Proposal& non_human, const Proposal& arm, const Proposal& head,
                                    const HoldProposal& hold, const SsmSummary& ssm, ConstraintSet& set,
                                    std::uint64_t reasons) noexcept;

}  // namespace cellguard::core::detail
