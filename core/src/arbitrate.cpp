// arbitrate(): SPEC §7's combination. Priority: (protective stop: supervisor.cpp) > SSM stop >
// hold > head retreat > arm deflection > non-human avoidance > re-plan > SSM-reduced > normal;
// then every constraint binds the winner, so no override ever moves any robot point towards a
// human faster than its SSM cap, whichever strategy produced it.
#include <algorithm>

#include "cellguard/core/geometry.hpp"
#include "decide.hpp"

namespace cellguard::core::detail {

Selection select(const TickView& tv, const Proposal& non_human, const Proposal& arm, const Proposal& head,
                 const HoldProposal& hold) noexcept {
  Selection sel;
  sel.v = tv.v_r;
  // Lowest priority first; each higher one that is active replaces what came before.
  for (const Proposal* c : {&non_human, &arm, &head}) {
    if (c->active) {
      sel.mode = c->mode;
      sel.dominant = c->dominant;
      sel.v = c->v;
    }
  }
  // A hold latched while the head retreat still runs lets the retreat finish (eq. 30 before 31).
  if (hold.p.active && sel.mode != SafetyMode::kHeadRetreat) {
    sel.mode = SafetyMode::kHold;
    sel.v = Eigen::Vector3d::Zero();
  }
  return sel;
}

TickOutputs arbitrate(const TickView& tv, const SupervisorParams& p, const StrategyMemory& mem,
                      const Proposal& non_human, const Proposal& arm, const Proposal& head, const HoldProposal& hold,
                      const SsmSummary& ssm, ConstraintSet& set, std::uint64_t reasons) noexcept {
  TickOutputs out;
  const Selection sel = select(tv, non_human, arm, head, hold);
  SafetyMode mode = sel.mode;
  ObstacleClass dominant = sel.dominant;
  Eigen::Vector3d v = sel.v;
  reasons |= non_human.reasons | arm.reasons | head.reasons | hold.p.reasons | ssm.reasons;
  // Separation below C + Z_d + Z_r, or a measured speed S_p does not allow, outranks even the
  // retreat: stand still (SPEC §7).
  if (mode == SafetyMode::kHold || ssm.distance_stop || ssm.speed_stop) {
    mode = SafetyMode::kHold;
    v = Eigen::Vector3d::Zero();
    if (dominant == ObstacleClass::kNone || dominant == ObstacleClass::kNonHuman) {
      dominant = hold.head_in_area || hold.head_blocking ? ObstacleClass::kHumanHead : ObstacleClass::kHumanBody;
    }
  }

  // ---- constraints: no approach to non-human obstacles, SSM cap towards every human point ----
  // (A path-following robot's programme is v_r here in the modes that follow it: the same test.)
  bool ssm_active = v.norm() > ssm.speed_limit_mps;
  for (std::size_t i = ssm.first_constraint; i < set.count && !ssm_active; ++i) {
    ssm_active = v.dot(set.items[i].n) > set.items[i].limit;
  }
  const EnforceResult er = enforce_constraints(v, set);
  // S_p's speed limit (the human's travel while a fast robot brakes): scaling keeps every
  // half-space constraint met (each limit is >= 0).
  const double v_norm = v.norm();
  if (v_norm > ssm.speed_limit_mps) {
    v *= ssm.speed_limit_mps / v_norm;
  }
  if (er == EnforceResult::kStopped && mode < SafetyMode::kHold) {
    mode = SafetyMode::kHold;  // an incomplete set (capacity): V = 0 satisfies every constraint
  }
  if (er == EnforceResult::kScaled) {
    ssm_active = true;
  }
  if (ssm_active) {
    reasons |= kReasonSsmCap;
    if (mode < SafetyMode::kSsmReduced) {
      mode = SafetyMode::kSsmReduced;
      dominant = ObstacleClass::kHumanBody;
    }
  }
  // Following a re-planned leg: the re-plan chose the direction, SSM (its reason bit stays) only
  // the speed, so the mode names the re-plan (SR-05's strategy stays visible).
  if ((mode == SafetyMode::kNormal || mode == SafetyMode::kSsmReduced) && tv.replanning) {
    mode = SafetyMode::kReplan;
    dominant = ObstacleClass::kHumanArm;
  }

  // ---- the override ----------------------------------------------------------------------------
  // Speed ratio for path-following robots: safe for the robot's own path direction; a ratio
  // cannot deflect, retreat or go around, so those modes pause the path instead.
  double scale = speed_scale_for(tv.v_plan, set);
  if (mode >= SafetyMode::kArmDeflect || mem.escaping || mode == SafetyMode::kHold ||
      (mem.arm_phase != ArmPhase::kIdle && segment_hits(mem.arm_box, tv.tcp2, tv.target2))) {
    scale = 0.0;
  }
  const double plan_speed = tv.v_plan.norm();
  if (plan_speed * scale > ssm.speed_limit_mps) {
    scale = ssm.speed_limit_mps / plan_speed;  // S_p's speed limit binds the programme too
    reasons |= kReasonSsmCap;
  }
  VelocityOverride& cmd = out.command;
  if (ssm.speed_stop) {
    // The robot is faster towards a human than the separation allows: its protective stop
    // (the guaranteed deceleration S_p assumes), not a velocity it would ramp down to.
    cmd.command = OverrideCommand::kStop;
    v = Eigen::Vector3d::Zero();
    scale = 0.0;
  } else if (!tv.velocity_capable || mode == SafetyMode::kNormal) {
    if (!tv.velocity_capable && mode >= SafetyMode::kAvoidObstacle) {
      reasons |= kReasonRobotNotVelocityCapable;
    }
    cmd.command = OverrideCommand::kFollowPath;
    v = scale * tv.v_plan;
  } else {
    cmd.command = OverrideCommand::kVelocity;
  }
  cmd.tcp_vel_mps = from_eigen(v);
  // The robot scales its own programme, which may be faster than the limit (SR-10).
  cmd.speed_scale = scale * tv.programme_ratio;

  double di_max = 0.0;
  double intended_max = 0.0;
  for (const PersonView& pv : tv.persons) {
    di_max = std::max(di_max, pv.di_mps);
    intended_max = std::max(intended_max, pv.intended_di_mps);
  }
  SafetyState& st = out.state;
  st.mode = mode;
  st.dominant_class = dominant;
  st.reasons = reasons;
  st.danger_index_mps = di_max;
  st.intended_danger_index_mps = intended_max;
  st.min_separation_m = ssm.min_separation_m;
  st.min_obstacle_distance_m = tv.min_obstacle_distance_m;
  st.ssm_cap_mps = ssm.any_pair ? ssm.cap_at_min_mps : p.limits.max_tcp_speed_mps;
  st.obstacle_count = static_cast<std::uint32_t>(tv.obstacle_count);
  st.replanning = mem.arm_phase == ArmPhase::kReplanning ? 1 : 0;
  st.via_point_m = from_eigen(mem.via_point);
  return out;
}

}  // namespace cellguard::core::detail
