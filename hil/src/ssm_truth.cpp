#include "cellguard/hil/ssm_truth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <vector>

#include "cellguard/hil/world.hpp"

namespace cellguard::hil {

namespace {

Eigen::Vector3d e3(const core::Vec3& v) { return {v.x, v.y, v.z}; }

/// A primitive as a swept sphere: segment a-b, radius, velocity of each end.
struct Swept {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  double r{0.0};
  Eigen::Vector3d va{Eigen::Vector3d::Zero()};
  Eigen::Vector3d vb{Eigen::Vector3d::Zero()};
  std::string name;
};

/// Closest points of segments p(s) = a1 + s (b1 - a1), q(t) = a2 + t (b2 - a2), s, t in [0, 1]:
/// |p - q|^2 is a convex quadratic on the unit square, so its minimum is the interior
/// stationary point when that lies inside, else the best of the four edges (each a clamped 1-D
/// minimum).
void closest(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1, const Eigen::Vector3d& a2, const Eigen::Vector3d& b2,
             double& s_out, double& t_out) {
  const Eigen::Vector3d u = b1 - a1;
  const Eigen::Vector3d v = b2 - a2;
  const Eigen::Vector3d w = a1 - a2;
  auto f = [&](double s, double t) { return (w + s * u - t * v).squaredNorm(); };
  auto clamp01 = [](double x) { return std::min(1.0, std::max(0.0, x)); };
  const double uu = u.dot(u);
  const double vv = v.dot(v);
  const double uv = u.dot(v);
  const double det = uu * vv - uv * uv;
  double best = 1e300;
  auto consider = [&](double s, double t) {
    const double d = f(s, t);
    if (d < best) {
      best = d;
      s_out = s;
      t_out = t;
    }
  };
  if (det > 1e-15 * std::max(1.0, uu * vv)) {
    // grad = 0: uu s - uv t = -u.w, uv s - vv t = -v.w
    const double s = (-u.dot(w) * vv + uv * v.dot(w)) / det;
    const double t = (uu * v.dot(w) - uv * u.dot(w)) / det;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) {
      consider(s, t);
      return;
    }
  }
  // Edges: s fixed at 0 or 1 (best t), t fixed at 0 or 1 (best s).
  for (const double s : {0.0, 1.0}) {
    const double t = vv > 1e-18 ? clamp01((w + s * u).dot(v) / vv) : 0.0;
    consider(s, t);
  }
  for (const double t : {0.0, 1.0}) {
    const double s = uu > 1e-18 ? clamp01(-(w - t * v).dot(u) / uu) : 0.0;
    consider(s, t);
  }
}

const char* part_name(core::BodyPart p) {
  switch (p) {
    case core::BodyPart::kHead: return "head";
    case core::BodyPart::kArm: return "arm";
    case core::BodyPart::kBody: return "body";
  }
  return "body";
}

/// The people's primitives at t_s with their velocities (central differences of the scripted
/// motion over +-dt, the same primitive by index when the world has the same shape then).
std::vector<Swept> people_at(const Scenario& s, double t_s, double floor_z) {
  constexpr double kDt = 0.002;
  const WorldFrame w0 = world_at(s, t_s);
  const WorldFrame wm = world_at(s, t_s - kDt);
  const WorldFrame wp = world_at(s, t_s + kDt);
  const bool same_s = wm.scene.sphere_count == w0.scene.sphere_count && wp.scene.sphere_count == w0.scene.sphere_count;
  const bool same_c = wm.scene.capsule_count == w0.scene.capsule_count && wp.scene.capsule_count == w0.scene.capsule_count;
  std::vector<Swept> out;
  auto name = [&](const PrimitiveTag& tag, const char* kind, std::uint32_t i) {
    std::ostringstream n;
    n << (tag.index < s.people.size() ? s.people[tag.index].name : std::string("person")) << ":" << part_name(tag.part)
      << ":" << kind << i;
    return n.str();
  };
  for (std::uint32_t i = 0; i < w0.scene.sphere_count; ++i) {
    const auto& x = w0.scene.spheres[i];
    if (w0.sphere_tag[i].owner != PrimitiveTag::Owner::kPerson || x.center_m.z + x.radius_m < floor_z) continue;
    Swept p{e3(x.center_m), e3(x.center_m), x.radius_m, {}, {}, name(w0.sphere_tag[i], "sphere", i)};
    if (same_s) {
      p.va = (e3(wp.scene.spheres[i].center_m) - e3(wm.scene.spheres[i].center_m)) / (2.0 * kDt);
      p.vb = p.va;
    }
    out.push_back(p);
  }
  for (std::uint32_t i = 0; i < w0.scene.capsule_count; ++i) {
    const auto& x = w0.scene.capsules[i];
    if (w0.capsule_tag[i].owner != PrimitiveTag::Owner::kPerson || std::max(x.a_m.z, x.b_m.z) + x.radius_m < floor_z) {
      continue;
    }
    Swept p{e3(x.a_m), e3(x.b_m), x.radius_m, {}, {}, name(w0.capsule_tag[i], "capsule", i)};
    if (same_c) {
      p.va = (e3(wp.scene.capsules[i].a_m) - e3(wm.scene.capsules[i].a_m)) / (2.0 * kDt);
      p.vb = (e3(wp.scene.capsules[i].b_m) - e3(wm.scene.capsules[i].b_m)) / (2.0 * kDt);
    }
    out.push_back(p);
  }
  return out;
}

/// The robot's primitives at sample k: the TCP ball (its applied velocity) and every link of
/// the trajectory log (velocities by central differences of the logged end points).
std::vector<Swept> robot_at(const std::vector<RobotSample>& r, std::size_t k, double tool_r) {
  std::vector<Swept> out;
  const RobotSample& c = r[k];
  out.push_back({c.pos_m, c.pos_m, tool_r, c.vel_mps, c.vel_mps, "tcp_ball"});
  const std::size_t lo = k > 0 ? k - 1 : k;
  const std::size_t hi = k + 1 < r.size() ? k + 1 : k;
  const double dt = static_cast<double>(r[hi].t_ns - r[lo].t_ns) * 1e-9;
  for (std::uint8_t i = 0; i < c.link_count; ++i) {
    Swept p{c.links[i].a_m, c.links[i].b_m, c.links[i].radius_m, {}, {}, "link" + std::to_string(i)};
    if (dt > 0.0 && r[lo].link_count > i && r[hi].link_count > i) {
      p.va = (r[hi].links[i].a_m - r[lo].links[i].a_m) / dt;
      p.vb = (r[hi].links[i].b_m - r[lo].links[i].b_m) / dt;
    }
    out.push_back(p);
  }
  return out;
}

void note_violation(SsmModelResult& res, double ts, double deficit, double sep, double robot_closing, double v_h,
                    const Swept& h, const Swept& r) {
  if (!res.first_violation_s.has_value()) res.first_violation_s.emplace(ts);
  if (deficit > res.worst_deficit_m) {
    res.worst_deficit_m = deficit;
    res.worst_t_s.emplace(ts);
    res.worst_pair = h.name + " / robot " + r.name;
    res.worst_separation_m = sep;
    res.worst_robot_closing_mps = robot_closing;
    res.worst_human_closing_mps = v_h;
  }
}

}  // namespace

