#include "cellguard/hil/world.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace cellguard::hil {

namespace {

using core::JointId;

constexpr std::size_t ji(JointId j) noexcept { return static_cast<std::size_t>(j); }

core::Vec3 v3(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d clamp_above(Eigen::Vector3d p, double z) noexcept {
  if (p.z() < z) p.z() = z;
  return p;
}

}  // namespace

bool present(const ObstacleSpec& o, double t_s) noexcept { return t_s >= o.from_s && t_s < o.until_s; }
bool present(const PersonSpec& p, double t_s) noexcept { return t_s >= p.from_s && t_s < p.until_s; }

BodyPose pose_at(const PersonSpec& p, double t_s, const BodyDims& d) {
  BodyPose b;
  const Eigen::Vector3d torso = p.torso.at(t_s);
  const Eigen::Vector3d up(0.0, 0.0, 1.0);
  double yaw = 0.0;
  if (p.facing_deg) {
    yaw = *p.facing_deg * M_PI / 180.0;
  } else {
    // Facing the robot base (world origin) from where the torso starts: people look at the robot.
    const Eigen::Vector3d t0 = p.torso.points().empty() ? torso : p.torso.points().front().p_m;
    yaw = std::atan2(-t0.y(), -t0.x());
  }
  const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
  b.lateral = up.cross(forward);  // person's left
  const Eigen::Vector3d head = p.head.empty() ? Eigen::Vector3d(torso + Eigen::Vector3d(0.0, 0.0, 0.48)) : p.head.at(t_s);
  const Eigen::Vector3d neck = torso + d.neck_fraction * (head - torso);
  const Eigen::Vector3d sh_l = neck + d.shoulder_half_width_m * b.lateral - d.shoulder_drop_m * up;
  const Eigen::Vector3d sh_r = neck - d.shoulder_half_width_m * b.lateral - d.shoulder_drop_m * up;
  const Eigen::Vector3d hand_l =
      p.hand_left.empty() ? Eigen::Vector3d(sh_l - d.arm_length_m * up + 0.05 * b.lateral) : p.hand_left.at(t_s);
  const Eigen::Vector3d hand_r =
      p.hand_right.empty() ? Eigen::Vector3d(sh_r - d.arm_length_m * up - 0.05 * b.lateral) : p.hand_right.at(t_s);
  // Default elbow: half-way, bent slightly down and outwards (a relaxed arm).
  const Eigen::Vector3d el_l =
      p.elbow_left.empty() ? Eigen::Vector3d(0.5 * (sh_l + hand_l) - 0.04 * up + 0.03 * b.lateral) : p.elbow_left.at(t_s);
  const Eigen::Vector3d el_r = p.elbow_right.empty() ? Eigen::Vector3d(0.5 * (sh_r + hand_r) - 0.04 * up - 0.03 * b.lateral)
                                                     : p.elbow_right.at(t_s);
  auto wrist = [&](const Eigen::Vector3d& hand, const Eigen::Vector3d& elbow) {
    const Eigen::Vector3d d_he = elbow - hand;
    const double n = d_he.norm();
    return n > 1e-6 ? Eigen::Vector3d(hand + d.wrist_from_hand_m * d_he / n) : hand;
  };
  const Eigen::Vector3d hip_c = torso - d.hip_drop_m * up;
  b.joint[ji(JointId::kHead)] = head;
  b.joint[ji(JointId::kNeck)] = neck;
  b.joint[ji(JointId::kTorso)] = torso;
  b.joint[ji(JointId::kShoulderLeft)] = sh_l;
  b.joint[ji(JointId::kShoulderRight)] = sh_r;
  b.joint[ji(JointId::kElbowLeft)] = el_l;
  b.joint[ji(JointId::kElbowRight)] = el_r;
  b.joint[ji(JointId::kWristLeft)] = wrist(hand_l, el_l);
  b.joint[ji(JointId::kWristRight)] = wrist(hand_r, el_r);
  b.joint[ji(JointId::kHandLeft)] = hand_l;
  b.joint[ji(JointId::kHandRight)] = hand_r;
  b.joint[ji(JointId::kHipLeft)] = hip_c + d.hip_half_width_m * b.lateral;
  b.joint[ji(JointId::kHipRight)] = hip_c - d.hip_half_width_m * b.lateral;
  b.joint[ji(JointId::kKneeLeft)] = b.joint[ji(JointId::kHipLeft)] - d.thigh_m * up;
  b.joint[ji(JointId::kKneeRight)] = b.joint[ji(JointId::kHipRight)] - d.thigh_m * up;
  return b;
}

namespace {

struct Builder {
  WorldFrame& w;
  double floor_z;

