// Danger index (SPEC §6) and strategies (paper eq. 24-38, SPEC §7) against hand computations.
#include <cellguard/core/ssm.hpp>
#include <cellguard/core/strategy.hpp>
#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace {

using namespace cellguard::core;
using V3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// ---- danger index ------------------------------------------------------------------------------

TEST(DangerIndex, ByHand) {
  // Robot at origin moving +x at 0.5 m/s; hand at (1, 0, 0) moving -x at 0.3 m/s.
  // u = (1, 0, 0); DI = (v_r - v_h) . u = (0.5 - (-0.3)) = 0.8 m/s: closing.
  EXPECT_NEAR(danger_index(V3::Zero(), V3(0.5, 0, 0), V3(1, 0, 0), V3(-0.3, 0, 0), true), 0.8, 1e-15);
  // Hand moving away faster than the robot follows: DI = 0.5 - 0.7 = -0.2 (separating).
  EXPECT_NEAR(danger_index(V3::Zero(), V3(0.5, 0, 0), V3(1, 0, 0), V3(0.7, 0, 0), true), -0.2, 1e-15);
  // 45 degrees: u = (1,1,0)/sqrt2, v_r = (1,0,0): DI = 1/sqrt2.
  EXPECT_NEAR(danger_index(V3::Zero(), V3(1, 0, 0), V3(2, 2, 0), V3::Zero(), true), 1.0 / std::sqrt(2.0), 1e-15);
  // Danger condition false: 0 (paper eq. 23, safe state).
  EXPECT_EQ(danger_index(V3::Zero(), V3(1, 0, 0), V3(1, 0, 0), V3::Zero(), false), 0.0);
}

TEST(DangerIndex, SignMatchesNumericalDerivativeOfDistance) {
  // DI must equal -d/dt |p_h - p_r| (positive when approaching) for random configurations.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  std::uniform_real_distribution<double> vel(-1.5, 1.5);
  int approaching = 0;
  for (int i = 0; i < 2000; ++i) {
    const V3 pr(pos(rng), pos(rng), pos(rng));
    const V3 ph(pos(rng), pos(rng), pos(rng));
    if ((ph - pr).norm() < 0.05) continue;
    const V3 vr(vel(rng), vel(rng), vel(rng));
    const V3 vh(vel(rng), vel(rng), vel(rng));
    const double h = 1e-6;
    const double d0 = (ph - pr).norm();
    const double d1 = ((ph + vh * h) - (pr + vr * h)).norm();
    const double numeric = -(d1 - d0) / h;
    const double di = danger_index(pr, vr, ph, vh, true);
    ASSERT_NEAR(di, numeric, 1e-4) << i;
    approaching += di > 0 ? 1 : 0;
  }
  EXPECT_GT(approaching, 500);  // both signs exercised
}

TEST(DangerIndex, PaperLiteralFormulaHasTheOppositeSign) {
  // SPEC §6: read literally, eq. 18-23 gives DI > 0 when the two separate. Robot at origin
  // heading to (1, 0) at 0.5 m/s, joint at (1, 0.2) standing still: they approach.
  const double literal = danger_index_paper_literal({0, 0}, {1, 0}, 0.5, {1, 0.2}, {0, 0});
  const double ours = danger_index(V3::Zero(), V3(0.5, 0, 0), V3(1, 0.2, 0), V3::Zero(), true);
  EXPECT_GT(ours, 0.0);
  EXPECT_LT(literal, 0.0);
  // Hand computation of the literal one: beta = atan(0.2), gamma = 0, alpha = beta,
  // v'_m = 0.5 cos(beta), v'_k = 0, DI = +1 * (0 - 0.5 cos(beta)).
  EXPECT_NEAR(literal, -0.5 * std::cos(std::atan(0.2)), 1e-12);
  EXPECT_NEAR(ours, 0.5 * std::cos(std::atan(0.2)), 1e-12);  // same magnitude, sign fixed
}

TEST(DangerIndex, ContactAndZeroVelocityAreFinite) {
  // p_h == p_r: direction taken along the relative velocity, DI = |v_r - v_h|.
  EXPECT_NEAR(danger_index(V3(1, 1, 1), V3(0.3, 0.4, 0), V3(1, 1, 1), V3::Zero(), true), 0.5, 1e-12);
  EXPECT_EQ(danger_index(V3(1, 1, 1), V3::Zero(), V3(1, 1, 1), V3::Zero(), true), 0.0);
}

