// ISO/TS 15066 speed and separation monitoring (SPEC §7, SR-03) held to an oracle written here
// from the geometry and the standard's formula, not from core's cap: moving humans with many
// joints, robots with several link capsules (velocities and velocity maps), random stopping
// terms, both human-speed models. Plus the stopping model, the measured-speed stop, the
// primitives' capacity, unknown-is-human and the time arithmetic (UBSan runs these).
#include <cellguard/core/ssm.hpp>
#include <cellguard/core/supervisor.hpp>
#include <cellguard/core/time.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "cell_sim.hpp"

namespace {

using namespace cgtest;

constexpr std::size_t J(JointId j) { return static_cast<std::size_t>(j); }

// ---- the oracle: written from the standard, independent of core/src ----------------------------

/// S_p = v_h (T_r + T_s) + v_r T_r + B_s + C + Z_d + Z_r with T_s = v_r / a, B_s = v_r^2 / (2 a).
double oracle_sp(double v_h, double v_r, double a, const SsmParams& p) {
  v_h = std::max(0.0, v_h);
  v_r = std::max(0.0, v_r);
  return v_h * (p.t_r_s + v_r / a) + v_r * p.t_r_s + v_r * v_r / (2.0 * a) + p.c_m + p.z_d_m + p.z_r_m;
}

/// The separation a robot point needs, from the motion: it keeps its velocity (speed v, closing
/// component v_c, negative when moving away) for T_r, then brakes along its path at a to rest
/// in v / a (its closing component falls with its speed: v_c v / (2 a) of travel towards the
/// human); the human closes at v_h until then; what is left must be C + Z_d + Z_r.
double oracle_sp_path(double v_h, double v_c, double v, double a, const SsmParams& p) {
  v_h = std::max(0.0, v_h);
  const double t_stop = v / a;
  return v_h * (p.t_r_s + t_stop) + v_c * (p.t_r_s + 0.5 * t_stop) + p.c_m + p.z_d_m + p.z_r_m;
}

/// Distance from point q to segment a-b by golden-section search over the segment parameter
/// (convex in it): a different method from core's closed form on purpose.
double oracle_point_segment(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double& t_out) {
  double lo = 0.0;
  double hi = 1.0;
  auto f = [&](double t) { return (a + t * (b - a) - q).norm(); };
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int i = 0; i < 80; ++i) {
    const double m1 = hi - g * (hi - lo);
    const double m2 = lo + g * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  t_out = 0.5 * (lo + hi);
  return f(t_out);
}

/// Closest pair of two segments: nested golden-section search (outer over s, inner over t).
struct OraclePair {
  double s;
  double t;
  double d;
};
OraclePair oracle_segments(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1, const Eigen::Vector3d& a2,
                           const Eigen::Vector3d& b2) {
  double lo = 0.0;
  double hi = 1.0;
  auto f = [&](double s, double& t) { return oracle_point_segment(a1 + s * (b1 - a1), a2, b2, t); };
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double t = 0.0;
  for (int i = 0; i < 80; ++i) {
    const double m1 = hi - g * (hi - lo);
    const double m2 = lo + g * (hi - lo);
    double t1 = 0.0;
    double t2 = 0.0;
    if (f(m1, t1) < f(m2, t2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double s = 0.5 * (lo + hi);
  const double d = f(s, t);
  return {s, t, d};
}

Eigen::Matrix3d mat(const VelocityMap& m) {
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

// ---- closed forms ------------------------------------------------------------------------------

TEST(Ssm, CapIsTheInverseOfTheProtectiveDistanceWithTsFromTheDeceleration_SR03) {
  const SsmParams p;
  for (const double a : {0.5, 2.0, 6.0}) {
    for (const double vh : {0.0, 0.3, 1.6, 2.0}) {
      const SsmTerms t{a, 0.05, 0.17};
      for (double sep = 0.0; sep < 3.0; sep += 0.037) {
        const double cap = ssm_speed_cap(sep, vh, t);
        if (cap > 0.0) {
          EXPECT_NEAR(oracle_sp(vh, cap, a, SsmParams{}), sep, 1e-9) << a << " " << vh << " " << sep;
        } else {
          EXPECT_GE(oracle_sp(vh, 0.0, a, SsmParams{}), sep - 1e-12);
        }
        EXPECT_NEAR(ssm_protective_distance(vh, cap, t), cap > 0.0 ? sep : ssm_protective_distance(vh, 0.0, t), 1e-9);
      }
    }
  }
  (void)p;
}

TEST(Ssm, StoppingTimeGrowsWithSpeed_SR03) {
  // Above 0.4 m/s a robot braking at 2 m/s^2 needs longer than the former fixed 0.2 s: S_p must
  // grow with v_h v / a, not v_h 0.2.
  const SsmTerms t{2.0, 0.05, 0.17};
  const double v = 1.0;
  const double vh = 1.6;
  EXPECT_NEAR(ssm_protective_distance(vh, v, t), vh * (0.05 + v / 2.0) + v * 0.05 + v * v / 4.0 + 0.17, 1e-12);
  EXPECT_GT(ssm_protective_distance(vh, v, t), vh * (0.05 + 0.2) + v * 0.05 + v * v / 4.0 + 0.17);
}

TEST(Ssm, DecelerationIsTheMostConservativeOfConfigTimeAndRobot_SR03) {
  SsmParams s;
  LimitParams l;
  s.a_stop_mps2 = 3.0;
  s.t_s_s = 0.5;  // 1 m/s in 0.5 s: 2 m/s^2
  l.max_tcp_speed_mps = 1.0;
  EXPECT_DOUBLE_EQ(ssm_deceleration(s, l, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(ssm_deceleration(s, l, 1.5), 1.5);
  EXPECT_DOUBLE_EQ(ssm_deceleration(s, l, 9.0), 2.0);
  s.t_s_s = 0.1;
  EXPECT_DOUBLE_EQ(ssm_deceleration(s, l, 0.0), 3.0);
}

TEST(Ssm, ConstantHumanSpeedFollowsIso13855_SR03) {
  const SsmParams p;
  EXPECT_DOUBLE_EQ(p.v_h_constant_mps, 1.6);
  EXPECT_DOUBLE_EQ(p.v_h_near_mps, 2.0);
  EXPECT_DOUBLE_EQ(p.v_h_near_distance_m, 0.5);
  EXPECT_DOUBLE_EQ(ssm_constant_human_speed(p, 0.49, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(ssm_constant_human_speed(p, 0.51, 0.0), 1.6);
  EXPECT_DOUBLE_EQ(ssm_constant_human_speed(p, 0.51, 0.05), 2.0);  // within the uncertainty of 0.5 m
}

TEST(Ssm, ClosestSegmentsAgreesWithAnIndependentSearch) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d a1(u(rng), u(rng), u(rng));
    Eigen::Vector3d b1(u(rng), u(rng), u(rng));
    const Eigen::Vector3d a2(u(rng), u(rng), u(rng));
    Eigen::Vector3d b2(u(rng), u(rng), u(rng));
    if (i % 5 == 0) b1 = a1;                   // a point
    if (i % 7 == 0) b2 = a2 + 0.5 * (b1 - a1);  // parallel
    const SegmentClosest c = closest_segments(a1, b1, a2, b2);
    const OraclePair o = oracle_segments(a1, b1, a2, b2);
    EXPECT_NEAR(c.distance_m, o.d, 1e-6) << i;
    EXPECT_NEAR((c.p - c.q).norm(), c.distance_m, 1e-12);
  }
}

TEST(Ssm, HumanPrimitivesNeverExceedTheirCapacityForAnyValidityPattern) {
  std::size_t worst = 0;
  for (std::uint32_t m = 0; m < (1U << kMaxJoints); ++m) worst = std::max(worst, human_primitive_count(m));
  EXPECT_EQ(worst, kMaxHumanPrimitives);
  EXPECT_EQ(human_primitive_count((1U << kMaxJoints) - 1U), kMaxJoints + kBones.size());  // joints + bones
  EXPECT_EQ(human_primitive_count(1U << J(JointId::kHead)), 1U);                          // a lone head
  // The worst case of one tick (README): tracked and unknown persons x primitives x robot
  // primitives + blobs x robot primitives, within the constraint set with the obstacles.
  EXPECT_EQ(kMaxSsmPairs, 2048U);
  EXPECT_EQ(kMaxSsmConstraints, 4096U);
  EXPECT_EQ(kMaxConstraints, kMaxObstacles + kMaxSsmConstraints);
}

// ---- the property test -------------------------------------------------------------------------

struct Scene {
  SupervisorParams p;
  RobotState robot;
  struct Human {
    std::array<Eigen::Vector3d, kMaxJoints> p0{};
    Eigen::Vector3d v{Eigen::Vector3d::Zero()};
    std::uint32_t valid{0};
  };
  std::vector<Human> humans;
};

Scene random_scene(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  Scene sc;
  SupervisorParams& p = sc.p;
  p = test_params();
  p.ssm.human_speed = u01(rng) < 0.5 ? HumanSpeedModel::kConstant : HumanSpeedModel::kMeasured;
  p.ssm.a_stop_mps2 = uni(0.8, 5.0);
  p.ssm.t_r_s = uni(0.02, 0.15);
  p.limits.max_tcp_speed_mps = uni(0.3, 1.5);
  p.ssm.t_s_s = p.limits.max_tcp_speed_mps / p.ssm.a_stop_mps2 * uni(1.0, 2.0);
  p.ssm.c_m = uni(0.0, 0.2);
  p.ssm.z_d_m = uni(0.0, 0.1);
  p.ssm.z_r_m = uni(0.0, 0.05);
  p.ssm.k_sigma = uni(1.0, 3.0);
  p.ssm.new_track_ns = 100 * kMs;
  p.strategy.replan_margin_m = p.ssm.c_m + p.ssm.z_d_m + p.ssm.z_r_m + 0.05;
  p.tracker.track_timeout_ns = 2 * kSec;
  p.tracker.joint_timeout_ns = kSec;
  // Robot: base at the origin, 1-4 links chained to the TCP, each end with its own velocity
  // and a random velocity map (the oracle uses the published ones, exactly as given).
  RobotState& r = sc.robot;
  r.stamp_ns = 0;
  r.tcp_pos_m = {uni(0.2, 0.6), uni(-0.4, 0.4), uni(0.3, 0.6)};
  r.tcp_vel_mps = {uni(-0.5, 0.5), uni(-0.5, 0.5), uni(-0.2, 0.2)};
  r.planned_vel_mps = {uni(-1.0, 1.0), uni(-1.0, 1.0), uni(-0.3, 0.3)};
  r.path_start_m = r.tcp_pos_m;
  r.path_target_m = from_eigen(to_eigen(r.tcp_pos_m) + to_eigen(r.planned_vel_mps));
  r.flags = kRobotVelocityCapable;
  r.stop_decel_mps2 = u01(rng) < 0.5 ? 0.0 : p.ssm.a_stop_mps2 * uni(1.0, 2.0);
  const int links = 1 + static_cast<int>(u01(rng) * 4.0);
  Eigen::Vector3d a(0.0, 0.0, 0.0);
  r.capsule_count = static_cast<std::uint32_t>(links);
  for (int k = 0; k < links; ++k) {
    const double f = static_cast<double>(k + 1) / links;
    const Eigen::Vector3d b = f * to_eigen(r.tcp_pos_m) + Eigen::Vector3d(0.0, 0.0, (1.0 - f) * 0.3);
    Capsule& c = r.capsules[static_cast<std::size_t>(k)];
    c.a_m = from_eigen(a);
    c.b_m = from_eigen(b);
    c.radius_m = uni(0.03, 0.08);
    c.vel_a_mps = {uni(-0.6, 0.6), uni(-0.6, 0.6), uni(-0.3, 0.3)};
    c.vel_b_mps = {uni(-0.6, 0.6), uni(-0.6, 0.6), uni(-0.3, 0.3)};
    for (double& m : c.map_a) m = uni(-1.0, 1.0);
    for (double& m : c.map_b) m = uni(-1.0, 1.0);
    c.flags = kCapsuleMapsValid;
    a = b;
  }
  // Humans: 1-3 persons translating at up to 1.5 m/s, 6-15 valid joints near the robot.
  const int persons = 1 + static_cast<int>(u01(rng) * 3.0);
  for (int k = 0; k < persons; ++k) {
    Scene::Human h;
    const Eigen::Vector3d c(uni(0.3, 1.3), uni(-0.9, 0.9), uni(0.2, 1.2));
    h.v = Eigen::Vector3d(uni(-1.5, 1.5), uni(-1.5, 1.5), uni(-0.3, 0.3));
    if (h.v.norm() > 1.5) h.v *= 1.5 / h.v.norm();
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      h.p0[j] = c + Eigen::Vector3d(uni(-0.3, 0.3), uni(-0.3, 0.3), uni(-0.4, 0.4));
      if (u01(rng) < 0.8 || j < 6) h.valid |= 1U << j;
    }
    sc.humans.push_back(h);
  }
  return sc;
}

double radius_of(BodyPart part, const SsmParams& s) {
  return part == BodyPart::kHead ? s.radius_head_m : part == BodyPart::kArm ? s.radius_arm_m : s.radius_body_m;
}

/// Every (bone or lone joint, robot capsule) pair at the truth: the command's speed of the
/// robot point towards the human point must fit S_p (or the command is a stop), and a robot
/// whose measured speed does not fit must be told to stop.
void check_against_oracle(const Scene& sc, const TickOutputs& out, double t_s, int iter) {
  const SsmParams& s = sc.p.ssm;
  SsmParams base = s;  // the oracle's Z_d is the configured figure: the truth has no estimation error
  const double a = std::min({s.a_stop_mps2, sc.p.limits.max_tcp_speed_mps / s.t_s_s,
                             sc.robot.stop_decel_mps2 > 0.0 ? sc.robot.stop_decel_mps2 : 1e9});
  constexpr double kTol = 2e-3;  // m: the tracker's residual on noise-free constant-velocity motion
  const bool stop = out.command.command == OverrideCommand::kStop;
  const Eigen::Vector3d v_cmd = stop ? Eigen::Vector3d::Zero() : to_eigen(out.command.tcp_vel_mps);
  for (const Scene::Human& h : sc.humans) {
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segs;
    std::vector<double> radii;
    // Each tracked joint and the body segments between them (SPEC §7).
    for (const Bone& b : kBones) {
      const std::uint32_t m = (1U << J(b.a)) | (1U << J(b.b));
      if ((h.valid & m) != m) continue;
      segs.emplace_back(h.p0[J(b.a)] + t_s * h.v, h.p0[J(b.b)] + t_s * h.v);
      radii.push_back(radius_of(b.part, s));
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      if ((h.valid & (1U << j)) == 0U) continue;
      segs.emplace_back(h.p0[j] + t_s * h.v, h.p0[j] + t_s * h.v);
      radii.push_back(radius_of(body_part_of(static_cast<JointId>(j)), s));
    }
    for (std::size_t i = 0; i < segs.size(); ++i) {
      for (std::uint32_t k = 0; k < sc.robot.capsule_count; ++k) {
        const Capsule& c = sc.robot.capsules[k];
        const OraclePair o = oracle_segments(segs[i].first, segs[i].second, to_eigen(c.a_m), to_eigen(c.b_m));
        const Eigen::Vector3d ph = segs[i].first + o.s * (segs[i].second - segs[i].first);
        const Eigen::Vector3d pr = to_eigen(c.a_m) + o.t * (to_eigen(c.b_m) - to_eigen(c.a_m));
        const double sep = o.d - radii[i] - c.radius_m;
        if (o.d < 1e-6) continue;  // contact: nothing but the stop is checked below
        const Eigen::Vector3d u = (ph - pr) / o.d;
        const Eigen::Matrix3d m = (1.0 - o.t) * mat(c.map_a) + o.t * mat(c.map_b);
        const Eigen::Vector3d w_cmd = m * v_cmd;
        const double closing_cmd = w_cmd.dot(u);
        const Eigen::Vector3d w_meas = (1.0 - o.t) * to_eigen(c.vel_a_mps) + o.t * to_eigen(c.vel_b_mps);
        const double v_meas = w_meas.dot(u);
        const double v_h = s.human_speed == HumanSpeedModel::kConstant
                               ? (sep < s.v_h_near_distance_m ? s.v_h_near_mps : s.v_h_constant_mps)
                               : std::max(0.0, -h.v.dot(u));
        // Both against the stop the robot really makes: braking along its path (its whole
        // speed sets T_s), not only its closing component.
        if (w_cmd.norm() > 1e-6) {
          EXPECT_GE(sep + kTol, oracle_sp_path(v_h, closing_cmd, w_cmd.norm(), a, base))
              << "iter " << iter << ": the command moves a robot point at " << w_cmd.norm() << " m/s (closing "
              << closing_cmd << " m/s) with " << sep << " m separation";
        }
        if (w_meas.norm() > 1e-3 && sep + kTol < oracle_sp_path(v_h, v_meas, w_meas.norm(), a, base)) {
          EXPECT_TRUE(stop) << "iter " << iter << ": measured " << w_meas.norm() << " m/s (closing " << v_meas
                            << " m/s) at " << sep << " m from a human point, S_p "
                            << oracle_sp_path(v_h, v_meas, w_meas.norm(), a, base) << ", yet no stop";
        }
      }
    }
  }
}

/// Camera and skeleton frames every 33 ms, captured 10 ms before they reach the loop.
struct Frames {
  std::uint64_t cam_seq{0};
  std::uint64_t sk_seq{0};
  std::int64_t last{-kSec};
  ObstacleFrame cam{};
  SkeletonFrame sk{};
  /// A frame pair due at `now`: headers filled, wired into `in`; returns its capture time, or -1.
  std::int64_t due(std::int64_t now, TickInputs& in) {
    if (now - last < 33 * kMs) return -1;
    last = now;
    const std::int64_t capture = now - 10 * kMs;
    cam = camera_frame(capture, ++cam_seq);
    sk = skeleton_frame(capture, ++sk_seq);
    in.camera = &cam;
    in.kinect = &sk;
    in.kinect_count = 1;
    return capture;
  }
};

TEST(SsmProperty, EveryRobotPointAgainstEveryHumanPointFitsSp_SR03) {
  std::mt19937_64 rng(20240913);
  int stops = 0;
  int capped = 0;
  for (int iter = 0; iter < 60; ++iter) {
    Scene sc = random_scene(rng);
    Supervisor sup;
    ASSERT_TRUE(sup.init(sc.p).ok()) << "iter " << iter;
    const std::int64_t t0 = 10 * kSec;
    TickOutputs out;
    std::uint64_t seq = 0;
    Frames fr;
    SkeletonFrame& sk = fr.sk;
    const std::int64_t end = t0 + 1200 * kMs;
    for (std::int64_t now = t0; now <= end; now += kMs) {
      TickInputs in;
      in.health = all_ok();
      const std::int64_t capture = fr.due(now, in);
      if (capture >= 0) {
        const double ts = static_cast<double>(capture - t0) * 1e-9;
        sk.count = static_cast<std::uint32_t>(sc.humans.size());
        for (std::size_t k = 0; k < sc.humans.size(); ++k) {
          Person& ps = sk.persons[k];
          ps.id = static_cast<std::uint32_t>(k + 1);
          for (std::size_t j = 0; j < kMaxJoints; ++j) {
            if ((sc.humans[k].valid & (1U << j)) == 0U) continue;
            const Eigen::Vector3d q = sc.humans[k].p0[j] + ts * sc.humans[k].v;
            ps.joints[j] = joint_at(q.x(), q.y(), q.z());
          }
        }
      }
      RobotState r = sc.robot;
      r.stamp_ns = now;
      r.seq = ++seq;
      in.robot = &r;
      out = sup.step(in, now);
    }
    ASSERT_NE(out.state.mode, SafetyMode::kProtectiveStop) << "iter " << iter << " reasons " << out.state.reasons;
    check_against_oracle(sc, out, static_cast<double>(end - t0) * 1e-9, iter);
    stops += out.command.command == OverrideCommand::kStop ? 1 : 0;
    capped += (out.state.reasons & kReasonSsmCap) != 0U ? 1 : 0;
  }
  // The scenes are close enough that SSM acts in many of them (the test would prove nothing if
  // every robot stood still or none were capped).
  EXPECT_GT(stops, 3);
  EXPECT_GT(capped, 3);
}

// ---- the measured speed binds too --------------------------------------------------------------

TEST(Ssm, MeasuredSpeedAboveTheCapIsAStopNotASlowerCommand_SR03) {
  SupervisorParams p = test_params();
  CellSim cell(p);
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[J(JointId::kTorso)] = joint_at(0.9, 0.0, 1.2);
  };
  cell.start();
  cell.run_for(200 * kMs);
  ASSERT_NE(cell.out.command.command, OverrideCommand::kStop);
  // The robot reports moving towards the person at 1 m/s, faster than any cap at 0.9 m.
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.tcp_vel_mps = {1.0, 0.0, 0.0};
  };
  cell.tick();
  EXPECT_EQ(cell.out.command.command, OverrideCommand::kStop);
  EXPECT_EQ(cell.out.command.speed_scale, 0.0);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonSsmSpeedStop));
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
  // Across the person at the same speed: the robot needs 0.5 s to stop, braking along its path,
  // in which the person (1.6 m/s) closes 0.8 m: S_p is 1.05 m > 0.75 m, a stop too.
  const double sep = 0.9 - p.ssm.radius_body_m;
  const double a = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
  ASSERT_LT(sep, oracle_sp_path(p.ssm.v_h_constant_mps, 0.0, 1.0, a, p.ssm));
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.tcp_vel_mps = {0.0, 1.0, 0.0};
  };
  cell.tick();
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonSsmSpeedStop));
  // Moving away slowly is no reason to stop (S_p at -0.3 m/s is 0.45 m).
  ASSERT_GT(sep, oracle_sp_path(p.ssm.v_h_constant_mps, -0.3, 0.3, a, p.ssm) + 0.1);
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.tcp_vel_mps = {-0.3, 0.0, 0.0};
  };
  cell.tick();
  EXPECT_FALSE(bits(cell.out.state.reasons, kReasonSsmSpeedStop));
  // Straight away at 1 m/s: the 0.3 m it retreats while reacting and braking do not make up for
  // the 0.88 m the person closes meanwhile (S_p 0.75 m): a stop.
  ASSERT_LT(sep, oracle_sp_path(p.ssm.v_h_constant_mps, -1.0, 1.0, a, p.ssm) + 1e-3);
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.tcp_vel_mps = {-1.0, 0.0, 0.0};
  };
  cell.tick();
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonSsmSpeedStop));
}

