#pragma once
// Speed and separation monitoring (ISO/TS 15066 §5.5.4, SPEC §7, SR-03): the protective
// separation distance, its inverse (the speed cap), the human speed models and the closest
// points between a human primitive and a robot primitive. Pure, allocation-free, real-time safe.
//
//   S_p(v_c, v) = v_h (T_r + T_s) + v_c T_r + B_s + C + Z_d + Z_r
//   T_s = v / a,  B_s = v_c v / (2 a)
//
// v is the robot point's speed (the norm of its velocity), v_c its speed towards the human
// point, v_h the human point's speed towards the robot point, a the deceleration the robot
// guarantees (ssm_deceleration()). A protective stop brakes the robot along its path: the
// point's velocity falls linearly to 0 in T_s = v / a (its whole speed, not only the closing
// component), so its closing component travels v_c v / (2 a) towards the human while it stops
// (v_c^2 / (2 a) only for a point moving straight at the human, v_c = v). Motion away from the
// human (v_c < 0) counts as such, but S_p never falls below the standstill figure
// S_p(0, 0) = v_h T_r + C + Z_d + Z_r.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/core/capacity.hpp"
#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"

namespace cellguard::core {

/// The bones SSM puts between the tracked joints (the hips joined, so the pelvis is covered),
/// each with the body part whose radius surrounds it (ssm.radius_*_m).
struct Bone {
  JointId a;
  JointId b;
  BodyPart part;
};
inline constexpr std::array<Bone, 15> kBones{{
    {JointId::kHead, JointId::kNeck, BodyPart::kHead},
    {JointId::kNeck, JointId::kTorso, BodyPart::kBody},
    {JointId::kNeck, JointId::kShoulderLeft, BodyPart::kBody},
    {JointId::kNeck, JointId::kShoulderRight, BodyPart::kBody},
    {JointId::kShoulderLeft, JointId::kElbowLeft, BodyPart::kArm},
    {JointId::kShoulderRight, JointId::kElbowRight, BodyPart::kArm},
    {JointId::kElbowLeft, JointId::kWristLeft, BodyPart::kArm},
    {JointId::kElbowRight, JointId::kWristRight, BodyPart::kArm},
    {JointId::kWristLeft, JointId::kHandLeft, BodyPart::kArm},
    {JointId::kWristRight, JointId::kHandRight, BodyPart::kArm},
    {JointId::kTorso, JointId::kHipLeft, BodyPart::kBody},
    {JointId::kTorso, JointId::kHipRight, BodyPart::kBody},
    {JointId::kHipLeft, JointId::kHipRight, BodyPart::kBody},
    {JointId::kHipLeft, JointId::kKneeLeft, BodyPart::kBody},
    {JointId::kHipRight, JointId::kKneeRight, BodyPart::kBody},
}};

/// Human primitives SSM builds from a joint validity mask (bit j = joint j valid): every valid
/// joint (a point) and every bone with both ends valid (a segment). At most kMaxHumanPrimitives.
[[nodiscard]] constexpr std::size_t human_primitive_count(std::uint32_t valid_mask) noexcept {
  std::size_t n = 0;
  for (const Bone& b : kBones) {
    const std::uint32_t m = (1U << static_cast<unsigned>(b.a)) | (1U << static_cast<unsigned>(b.b));
    n += (valid_mask & m) == m ? 1U : 0U;
  }
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    n += (valid_mask & (1U << j)) != 0U ? 1U : 0U;
  }
  return n;
}

/// The terms of S_p that do not depend on the two speeds.
struct SsmTerms {
  double a_mps2{2.0};    ///< guaranteed deceleration (> 0)
  double t_r_s{0.05};    ///< reaction time T_r
  double fixed_m{0.17};  ///< C + Z_d + Z_r of the pair
};

/// Deceleration the cap assumes: min(a_stop, max_tcp_speed / t_s_s, the robot's published stop
/// deceleration when > 0). The datasheet stopping time from top speed and the guaranteed
/// deceleration describe the same brake; the more conservative one counts.
[[nodiscard]] double ssm_deceleration(const SsmParams& p, const LimitParams& l, double published_mps2) noexcept;

/// S_p for a robot point moving at speed v_speed with the component v_closing of it towards the
/// human point (|v_closing| <= v_speed; a larger |v_closing| counts as the speed) and a human
/// closing speed v_h (negative counts as 0). The one definition of S_p in core.
[[nodiscard]] double ssm_protective_distance(double v_h_mps, double v_closing_mps, double v_speed_mps,
                                             const SsmTerms& t) noexcept;

/// S_p for a robot point moving straight at the human at v_r (v_closing = v_speed = v_r;
/// negative counts as 0).
[[nodiscard]] double ssm_protective_distance(double v_h_mps, double v_r_mps, const SsmTerms& t) noexcept;

/// Largest speed v with S_p(v, v) <= separation (a point moving straight at the human, so any
/// motion at up to v fits): the root of v^2/(2a) + v (T_r + v_h/a) + v_h T_r + fixed - S = 0;
/// 0 when even v = 0 violates it.
[[nodiscard]] double ssm_speed_cap(double separation_m, double v_h_mps, const SsmTerms& t) noexcept;

/// What a robot point whose speed stays at or below v_speed_bound may do at a separation so
/// that S_p(v_c, v) <= separation: move with a closing speed up to closing_mps at any speed up to
/// speed_mps (S_p grows with both, so the pair of limits is the binding one at the bound).
/// When the bound leaves room for closing, speed_mps = v_speed_bound and closing_mps >= 0 (the
/// inverse of S_p in v_c at v = v_speed_bound). When even motion across the human at that speed
/// does not fit (the human's travel during T_s = v/a alone is too long), closing_mps = 0 and
/// speed_mps < v_speed_bound is the speed at which motion across just fits; below the
/// standstill figure both are 0.
struct SsmMotionLimit {
  double closing_mps{0.0};
  double speed_mps{0.0};
};
[[nodiscard]] SsmMotionLimit ssm_motion_limit(double separation_m, double v_h_mps, double v_speed_bound_mps,
                                              const SsmTerms& t) noexcept;

/// The constant human speed of ISO 13855 at a separation: v_h_near_mps closer than
/// v_h_near_distance_m (+ margin_m, the caller's position uncertainty), else v_h_constant_mps.
[[nodiscard]] double ssm_constant_human_speed(const SsmParams& p, double separation_m, double margin_m) noexcept;

/// Closest points of two segments p0-p1 and q0-q1 (either may be a point): parameters s, t in
/// [0, 1] of the points on each and their distance.
struct SegmentClosest {
  double s{0.0};
  double t{0.0};
  Eigen::Vector3d p{Eigen::Vector3d::Zero()};
  Eigen::Vector3d q{Eigen::Vector3d::Zero()};
  double distance_m{0.0};
};
[[nodiscard]] SegmentClosest closest_segments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) noexcept;

}  // namespace cellguard::core
