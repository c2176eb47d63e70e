// SR-05 in closed loop (issue 15): the supervisor at 1 kHz with 30 Hz camera and skeleton
// frames and a kinematic robot that follows its override (cell_sim.hpp). Arms lie across the
// robot's path; the verdict is geometry written here, against the scripted forearms:
//   - the TCP never enters a forearm's camera footprint, and keeps at least the forearm's
//     radius + C (0.10 m) from its axis (the SSM clearance the supervisor must keep);
//   - it reaches the original target (or, with the target under the arm, holds still: no
//     circling), and a re-plan is seen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "cell_sim.hpp"

using namespace cgtest;

namespace {

constexpr std::size_t J(JointId j) { return static_cast<std::size_t>(j); }

struct Forearm {
  Eigen::Vector2d elbow;
  Eigen::Vector2d hand;
  double radius_m{0.04};
  double z_m{0.45};
  /// The camera's footprint: the axis-aligned box around the capsule's plan view.
  [[nodiscard]] Obstacle blob() const {
    const double x0 = std::min(elbow.x(), hand.x()) - radius_m;
    const double x1 = std::max(elbow.x(), hand.x()) + radius_m;
    const double y0 = std::min(elbow.y(), hand.y()) - radius_m;
    const double y1 = std::max(elbow.y(), hand.y()) + radius_m;
    return obstacle_at((x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0);
  }
  [[nodiscard]] double distance(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = hand - elbow;
    const double t = std::clamp((p - elbow).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (p - (elbow + t * d)).norm();
  }
};

Forearm across(const Eigen::Vector2d& c, double theta_deg, double length) {
  const double th = theta_deg * std::numbers::pi / 180.0;
  const Eigen::Vector2d d(std::cos(th) * length / 2, std::sin(th) * length / 2);
  return {c + d, c - d};
}

/// A person standing at body (head outside rho of the path), reaching in with one or two forearms.
void arm_scene(CellSim& cell, const std::vector<Forearm>& arms, const Eigen::Vector2d& body, bool* present) {
  cell.kinect_scene = [arms, body, present](SkeletonFrame& f, std::int64_t) {
    if (present != nullptr && !*present) return;
    f.count = 1;
    Person& p = f.persons[0];
    p = Person{};
    p.id = 1;
    p.joints[J(JointId::kHead)] = joint_at(body.x(), body.y(), 1.6);
    p.joints[J(JointId::kNeck)] = joint_at(body.x(), body.y(), 1.45);
    p.joints[J(JointId::kTorso)] = joint_at(body.x(), body.y(), 1.2);
    const JointId elbows[2] = {JointId::kElbowRight, JointId::kElbowLeft};
    const JointId wrists[2] = {JointId::kWristRight, JointId::kWristLeft};
    const JointId hands[2] = {JointId::kHandRight, JointId::kHandLeft};
    for (std::size_t i = 0; i < arms.size() && i < 2; ++i) {
      const Forearm& a = arms[i];
      const Eigen::Vector2d w = 0.8 * a.hand + 0.2 * a.elbow;
      p.joints[J(elbows[i])] = joint_at(a.elbow.x(), a.elbow.y(), a.z_m);
      p.joints[J(wrists[i])] = joint_at(w.x(), w.y(), a.z_m);
      p.joints[J(hands[i])] = joint_at(a.hand.x(), a.hand.y(), a.z_m);
    }
  };
  cell.camera_scene = [arms, body, present](ObstacleFrame& f, std::int64_t) {
    if (present != nullptr && !*present) return;
    f.count = 0;
    for (const Forearm& a : arms) f.obstacles[f.count++] = a.blob();
    f.obstacles[f.count++] = obstacle_at(body.x(), body.y(), 0.4, 0.4);  // the body's own blob
  };
}

struct Outcome {
  bool replanned{false};
  bool deflected{false};
  bool held_no_path{false};
  bool reached{false};
  double min_axis_clearance_m{1e9};
  bool entered_footprint{false};
  double path_length_m{0.0};
  /// SR-03 from the truth: moving ticks whose motion does not fit S_p of any forearm (the
  /// scripted capsule, its true radius; ISO 13855's constant speed, 2.0 m/s below 0.5 m; the
  /// robot braking along its path at a), and the least separation - S_p.
  int sp_short_ticks{0};
  double min_sp_margin_m{1e9};
};

/// Distance from p to the segment a-b (3-D).
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

Outcome run(CellSim& cell, const std::vector<Forearm>& arms, double seconds) {
  Outcome o;
  Eigen::Vector3d prev = cell.plant.pos;
  const std::int64_t end = cell.now_ns + static_cast<std::int64_t>(seconds * 1e9);
  while (cell.now_ns < end) {
    const TickOutputs& out = cell.tick();
    const Eigen::Vector2d tcp(cell.plant.pos.x(), cell.plant.pos.y());
    const double v = cell.plant.vel.norm();
    if (v > 1e-3) {
      const SsmParams& sp = cell.sup.params().ssm;
      for (const Forearm& a : arms) {
        const Eigen::Vector3d e(a.elbow.x(), a.elbow.y(), a.z_m);
        const Eigen::Vector3d h(a.hand.x(), a.hand.y(), a.z_m);
        const double sep = segment_distance(cell.plant.pos, e, h) - a.radius_m;
        // the worst direction of closing: the nearest point's, any point of the capsule
        const Eigen::Vector3d d = (e + std::clamp((cell.plant.pos - e).dot(h - e) / (h - e).squaredNorm(), 0.0, 1.0) * (h - e)) -
                                  cell.plant.pos;
        const double v_c = cell.plant.vel.dot(d.normalized());
        const double v_h = sep < sp.v_h_near_distance_m ? sp.v_h_near_mps : sp.v_h_constant_mps;
        const double acc = sp.a_stop_mps2;
        const double s_p = v_h * (sp.t_r_s + v / acc) + v_c * (sp.t_r_s + v / (2.0 * acc)) + sp.c_m + sp.z_d_m + sp.z_r_m;
        o.min_sp_margin_m = std::min(o.min_sp_margin_m, sep - s_p);
        if (sep < s_p) ++o.sp_short_ticks;
      }
    }
    for (const Forearm& a : arms) {
      o.min_axis_clearance_m = std::min(o.min_axis_clearance_m, a.distance(tcp) - a.radius_m);
      const Box2 fp = footprint(a.blob());
      o.entered_footprint = o.entered_footprint || (tcp.x() > fp.min_x && tcp.x() < fp.max_x && tcp.y() > fp.min_y &&
                                                    tcp.y() < fp.max_y);
    }
    o.replanned = o.replanned || out.state.mode == SafetyMode::kReplan;
    o.deflected = o.deflected || out.state.mode == SafetyMode::kArmDeflect;
    o.held_no_path = o.held_no_path || (out.state.mode == SafetyMode::kHold && bits(out.state.reasons, kReasonReplanNoPath));
    o.path_length_m += (cell.plant.pos - prev).norm();
    if (std::getenv("CELLGUARD_TEST_TRACE") != nullptr && (cell.now_ns / kMs) % 100 == 0) {
      std::printf("t %.1f cmd %d sc %.3f v %.3f %.3f pos %.3f %.3f %.3f mode %d reasons %llx di %.2f via %.3f %.3f repl %d\n",
                  static_cast<double>(cell.now_ns) * 1e-9, static_cast<int>(out.command.command), out.command.speed_scale,
                  cell.plant.vel.x(), cell.plant.vel.y(), cell.plant.pos.x(), cell.plant.pos.y(), cell.plant.pos.z(),
                  static_cast<int>(out.state.mode), static_cast<unsigned long long>(out.state.reasons),
                  out.state.danger_index_mps, out.state.via_point_m.x, out.state.via_point_m.y, out.state.replanning);
    }
    prev = cell.plant.pos;
    if ((cell.plant.pos - cell.plant.target).norm() < 0.01) {
      o.reached = true;
      break;
    }
  }
  return o;
}

/// The robot works in its plane at z = 0.4 (the paper's planar method; SSM's constraints are
/// 3-D and would otherwise let it dive under the arm), from y = -1.0 (outside rho of the arms,
/// so it closes in at its programme speed) to y = target_y.
CellSim make_cell(double target_y = 0.8) {
  CellSim cell;
  cell.plant.pos = {0.3, -1.0, 0.4};
  cell.plant.target = {0.3, target_y, 0.4};
  cell.plant.speed = 0.4;  // head-on closing 0.4 m/s > F_h = 0.25
  cell.plant.planar = true;
  return cell;
}

constexpr double kC = 0.10;  // SSM intrusion distance C: the least clearance the TCP may keep
/// The target beyond the arms across the path: outside SSM's stand-off from every forearm for
/// a robot moving at the programme's 0.4 m/s (ssm_standoff_from_axis below: 0.71 m from the
/// axis; the arms end at y <= 0.28), so the robot that goes around can reach it. At the earlier
/// y = 0.8 (0.5-0.6 m from the arms: outside the closing-only standstill figure, 0.43 m) the last
/// leg runs straight at the arm inside S_p braking along the path, and the robot stalled
/// 0.04-0.12 m short of the target, honestly.
constexpr double kTargetBeyondY = 1.1;

}  // namespace

TEST(ReplanLoop, ArmAcrossThePathAtSeveralAnglesIsGoneAroundToTheTarget_SR05) {
  for (const double deg : {0.0, 30.0, 60.0, 120.0, 150.0}) {
    CellSim cell = make_cell(kTargetBeyondY);
    const std::vector<Forearm> arms{across({0.3, 0.1}, deg, 0.40)};
    arm_scene(cell, arms, {1.6, 0.1}, nullptr);
    cell.start();
    const Outcome o = run(cell, arms, 30.0);
    EXPECT_TRUE(o.deflected) << deg << " deg";
    EXPECT_TRUE(o.replanned) << deg << " deg: the re-planner found no way";
    EXPECT_TRUE(o.reached) << deg << " deg: never reached the target; at " << cell.plant.pos.transpose();
    EXPECT_FALSE(o.entered_footprint) << deg << " deg";
    EXPECT_GT(o.min_axis_clearance_m, kC) << deg << " deg";
    EXPECT_FALSE(o.held_no_path) << deg << " deg";
    EXPECT_EQ(o.sp_short_ticks, 0) << deg << " deg: worst S - S_p " << o.min_sp_margin_m << " m";
    std::printf("[measure] arm at %.0f deg: path %.2f m, worst S - S_p %.3f m (truth)\n", deg, o.path_length_m, o.min_sp_margin_m);
  }
}

TEST(ReplanLoop, TwoArmsAcrossThePathAreGoneAround_SR05) {
  CellSim cell = make_cell(kTargetBeyondY);
  const std::vector<Forearm> arms{across({0.2, 0.05}, 10.0, 0.35), across({0.5, 0.15}, 170.0, 0.35)};
  arm_scene(cell, arms, {1.6, 0.1}, nullptr);
  cell.start();
  const Outcome o = run(cell, arms, 30.0);
  EXPECT_TRUE(o.replanned);
  EXPECT_TRUE(o.reached) << "at " << cell.plant.pos.transpose();
  EXPECT_FALSE(o.entered_footprint);
  EXPECT_GT(o.min_axis_clearance_m, kC);
  EXPECT_EQ(o.sp_short_ticks, 0) << "worst S - S_p " << o.min_sp_margin_m << " m";
}

/// SSM's stand-off from a still forearm for a robot that moves at the programme speed v
/// (SPEC §7, S_p braking along the path, ISO 13855's constant 1.6 m/s: the separation is above
/// v_h_near_distance_m): core caps the closing speed at the command's speed bound (the
/// programme's speed), and that cap is zero once the separation the pair may close to within
/// T_r, S - v_h T_r, falls to S_p(v_c = 0, v) = v_h (T_r + v/a) + C + Z_d + Z_r; S is measured
/// from the arm's surface. A target nearer the arm's axis than this is not approached (Z_d's
/// growth with the filter's covariance comes on top: a lower bound). With the closing-only
/// stopping term (before issue 9's S_p braking along the path) the figure was the standstill
/// one, 2 v_h T_r + C + Z_d + Z_r + r = 0.43 m; now 1.6 (0.1 + 0.4/2) + 0.17 + 0.06 = 0.71 m.
double ssm_standoff_from_axis(const SupervisorParams& p, double v_programme_mps) {
  const SsmParams& s = p.ssm;
  return s.v_h_constant_mps * (2.0 * s.t_r_s + v_programme_mps / s.a_stop_mps2) + s.c_m + s.z_d_m + s.z_r_m + s.radius_arm_m;
}

TEST(ReplanLoop, ArmNearTheTargetIsGoneAroundToTheTarget_SR05) {
  // The target lies just outside SSM's stand-off from the forearm (a target inside it is SSM's
  // to refuse, not the re-planner's to reach: the robot stalls at the stand-off on any path),
  // the forearm across the path short of it, so the re-planned path ends at the stand-off's edge.
  CellSim cell = make_cell();
  const double standoff = ssm_standoff_from_axis(cell.sup.params(), cell.plant.speed);
  const double arm_y = 0.8 - (standoff + 0.045);
  const std::vector<Forearm> arms{across({0.3, arm_y}, 0.0, 0.30)};
  const Box2 grown = grow(footprint(arms[0].blob()), cell.sup.params().strategy.replan_margin_m);
  ASSERT_FALSE(contains(grown, {0.3, 0.8}));
  ASSERT_LT(0.8 - grown.max_y, standoff);  // the grown box ends nearer the target than SSM lets the robot come
  ASSERT_GT(arms[0].distance({0.3, 0.8}), standoff);
  ASSERT_LT(arms[0].distance({0.3, 0.8}), standoff + 0.05);
  arm_scene(cell, arms, {-1.2, arm_y}, nullptr);  // the person on the far side of the base
  cell.start();
  const Outcome o = run(cell, arms, 30.0);
  EXPECT_TRUE(o.replanned);
  EXPECT_TRUE(o.reached) << "at " << cell.plant.pos.transpose();
  EXPECT_FALSE(o.entered_footprint);
  EXPECT_GT(o.min_axis_clearance_m, kC);
  EXPECT_EQ(o.sp_short_ticks, 0) << "worst S - S_p " << o.min_sp_margin_m << " m";
}

TEST(ReplanLoop, TargetUnderTheArmHoldsStillThenResumesWhenItLeaves_SR05) {
  // The forearm lies over the target: no path exists; the robot holds (kHold, replan_no_path)
  // instead of circling, and goes on once the arm is withdrawn.
  CellSim cell = make_cell();
  const std::vector<Forearm> arms{across({0.3, 0.75}, 0.0, 0.40)};
  bool present = true;
  arm_scene(cell, arms, {1.6, 0.75}, &present);
  cell.start();
  Outcome o = run(cell, arms, 6.0);
  EXPECT_FALSE(o.reached);
  EXPECT_TRUE(o.held_no_path);
  EXPECT_FALSE(o.entered_footprint);
  EXPECT_GT(o.min_axis_clearance_m, kC);
  EXPECT_EQ(o.sp_short_ticks, 0) << "worst S - S_p " << o.min_sp_margin_m << " m";
  // Held still: over the last 3 s the TCP moved less than 1 cm.
  const Eigen::Vector3d at = cell.plant.pos;
  const Outcome still = run(cell, arms, 3.0);
  EXPECT_LT((cell.plant.pos - at).norm(), 0.01);
  EXPECT_LT(still.path_length_m, 0.01) << "circling while held";
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  // The arm goes away: the robot continues to its target.
  present = false;
  const Outcome after = run(cell, {}, 10.0);
  EXPECT_TRUE(after.reached) << "at " << cell.plant.pos.transpose();
}