// ---- non-human, eq. 24-28 ----------------------------------------------------------------------

TEST(NonHuman, RemovesApproachingComponentEq24To28) {
  // B = origin, A = (1, 1): a = (1,1)/sqrt2. V_r = (0.4, 0): r = (1, 0), beta = acos(a.r) = 45 deg.
  // V = V_r - (V_r.a) a = (0.4,0) - 0.4/sqrt2 * (1,1)/sqrt2 = (0.2, -0.2); |V| = 0.4 sin(45) = 0.2828
  const V3 v = avoid_non_human(V3(0.4, 0, 0), V3(1, 1, 0));
  EXPECT_NEAR(v.x(), 0.2, 1e-15);
  EXPECT_NEAR(v.y(), -0.2, 1e-15);
  const double beta = kPi / 4.0;
  const double gamma = kPi / 2.0 - beta;                     // eq. 27
  EXPECT_NEAR(v.norm(), 0.4 * std::cos(gamma), 1e-15);       // eq. 28 magnitude
  EXPECT_NEAR(v.dot(V3(1, 1, 0).normalized()), 0.0, 1e-15);  // no approach left
}

TEST(NonHuman, NoChangeWhenMovingApartOrDegenerate) {
  EXPECT_EQ(avoid_non_human(V3(-0.4, 0.1, 0), V3(1, 0, 0)), V3(-0.4, 0.1, 0));  // beta > pi/2
  EXPECT_EQ(avoid_non_human(V3(0, 0.3, 0), V3(1, 0, 0)), V3(0, 0.3, 0));       // beta = pi/2
  EXPECT_EQ(avoid_non_human(V3::Zero(), V3(1, 0, 0)), V3::Zero());             // V_r = 0
  EXPECT_EQ(avoid_non_human(V3(0.2, 0, 0), V3::Zero()), V3(0.2, 0, 0));        // a undefined
  // r parallel to a: everything is approach, nothing remains.
  EXPECT_NEAR(avoid_non_human(V3(0.5, 0, 0), V3(2, 0, 0)).norm(), 0.0, 1e-15);
}

// ---- head, eq. 29-31 ---------------------------------------------------------------------------

TEST(Head, RetreatScaleIsTheSigmoidOfEq30) {
  // s = 1 / (1 + exp(k (v0 / v_h - 1))): v_h = v0 -> 1/2; k = 6, v0 = 2.5, v_h = 5 -> 1/(1+e^-3)
  EXPECT_NEAR(head_retreat_scale(2.5, 2.5, 6.0), 0.5, 1e-15);
  EXPECT_NEAR(head_retreat_scale(5.0, 2.5, 6.0), 1.0 / (1.0 + std::exp(-3.0)), 1e-15);
  EXPECT_NEAR(head_retreat_scale(1.25, 2.5, 6.0), 1.0 / (1.0 + std::exp(6.0)), 1e-15);
  EXPECT_EQ(head_retreat_scale(0.0, 2.5, 6.0), 0.0);   // head not approaching
  EXPECT_EQ(head_retreat_scale(-1.0, 2.5, 6.0), 0.0);
  EXPECT_EQ(head_retreat_scale(1e-300, 2.5, 6.0), 0.0);  // exp overflow stays finite
  EXPECT_EQ(head_retreat_scale(std::numeric_limits<double>::quiet_NaN(), 2.5, 6.0), 0.0);
}

TEST(Head, RetreatAlongMinusR) {
  // V_r = (0.5, 0, 0) towards a head ahead at +x: retreat along -r at |V_r| s.
  const V3 v = head_retreat(V3(0.5, 0, 0), V3(1, 0, 0), 0.4);
  EXPECT_NEAR(v.x(), -0.2, 1e-15);
  EXPECT_NEAR(v.y(), 0.0, 1e-15);
  // Head behind the robot (u_head = -x): -r would approach it, so move away from the head.
  const V3 w = head_retreat(V3(0.5, 0, 0), V3(-1, 0, 0), 0.4);
  EXPECT_NEAR(w.x(), 0.2, 1e-15);
  EXPECT_EQ(head_retreat(V3::Zero(), V3(1, 0, 0), 1.0), V3::Zero());
}

