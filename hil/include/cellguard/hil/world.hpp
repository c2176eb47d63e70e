#pragma once
// The scripted world at one scenario instant: the person body model (joints from the scripted
// torso/head/hand tracks and body proportions), the sim::Scene the sensors render, and the
// ground truth the judge measures against (which primitive belongs to which obstacle or
// person). Deterministic functions of the scenario and the time. Not real-time code.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::hil {

inline constexpr std::size_t kJointCount = static_cast<std::size_t>(core::JointId::kCount);

/// Body proportions of the rendered people (metres). One set for everybody: the detectors are
/// tested on a plausible adult, not on anthropometric variety.
struct BodyDims {
  double head_radius_m{0.10};
  double neck_fraction{0.62};       ///< neck on the torso->head line
  double shoulder_half_width_m{0.19};
  double shoulder_drop_m{0.04};
  double chest_radius_m{0.14};
  double hip_drop_m{0.28};          ///< hips below the torso centre
  double hip_half_width_m{0.10};
  double thigh_m{0.45};
  double leg_radius_m{0.07};
  double upper_arm_radius_m{0.05};
  double forearm_radius_m{0.04};
  double hand_radius_m{0.05};
  double arm_length_m{0.60};        ///< shoulder -> hand when hanging
  double wrist_from_hand_m{0.08};
};

/// A person's joints at one instant (world frame), indexed by core::JointId.
struct BodyPose {
  std::array<Eigen::Vector3d, kJointCount> joint{};
  Eigen::Vector3d lateral{0.0, 1.0, 0.0};  ///< unit vector to the person's left
};

/// Joints of `p` at scenario time t_s.
[[nodiscard]] BodyPose pose_at(const PersonSpec& p, double t_s, const BodyDims& dims = {});

/// What a primitive of the scene stands for.
struct PrimitiveTag {
  enum class Owner : std::uint8_t { kObstacle, kPerson } owner{Owner::kObstacle};
  std::uint16_t index{0};  ///< into Scenario::obstacles or Scenario::people
  core::BodyPart part{core::BodyPart::kBody};  ///< for people: which body part
};

/// The scene at one instant plus a tag per primitive (same order as the scene's arrays).
struct WorldFrame {
  sim::Scene scene{};
  std::array<PrimitiveTag, sim::kMaxSceneSpheres> sphere_tag{};
  std::array<PrimitiveTag, sim::kMaxSceneCapsules> capsule_tag{};
  std::array<PrimitiveTag, sim::kMaxSceneBoxes> box_tag{};
  std::array<PrimitiveTag, sim::kMaxSceneCylinders> cylinder_tag{};
  std::uint32_t overflow{0};  ///< primitives that did not fit (the scenario is too crowded)
};

struct WorldOptions {
  double floor_z_m{0.0};             ///< the working plane (robot table) the camera sees
  sim::Colour floor_colour{sim::grey(90)};
  bool include_people{true};
  bool include_obstacles{true};
};

/// Scene of the scenario at scenario time t_s (before the start: t_s < 0 shows an empty cell,
/// which is what the sensors learn their background from).
[[nodiscard]] WorldFrame world_at(const Scenario& s, double t_s, const WorldOptions& opt = {},
                                  const BodyDims& dims = {});

/// True when the obstacle / person is present at t_s.
[[nodiscard]] bool present(const ObstacleSpec& o, double t_s) noexcept;
[[nodiscard]] bool present(const PersonSpec& p, double t_s) noexcept;

}  // namespace cellguard::hil