// ---- a protective stop brakes along the path (the stopping model) ------------------------------

/// Kinematic oracle, written from the motion and not from S_p: from this instant the robot point
/// at p moving with w brakes along its path at a (its velocity falls linearly to 0 in |w| / a,
/// keeping its direction), while the human surface may move at up to v_h in any direction from
/// h (the constant model's worst case). The least separation the human can reach before the
/// robot stands still (sampled over the stop; the reach grows and the robot decelerates, so it
/// is the last sample in practice).
double standstill_reach(const Eigen::Vector3d& p, const Eigen::Vector3d& w, const Eigen::Vector3d& h, double radius,
                        double v_h, double a) {
  const double v = w.norm();
  const double t_stop = v / a;
  double worst = (h - p).norm() - radius;
  for (int i = 1; i <= 400; ++i) {
    const double t = t_stop * static_cast<double>(i) / 400.0;
    const Eigen::Vector3d pr = v > 0.0 ? Eigen::Vector3d(p + w * t - 0.5 * a * t * t * (w / v)) : p;
    worst = std::min(worst, (h - pr).norm() - radius - v_h * t);
  }
  return worst;
}

/// One lone torso joint walking with the robot's cross motion, so the robot closes on it at
/// 0.3 m/s while moving at 0.95 m/s: the closing component is small, the speed is not.
struct ObliqueCell {
  SupervisorParams p;
  Eigen::Vector3d h0{1.6, 0.0, 1.2};
  Eigen::Vector3d h_vel{0.0, 0.9, 0.0};
  Eigen::Vector3d programme{0.3, 0.9, 0.0};  // the robot's path velocity (closing 0.3, across 0.9)
  Eigen::Vector3d pos{0.0, 0.0, 1.2};
  Eigen::Vector3d vel{0.3, 0.9, 0.0};
  Supervisor sup;
  std::int64_t t0{10 * kSec};
  std::uint64_t seq{0};
  Frames fr;

