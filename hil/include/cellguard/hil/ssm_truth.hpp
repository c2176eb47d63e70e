#pragma once
// ISO/TS 15066 speed and separation monitoring judged against the truth (SR-03; hil/README.md
// "Judging"): at every robot period, every human primitive of the scripted world against the
// robot's TCP ball and every link capsule of its trajectory log, with the true speeds. Written
// from the geometry and the physics of the simulated robot, independently of core's
// implementation: S_p is the separation the pair needs now so that, were a protective stop
// triggered at this instant, the robot point (on at its velocity for T_r, then braking along its
// path at a, as the simulated robot does) stands still before the human point (closing at v_h
// all the while) comes within C + Z_d + Z_r.
#include <Eigen/Core>

#include <optional>
#include <string>

#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/timeline.hpp"

namespace cellguard::hil {

/// The terms of S_p the run's cell configured (ssm.*, limits.max_tcp_speed_mps, the robot's
/// stop deceleration) and the judge's own tolerance.
struct SsmJudgeTerms {
  double t_r_s{0.05};
  double a_mps2{2.0};        ///< min(a_stop, v_max / t_s, the robot's braking), along its path
  double c_m{0.10};
  double z_d_m{0.05};        ///< the configured figure (the truth has no estimation error)
  double z_r_m{0.02};
  double v_h_constant_mps{1.6};
  double v_h_near_mps{2.0};
  double v_h_near_distance_m{0.5};
  double moving_eps_mps{0.01};  ///< a robot point slower than this (its whole speed) stands still
  double floor_z_m{0.0};     ///< human primitives entirely below it are out of reach
  double tool_radius_m{0.05};  ///< the TCP ball
};

enum class HumanSpeed : std::uint8_t {
  kConstant = 0,  ///< ISO 13855: 1.6 m/s, 2.0 m/s closer than 0.5 m
  kMeasured = 1,  ///< the true closing speed of the human point
};

struct SsmModelResult {
  double violation_ms{0.0};          ///< time with a moving robot point inside S_p
  double worst_deficit_m{0.0};       ///< max of S_p - separation over those instants
  std::optional<double> worst_t_s;   ///< when (scenario time)
  std::string worst_pair;            ///< which human primitive and robot primitive
  double worst_separation_m{0.0};
  double worst_robot_closing_mps{0.0};
  double worst_human_closing_mps{0.0};
  std::optional<double> first_violation_s;
};

struct SsmTruthResult {
  bool people{false};             ///< a person was present at some robot period
  std::size_t samples{0};         ///< robot periods judged
  std::size_t robot_primitives{0};  ///< TCP ball + links found in the trajectory log
  SsmModelResult constant;
  SsmModelResult measured;
};

/// Judges SSM for both human-speed models over the scenario time [t0, end] of the timeline.
[[nodiscard]] SsmTruthResult judge_ssm(const Scenario& s, const Timeline& tl, const SsmJudgeTerms& terms);

/// S_p for a robot point moving with velocity v_r (its component towards the human point along
/// u, the unit vector robot -> human) and a human closing speed v_h, from the stop's kinematics:
/// the point keeps v_r for T_r, then its velocity falls linearly to 0 along its path in
/// T_s = |v_r| / a (displacement v_r T_s / 2); the human closes v_h (T_r + T_s) meanwhile.
///   S_p = v_h (T_r + T_s) + (v_r . u) (T_r + T_s / 2) + C + Z_d + Z_r
/// (motion away from the human, v_r . u < 0, counts: it is what the robot does while stopping).
[[nodiscard]] double protective_distance(double v_h_mps, const Eigen::Vector3d& v_r_mps, const Eigen::Vector3d& u,
                                         const SsmJudgeTerms& t) noexcept;

}  // namespace cellguard::hil
