#pragma once
// What one decision tick sees (the supervisor's per-tick scratch, built by build_views()): the
// robot and its primitives, the persons predicted to the tick time with their body primitives,
// the camera obstacles and their classes, the humans of unknown speed. Plain fixed-size data;
// the Supervisor owns one (no large stack frames on the loop thread). Real-time safe.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/core/capacity.hpp"
#include "cellguard/core/geometry.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/tracker.hpp"

namespace cellguard::core {

/// A robot point set: the TCP point or a link capsule, with the measured velocity of its ends
/// and its velocity maps (records.hpp Capsule; identity and the TCP's velocity when unknown).
struct RobotPrimitive {
  Eigen::Vector3d a{Eigen::Vector3d::Zero()};
  Eigen::Vector3d b{Eigen::Vector3d::Zero()};
  double radius_m{0.0};
  Eigen::Vector3d vel_a{Eigen::Vector3d::Zero()};
  Eigen::Vector3d vel_b{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d map_a{Eigen::Matrix3d::Identity()};
  Eigen::Matrix3d map_b{Eigen::Matrix3d::Identity()};
  double map_gain_a{1.0};  ///< upper bound of |map_a w| / |w| (spectral norm bound; exact for diagonal maps)
  double map_gain_b{1.0};
};

/// A human point set: one bone (segment between two valid joints) or a lone valid joint, with
/// the body's radius around it and what the tracker knows of its motion.
struct HumanPrimitive {
  Eigen::Vector3d a{Eigen::Vector3d::Zero()};
  Eigen::Vector3d b{Eigen::Vector3d::Zero()};
  Eigen::Vector3d vel_a{Eigen::Vector3d::Zero()};
  Eigen::Vector3d vel_b{Eigen::Vector3d::Zero()};
  double radius_m{0.0};
  double pos_sigma_m{0.0};    ///< the larger of the ends' predicted position sigmas
  double vel_sigma_mps{0.0};  ///< the larger of the ends' velocity sigmas
  double unpredicted_s{0.0};  ///< time since the measurement beyond the prediction horizon
  double gated_offset_m{0.0};  ///< the larger of the ends' distances to their newest gated measurement
  double gated_speed_mps{0.0};  ///< the larger of the speeds those displacements took
  bool speed_known{false};    ///< both ends tracked long enough for a measured closing speed
};

struct HumanPrimitives {
  std::array<HumanPrimitive, kMaxHumanPrimitives> items{};
  std::size_t count{0};
};

/// Per-person view of the tracker at the tick time.
struct PersonView {
  bool active{false};
  std::array<JointEstimate, kMaxJoints> joints{};
  std::size_t nearest{kMaxJoints};  ///< index of the joint nearest the robot
  Eigen::Vector3d p_r{Eigen::Vector3d::Zero()};  ///< robot point nearest that joint
  double separation_m{kNoSeparation};  ///< nearest joint centre to the robot surface
  Eigen::Vector3d u{Eigen::Vector3d::UnitX()};  ///< unit robot -> nearest joint
  double di_mps{0.0};           ///< DI on the measured TCP velocity: decides the strategies
  double intended_di_mps{0.0};  ///< DI on the robot's intended velocity V_r (diagnostics)
  /// Head trigger above the noise (SR-04): the head joint's DI minus danger.di_sigma_k sigma_DI,
  /// the larger over its fast (tracker) and slow (trigger) filter; on the measured TCP velocity
  /// (retreat) and on V_r (hold exit). 0 without the danger condition.
  double head_di_lo_mps{0.0};
  double head_intended_di_lo_mps{0.0};
  double head_approach_mps{0.0};  ///< the head's approach speed of the estimate behind head_di_lo_mps
  bool danger{false};
  bool seen_by_camera{false};   ///< some camera obstacle contains one of its joints
  ObstacleClass cls{ObstacleClass::kNone};  ///< class of the obstacle nearest the robot
  Eigen::Vector3d obstacle_center{Eigen::Vector3d::Zero()};
  Box2 obstacle_box{};
  HumanPrimitives body{};       ///< bones and lone joints for SSM
};

struct ObstacleView {
  ObstacleClass cls{ObstacleClass::kNonHuman};
  std::size_t person{kMaxPersons};  ///< tracked person whose joints it holds (kMaxPersons: none)
  bool unknown_human{false};        ///< no tracked joint, but taken for a human (SPEC §7): lost, over capacity, an unseen hand
  Box2 box{};
  Eigen::Vector2d center{Eigen::Vector2d::Zero()};  ///< footprint centre (camera's center_m)
  double distance_m{kNoSeparation};  ///< planar distance footprint <-> TCP
};

/// A person of unknown speed as the skeleton source last reported it (over the tracker's
/// capacity, or every joint below the confidence floor): used for SSM with the constant human
/// speed until tracker.joint_timeout_ms after its capture (SPEC §7 "Unknown is human").
struct UnknownPerson {
  bool used{false};
  std::uint32_t source_id{0};
  std::int64_t stamp_ns{0};
  std::uint32_t valid_mask{0};  ///< bit j: joint j is a finite, in-range position
  std::array<Vec3, kMaxJoints> pos_m{};
};

/// Everything one decision tick works from.
struct TickView {
  std::int64_t now_ns{0};
  Eigen::Vector3d tcp{Eigen::Vector3d::Zero()};
  Eigen::Vector2d tcp2{Eigen::Vector2d::Zero()};
  Eigen::Vector3d v_meas{Eigen::Vector3d::Zero()};  ///< measured TCP velocity
  Eigen::Vector3d target{Eigen::Vector3d::Zero()};
  Eigen::Vector2d target2{Eigen::Vector2d::Zero()};
  Eigen::Vector3d v_plan{Eigen::Vector3d::Zero()};  ///< the programme's V_r, clamped to the limit
  double plan_speed{0.0};
  double programme_ratio{1.0};  ///< |V_r clamped| / |V_r as planned|: a speed ratio scales the unclamped programme
  Eigen::Vector3d v_r{Eigen::Vector3d::Zero()};     ///< V_r along the current leg (via point when re-planning)
  Eigen::Vector2d leg_end{Eigen::Vector2d::Zero()}; ///< end of the path segment the robot is on
  double a_stop_mps2{0.0};                          ///< deceleration SSM assumes (ssm_deceleration)

  std::array<RobotPrimitive, kMaxRobotPrimitives> robot{};
  std::size_t robot_count{0};

  std::array<PersonView, kMaxPersons> persons{};
  std::array<HumanPrimitives, kMaxUnknownPersons> unknown{};  ///< persons of unknown speed
  std::size_t unknown_count{0};

  std::array<ObstacleView, kMaxObstacles> obstacles{};
  std::size_t obstacle_count{0};
  double min_obstacle_distance_m{kNoSeparation};
  double camera_age_s{0.0};  ///< tick time - capture of the camera frame in use
  std::uint64_t camera_seq{0};  ///< sequence number of the camera frame in use (the re-planner's clock)
  // The flags last (no padding between the vectors).
  bool velocity_capable{false};
  bool replanning{false};     ///< on a re-planned leg (via point)
  bool any_obstacle_in_rho{false};
};

}  // namespace cellguard::core