// ---- arm, eq. 32-38 as SPEC §7 reads them ------------------------------------------------------

TEST(Arm, DeflectionAngleByHand) {
  // DI = F_h: sigma(0) = 1/2 -> gamma = beta + (pi/2 - beta) / 2.
  EXPECT_NEAR(arm_deflection_angle(0.3, 0.25, 0.25, 5.0), 0.3 + (kPi / 2 - 0.3) / 2, 1e-15);
  // DI = 2 F_h: sigma(5) = 1/(1+e^-5).
  EXPECT_NEAR(arm_deflection_angle(0.3, 0.5, 0.25, 5.0), 0.3 + (kPi / 2 - 0.3) / (1 + std::exp(-5.0)), 1e-15);
}

TEST(Arm, DeflectKeepsSpeedAndTurnsAwayFromTheArm) {
  // a = +x (arm ahead), V_r = 0.5 (cos 20deg, sin 20deg, 0): beta = 20 deg.
  const double beta = 20.0 * kPi / 180.0;
  const V3 vr = 0.5 * V3(std::cos(beta), std::sin(beta), 0);
  const V3 v = arm_deflect(vr, V3(1, 0, 0), 0.25, 0.25, 5.0);
  const double gamma = beta + (kPi / 2 - beta) / 2;
  // v = unit(r - (r.a) a) = +y -> V = 0.5 (cos g, sin g, 0)
  EXPECT_NEAR(v.x(), 0.5 * std::cos(gamma), 1e-12);
  EXPECT_NEAR(v.y(), 0.5 * std::sin(gamma), 1e-12);
  EXPECT_NEAR(v.norm(), 0.5, 1e-12);
  // Full danger: perpendicular to the arm direction ("retreats vertically", exp. 5.2.3).
  const V3 full = arm_deflect(vr, V3(1, 0, 0), 100.0, 0.25, 5.0);
  EXPECT_NEAR(full.x(), 0.0, 1e-9);
  EXPECT_NEAR(full.norm(), 0.5, 1e-12);
  // Moving away from the arm (beta >= pi/2): unchanged.
  EXPECT_EQ(arm_deflect(V3(-0.5, 0, 0), V3(1, 0, 0), 1.0, 0.25, 5.0), V3(-0.5, 0, 0));
}

TEST(Arm, ParallelRAndADefinesAPerpendicular) {
  const V3 v = arm_deflect(V3(0.4, 0, 0), V3(1, 0, 0), 10.0, 0.25, 5.0);
  EXPECT_TRUE(v.allFinite());
  EXPECT_NEAR(v.norm(), 0.4, 1e-12);
  EXPECT_NEAR(v.x(), 0.0, 1e-6);  // turned a full quarter
  // a vertical and r vertical: still finite and |V_r| kept.
  const V3 w = arm_deflect(V3(0, 0, 0.3), V3(0, 0, 1), 10.0, 0.25, 5.0);
  EXPECT_TRUE(w.allFinite());
  EXPECT_NEAR(w.norm(), 0.3, 1e-12);
  EXPECT_EQ(arm_deflect(V3::Zero(), V3(1, 0, 0), 1.0, 0.25, 5.0), V3::Zero());
}

// ---- SSM (ISO/TS 15066) ------------------------------------------------------------------------

TEST(Ssm, ProtectiveDistanceByHand) {
  const SsmTerms t{2.0, 0.05, 0.17};  // a 2 m/s^2, T_r 0.05 s, C + Z_d + Z_r 0.17 m
  // v_h = 1, v_r = 0.5: T_s = 0.25 s; 1 * (0.05 + 0.25) + 0.5 * 0.05 + 0.25 / 4 + 0.17
  //   = 0.3 + 0.025 + 0.0625 + 0.17 = 0.5575
  EXPECT_NEAR(ssm_protective_distance(1.0, 0.5, t), 0.5575, 1e-12);
  // Standing robot: only the human's approach during the reaction time and the fixed terms.
  EXPECT_NEAR(ssm_protective_distance(1.6, 0.0, t), 1.6 * 0.05 + 0.17, 1e-12);
  // Separation 0.5, v_h 0: v^2/4 + 0.05 v - 0.33 = 0 -> v = 2 (-0.05 + sqrt(0.0025 + 0.33))
  EXPECT_NEAR(ssm_speed_cap(0.5, 0.0, t), 2.0 * (-0.05 + std::sqrt(0.0025 + 0.33)), 1e-12);
  EXPECT_EQ(ssm_speed_cap(0.1, 0.0, t), 0.0);  // below C + Z_d + Z_r
}