  ObliqueCell() {
    p = test_params();
    p.danger.rho_m = 0.1;  // SSM alone acts: no danger-signal strategy on a body far from rho
    p.strategy.escape_distance_m = 0.05;
    p.tracker.track_timeout_ns = 10 * kSec;
    EXPECT_TRUE(sup.init(p).ok());
  }
  [[nodiscard]] Eigen::Vector3d human(std::int64_t now) const {
    return h0 + static_cast<double>(now - t0) * 1e-9 * h_vel;
  }
  [[nodiscard]] double a() const { return std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s); }
  [[nodiscard]] double radius() const { return p.ssm.radius_body_m; }
  TickOutputs step(std::int64_t now) {
    TickInputs in;
    in.health = all_ok();
    const std::int64_t capture = fr.due(now, in);
    if (capture >= 0) {
      fr.sk.count = 1;
      fr.sk.persons[0] = Person{};
      fr.sk.persons[0].id = 1;
      const Eigen::Vector3d q = human(capture);
      fr.sk.persons[0].joints[J(JointId::kTorso)] = joint_at(q.x(), q.y(), q.z());
    }
    RobotState r;
    r.stamp_ns = now;
    r.seq = ++seq;
    r.tcp_pos_m = from_eigen(pos);
    r.tcp_vel_mps = from_eigen(vel);
    r.planned_vel_mps = from_eigen(programme);
    r.path_start_m = from_eigen(pos);
    r.path_target_m = from_eigen(pos + 2.0 * programme);
    r.flags = kRobotVelocityCapable;
    in.robot = &r;
    return sup.step(in, now);
  }
};

