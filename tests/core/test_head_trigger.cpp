// SR-04's head trigger above the noise (issue 15), in closed loop (cell_sim.hpp). The truth is
// scripted here: the head's true closing speed towards the robot is zero (it moves with the
// robot, beside its path, within rho) or a sustained 0.15 m/s. The skeletons carry seeded
// Gaussian joint noise: 20 mm (the Kinect v1 skeleton figure) and 60 mm (the depth path's head,
// three times noisier). Verdicts: no head retreat and no hold without a true approach; a retreat
// for the true slow approach. The same runs with the trigger's noise gate off (di_sigma_k = 0,
// the old "DI > F") must show false retreats, or the test could not tell the difference.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "cell_sim.hpp"

using namespace cgtest;

namespace {

constexpr std::size_t J(JointId j) { return static_cast<std::size_t>(j); }

struct HeadRun {
  int retreats{0};      ///< transitions into head retreat
  int holds{0};         ///< transitions into hold
  double first_retreat_s{-1.0};
  double minutes{0.0};
  /// The oracle from the truth (the scripted head, the plant's applied velocity): ticks whose
  /// motion does not fit S_p braking along the path (ISO/TS 15066 with ISO 13855's constant
  /// speed, written here from the kinematics), and the smallest margin separation - S_p.
  int sp_short_ticks{0};
  double min_sp_margin_m{1e9};
};

/// Robot runs +y along x = 0.3 at robot_speed_mps, back and forth (the plant's target flips at each end).
/// The head is dx beside the path (outside the movement area, inside rho), level with the TCP in
/// y and moving with it, and closes in along -x at approach_mps from t = approach_from_s.
HeadRun run_head(SupervisorParams p, double noise_m, double seconds, double approach_mps, double approach_from_s,
                 std::uint64_t seed, double robot_speed_mps = 0.25) {
  CellSim cell(p);
  cell.plant.pos = {0.3, -0.6, 0.4};
  cell.plant.target = {0.3, 0.6, 0.4};
  cell.plant.speed = robot_speed_mps;
  const double dx0 = 0.70;  // head centre beside the path: within rho (0.8) of the TCP, outside the 0.25 m area
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  struct Truth {
    double x;
    double y;
  };
  const std::int64_t t_start = cell.now_ns;
  // The truth at capture time t: the head keeps level with the TCP (the scene reads the plant).
  auto truth = [&](std::int64_t t) {
    const double ts = static_cast<double>(t - t_start) * 1e-9;
    const double closing = ts > approach_from_s ? approach_mps * (ts - approach_from_s) : 0.0;
    return Truth{0.3 + std::max(dx0 - closing, 0.3), cell.plant.pos.y()};
  };
  cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t t) {
    const Truth h = truth(t);
    f.count = 1;
    Person& pe = f.persons[0];
    pe = Person{};
    pe.id = 1;
    // Leaning over the table: the head at the TCP's height, so its closing speed is the DI.
    pe.joints[J(JointId::kHead)] = joint_at(h.x + n(rng), h.y + n(rng), 0.40 + n(rng));
    pe.joints[J(JointId::kNeck)] = joint_at(h.x + 0.15 + n(rng), h.y + n(rng), 0.35 + n(rng));
    pe.joints[J(JointId::kTorso)] = joint_at(h.x + 0.45 + n(rng), h.y + n(rng), 0.30 + n(rng));
  };
  cell.camera_scene = [&](ObstacleFrame& f, std::int64_t t) {
    const Truth h = truth(t);
    f.count = 1;
    f.obstacles[0] = obstacle_at(h.x + 0.05, h.y, 0.3, 0.3);  // the head (and shoulders) from above
  };
  cell.start();
  HeadRun r;
  SafetyMode prev = cell.out.state.mode;
  const std::int64_t t0 = cell.now_ns;
  const std::int64_t end = t0 + static_cast<std::int64_t>(seconds * 1e9);
  while (cell.now_ns < end) {
    if ((cell.plant.pos - cell.plant.target).norm() < 0.02) {
      cell.plant.target.y() = -cell.plant.target.y();  // shuttle
    }
    const TickOutputs& o = cell.tick();
    {
      const Truth h = truth(cell.now_ns);
      const Eigen::Vector3d head(h.x, h.y, 0.40);
      const Eigen::Vector3d d = head - cell.plant.pos;
      const double sep = d.norm() - p.ssm.radius_head_m;
      const double v = cell.plant.vel.norm();
      if (v > 1e-3) {
        const double v_c = cell.plant.vel.dot(d.normalized());
        const double v_h = sep < p.ssm.v_h_near_distance_m ? p.ssm.v_h_near_mps : p.ssm.v_h_constant_mps;
        const double a = p.ssm.a_stop_mps2;
        const double sp = v_h * (p.ssm.t_r_s + v / a) + v_c * (p.ssm.t_r_s + v / (2.0 * a)) + p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m;
        r.min_sp_margin_m = std::min(r.min_sp_margin_m, sep - sp);
        if (sep < sp) ++r.sp_short_ticks;
      }
    }
    if (o.state.mode == SafetyMode::kHeadRetreat && prev != SafetyMode::kHeadRetreat) {
      ++r.retreats;
      if (r.first_retreat_s < 0) r.first_retreat_s = static_cast<double>(cell.now_ns - t0) * 1e-9;
    }
    if (o.state.mode == SafetyMode::kHold && prev != SafetyMode::kHold) {
      ++r.holds;
      if (std::getenv("CELLGUARD_TEST_TRACE") != nullptr) std::printf("hold at %.3f reasons %llx\n", static_cast<double>(cell.now_ns - t0) * 1e-9, static_cast<unsigned long long>(o.state.reasons));
    }
    if (std::getenv("CELLGUARD_TEST_TRACE") != nullptr && (cell.now_ns / kMs) % 100 == 0) {
      const JointEstimate e = cell.sup.tracker().estimate(0, JointId::kHead, cell.now_ns);
      std::printf("t %.1f mode %d di %.3f vx %.3f sx %.3f slow vx %.3f sx %.4f\n", static_cast<double>(cell.now_ns - t0) * 1e-9,
                  static_cast<int>(o.state.mode), o.state.danger_index_mps, e.vel_mps.x, std::sqrt(e.vel_var_m2ps2.x),
                  e.slow_vel_mps.x, std::sqrt(e.slow_vel_var_m2ps2.x));
    }
    prev = o.state.mode;
  }
  r.minutes = seconds / 60.0;
  return r;
}