// ---- combination -------------------------------------------------------------------------------

TEST(Constraints, ProjectionSatisfiesAllAndZeroIsAlwaysFeasible) {
  ConstraintSet set;
  ASSERT_TRUE(set.add(V3(1, 0, 0), 0.0));
  ASSERT_TRUE(set.add(V3(0, 1, 0), 0.1));
  V3 v(0.5, 0.5, 0.2);
  ASSERT_EQ(enforce_constraints(v, set), EnforceResult::kProjected);
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(v.y(), 0.1, 1e-12);
  EXPECT_NEAR(v.z(), 0.2, 1e-12);  // unconstrained component untouched
  // Degenerate normals and non-finite limits are refused and make enforce fail (caller stops).
  ConstraintSet bad;
  EXPECT_FALSE(bad.add(V3::Zero(), 0.0));
  EXPECT_FALSE(bad.add(V3(1, 0, 0), std::numeric_limits<double>::quiet_NaN()));
  V3 w(0.1, 0, 0);
  EXPECT_EQ(enforce_constraints(w, bad), EnforceResult::kStopped);
  EXPECT_EQ(w, V3::Zero());
  // A scaled (non-unit) normal: (2, 0, 0) . V <= 0.4 is V.x <= 0.2; a vanishing one is vacuous.
  ConstraintSet scaled;
  ASSERT_TRUE(scaled.add_scaled(V3(2, 0, 0), 0.4));
  ASSERT_TRUE(scaled.add_scaled(V3(1e-12, 0, 0), 0.0));
  EXPECT_EQ(scaled.count, 1U);
  V3 x(0.5, 0.1, 0.0);
  ASSERT_EQ(enforce_constraints(x, scaled), EnforceResult::kProjected);
  EXPECT_NEAR(x.x(), 0.2, 1e-12);
  EXPECT_NEAR(x.y(), 0.1, 1e-12);
  // Capacity: the set refuses the one too many and counts it.
  ConstraintSet full;
  for (std::size_t i = 0; i < kMaxConstraints; ++i) ASSERT_TRUE(full.add(V3(1, 0, 0), 1.0));
  EXPECT_FALSE(full.add(V3(1, 0, 0), 1.0));
  EXPECT_EQ(full.dropped, 1U);
}

TEST(Constraints, ProjectionThatCannotConvergeScalesDownInsteadOfStopping) {
  // Many nearly parallel half-spaces through a narrow wedge make cyclic projection crawl; when
  // the sweep bound runs out the result is scaled into the feasible set, never left outside.
  ConstraintSet set;
  for (int i = 0; i < 400; ++i) {
    const double a = 1e-4 * i;
    set.add(V3(std::cos(a), std::sin(a), 0.0), 0.0);
    set.add(V3(std::cos(a), -std::sin(a), 0.0), 0.0);
  }
  set.add(V3(0.0, 1.0, 0.0), 0.3);
  V3 v(1.0, 0.9, 0.4);
  const EnforceResult r = enforce_constraints(v, set);
  EXPECT_NE(r, EnforceResult::kStopped);
  for (std::size_t i = 0; i < set.count; ++i) EXPECT_LE(v.dot(set.items[i].n), set.items[i].limit + 1e-9) << i;
  EXPECT_TRUE(v.allFinite());
}

TEST(Constraints, SpeedScaleForPathFollowingRobots) {
  ConstraintSet set;
  set.add(V3(1, 0, 0), 0.2);
  EXPECT_NEAR(speed_scale_for(V3(0.5, 0, 0), set), 0.4, 1e-15);  // 0.2 / 0.5
  EXPECT_EQ(speed_scale_for(V3(-0.5, 0, 0), set), 1.0);
  set.add(V3(0, 1, 0), 0.0);
  EXPECT_EQ(speed_scale_for(V3(0.1, 0.1, 0), set), 0.0);
}

}  // namespace