TEST(Ssm, AProtectiveStopBrakingAlongItsPathEndsOutsideCPlusZ_SR03) {
  // A robot that runs its programme whatever it is told and obeys only the protective stop (kStop):
  // the stop must come early enough that, braking along its path at a, it stands still before
  // the human (walking at the constant model's speed towards it) comes within C + Z_d + Z_r.
  // With T_s and B_s of the closing component alone (0.3 m/s) the stop came at ~0.55 m, and the
  // robot, 0.95 m/s fast, needed 0.475 s to stop: 0.76 m of human travel.
  ObliqueCell c;
  const double a = c.a();
  const double fixed = c.p.ssm.c_m + c.p.ssm.z_d_m + c.p.ssm.z_r_m;
  constexpr double kTol = 2e-3;  // m: the tracker's residual on noise-free constant-velocity motion
  std::int64_t now = c.t0;
  bool stopped = false;
  for (; now < c.t0 + 6 * kSec && !stopped; now += kMs) {
    const TickOutputs out = c.step(now);
    if (now - c.t0 < 300 * kMs) {
      continue;  // the tracker's start (the track is new: constant speed, no stop needed yet)
    }
    stopped = out.command.command == OverrideCommand::kStop;
    if (stopped) {
      EXPECT_TRUE(bits(out.state.reasons, kReasonSsmSpeedStop)) << "reasons " << out.state.reasons;
      EXPECT_EQ(out.state.reasons & 0xFFFFULL, 0U) << "a stream fault, not SSM: reasons " << out.state.reasons;
    }
    if (!stopped) {
      c.pos += c.vel * 1e-3;  // the programme runs on: a lower command is not obeyed
    }
  }
  ASSERT_TRUE(stopped) << "the robot was never stopped (it ran into the person)";
  const Eigen::Vector3d h = c.human(now - kMs);
  const double sep = (h - c.pos).norm() - c.radius();
  const double v_h = sep < c.p.ssm.v_h_near_distance_m ? c.p.ssm.v_h_near_mps : c.p.ssm.v_h_constant_mps;
  const double reach = standstill_reach(c.pos, c.vel, h, c.radius(), v_h, a);
  EXPECT_GE(reach + kTol, fixed) << "stop at separation " << sep << " m: at standstill the human can be at " << reach
                                 << " m (C + Z_d + Z_r " << fixed << " m)";
}

TEST(Ssm, EveryInstantOfAnObliqueApproachLeavesRoomForAStopAlongThePath_SR03) {
  // The same cell with a robot that obeys: it tracks the command within a (and brakes at a on a
  // stop). At every tick the kinematic oracle asks: were the robot stopped now, braking along its
  // path, would it stand still before the human could come within C + Z_d + Z_r? The cap and
  // the speed limit must keep the answer yes; and the robot must still make progress.
  ObliqueCell c;
  const double a = c.a();
  const double fixed = c.p.ssm.c_m + c.p.ssm.z_d_m + c.p.ssm.z_r_m;
  constexpr double kTol = 2e-3;
  double worst = 1e9;
  double worst_sep = 0.0;
  double min_sep = 1e9;
  int failing = 0;
  int limited = 0;
  const Eigen::Vector3d start = c.pos;
  for (std::int64_t now = c.t0; now < c.t0 + 4 * kSec; now += kMs) {
    const TickOutputs out = c.step(now);
    limited += bits(out.state.reasons, kReasonSsmCap) ? 1 : 0;
    Eigen::Vector3d desired = Eigen::Vector3d::Zero();
    if (out.command.command == OverrideCommand::kVelocity) {
      desired = to_eigen(out.command.tcp_vel_mps);
    } else if (out.command.command == OverrideCommand::kFollowPath) {
      desired = c.programme * out.command.speed_scale;
    }
    const Eigen::Vector3d dv = desired - c.vel;
    const double dv_max = a * 1e-3;
    c.vel = dv.norm() <= dv_max ? desired : Eigen::Vector3d(c.vel + dv * (dv_max / dv.norm()));
    c.pos += c.vel * 1e-3;
    if (now - c.t0 < 300 * kMs) {
      continue;
    }
    const Eigen::Vector3d h = c.human(now);
    const double sep = (h - c.pos).norm() - c.radius();
    min_sep = std::min(min_sep, sep);
    const double v_h = sep < c.p.ssm.v_h_near_distance_m ? c.p.ssm.v_h_near_mps : c.p.ssm.v_h_constant_mps;
    const double reach = standstill_reach(c.pos, c.vel, h, c.radius(), v_h, a);
    if (reach < worst) {
      worst = reach;
      worst_sep = sep;
    }
    failing += reach + kTol < fixed ? 1 : 0;
  }
  EXPECT_EQ(failing, 0) << "ticks where a stop along the path would end inside C + Z_d + Z_r; worst reach " << worst
                        << " m at separation " << worst_sep << " m (C + Z_d + Z_r " << fixed << " m)";
  // SSM had to act (the programme alone would close in to contact), and the robot still made
  // progress (not parked at the start).
  EXPECT_GT(limited, 1000);
  EXPECT_LT(min_sep, 1.3);
  EXPECT_GT((c.pos - start).norm(), 0.5);
}

namespace cap_oracle {
/// The closing speed S_p(v_h, braking along the path) allows a robot point moving straight at
/// the human at separation sep (the least a stop needs).
double oracle_cap(double sep, double v_h, const SupervisorParams& p) {
  const double a = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
  if (oracle_sp_path(v_h, 0.0, 0.0, a, p.ssm) > sep) return 0.0;
  double lo = 0.0;
  double hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double m = 0.5 * (lo + hi);
    (oracle_sp_path(v_h, m, m, a, p.ssm) <= sep ? lo : hi) = m;
  }
  return lo;
}
}  // namespace cap_oracle

TEST(Ssm, MeasuredModelHoldsANewJointToItsMeasuredSpeedWhenAboveTheConstant_SR03) {
  // Measured model: a new joint moves at the constant speed at least (ssm.new_track_ms), faster
  // when its measured velocity says so: a hand that enters the Kinect's view already thrusting at
  // 2.5 m/s, faster than ISO 13855's 2.0 m/s near figure. Oracle (from the truth): while the track
  // is new, the cap towards the hand never exceeds the closing speed S_p allows with the hand's
  // true 2.5 m/s at the true separation (for a robot point moving straight at the hand, the least
  // a stop braking along the path needs). The constant-only rule fails it.
  SupervisorParams p = test_params();
  p.ssm.human_speed = HumanSpeedModel::kMeasured;
  ASSERT_LT(p.ssm.v_h_near_mps, 2.5);
  CellSim cell(p);
  const double v_true = 2.5;
  const std::int64_t t_in = cell.now_ns + 300 * kMs;  // the hand enters the view, moving
  auto hand = [t_in, v_true](std::int64_t t) {
    return Eigen::Vector3d(2.4 - v_true * static_cast<double>(t - t_in) * 1e-9, 0.35, 1.2);
  };
  cell.kinect_scene = [hand, t_in](SkeletonFrame& f, std::int64_t t) {
    if (t < t_in) return;
    const Eigen::Vector3d q = hand(t);
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[J(JointId::kHandRight)] = joint_at(q.x(), q.y(), q.z());
  };
  cell.start();
  auto oracle_cap = [&](double sep) { return cap_oracle::oracle_cap(sep, v_true, p); };
  // A new joint's filter starts at rest (paper P(0)); its velocity estimate plus k sigma_v reaches
  // the truth ~200 ms (6 frames) in, so the check covers the rest of the new-track window (before
  // that only the constant speed stands in: core/README "Human speed").
  const std::int64_t from = t_in + 200 * kMs;
  ASSERT_LT(from + 50 * kMs, t_in + p.ssm.new_track_ns);
  int checked = 0;
  cell.run_for(t_in + p.ssm.new_track_ns + 100 * kMs - cell.now_ns, [&](const TickOutputs& o) {
    const std::int64_t t = cell.now_ns - kMs;  // the tick's time
    if (t < from || t >= t_in + p.ssm.new_track_ns) return;
    ASSERT_EQ(o.state.person_count, 1U);
    const double sep = (hand(t) - to_eigen(cell.robot.tcp_pos_m)).norm() - p.ssm.radius_arm_m;
    ++checked;
    EXPECT_LE(o.state.ssm_cap_mps, oracle_cap(sep) + 1e-6) << (t - t_in) / kMs << " ms after the hand came in, " << sep
                                                           << " m";
  });
  EXPECT_GT(checked, 50);
}

