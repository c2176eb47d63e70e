// The hold latch (paper eq. 31, SR-04): a head in the movement area, or one the robot's intended
// motion would close in on, holds the robot until the area has been clear for the hold-off; a
// person lost inside the zone holds it until the camera shows the zone clear (SPEC §5, §7).
#include "cellguard/core/geometry.hpp"
#include "decide.hpp"

namespace cellguard::core::detail {

namespace {

/// Movement area (eq. 31): the corridor of the remaining path TCP -> leg end grown by margin
/// (which includes a disc of that radius around the TCP).
bool in_movement_area(const Eigen::Vector2d& q, const Eigen::Vector2d& tcp, const Eigen::Vector2d& leg_end,
                      double margin) noexcept {
  return (q - closest_on_segment(tcp, leg_end, q)).norm() <= margin;
}

}  // namespace

HoldProposal propose_hold(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept {
  const StrategyParams& sp = p.strategy;
  const DangerParams& dp = p.danger;
  HoldProposal h;
  h.p.mode = SafetyMode::kHold;
  for (const PersonView& pv : tv.persons) {
    if (!pv.active) {
      continue;
    }
    const JointEstimate& head = pv.joints[static_cast<std::size_t>(JointId::kHead)];
    if (head.valid && in_movement_area(xy(head.pos_m), tv.tcp2, tv.leg_end, sp.movement_area_margin_m)) {
      h.head_in_area = true;
    }
    if (pv.danger && pv.cls == ObstacleClass::kHumanHead) {
      // Above the noise, as the trigger (SR-04): noise alone never keeps the robot held.
      h.head_blocking = h.head_blocking || pv.head_intended_di_lo_mps > dp.f_head_mps * dp.di_exit_ratio;
    }
  }
  for (std::size_t i = 0; i < tv.obstacle_count; ++i) {
    if (tv.obstacles[i].cls == ObstacleClass::kHumanHead &&
        in_movement_area(tv.obstacles[i].center, tv.tcp2, tv.leg_end, sp.movement_area_margin_m)) {
      h.head_in_area = true;
    }
  }
  if (h.head_in_area || h.head_blocking) {
    mem.hold_latched = true;
    mem.area_clear_since_ns = -1;
  }
  if (mem.lost_in_zone && tv.any_obstacle_in_rho) {
    mem.area_clear_since_ns = -1;  // the camera still shows something in the zone
  }
  if (!mem.hold_latched && !mem.lost_in_zone) {
    return h;
  }
  const bool clear = !h.head_in_area && !h.head_blocking && !(mem.lost_in_zone && tv.any_obstacle_in_rho);
  if (!clear) {
    h.p.active = true;
  } else {
    if (mem.area_clear_since_ns < 0) {
      mem.area_clear_since_ns = tv.now_ns;
    }
    if (tv.now_ns - mem.area_clear_since_ns >= sp.hold_off_ns) {
      mem.hold_latched = false;
      mem.lost_in_zone = false;
      mem.area_clear_since_ns = -1;
    } else {
      h.p.active = true;
      h.p.reasons |= kReasonHoldOff;
    }
  }
  if (h.head_in_area) {
    h.p.reasons |= kReasonHeadInArea;
  }
  if (h.head_blocking) {
    h.p.reasons |= kReasonHeadDanger;
  }
  if (mem.lost_in_zone) {
    h.p.reasons |= kReasonTrackLostInZone;
  }
  return h;
}

}  // namespace cellguard::core::detail