SupervisorParams gate_off(SupervisorParams p) {
  p.danger.di_sigma_k = 0.0;  // the old trigger: DI > F on the estimates
  return p;
}

/// The robot's speed in the no-trigger tests: the one of HIL scenario 22 (head alongside at rho).
/// The head is 0.70 m beside the path, 0.58 m from its surface; a robot moving across it at
/// 0.15 m/s and braking along its path needs S_p = 1.6 (0.05 + 0.15/2) + 0.17 = 0.37 m, so the
/// head is 0.21 m (3.5 sigma of the depth path's 60 mm noise) outside S_p and no SSM stop is due.
/// At the earlier 0.25 m/s, S_p = 0.45 m plus Z_d's growth with the covariance: the joint noise
/// crossed it and SSM stopped the robot (1 / 48 holds in 60 s), which is SSM, not the trigger.
constexpr double kBesideSpeedMps = 0.15;

}  // namespace

TEST(HeadTrigger, HeadMovingWithTheRobotBesideThePathNeverTriggers_SkeletonNoise_SR04) {
  const SupervisorParams p = test_params();
  const HeadRun on = run_head(p, 0.02, 60.0, 0.0, 1e9, 41, kBesideSpeedMps);
  const HeadRun off = run_head(gate_off(p), 0.02, 60.0, 0.0, 1e9, 41, kBesideSpeedMps);
  std::printf("[measure] skeleton noise 20 mm, zero true closing speed: false head retreats %.1f/min (gate off: %.1f/min), holds %d (%d), worst S - S_p %.3f m\n",
              on.retreats / on.minutes, off.retreats / off.minutes, on.holds, off.holds, on.min_sp_margin_m);
  EXPECT_EQ(on.retreats, 0);
  EXPECT_EQ(on.holds, 0);
  EXPECT_EQ(on.sp_short_ticks, 0) << "worst margin " << on.min_sp_margin_m << " m";
  EXPECT_GT(off.retreats, 0) << "the scene does not exercise the noise (test cannot fail)";
}

TEST(HeadTrigger, HeadMovingWithTheRobotBesideThePathNeverTriggers_DepthNoise_SR04) {
  const SupervisorParams p = test_params();
  const HeadRun on = run_head(p, 0.06, 60.0, 0.0, 1e9, 42, kBesideSpeedMps);
  const HeadRun off = run_head(gate_off(p), 0.06, 60.0, 0.0, 1e9, 42, kBesideSpeedMps);
  std::printf("[measure] depth-like noise 60 mm, zero true closing speed: false head retreats %.1f/min (gate off: %.1f/min), holds %d (%d), worst S - S_p %.3f m\n",
              on.retreats / on.minutes, off.retreats / off.minutes, on.holds, off.holds, on.min_sp_margin_m);
  EXPECT_EQ(on.retreats, 0);
  EXPECT_EQ(on.holds, 0);
  EXPECT_EQ(on.sp_short_ticks, 0) << "worst margin " << on.min_sp_margin_m << " m";
  EXPECT_GT(off.retreats, 0) << "the scene does not exercise the noise (test cannot fail)";
}

TEST(HeadTrigger, TrueSlowApproachAtFifteenCentimetresPerSecondRetreats_SR04) {
  // 0.15 m/s of true closing speed, F = 0.10: above F, but within the fast filter's noise; the
  // slow trigger filter sees it within about a second and a half (core/README.md), before the
  // head reaches the movement area (0.45 m of closing: 3 s).
  // SSM with the measured human speed (SPEC §7's `measured`: the head's 0.15 m/s + k sigma_v):
  // with ISO 13855's constant 2.0 m/s the head's pairs cap the robot's motion across them from
  // about 0.5 m (i9's second constraint bounds the tangential motion too), SSM pushes the TCP
  // away and slows it, the head (level with the TCP) manoeuvres with it, and the hold latch
  // (intended DI above 0.8 F) holds the robot before the trigger's DI - k sigma_DI reaches F:
  // a held robot, not a measurement of the trigger. With `measured` the first retreats are
  // within 0.01 s of the scene's before i9's second constraint (2.62 / 3.04 / 3.30 s).
  SupervisorParams p = test_params();
  p.ssm.human_speed = HumanSpeedModel::kMeasured;
  for (const std::uint64_t seed : {7U, 8U, 9U}) {
    const HeadRun r = run_head(p, 0.02, 6.0, 0.15, 1.0, seed);
    std::printf("[measure] true approach 0.15 m/s from t = 1 s (seed %llu): first head retreat at %.2f s\n",
                static_cast<unsigned long long>(seed), r.first_retreat_s);
    EXPECT_GE(r.retreats, 1) << "seed " << seed;
    EXPECT_GT(r.first_retreat_s, 1.0) << "seed " << seed << ": triggered before the approach began";
    EXPECT_LT(r.first_retreat_s, 3.5) << "seed " << seed << ": later than the head reaching the movement area";
  }
}