TEST(Ssm, AThrustTheGateRejectsHoldsTheRobotToWhereTheHandWasMeasured_SR03) {
  // A hand still 0.9 m from the TCP for 1 s, then thrust at it at 2.0 m/s (the constant model's
  // near speed) to 0.45 m: faster than the filter's motion model (here sigma_a = 0.5 m/s^2), so
  // the gate rejects its first frames and the filter holds the hand where it was until the
  // restart. Oracle (the scripted truth, both models): from the second gated frame on, the cap
  // never exceeds the closing speed S_p allows at the separation of the hand where the newest
  // frame measured it, with v_h = 1.6 m/s (constant model) or the hand's true speed (measured);
  // the first counts only by its displacement beyond the gate (the HIL thrust is the end-to-end
  // oracle for it: 16_hand_thrust_fast).
  for (const HumanSpeedModel model : {HumanSpeedModel::kConstant, HumanSpeedModel::kMeasured}) {
    SupervisorParams p = test_params();
    p.ssm.human_speed = model;
    p.tracker.sigma_accel_mps2 = 0.5;
    CellSim cell(p);
    cell.start();
    const Eigen::Vector3d tcp0 = to_eigen(cell.robot.tcp_pos_m);
    const std::int64_t t_go = cell.now_ns + kSec;
    const double v = 2.0;
    auto hand = [&](std::int64_t t) {
      const double s = std::clamp(v * static_cast<double>(t - t_go) * 1e-9, 0.0, 0.45);
      return Eigen::Vector3d(tcp0.x() + 0.9 - s, tcp0.y(), tcp0.z());
    };
    std::int64_t newest_capture = 0;
    cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t t) {
      f.count = 1;
      f.persons[0] = Person{};
      f.persons[0].joints[J(JointId::kTorso)] = joint_at(tcp0.x() + 1.4, tcp0.y(), tcp0.z());
      const Eigen::Vector3d h = hand(t);
      f.persons[0].joints[J(JointId::kHandRight)] = joint_at(h.x(), h.y(), h.z());
      newest_capture = t;
    };
    std::uint32_t gated_before = 0;
    bool gated_seen = false;
    std::int64_t first_gated_capture = 0;
    int checked = 0;
    cell.run_for(t_go - cell.now_ns + 600 * kMs, [&](const TickOutputs& o) {
      const std::int64_t t = cell.now_ns - kMs;  // the tick's time
      if (t < t_go) {
        gated_before = o.state.gated_total;
        return;
      }
      if (!gated_seen && o.state.gated_total > gated_before) {
        gated_seen = true;
        first_gated_capture = newest_capture;
      }
      if (!gated_seen || newest_capture < t_go) return;
      const double sep = (hand(newest_capture) - to_eigen(cell.robot.tcp_pos_m)).norm() - p.ssm.radius_arm_m;
      if (newest_capture == first_gated_capture) {
        // The first gated frame counts only by the part of its displacement beyond the gate (a
        // clean joint: what noise cannot explain), not in full (core/README "Gated measurements").
        return;
      }
      ++checked;
      // The human speed: ISO 13855's walking speed (constant model) or the truth (measured).
      const bool thrusting = newest_capture >= t_go && hand(newest_capture).x() > tcp0.x() + 0.45 + 1e-9;
      const double v_h = model == HumanSpeedModel::kConstant ? p.ssm.v_h_constant_mps : (thrusting ? v : 0.0);
      EXPECT_LE(o.state.ssm_cap_mps, cap_oracle::oracle_cap(sep, v_h, p) + 1e-6)
          << static_cast<int>(model) << ": " << (t - t_go) / kMs << " ms into the thrust, " << sep << " m";
    });
    ASSERT_TRUE(gated_seen) << "the thrust was not gated: the test shows nothing";
    EXPECT_GT(checked, 100) << static_cast<int>(model);
  }
}

TEST(Ssm, AJointThatKeepsProducingOutliersIsHeldOnlyToAProgressingDisplacement_SR03) {
  // A hand still 0.9 m from the TCP whose source puts it 0.4 m nearer for one frame in every six
  // (the depth extractor's joint jumps): its gated measurements are no evidence of motion one by
  // one, and holding the robot to each would stop it all the time. Then two gated frames that
  // progress (0.25 m, then 0.4 m nearer): that is a motion, and the robot is held to it. Oracle:
  // the geometry (S_p at the measured point's separation, v_h = 1.6 m/s).
  SupervisorParams p = test_params();
  CellSim cell(p);
  cell.start();
  const Eigen::Vector3d tcp0 = to_eigen(cell.robot.tcp_pos_m);
  const Eigen::Vector3d still = tcp0 + Eigen::Vector3d(0.9, 0.0, 0.0);
  const std::int64_t t_noisy = cell.now_ns + 200 * kMs;
  const std::int64_t t_motion = t_noisy + 2 * kSec;
  int frame = 0;
  std::int64_t last_outlier_capture = 0;
  std::int64_t motion_capture[2] = {0, 0};
  Eigen::Vector3d measured = still;
  cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[J(JointId::kTorso)] = joint_at(tcp0.x() + 1.4, tcp0.y(), tcp0.z());
    Eigen::Vector3d h = still;
    if (t >= t_motion && motion_capture[1] == 0) {
      const int i = motion_capture[0] == 0 ? 0 : 1;
      motion_capture[i] = t;
      h = still - Eigen::Vector3d(i == 0 ? 0.25 : 0.40, 0.0, 0.0);
    } else if (t >= t_noisy && t < t_motion - 100 * kMs && ++frame % 6 == 0) {
      h = still - Eigen::Vector3d(0.4, 0.0, 0.0);
      last_outlier_capture = t;
    }
    measured = h;
    f.persons[0].joints[J(JointId::kHandRight)] = joint_at(h.x(), h.y(), h.z());
  };
  int outliers_checked = 0;
  int held_checked = 0;
  double cap_before = 0.0;
  cell.run_for(t_motion - cell.now_ns + 200 * kMs, [&](const TickOutputs& o) {
    const std::int64_t t = cell.now_ns - kMs;
    const double sep_still = (still - to_eigen(cell.robot.tcp_pos_m)).norm() - p.ssm.radius_arm_m;
    const double sep_meas = (measured - to_eigen(cell.robot.tcp_pos_m)).norm() - p.ssm.radius_arm_m;
    if (t > t_noisy + kSec && t < t_motion - 100 * kMs && last_outlier_capture > 0 &&
        t >= last_outlier_capture + cell.sensor_latency_ns + kMs && t < last_outlier_capture + 33 * kMs) {
      // Inside an outlier frame, once its source is known to produce them: not held to it.
      ++outliers_checked;
      EXPECT_GT(o.state.ssm_cap_mps, cap_oracle::oracle_cap(sep_meas, p.ssm.v_h_near_mps, p) + 0.05)
          << "held to an outlier " << sep_meas << " m away; the hand is at " << sep_still << " m";
    }
    if (t < t_motion) cap_before = o.state.ssm_cap_mps;
    if (motion_capture[1] > 0 && t >= motion_capture[1] + cell.sensor_latency_ns + kMs &&
        t < motion_capture[1] + 33 * kMs) {
      ++held_checked;
      EXPECT_LE(o.state.ssm_cap_mps, cap_oracle::oracle_cap(sep_meas, p.ssm.v_h_constant_mps, p) + 1e-6)
          << "a progressing displacement not held: " << sep_meas << " m";
    }
  });
  EXPECT_GT(outliers_checked, 50);
  EXPECT_GT(held_checked, 10);
  EXPECT_GT(cap_before, 0.0);
}