  void sphere(const Eigen::Vector3d& c, double r, sim::Colour col, PrimitiveTag tag) {
    const std::uint32_t i = w.scene.sphere_count;
    if (!w.scene.add(sim::Sphere{v3(c), r, col})) {
      ++w.overflow;
      return;
    }
    w.sphere_tag[i] = tag;
  }
  void capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, sim::Colour col, PrimitiveTag tag) {
    const std::uint32_t i = w.scene.capsule_count;
    if (!w.scene.add(sim::Capsule{v3(a), v3(b), r, col})) {
      ++w.overflow;
      return;
    }
    w.capsule_tag[i] = tag;
  }
  void box(const Eigen::Vector3d& mn, const Eigen::Vector3d& mx, sim::Colour col, PrimitiveTag tag) {
    const std::uint32_t i = w.scene.box_count;
    if (!w.scene.add(sim::Box{v3(mn), v3(mx), col})) {
      ++w.overflow;
      return;
    }
    w.box_tag[i] = tag;
  }
  void cylinder(const Eigen::Vector3d& base, double r, double h, sim::Colour col, PrimitiveTag tag) {
    const std::uint32_t i = w.scene.cylinder_count;
    if (!w.scene.add(sim::Cylinder{v3(base), r, h, col})) {
      ++w.overflow;
      return;
    }
    w.cylinder_tag[i] = tag;
  }
};

}  // namespace

WorldFrame world_at(const Scenario& s, double t_s, const WorldOptions& opt, const BodyDims& d) {
  WorldFrame w;
  w.scene.floor_z_m = opt.floor_z_m;
  w.scene.floor_colour = opt.floor_colour;
  w.scene.light_gain = s.light_gain(t_s < 0.0 ? 0.0 : t_s);
  if (t_s < 0.0) {
    return w;  // warm-up: the empty cell
  }
  Builder b{w, opt.floor_z_m};
  if (opt.include_obstacles) {
    for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
      const ObstacleSpec& o = s.obstacles[i];
      if (!present(o, t_s)) continue;
      const PrimitiveTag tag{PrimitiveTag::Owner::kObstacle, static_cast<std::uint16_t>(i), core::BodyPart::kBody};
      const Eigen::Vector3d p = o.path.at(t_s);
      switch (o.shape) {
        case ShapeKind::kSphere:
          b.sphere(p, o.radius_m, o.colour, tag);
          break;
        case ShapeKind::kCapsule:
          b.capsule(p, p + o.axis_m, o.radius_m, o.colour, tag);
          break;
        case ShapeKind::kBox: {
          const Eigen::Vector3d half(0.5 * o.size_m.x(), 0.5 * o.size_m.y(), 0.0);
          b.box(p - half, p + half + Eigen::Vector3d(0.0, 0.0, o.size_m.z()), o.colour, tag);
          break;
        }
        case ShapeKind::kCylinder:
          b.cylinder(p, o.radius_m, o.height_m, o.colour, tag);
          break;
      }
    }
  }
  if (opt.include_people) {
    for (std::size_t i = 0; i < s.people.size(); ++i) {
      const PersonSpec& ps = s.people[i];
      if (!present(ps, t_s)) continue;
      const BodyPose pose = pose_at(ps, t_s, d);
      const auto idx = static_cast<std::uint16_t>(i);
      const PrimitiveTag head{PrimitiveTag::Owner::kPerson, idx, core::BodyPart::kHead};
      const PrimitiveTag arm{PrimitiveTag::Owner::kPerson, idx, core::BodyPart::kArm};
      const PrimitiveTag body{PrimitiveTag::Owner::kPerson, idx, core::BodyPart::kBody};
      const auto& j = pose.joint;
      const sim::Colour c = ps.colour;
      b.sphere(j[ji(JointId::kHead)], d.head_radius_m, c, head);
      // Neck, chest (hips -> neck), legs down to the floor (hidden below the working plane).
      b.capsule(j[ji(JointId::kNeck)], j[ji(JointId::kHead)], 0.05, c, body);
      const Eigen::Vector3d hip_c = 0.5 * (j[ji(JointId::kHipLeft)] + j[ji(JointId::kHipRight)]);
      b.capsule(hip_c, j[ji(JointId::kNeck)] - Eigen::Vector3d(0.0, 0.0, 0.06), d.chest_radius_m, c, body);
      b.capsule(j[ji(JointId::kShoulderLeft)], j[ji(JointId::kShoulderRight)], 0.06, c, body);
      // Legs down to the working plane only: the person stands at the edge of the cell's
      // table, which hides what is below it from the overhead camera.
      for (const JointId hip : {JointId::kHipLeft, JointId::kHipRight}) {
        const JointId knee = hip == JointId::kHipLeft ? JointId::kKneeLeft : JointId::kKneeRight;
        const double z_min = opt.floor_z_m + d.leg_radius_m;
        if (j[ji(hip)].z() <= z_min) continue;
        b.capsule(j[ji(hip)], clamp_above(j[ji(knee)], z_min), d.leg_radius_m, c, body);
      }
      struct Arm {
        JointId shoulder, elbow, wrist, hand;
      };
      for (const Arm a : {Arm{JointId::kShoulderLeft, JointId::kElbowLeft, JointId::kWristLeft, JointId::kHandLeft},
                          Arm{JointId::kShoulderRight, JointId::kElbowRight, JointId::kWristRight, JointId::kHandRight}}) {
        b.capsule(j[ji(a.shoulder)], j[ji(a.elbow)], d.upper_arm_radius_m, c, arm);
        b.capsule(j[ji(a.elbow)], j[ji(a.wrist)], d.forearm_radius_m, c, arm);
        b.sphere(j[ji(a.hand)], d.hand_radius_m, c, arm);
      }
    }
  }
  return w;
}

}  // namespace cellguard::hil
