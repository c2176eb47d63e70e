// build_ssm(): ISO/TS 15066 speed and separation monitoring on every human point against every
// robot point (SPEC §7, SR-03). One linear constraint per pair on the commanded TCP velocity V:
// the pair's robot point moves with M V (M its velocity map), so its speed towards the human
// point is (M^T u) . V, which must stay within the pair's cap. A protective stop brakes along the
// path, so S_p grows with the point's whole speed too (T_s = v / a, ssm.hpp): the cap is taken at
// a bound of that speed over the command's life, and where even motion across the human does not
// fit at that bound, a limit on the command's speed (SsmSummary::speed_limit_mps) takes over.
#include <algorithm>
#include <cmath>

#include "cellguard/core/geometry.hpp"
#include "cellguard/core/ssm.hpp"
#include "decide.hpp"

namespace cellguard::core::detail {

namespace {

/// Robot closing speeds at or below this count as not closing (numerical noise of a standstill).
constexpr double kClosingEpsMps = 1e-3;

struct PairContext {
  const TickView& tv;
  const SupervisorParams& p;
  const Eigen::Vector3d& v_proposed;  ///< the winning proposal's velocity, before the constraints
  double v_command_bound;  ///< the most the TCP command may be (|proposal|, |programme|): constraints only shorten it
  ConstraintSet& set;
  SsmSummary& sum;
};

/// The velocity-map row combination, measured velocity and map gain bound of the robot point at
/// fraction t (the gain of a convex combination is at most the combination of the gains).
struct RobotPoint3 {
  Eigen::Matrix3d map;
  Eigen::Vector3d vel;
  double gain;
};
RobotPoint3 robot_point_motion(const RobotPrimitive& r, double t) noexcept {
  return {(1.0 - t) * r.map_a + t * r.map_b, (1.0 - t) * r.vel_a + t * r.vel_b,
          (1.0 - t) * r.map_gain_a + t * r.map_gain_b};
}

/// The largest speed of w towards a human point whose direction is u within the angle whose sine
/// is sin_d (the points' position uncertainty over their distance): w . u cos d + |w_t| sin d.
double worst_closing(const Eigen::Vector3d& w, const Eigen::Vector3d& u, double sin_d) noexcept {
  const double along = w.dot(u);
  const double tangential = (w - along * u).norm();
  const double cos_d = std::sqrt(std::max(0.0, 1.0 - sin_d * sin_d));
  return along * cos_d + tangential * sin_d;
}

/// One (human point, robot point) pair: separation sep along u (robot -> human), the human's
/// closing speed v_h, the pair's C + Z_d + Z_r, the sine of u's angular uncertainty, the robot
/// point's motion.
void add_pair(PairContext& c, double sep, const Eigen::Vector3d& u, double v_h, double fixed_m, double sin_d,
              const RobotPoint3& rp) noexcept {
  const SsmParams& s = c.p.ssm;
  const SsmTerms terms{c.tv.a_stop_mps2, s.t_r_s, fixed_m};
  c.sum.any_pair = true;
  // Measured robot speed towards the human point, at the worst direction u may have, and its
  // whole speed (a protective stop brakes along the path: T_s = speed / a).
  const double closing = worst_closing(rp.vel, u, sin_d);
  const double speed = rp.vel.norm();
  const double cap_now = ssm_speed_cap(sep, v_h, terms);
  if (sep < c.sum.min_separation_m) {
    c.sum.min_separation_m = sep;
    c.sum.cap_at_min_mps = cap_now;
  }
  if (sep < fixed_m) {
    c.sum.distance_stop = true;  // below C + Z_d + Z_r: stand still (SPEC §7)
  }
  if (speed > kClosingEpsMps && ssm_protective_distance(v_h, closing, speed, terms) > sep) {
    // S < S_p(measured speed): a lower command the robot needs time to reach is not enough.
    c.sum.speed_stop = true;
  }
  // A command holds for up to T_r (until the next one arrives or the robot's deadline stops
  // it): cap it for the separation the pair may close to by then, so that S >= S_p holds at
  // every instant it is in force, not only at the tick that computed it. Over that time the
  // point's speed stays between the measured one and the command's (the robot ramps from one
  // to the other), so the larger of the two bounds it.
  const double v_bound = std::max(speed, rp.gain * c.v_command_bound);
  const SsmMotionLimit lim =
      ssm_motion_limit(sep - (std::max(closing, 0.0) + v_h) * s.t_r_s, v_h, v_bound, terms);
  if (lim.speed_mps < v_bound) {
    // The point must be slower than the bound: so must the TCP command (|M V| <= gain |V|).
    const double tcp_limit = rp.gain > 1e-9 ? lim.speed_mps / rp.gain : kNoSpeedLimitMps;
    c.sum.speed_limit_mps = std::min(c.sum.speed_limit_mps, tcp_limit);
  }
  const double cap_cmd = lim.closing_mps;
  const double v_max = c.p.limits.max_tcp_speed_mps * (1.0 + 1e-9);
  const Eigen::Vector3d n = rp.map.transpose() * u;
  if (cap_cmd < n.norm() * v_max && !c.set.add_scaled(n, cap_cmd)) {
    c.sum.reasons |= kReasonCapacity;
  }
  // u is only known to within an angle: the proposal's motion across u may be motion towards
  // the true human point. The normal tilted by that angle towards the proposal's tangential
  // motion bounds it too (a robot may not slide along a person at the edge of S_p).
  const Eigen::Vector3d w = rp.map * c.v_proposed;
  const Eigen::Vector3d w_t = w - w.dot(u) * u;
  const double w_t_norm = w_t.norm();
  if (sin_d > 0.0 && w_t_norm > 1e-9) {
    const double cos_d = std::sqrt(std::max(0.0, 1.0 - sin_d * sin_d));
    const Eigen::Vector3d n_tilt = rp.map.transpose() * (cos_d * u + sin_d * (w_t / w_t_norm));
    if (cap_cmd < n_tilt.norm() * v_max && !c.set.add_scaled(n_tilt, cap_cmd)) {
      c.sum.reasons |= kReasonCapacity;
    }
  }
}

/// Sine of the angular uncertainty of the direction between two points at distance d whose
/// positions are uncertain by e_m together.
double direction_uncertainty(double e_m, double d_m) noexcept {
  return d_m > e_m ? e_m / d_m : 1.0;
}

UnitResult direction(const Eigen::Vector3d& human, const Eigen::Vector3d& robot, const RobotPoint3& rp) noexcept {
  UnitResult u = unit(human - robot);
  if (!u.ok) {
    u = unit(rp.vel);  // contact: whatever the robot point does closes in
    if (!u.ok) {
      u = {Eigen::Vector3d::UnitX(), true};
    }
  }
  return u;
}

/// A human primitive against every robot primitive.
void add_human(PairContext& c, const HumanPrimitive& h, bool speed_unknown) noexcept {
  const SsmParams& s = c.p.ssm;
  for (std::size_t r = 0; r < c.tv.robot_count; ++r) {
    const RobotPrimitive& rob = c.tv.robot[r];
    const SegmentClosest sc = closest_segments(h.a, h.b, rob.a, rob.b);
    const double sep = sc.distance_m - h.radius_m - rob.radius_m;
    const RobotPoint3 rp = robot_point_motion(rob, sc.t);
    const Eigen::Vector3d u = direction(sc.p, sc.q, rp).u;
    // Z_d: the base figure, k sigma of the predicted position, the distance to a gated
    // measurement (the gate cannot tell a fast limb from an outlier: the point may be there), and
    // what the human may have moved, unpredicted, since the measurement beyond the prediction horizon.
    const double z_pos = s.z_d_m + s.k_sigma * h.pos_sigma_m + h.gated_offset_m;
    const double v_const = ssm_constant_human_speed(s, sep, z_pos);
    const double z_d = z_pos + v_const * h.unpredicted_s;
    double v_h = v_const;
    if (s.human_speed == HumanSpeedModel::kMeasured && !speed_unknown) {
      const Eigen::Vector3d vh = (1.0 - sc.s) * h.vel_a + sc.s * h.vel_b;
      const double measured = std::max(s.v_h_min_mps, std::max(0.0, -vh.dot(u)) + s.k_sigma * h.vel_sigma_mps);
      // A new or re-initialised joint moves at the constant speed at least, faster when its first
      // velocity says so (a restart moving after gated measurements: a fast limb, tracker.cpp); so
      // does a joint whose newest measurement was gated (its filter's motion model just failed),
      // and at least as fast as that measurement's displacement took.
      v_h = h.speed_known && !(h.gated_offset_m > 0.0 || h.gated_speed_mps > 0.0) ? measured : std::max({v_const, measured, h.gated_speed_mps});
    }
    add_pair(c, sep, u, v_h, s.c_m + z_d + s.z_r_m, direction_uncertainty(z_d + s.z_r_m, sc.distance_m), rp);
  }
}

/// Closest points of a planar segment and a box: parameter t on the segment, the box point, the
/// distance (0 when they meet).
struct PlanarClosest {
  double t{0.0};
  Eigen::Vector2d seg{Eigen::Vector2d::Zero()};
  Eigen::Vector2d box{Eigen::Vector2d::Zero()};
  double distance_m{0.0};
};
PlanarClosest closest_segment_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Box2& box) noexcept {
  auto clamp_box = [&](const Eigen::Vector2d& q) noexcept {
    return Eigen::Vector2d(std::clamp(q.x(), box.min_x, box.max_x), std::clamp(q.y(), box.min_y, box.max_y));
  };
  PlanarClosest best;
  best.distance_m = kNoSeparation;
  auto consider = [&](double t, const Eigen::Vector2d& on_seg, const Eigen::Vector2d& on_box) noexcept {
    const double d = (on_seg - on_box).norm();
    if (d < best.distance_m) {
      best = {t, on_seg, on_box, d};
    }
  };
  if (segment_hits(box, a, b)) {
    const Eigen::Vector2d m = clamp_box(0.5 * (a + b));
    consider(0.5, m, m);
    best.distance_m = 0.0;
    return best;
  }
  consider(0.0, a, clamp_box(a));
  consider(1.0, b, clamp_box(b));
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const std::array<Eigen::Vector2d, 4> corners{Eigen::Vector2d(box.min_x, box.min_y), Eigen::Vector2d(box.max_x, box.min_y),
                                               Eigen::Vector2d(box.max_x, box.max_y), Eigen::Vector2d(box.min_x, box.max_y)};
  for (const Eigen::Vector2d& q : corners) {
    const double t = len2 > 1e-18 ? std::clamp((q - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    consider(t, a + t * d, q);
  }
  return best;
}

/// A camera blob taken for a human of unknown speed: a prism of unlimited height (the overhead
/// camera sees no heights) against every robot primitive, planar.
void add_blob(PairContext& c, const ObstacleView& ov) noexcept {
  const SsmParams& s = c.p.ssm;
  for (std::size_t r = 0; r < c.tv.robot_count; ++r) {
    const RobotPrimitive& rob = c.tv.robot[r];
    const PlanarClosest pc = closest_segment_box(xy(rob.a), xy(rob.b), ov.box);
    const double sep = pc.distance_m - rob.radius_m;
    const RobotPoint3 rp = robot_point_motion(rob, pc.t);
    UnitResult u = unit(Eigen::Vector3d(pc.box.x() - pc.seg.x(), pc.box.y() - pc.seg.y(), 0.0));
    if (!u.ok) {
      u = direction(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), rp);
    }
    const double v_h = ssm_constant_human_speed(s, sep, s.z_d_m);
    const double z_d = s.z_d_m + v_h * c.tv.camera_age_s;
    add_pair(c, sep, u.u, v_h, s.c_m + z_d + s.z_r_m, direction_uncertainty(z_d + s.z_r_m, pc.distance_m), rp);
  }
}

}  // namespace

SsmSummary build_ssm(const TickView& tv, const SupervisorParams& p, const Eigen::Vector3d& v_proposed,
                     ConstraintSet& set) noexcept {
  SsmSummary sum;
  sum.first_constraint = set.count;
  PairContext c{tv, p, v_proposed, std::max(v_proposed.norm(), tv.v_plan.norm()), set, sum};
  for (const PersonView& pv : tv.persons) {
    if (!pv.active) {
      continue;
    }
    for (std::size_t i = 0; i < pv.body.count; ++i) {
      add_human(c, pv.body.items[i], false);
    }
  }
  for (std::size_t k = 0; k < tv.unknown_count; ++k) {
    for (std::size_t i = 0; i < tv.unknown[k].count; ++i) {
      add_human(c, tv.unknown[k].items[i], true);
    }
  }
  for (std::size_t i = 0; i < tv.obstacle_count; ++i) {
    if (tv.obstacles[i].unknown_human) {
      add_blob(c, tv.obstacles[i]);
    }
  }
  if (sum.distance_stop) {
    sum.reasons |= kReasonSsmStop;
  }
  if (sum.speed_stop) {
    sum.reasons |= kReasonSsmSpeedStop;
  }
  return sum;
}

}  // namespace cellguard::core::detail