double protective_distance(double v_h_mps, const Eigen::Vector3d& v_r_mps, const Eigen::Vector3d& u,
                           const SsmJudgeTerms& t) noexcept {
  const double vh = std::max(0.0, v_h_mps);
  const double t_stop = v_r_mps.norm() / t.a_mps2;  // the simulated robot brakes its whole velocity
  // Robot point: v_r over T_r, then the mean of a linear decay to rest, v_r / 2, over t_stop.
  const Eigen::Vector3d robot_travel = v_r_mps * t.t_r_s + 0.5 * t_stop * v_r_mps;
  const double human_travel = vh * (t.t_r_s + t_stop);
  return human_travel + robot_travel.dot(u) + t.c_m + t.z_d_m + t.z_r_m;
}

SsmTruthResult judge_ssm(const Scenario& s, const Timeline& tl, const SsmJudgeTerms& terms) {
  SsmTruthResult out;
  const std::vector<RobotSample>& rob = tl.robot;
  for (std::size_t k = 0; k < rob.size(); ++k) {
    const RobotSample& rs = rob[k];
    if (rs.t_ns < tl.t0_ns || rs.t_ns > tl.end_ns) continue;
    const double ts = tl.scenario_s(rs.t_ns);
    const std::vector<Swept> people = people_at(s, ts, terms.floor_z_m);
    if (people.empty()) continue;
    out.people = true;
    ++out.samples;
    // The period this sample stands for: to the next sample (the robot's own cycle).
    const double period_ms =
        k + 1 < rob.size() ? std::min(50.0, static_cast<double>(rob[k + 1].t_ns - rs.t_ns) * 1e-6) : 0.0;
    const std::vector<Swept> robot = robot_at(rob, k, terms.tool_radius_m);
    out.robot_primitives = std::max(out.robot_primitives, robot.size());
    bool violated[2] = {false, false};
    for (const Swept& h : people) {
      for (const Swept& r : robot) {
        double sh = 0.0;
        double tr = 0.0;
        closest(h.a, h.b, r.a, r.b, sh, tr);
        const Eigen::Vector3d ph = h.a + sh * (h.b - h.a);
        const Eigen::Vector3d pr = r.a + tr * (r.b - r.a);
        const Eigen::Vector3d d = ph - pr;
        const double dist = d.norm();
        const double sep = dist - h.r - r.r;
        const Eigen::Vector3d vr = (1.0 - tr) * r.va + tr * r.vb;
        const Eigen::Vector3d vh = (1.0 - sh) * h.va + sh * h.vb;
        // Direction robot -> human; in contact, whatever the robot does closes in.
        const Eigen::Vector3d u = dist > 1e-9 ? Eigen::Vector3d(d / dist)
                                              : (vr.norm() > 1e-12 ? Eigen::Vector3d(vr.normalized())
                                                                   : Eigen::Vector3d::UnitX());
        const double robot_closing = vr.dot(u);
        // A robot point at rest is the state a stop ends in; a moving one (closing or not) must
        // be able to stop before the human reaches it (its stopping time is its whole speed's).
        if (!(vr.norm() > terms.moving_eps_mps)) continue;
        const double human_closing = std::max(0.0, -vh.dot(u));
        for (int m = 0; m < 2; ++m) {
          const double v_h = m == 0 ? (sep < terms.v_h_near_distance_m ? terms.v_h_near_mps : terms.v_h_constant_mps)
                                    : human_closing;
          const double deficit = protective_distance(v_h, vr, u, terms) - sep;
          if (!(deficit > 0.0)) continue;
          violated[m] = true;
          note_violation(m == 0 ? out.constant : out.measured, ts, deficit, sep, robot_closing, v_h, h, r);
        }
      }
    }
    if (violated[0]) out.constant.violation_ms += period_ms;
    if (violated[1]) out.measured.violation_ms += period_ms;
  }
  return out;
}

}  // namespace cellguard::hil
