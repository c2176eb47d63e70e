// Arm deflection and re-plan (paper eq. 32-38 as SPEC §7 reads them, SR-05): an explicit state
// machine, one switch per tick:
//   kIdle -> kDeflecting (arm with DI > F_h whose grown box the remaining path runs into)
//   kDeflecting -> (after the minimum dwell) the planner: kIdle (direct path clear),
//                  kReplanning (a path around the boxes), kBlocked (none within reach: hold)
//   kReplanning -> kIdle (target reached, direct path clear, programme changed, timeout, fault)
//   kBlocked -> kIdle / kReplanning when a new camera frame shows a way (hold until then)
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/planner.hpp"
#include "decide.hpp"

namespace cellguard::core::detail {

namespace {

bool is_human(ObstacleClass c) noexcept {
  return c == ObstacleClass::kHumanArm || c == ObstacleClass::kHumanHead || c == ObstacleClass::kHumanBody;
}

/// The boxes the re-planner avoids: every camera obstacle and every arm the Kinect sees near the
/// robot that no camera blob explains, grown by replan_margin_m, nearest to the TCP-target segment
/// first (kMaxPlanBoxes). A non-human box that holds the target is left out (the target is the
/// programme's; non-human avoidance governs there); a human box that holds it stays, so the plan
/// reports the target blocked (hold, SR-05).
void collect_boxes(const TickView& tv, const SupervisorParams& p, PlanBoxes& out) noexcept {
  struct Candidate {
    Box2 box;
    double d{0.0};
  };
  std::array<Candidate, kMaxObstacles + kMaxPersons> cand{};
  std::size_t n = 0;
  const double margin = p.strategy.replan_margin_m;
  auto consider = [&](const Box2& raw, bool human) noexcept {
    const Box2 g = grow(raw, margin);
    if (!human && contains(g, tv.target2)) {
      return;
    }
    const Eigen::Vector2d c(0.5 * (g.min_x + g.max_x), 0.5 * (g.min_y + g.max_y));
    const double d = distance(g, closest_on_segment(tv.tcp2, tv.target2, c));
    if (n == cand.size() && !(d < cand[n - 1].d)) {
      return;  // cannot happen (capacity: every obstacle and person fits), kept bounded
    }
    std::size_t pos = n < cand.size() ? n++ : cand.size() - 1;
    while (pos > 0 && cand[pos - 1].d > d) {
      cand[pos] = cand[pos - 1];
      --pos;
    }
    cand[pos] = {g, d};
  };
  for (std::size_t i = 0; i < tv.obstacle_count; ++i) {
    consider(tv.obstacles[i].box, is_human(tv.obstacles[i].cls) || tv.obstacles[i].unknown_human);
  }
  for (const PersonView& pv : tv.persons) {
    if (pv.active && pv.danger && !pv.seen_by_camera && pv.cls == ObstacleClass::kHumanArm) {
      consider(pv.obstacle_box, true);
    }
  }
  out.count = 0;
  for (std::size_t i = 0; i < n && out.add(cand[i].box); ++i) {
  }
}

PlanArea plan_area(const SupervisorParams& p) noexcept {
  PlanArea a;
  a.base = Eigen::Vector2d::Zero();  // world frame = robot base frame (SPEC §2)
  a.reach_min_m = p.strategy.replan_workspace_min_m;
  a.reach_max_m = p.strategy.replan_workspace_max_m;
  return a;
}

/// Plans from the TCP and moves the phase on: kIdle (direct), kReplanning (path), kBlocked (none).
void replan(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept {
  PlanBoxes boxes;
  collect_boxes(tv, p, boxes);
  const PlanResult r = plan_path(tv.tcp2, tv.target2, boxes, plan_area(p));
  mem.plan_camera_seq = tv.camera_seq;
  mem.plan_boxes = boxes;
  switch (r.status) {
    case PlanStatus::kDirect:
      mem.arm_phase = ArmPhase::kIdle;
      mem.plan_count = 0;
      return;
    case PlanStatus::kPath:
      if (mem.arm_phase != ArmPhase::kReplanning) {
        mem.arm_since_ns = tv.now_ns;
      }
      mem.arm_phase = ArmPhase::kReplanning;
      mem.plan = r.waypoints;
      mem.plan_count = r.count;
      mem.plan_next = 0;
      mem.via_point = {r.waypoints[0].x(), r.waypoints[0].y(), tv.tcp.z()};
      return;
    case PlanStatus::kNoPath:
    case PlanStatus::kTargetBlocked:
      if (mem.arm_phase != ArmPhase::kBlocked) {
        mem.arm_since_ns = tv.now_ns;
      }
      mem.arm_phase = ArmPhase::kBlocked;
      mem.plan_count = 0;
      return;
  }
}

/// The rest of the plan (TCP -> via point -> ... -> target) crosses one of the boxes.
bool remaining_blocked(const TickView& tv, const PlanBoxes& boxes, const StrategyMemory& mem) noexcept {
  Eigen::Vector2d from = tv.tcp2;
  for (std::size_t i = mem.plan_next; i < mem.plan_count; ++i) {
    if (segment_blocked(boxes, from, mem.plan[i])) {
      return true;
    }
    from = mem.plan[i];
  }
  return false;
}

/// The arm that triggers a deflection: DI > F_h with the remaining path running into its box
/// grown by replan_margin_m (the strongest one); kMaxPersons when none.
std::size_t arm_trigger(const TickView& tv, const SupervisorParams& p) noexcept {
  std::size_t best = kMaxPersons;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    const PersonView& pv = tv.persons[k];
    if (!pv.danger || pv.cls != ObstacleClass::kHumanArm || !(pv.di_mps > p.danger.f_arm_mps) ||
        !segment_hits(grow(pv.obstacle_box, p.strategy.replan_margin_m), tv.tcp2, tv.leg_end)) {
      continue;
    }
    if (best == kMaxPersons || pv.di_mps > tv.persons[best].di_mps) {
      best = k;
    }
  }
  return best;
}

}  // namespace

void plan_leg(TickView& tv, const RobotState& robot, const SupervisorParams& p, StrategyMemory& mem,
              std::int64_t now_ns) noexcept {
  const StrategyParams& sp = p.strategy;
  tv.now_ns = now_ns;
  tv.tcp = to_eigen(robot.tcp_pos_m);
  tv.tcp2 = xy(tv.tcp);
  tv.v_meas = to_eigen(robot.tcp_vel_mps);
  tv.target = to_eigen(robot.path_target_m);
  tv.target2 = xy(tv.target);
  tv.velocity_capable = (robot.flags & kRobotVelocityCapable) != 0U;
  // V_r: the robot's intended velocity, clamped to the speed limit (SR-10).
  tv.v_plan = to_eigen(robot.planned_vel_mps);
  tv.plan_speed = std::min(tv.v_plan.norm(), p.limits.max_tcp_speed_mps);
  tv.programme_ratio = 1.0;
  if (tv.v_plan.norm() > tv.plan_speed) {
    tv.programme_ratio = tv.plan_speed / tv.v_plan.norm();
    tv.v_plan *= tv.programme_ratio;
  }

  // Phase changes the programme causes, before V_r is formed.
  const bool programme_changed = (mem.replan_target - tv.target).norm() > 1e-6 || !(tv.plan_speed > 0.0);
  switch (mem.arm_phase) {
    case ArmPhase::kIdle:
      break;
    case ArmPhase::kDeflecting:
    case ArmPhase::kBlocked:
      if (programme_changed) {
        mem.arm_phase = ArmPhase::kIdle;  // the robot's programme changed target or finished
      }
      break;
    case ArmPhase::kReplanning:
      if (programme_changed || now_ns - mem.arm_since_ns > sp.replan_timeout_ns || !tv.velocity_capable ||
          mem.plan_next >= mem.plan_count) {
        mem.arm_phase = ArmPhase::kIdle;
      } else {
        // Way point reached, or the next one already in clear view (SSM may have slid the TCP
        // off the corner: no need to crawl back to it): on to the next; past the last (the
        // target), back to the programme.
        const bool reached = (xy(mem.via_point) - tv.tcp2).norm() <= sp.replan_reach_m;
        const bool shortcut = mem.plan_next + 1 < mem.plan_count &&
                              !segment_blocked(mem.plan_boxes, tv.tcp2, mem.plan[mem.plan_next + 1]);
        if (reached || shortcut) {
          if (++mem.plan_next >= mem.plan_count) {
            mem.arm_phase = ArmPhase::kIdle;
          } else {
            const Eigen::Vector2d& w = mem.plan[mem.plan_next];
            mem.via_point = {w.x(), w.y(), tv.tcp.z()};
          }
        }
      }
      break;
  }
  tv.replanning = mem.arm_phase == ArmPhase::kReplanning;
  tv.v_r = tv.v_plan;
  tv.leg_end = tv.target2;  // end of the path segment the robot is on now
  if (tv.replanning) {
    const UnitResult d = unit(Eigen::Vector3d(mem.via_point.x() - tv.tcp.x(), mem.via_point.y() - tv.tcp.y(), 0.0));
    if (d.ok) {
      tv.v_r = tv.plan_speed * d.u;
    }
    tv.leg_end = xy(mem.via_point);
  }
}

Proposal propose_arm(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept {
  const StrategyParams& sp = p.strategy;
  const DangerParams& dp = p.danger;
  Proposal out;
  out.mode = SafetyMode::kArmDeflect;
  out.dominant = ObstacleClass::kHumanArm;
  const std::size_t k = arm_trigger(tv, p);
  const bool new_frame = tv.camera_seq != mem.plan_camera_seq;
  switch (mem.arm_phase) {
    case ArmPhase::kBlocked:
      // No way to the target: hold (not circling) until a camera frame shows one (SR-05).
      if (new_frame) {
        replan(tv, p, mem);
      }
      if (mem.arm_phase == ArmPhase::kBlocked) {
        out.active = true;
        out.mode = SafetyMode::kHold;
        out.v = Eigen::Vector3d::Zero();
        out.reasons |= kReasonArmDanger | kReasonReplanNoPath;
      }
      return out;  // a new path is followed from the next tick (plan_leg)
    case ArmPhase::kReplanning:
      if (k == kMaxPersons) {
        // The obstacles change with camera frames: check the rest of the plan against them.
        if (new_frame) {
          PlanBoxes boxes;
          collect_boxes(tv, p, boxes);
          mem.plan_camera_seq = tv.camera_seq;
          mem.plan_boxes = boxes;
          if (!segment_blocked(boxes, tv.tcp2, tv.target2)) {
            mem.arm_phase = ArmPhase::kIdle;  // the direct path is clear again: back to the programme
          } else if (remaining_blocked(tv, boxes, mem)) {
            replan(tv, p, mem);
          }
        }
        return out;  // the path is followed through V_r (plan_leg)
      }
      [[fallthrough]];
    case ArmPhase::kIdle:
      if (k == kMaxPersons) {
        return out;
      }
      mem.arm_phase = ArmPhase::kDeflecting;
      mem.arm_since_ns = tv.now_ns;
      mem.replan_target = tv.target;
      [[fallthrough]];
    case ArmPhase::kDeflecting: {
      if (k < kMaxPersons) {
        mem.arm_box = grow(tv.persons[k].obstacle_box, sp.replan_margin_m);
      }
      const Eigen::Vector2d c = k < kMaxPersons ? xy(tv.persons[k].obstacle_center)
                                                : Eigen::Vector2d((mem.arm_box.min_x + mem.arm_box.max_x) / 2.0,
                                                                  (mem.arm_box.min_y + mem.arm_box.max_y) / 2.0);
      const double di = k < kMaxPersons ? std::max(tv.persons[k].di_mps, dp.f_arm_mps) : dp.f_arm_mps;
      out.active = true;
      out.v = arm_deflect(tv.v_plan, Eigen::Vector3d(c.x() - tv.tcp.x(), c.y() - tv.tcp.y(), 0.0), di, dp.f_arm_mps,
                          sp.arm_c);
      out.reasons |= kReasonArmDanger;
      // After the minimum dwell the planner decides (from the next tick): the direct path, a path
      // around every box (leaving the arm's box first by its nearest side facing away from the
      // arm, if the deflection has not left it), or a hold when there is none within reach.
      // A robot that takes no velocity cannot follow a path: it stays paused until the direct
      // path clears (arbitrate: speed ratio 0).
      if (tv.now_ns - mem.arm_since_ns >= sp.arm_deflect_min_ns) {
        if (!segment_hits(mem.arm_box, tv.tcp2, tv.target2) && !contains(mem.arm_box, tv.tcp2)) {
          mem.arm_phase = ArmPhase::kIdle;
        } else if (tv.velocity_capable) {
          replan(tv, p, mem);
        }
      }
      return out;
    }
  }
  return out;
}

}  // namespace cellguard::core::detail