TEST(Ssm, EachLinkPointMovesWithItsOwnVelocityNotTheTcps_SR03) {
  // The TCP stands still; a link of the robot sweeps its free end towards a hand at 1 m/s: a stop.
  SupervisorParams p = test_params();
  CellSim cell(p);
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = Person{};
    f.persons[0].joints[J(JointId::kHandLeft)] = joint_at(0.0, 0.9, 0.6);
  };
  cell.start();
  Eigen::Vector3d link_end_vel(0.0, 1.0, 0.0);
  Eigen::Vector3d planned(0.0, 0.0, 0.0);
  cell.tamper = [&](TickInputs& in) {
    if (in.robot == nullptr) return;
    RobotState& r = cell.robot;
    r.tcp_vel_mps = {};
    r.planned_vel_mps = from_eigen(planned);
    r.path_target_m = from_eigen(to_eigen(r.tcp_pos_m) + 2.0 * planned);
    r.capsule_count = 1;
    Capsule& c = r.capsules[0];
    c.a_m = {0.0, 0.0, 0.0};
    c.b_m = {0.0, 0.3, 0.6};
    c.radius_m = 0.05;
    c.vel_a_mps = {};
    c.vel_b_mps = from_eigen(link_end_vel);
    c.map_a = {};
    c.map_b = kIdentityMap;
    c.flags = kCapsuleMapsValid;
  };
  cell.tick();
  EXPECT_EQ(cell.out.command.command, OverrideCommand::kStop);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonSsmSpeedStop));
  // Standing still, the map bounds the command: a programme along +y moves the link's end
  // towards the hand (map_b = I) and is capped to what S_p allows at 0.49 m.
  link_end_vel.setZero();
  planned = {0.0, 0.8, 0.0};
  cell.run_for(5 * kMs);
  ASSERT_NE(cell.out.command.command, OverrideCommand::kStop);
  const double closing_link = cell.out.command.tcp_vel_mps.y;
  const double sep = 0.6 - 0.05 - p.ssm.radius_arm_m;
  const double a = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
  EXPECT_LT(closing_link, 0.8);  // capped below the programme's speed
  EXPECT_GE(sep, oracle_sp(p.ssm.v_h_near_mps, std::max(0.0, closing_link), a, p.ssm));
  // Along -y the link's end moves away; no closing cap, but its speed sets the stopping time in
  // which the hand closes (2 m/s): the speed is limited so that a stop along the path still fits.
  planned = {0.0, -0.8, 0.0};
  cell.run_for(5 * kMs);
  const double away = -cell.out.command.tcp_vel_mps.y;
  EXPECT_GT(away, 0.02);
  EXPECT_LT(away, 0.8);
  EXPECT_GE(sep, oracle_sp_path(p.ssm.v_h_near_mps, 0.0, away, a, p.ssm));
}

// ---- unknown is human (SPEC §7) ----------------------------------------------------------------

/// A full-body person at (x, y) at the TCP's height.
Person body_at(double x, double y, std::uint32_t id, float conf = 0.9F) {
  Person p;
  p.id = id;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    p.joints[j] = joint_at(x + 0.02 * static_cast<double>(j % 3), y + 0.02 * static_cast<double>(j % 5), 1.2, conf);
  }
  return p;
}

TEST(UnknownIsHuman, APersonBeyondTheTrackersCapacityIsAHumanOfUnknownSpeed_SR03) {
  SupervisorParams p = test_params();
  p.ssm.human_speed = HumanSpeedModel::kMeasured;
  CellSim cell(p);
  // Four people far away fill the tracker; a fifth stands in front of the robot.
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t t) {
    f.count = 4;
    for (std::uint32_t k = 0; k < 4; ++k) f.persons[k] = body_at(3.0, -3.0 + 2.0 * k, k + 1);
    if (t > 10 * kSec + 300 * kMs) f.persons[3] = body_at(0.6, 0.0, 9);  // id 9 finds no free track
  };
  cell.start();
  cell.run_for(400 * kMs);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonUnknownHuman));
  EXPECT_GE(cell.sup.counters().unknown_persons, 1U);
  // It is an SSM human at the constant speed: the robot may not close on it (0.6 m ahead).
  EXPECT_LE(cell.out.command.tcp_vel_mps.x, 0.0 + 1e-9);
}

TEST(UnknownIsHuman, ASkeletonWithEveryJointBelowTheConfidenceFloorIsStillHuman_SR03) {
  CellSim cell;
  cell.kinect_scene = [](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = body_at(0.55, 0.0, 3, 0.05F);  // under tracker.min_confidence (0.2)
  };
  cell.start();
  cell.run_for(100 * kMs);
  EXPECT_EQ(cell.out.state.person_count, 0U);  // not a track
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonUnknownHuman));
  EXPECT_LE(cell.out.command.tcp_vel_mps.x, 1e-9);
}

TEST(UnknownIsHuman, ATruncatedSkeletonFrameTurnsUnexplainedBlobsHuman_SR03) {
  CellSim cell;
  bool truncated = false;
  cell.kinect_scene = [&truncated](SkeletonFrame& f, std::int64_t) {
    if (truncated) f.flags |= kSkeletonTruncated;
  };
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.6, 0.25, 0.2, 0.2);  // beside the path
  };
  cell.start();
  cell.run_for(100 * kMs);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kAvoidObstacle);  // a box, non-human
  truncated = true;
  cell.run_for(100 * kMs);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonUnknownHuman));
  EXPECT_NE(cell.out.state.mode, SafetyMode::kAvoidObstacle);  // never a non-human obstacle now
  EXPECT_TRUE(cell.out.state.mode == SafetyMode::kSsmReduced || cell.out.state.mode == SafetyMode::kHold)
      << static_cast<int>(cell.out.state.mode);
}

TEST(UnknownIsHuman, APersonLostNearTheRobotLatchesAtTheJointTimeout_SR03) {
  SupervisorParams p = test_params();
  CellSim cell(p);
  bool person = true;
  cell.kinect_scene = [&person](SkeletonFrame& f, std::int64_t) {
    if (!person) return;
    f.count = 1;
    f.persons[0] = body_at(1.6, 0.8, 4);  // 1.8 m away: beyond rho, within rho + S_p(v_max)
  };
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.6, 0.5, 0.2, 0.2);  // something the camera still sees within rho
  };
  cell.start();
  cell.run_for(100 * kMs);
  person = false;
  const std::int64_t lost = cell.sk_frame.stamp_ns;
  const std::int64_t latched = cell.run_until(kSec, [](const TickOutputs& o) {
    return (o.state.reasons & kReasonTrackLostInZone) != 0U;
  });
  ASSERT_GE(latched, 0);
  // At the joint timeout (the last frame's capture + joint_timeout_ms), not at the track timeout.
  EXPECT_LE(latched - lost, p.tracker.joint_timeout_ns + 2 * kMs);
  EXPECT_LT(latched - lost, p.tracker.track_timeout_ns);
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kHold);
}

// ---- unknown is human: a tracked person's unseen hand (SPEC §7) -------------------------------
// The oracle is the rule as core/README states it, from ISO 13857 / ISO 13855 (an arm reaches
// 850 mm from its shoulder joint) and 95th-percentile adult dimensions: a hand the Kinect does not
// see now is within 0.85 m (planar) of that side's shoulder, elbow or wrist, 1.30 m of the head,
// neck, torso or the other shoulder, 1.50 m of a hip; only when none of those is tracked, 1.70 m
// of the other elbow, 2.15 m of the other wrist or hand, 2.05 m of a knee. Each reach grows by
// k sigma of the joint's position and the near speed (2 m/s) over the camera frame's age. A camera
// blob holding no joint and within that reach is taken for the hand; beyond it, a thing.

/// A person of whom the Kinect reports only `joints` (the rest outside its view).
Person partial_person(std::uint32_t id, std::initializer_list<std::pair<JointId, Eigen::Vector3d>> joints,
                      float conf = 0.9F) {
  Person p;
  p.id = id;
  for (const auto& [j, at] : joints) p.joints[J(j)] = joint_at(at.x(), at.y(), at.z(), conf);
  return p;
}

/// Planar distance from (x, y) to an axis-aligned box of centre c and size l x w (the oracle's
/// own: the gap along each axis).
double planar_gap(double x, double y, double cx, double cy, double l, double w) {
  const double dx = std::max(0.0, std::abs(x - cx) - 0.5 * l);
  const double dy = std::max(0.0, std::abs(y - cy) - 0.5 * w);
  return std::hypot(dx, dy);
}

/// The robot (a point TCP from the origin towards +x) meets a 0.1 m blob at (0.55, 0); the
/// Kinect reports `person` (or nobody) in every frame. What the supervisor did at any tick.
struct BlobRun {
  bool avoided_as_thing{false};
  bool unknown_human{false};
};
BlobRun blob_ahead(const std::optional<Person>& person, const SupervisorParams& p = test_params(),
                   std::int64_t sensor_latency_ns = 10 * kMs) {
  CellSim cell(p);
  cell.sensor_latency_ns = sensor_latency_ns;
  cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t) {
    if (!person) return;
    f.count = 1;
    f.persons[0] = *person;
  };
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.55, 0.0, 0.1, 0.1);
  };
  cell.start();
  BlobRun r;
  cell.run_for(200 * kMs, [&](const TickOutputs& o) {
    r.avoided_as_thing = r.avoided_as_thing || o.state.mode == SafetyMode::kAvoidObstacle;
    r.unknown_human = r.unknown_human || bits(o.state.reasons, kReasonUnknownHuman);
  });
  return r;
}

