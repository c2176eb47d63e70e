#pragma once
// The names of core's enums, one table per enum (param_table.hpp's EnumNames): YAML (scenario
// files, configuration), logs, the evidence JSON, reports and replay messages all use these.
// Pure: constexpr data.
#include <cstdint>

#include "cellguard/core/param_table.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"

namespace cellguard::core {

namespace names_detail {
template <class E>
constexpr EnumName n(E v, const char* name) noexcept {
  return {static_cast<std::int64_t>(v), name};
}
}  // namespace names_detail

inline constexpr EnumName kSafetyModeNameList[] = {
    names_detail::n(SafetyMode::kNormal, "normal"),
    names_detail::n(SafetyMode::kReplan, "replan"),
    names_detail::n(SafetyMode::kSsmReduced, "ssm_reduced"),
    names_detail::n(SafetyMode::kAvoidObstacle, "avoid_obstacle"),
    names_detail::n(SafetyMode::kArmDeflect, "arm_deflect"),
    names_detail::n(SafetyMode::kHeadRetreat, "head_retreat"),
    names_detail::n(SafetyMode::kHold, "hold"),
    names_detail::n(SafetyMode::kProtectiveStop, "protective_stop"),
};
inline constexpr EnumNames kSafetyModeNames{kSafetyModeNameList};

inline constexpr EnumName kStreamHealthNameList[] = {
    names_detail::n(StreamHealth::kOk, "ok"),           names_detail::n(StreamHealth::kDisabled, "disabled"),
    names_detail::n(StreamHealth::kMissing, "missing"), names_detail::n(StreamHealth::kStale, "stale"),
    names_detail::n(StreamHealth::kFrozen, "frozen"),   names_detail::n(StreamHealth::kInvalid, "invalid"),
    names_detail::n(StreamHealth::kNotReady, "not_ready"),
};
inline constexpr EnumNames kStreamHealthNames{kStreamHealthNameList};

inline constexpr EnumName kStreamIdNameList[] = {
    names_detail::n(StreamId::kCamera, "camera"),
    names_detail::n(StreamId::kKinect, "kinect"),
    names_detail::n(StreamId::kRobot, "robot"),
    names_detail::n(StreamId::kExternalSkeleton, "external_skeleton"),
};
inline constexpr EnumNames kStreamIdNames{kStreamIdNameList};

inline constexpr EnumName kSupervisorStateNameList[] = {
    names_detail::n(SupervisorState::kStartup, "startup"),
    names_detail::n(SupervisorState::kFault, "fault"),
    names_detail::n(SupervisorState::kRecovering, "recovering"),
    names_detail::n(SupervisorState::kActive, "active"),
};
inline constexpr EnumNames kSupervisorStateNames{kSupervisorStateNameList};

inline constexpr EnumName kObstacleClassNameList[] = {
    names_detail::n(ObstacleClass::kNone, "none"),
    names_detail::n(ObstacleClass::kNonHuman, "non_human"),
    names_detail::n(ObstacleClass::kHumanBody, "human_body"),
    names_detail::n(ObstacleClass::kHumanArm, "human_arm"),
    names_detail::n(ObstacleClass::kHumanHead, "human_head"),
};
inline constexpr EnumNames kObstacleClassNames{kObstacleClassNameList};

inline constexpr EnumName kBodyPartNameList[] = {
    names_detail::n(BodyPart::kHead, "head"),
    names_detail::n(BodyPart::kArm, "arm"),
    names_detail::n(BodyPart::kBody, "body"),
};
inline constexpr EnumNames kBodyPartNames{kBodyPartNameList};

inline constexpr EnumName kOverrideCommandNameList[] = {
    names_detail::n(OverrideCommand::kStop, "stop"),
    names_detail::n(OverrideCommand::kFollowPath, "follow_path"),
    names_detail::n(OverrideCommand::kVelocity, "velocity"),
};
inline constexpr EnumNames kOverrideCommandNames{kOverrideCommandNameList};

inline constexpr EnumName kJointIdNameList[] = {
    names_detail::n(JointId::kHead, "head"),
    names_detail::n(JointId::kNeck, "neck"),
    names_detail::n(JointId::kTorso, "torso"),
    names_detail::n(JointId::kShoulderLeft, "shoulder_left"),
    names_detail::n(JointId::kShoulderRight, "shoulder_right"),
    names_detail::n(JointId::kElbowLeft, "elbow_left"),
    names_detail::n(JointId::kElbowRight, "elbow_right"),
    names_detail::n(JointId::kWristLeft, "wrist_left"),
    names_detail::n(JointId::kWristRight, "wrist_right"),
    names_detail::n(JointId::kHandLeft, "hand_left"),
    names_detail::n(JointId::kHandRight, "hand_right"),
    names_detail::n(JointId::kHipLeft, "hip_left"),
    names_detail::n(JointId::kHipRight, "hip_right"),
    names_detail::n(JointId::kKneeLeft, "knee_left"),
    names_detail::n(JointId::kKneeRight, "knee_right"),
};
inline constexpr EnumNames kJointIdNames{kJointIdNameList};
static_assert(sizeof(kJointIdNameList) / sizeof(kJointIdNameList[0]) == kMaxJoints, "a name for every joint");

}  // namespace cellguard::core