TEST(UnknownIsHuman, ABlobWithinReachOfAnUntrackedHandIsThatHandNotAThing_SR03) {
  // Control: nobody tracked, the blob is a thing (non-human avoidance).
  const BlobRun nobody = blob_ahead(std::nullopt);
  EXPECT_TRUE(nobody.avoided_as_thing);
  EXPECT_FALSE(nobody.unknown_human);
  // Only the head tracked, 1.10 m (planar) from the blob: within the 1.30 m reach of either hand.
  const Eigen::Vector3d head(1.3, 0.9, 1.6);
  ASSERT_NEAR(planar_gap(head.x(), head.y(), 0.55, 0.0, 0.1, 0.1), std::hypot(0.7, 0.85), 1e-12);
  const BlobRun head_only = blob_ahead(partial_person(5, {{JointId::kHead, head}}));
  EXPECT_FALSE(head_only.avoided_as_thing);
  EXPECT_TRUE(head_only.unknown_human);
  // The same person with both hands seen elsewhere: the blob is not a hand of theirs.
  const BlobRun hands_known = blob_ahead(partial_person(
      5, {{JointId::kHead, head}, {JointId::kHandLeft, {1.3, 0.7, 1.0}}, {JointId::kHandRight, {1.3, 1.1, 1.0}}}));
  EXPECT_TRUE(hands_known.avoided_as_thing);
  EXPECT_FALSE(hands_known.unknown_human);
  // One hand seen, the other not: the blob may be the other one.
  const BlobRun one_hand = blob_ahead(partial_person(5, {{JointId::kHead, head}, {JointId::kHandLeft, {1.3, 0.7, 1.0}}}));
  EXPECT_FALSE(one_hand.avoided_as_thing);
  EXPECT_TRUE(one_hand.unknown_human);
}

TEST(UnknownIsHuman, TheUnseenHandsReachIsMeasuredFromEachTrackedJoint_SR03) {
  // k = 0 and the camera frame's age at most 43 ms (33 ms frames + 10 ms latency): the margin is
  // at most 2 m/s x 43 ms = 0.086 m. Within: reach - 0.02 (human at every tick); beyond: reach +
  // 0.086 + 0.02 (a thing at every tick). Along +y (planar gap = dy) and along the diagonal.
  SupervisorParams p = test_params();
  p.ssm.k_sigma = 0.0;
  const double margin = p.ssm.v_h_near_mps * 0.043;
  struct Case {
    JointId joint;
    double reach_m;
  };
  const double bx = 0.55;
  const double edge = 0.05;  // the blob's half width
  // The left hand seen far away, so only the right hand is unseen (the right side's own joints
  // reach 0.85 m; the left hand, a fallback origin, is not used while a primary one is tracked).
  for (const Case c : {Case{JointId::kHead, 1.30}, Case{JointId::kNeck, 1.30}, Case{JointId::kTorso, 1.30},
                       Case{JointId::kShoulderLeft, 1.30}, Case{JointId::kShoulderRight, 0.85},
                       Case{JointId::kElbowRight, 0.85}, Case{JointId::kWristRight, 0.85},
                       Case{JointId::kHipLeft, 1.50}, Case{JointId::kHipRight, 1.50}}) {
    for (const bool diagonal : {false, true}) {
      for (const double gap : {c.reach_m - 0.02, c.reach_m + margin + 0.02}) {
        const double d = diagonal ? gap / std::sqrt(2.0) : gap;
        const Eigen::Vector3d at(diagonal ? bx + edge + d : bx, edge + d, 1.4);
        ASSERT_NEAR(planar_gap(at.x(), at.y(), bx, 0.0, 0.1, 0.1), gap, 1e-12);
        const BlobRun r =
            blob_ahead(partial_person(5, {{c.joint, at}, {JointId::kHandLeft, {bx + 2.5, 2.5, 1.0}}}), p);
        const bool within = gap < c.reach_m;
        EXPECT_EQ(r.unknown_human, within) << static_cast<int>(c.joint) << " at " << gap << (diagonal ? " diag" : "");
        EXPECT_EQ(r.avoided_as_thing, !within) << static_cast<int>(c.joint) << " at " << gap << (diagonal ? " diag" : "");
      }
    }
  }
  // Fallback origins, when the Kinect sees only the other arm or a knee: the left elbow 1.70 m,
  // the left wrist or hand 2.15 m, a knee 2.05 m.
  for (const Case c : {Case{JointId::kElbowLeft, 1.70}, Case{JointId::kWristLeft, 2.15},
                       Case{JointId::kHandLeft, 2.15}, Case{JointId::kKneeLeft, 2.05}}) {
    for (const double gap : {c.reach_m - 0.02, c.reach_m + margin + 0.02}) {
      const BlobRun r = blob_ahead(partial_person(5, {{c.joint, {bx, edge + gap, 1.0}}}), p);
      EXPECT_EQ(r.unknown_human, gap < c.reach_m) << static_cast<int>(c.joint) << " at " << gap;
    }
  }
  // The left elbow is no origin for the right hand while the head is tracked 1.40 m away.
  const BlobRun both = blob_ahead(
      partial_person(5, {{JointId::kHead, {bx, edge + 1.40, 1.6}}, {JointId::kElbowLeft, {bx, edge + 1.0, 1.2}},
                         {JointId::kHandLeft, {bx + 2.5, 2.5, 1.0}}}),
      p);
  EXPECT_FALSE(both.unknown_human);
}

TEST(UnknownIsHuman, TheReachGrowsWithTheCameraFramesAge_SR03) {
  // The head 1.30 + 0.10 m from the blob: beyond the reach with fresh frames (1 ms latency:
  // margin <= 2 m/s x 34 ms = 0.068 m), within it with old ones (60 ms latency, still inside the
  // streams' 100 ms max age: margin >= 2 m/s x 60 ms = 0.12 m).
  SupervisorParams p = test_params();
  p.ssm.k_sigma = 0.0;
  const Person person = partial_person(5, {{JointId::kHead, {0.55, 0.05 + 1.40, 1.6}}});
  EXPECT_FALSE(blob_ahead(person, p, 1 * kMs).unknown_human);
  EXPECT_TRUE(blob_ahead(person, p, 60 * kMs).unknown_human);
}

TEST(UnknownIsHuman, AHandTheTrackerOnlyPredictsIsNotSeen_SR03) {
  // Head and right hand reported; the hand (0.30 m beside the blob) leaves the Kinect's view.
  // The tracker coasts it until tracker.joint_timeout_ms, but from the Kinect stream's max age
  // after its last capture it counts as unseen, and the blob may be it.
  const SupervisorParams p = test_params();
  CellSim cell(p);
  bool hand = true;
  cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = partial_person(5, {{JointId::kHead, {1.3, 0.9, 1.6}}, {JointId::kHandLeft, {0.55, 1.4, 1.0}}});
    if (hand) f.persons[0].joints[J(JointId::kHandRight)] = joint_at(0.55, 0.40, 1.0);
  };
  cell.camera_scene = [](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(0.55, 0.0, 0.1, 0.1);
  };
  cell.start();
  cell.run_for(100 * kMs, [](const TickOutputs& o) { EXPECT_FALSE(bits(o.state.reasons, kReasonUnknownHuman)); });
  hand = false;
  const std::int64_t last_capture = cell.sk_frame.stamp_ns;
  const std::int64_t human = cell.run_until(kSec, [](const TickOutputs& o) { return bits(o.state.reasons, kReasonUnknownHuman); });
  ASSERT_GE(human, 0);
  EXPECT_GT(human - last_capture, p.streams[1].max_age_ns);
  EXPECT_LE(human - last_capture, p.streams[1].max_age_ns + 2 * kMs);
  EXPECT_LT(human - last_capture, p.tracker.joint_timeout_ns);  // while the track still holds the hand
}

TEST(UnknownIsHuman, APersonOfUnknownSpeedHasNoSeenHands_SR03) {
  // Every joint below the confidence floor (a person of unknown speed), hands included, 1.10 m
  // from the blob: its reported hands are not measurements, so the blob may be either hand. The
  // same person at full confidence, hands 0.9 m from the blob: a thing.
  const auto person = [](float conf) {
    return partial_person(6, {{JointId::kHead, {1.3, 0.9, 1.6}}, {JointId::kHandLeft, {1.3, 0.7, 1.0}},
                              {JointId::kHandRight, {1.3, 1.1, 1.0}}}, conf);
  };
  const BlobRun low = blob_ahead(person(0.05F));
  EXPECT_TRUE(low.unknown_human);
  EXPECT_FALSE(low.avoided_as_thing);
  const BlobRun high = blob_ahead(person(0.9F));
  EXPECT_FALSE(high.unknown_human);
  EXPECT_TRUE(high.avoided_as_thing);
}

TEST(UnknownIsHuman, TheRobotClosesOnAnUnseenHandOnlyAsSpAtTheConstantSpeedAllows_SR03) {
  // Judged from the geometry: at every tick, the robot's applied velocity against the blob's
  // footprint (a prism: the camera sees no heights) meets S_p with ISO 13855's speeds (2.0 m/s
  // closer than 0.5 m, else 1.6 m/s), the frame's age at that speed added to Z_d.
  // The blob 1.0 m ahead of the robot's start (the cap binds at the command's speed: closer, a
  // 0.5 m/s programme would not start), the head 1.10 m from it (within 1.30 m), beyond rho of the path.
  const SupervisorParams p = test_params();
  CellSim cell(p);
  cell.plant.target = {2.0, 0.0, 1.2};
  const Eigen::Vector3d head(1.8, 0.9, 1.6);
  cell.kinect_scene = [&](SkeletonFrame& f, std::int64_t) {
    f.count = 1;
    f.persons[0] = partial_person(5, {{JointId::kHead, head}});
  };
  const double cx = 1.05;
  const double cy = 0.0;
  cell.camera_scene = [&](ObstacleFrame& f, std::int64_t) {
    f.count = 1;
    f.obstacles[0] = obstacle_at(cx, cy, 0.1, 0.1);
  };
  cell.start();
  const double a = std::min(p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps / p.ssm.t_s_s);
  int checked = 0;
  double closest = 1e9;
  for (int i = 0; i < 1500; ++i) {
    // At the decision instant: where the TCP was, the velocity it was given, the camera frame's
    // age (its capture, sensor_latency before it arrived, possibly at this very tick).
    const Eigen::Vector3d tcp = cell.plant.pos;
    const std::int64_t t_tick = cell.now_ns;
    cell.tick();
    const double age_s = static_cast<double>(t_tick - (cell.last_frame_ns - cell.sensor_latency_ns)) * 1e-9;
    const Eigen::Vector3d v = cell.plant.vel;
    const double sep = planar_gap(tcp.x(), tcp.y(), cx, cy, 0.1, 0.1);
    closest = std::min(closest, sep);
    const double speed = v.norm();
    if (speed < 1e-9) continue;
    // The closing direction: from the TCP to the box's nearest point (planar).
    const Eigen::Vector2d q(std::clamp(tcp.x(), cx - 0.05, cx + 0.05), std::clamp(tcp.y(), cy - 0.05, cy + 0.05));
    const Eigen::Vector2d d = q - Eigen::Vector2d(tcp.x(), tcp.y());
    ASSERT_GT(d.norm(), 0.0) << i;
    const double v_c = Eigen::Vector2d(v.x(), v.y()).dot(d.normalized());
    const double v_h = sep < 0.5 ? 2.0 : 1.6;
    SsmParams s = p.ssm;
    s.z_d_m += v_h * age_s;
    EXPECT_GE(sep, oracle_sp_path(v_h, v_c, speed, a, s) - 1e-6) << "tick " << i << ": " << speed << " m/s, closing "
                                                                << v_c << " at " << sep << " m";
    ++checked;
  }
  ASSERT_NEAR(planar_gap(head.x(), head.y(), cx, cy, 0.1, 0.1), std::hypot(0.7, 0.85), 1e-12);
  EXPECT_GT(checked, 50);        // it moved (the oracle was applied)
  EXPECT_LT(closest, 0.9);       // and closed in (not stopped at the blob's first sight)
  EXPECT_GT(closest, p.ssm.c_m);  // never inside C
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonUnknownHuman));
}

// ---- stamps and time (run under UBSan in the ASan+UBSan preset) --------------------------------

TEST(Stamps, StampsAtOrBelowZeroAreInvalid_SR01) {
  for (const std::int64_t bad : {std::int64_t{0}, std::int64_t{-1}, std::numeric_limits<std::int64_t>::min()}) {
    CellSim cell;
    cell.start();
    cell.tamper = [&](TickInputs& in) {
      cell.cam_frame = camera_frame(bad, cell.cam_seq + 1);
      in.camera = &cell.cam_frame;
    };
    cell.tick();
    EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop) << bad;
    EXPECT_TRUE(bits(cell.out.state.reasons, stream_reason(StreamId::kCamera, StreamHealth::kInvalid))) << bad;
  }
}

TEST(Stamps, RecordsOlderThanTheirStreamsMaxAgeAreNotUsed_SR01) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  cell.start();
  // The camera pauses (stale after its max age), then resumes with frames already older than
  // watchdog.camera.max_age_ms on arrival: they must not make the stream fresh again.
  cell.camera_on = false;
  cell.run_for(p.streams[0].max_age_ns + 20 * kMs);
  ASSERT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop);
  cell.camera_on = true;
  cell.sensor_latency_ns = p.streams[0].max_age_ns + 15 * kMs;
  bool flagged = false;
  cell.run_for(500 * kMs, [&](const TickOutputs& o) {
    EXPECT_EQ(o.state.mode, SafetyMode::kProtectiveStop);
    flagged = flagged || bits(o.state.reasons, kReasonStaleRecord);
  });
  EXPECT_TRUE(bits(cell.out.state.reasons, stream_reason(StreamId::kCamera, StreamHealth::kStale)));
  EXPECT_TRUE(flagged);
  EXPECT_GT(cell.sup.counters().stale_records, 10U);
  // Fresh frames again: recovery.
  cell.sensor_latency_ns = 10 * kMs;
  cell.run_until(2 * kSec, [](const TickOutputs& o) { return o.state.mode != SafetyMode::kProtectiveStop; });
  EXPECT_NE(cell.out.state.mode, SafetyMode::kProtectiveStop);
}

TEST(Stamps, ExtremeStampsAndTickTimesNeverOverflow_SR01) {
  // Every combination of extreme tick times and capture stamps: no undefined behaviour (the
  // ASan+UBSan build traps signed overflow), finite outputs, a protective stop.
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const std::array<std::int64_t, 7> values{kMin, kMin + 1, -1, 0, 1, kMax - 1, kMax};
  for (const std::int64_t now : values) {
    for (const std::int64_t stamp : values) {
      Supervisor sup;
      ASSERT_TRUE(sup.init(test_params()).ok());
      ObstacleFrame cam = camera_frame(stamp, 1);
      SkeletonFrame sk = skeleton_frame(stamp, 1);
      sk.count = 1;
      sk.persons[0] = body_at(0.5, 0.0, 1);
      RobotState r = robot_at({0, 0, 1.2}, {1, 0, 1.2}, 0.5, stamp, 1);
      TickInputs in;
      in.health = all_ok();
      in.camera = &cam;
      in.kinect = &sk;
      in.kinect_count = 1;
      in.robot = &r;
      for (int k = 0; k < 3; ++k) {
        const TickOutputs o = sup.step(in, now);
        EXPECT_TRUE(is_finite(o.command.tcp_vel_mps));
        EXPECT_TRUE(std::isfinite(o.command.speed_scale));
        if (stamp <= 0 || now <= 0) {
          EXPECT_EQ(o.state.mode, SafetyMode::kProtectiveStop) << now << " " << stamp;
        }
        in.camera = nullptr;
        in.kinect = nullptr;
        in.kinect_count = 0;
        in.robot = nullptr;
      }
    }
  }
}

TEST(Stamps, SaturatingArithmetic) {
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(sat_sub_ns(kMax, -1), kMax);
  EXPECT_EQ(sat_sub_ns(kMin, 1), kMin);
  EXPECT_EQ(sat_sub_ns(0, kMin), kMax);
  EXPECT_EQ(sat_add_ns(kMax, 1), kMax);
  EXPECT_EQ(sat_add_ns(kMin, -1), kMin);
  EXPECT_EQ(sat_sub_ns(5, 3), 2);
  EXPECT_EQ(sat_add_ns(-5, 3), -2);
}

// ---- the robot's stop deceleration (convention 2) ------------------------------------------------

TEST(Ssm, ARobotPublishingLessBrakingThanConfiguredIsAFault_SR03) {
  const SupervisorParams p = test_params();
  CellSim cell(p);
  cell.start();
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.stop_decel_mps2 = 0.5 * p.ssm.a_stop_mps2;
  };
  cell.tick();
  EXPECT_EQ(cell.out.state.mode, SafetyMode::kProtectiveStop);
  EXPECT_TRUE(bits(cell.out.state.reasons, kReasonRobotStopDecel));
  cell.tamper = [&](TickInputs& in) {
    if (in.robot != nullptr) cell.robot.stop_decel_mps2 = 2.0 * p.ssm.a_stop_mps2;
  };
  cell.run_for(50 * kMs);
  EXPECT_FALSE(bits(cell.out.state.reasons, kReasonRobotStopDecel));
}

}  // namespace
