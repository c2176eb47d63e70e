#include "cellguard/link/topics.hpp"

#include "cellguard/link/wire.hpp"
#include "dds/dds.h"

namespace cellguard::link {

const char* topic_base_name(Topic t) noexcept {
  switch (t) {
    case Topic::kSafetyState: return "cellguard/safety_state";
    case Topic::kVelocityOverride: return "cellguard/velocity_override";
    case Topic::kRobotState: return "cellguard/robot_state";
    case Topic::kObstacles: return "cellguard/obstacles";
    case Topic::kSkeletons: return "cellguard/skeletons";
    case Topic::kExternalSkeletons: return "cellguard/external_skeletons";
    case Topic::kDiagnostics: return "cellguard/diagnostics";
    case Topic::kNodeHealth: return "cellguard/node_health";
    case Topic::kClockProbe: return "cellguard/clock_probe";
    case Topic::kClockEcho: return "cellguard/clock_echo";
    case Topic::kCount: break;
  }
  return "cellguard/invalid";
}

std::string topic_name(Topic t, Naming n) {
  // ROS 2 maps topic "/x" to DDS topic "rt/x".
  return n == Naming::kRos2 ? std::string("rt/") + topic_base_name(t) : std::string(topic_base_name(t));
}

const dds_topic_descriptor& topic_descriptor(Topic t, Naming n) noexcept {
  const bool ros = n == Naming::kRos2;
  switch (t) {
    case Topic::kSafetyState:
      return ros ? cellguard_msgs_msg_dds__SafetyState__desc : cellguard_msg_SafetyState_desc;
    case Topic::kVelocityOverride:
      return ros ? cellguard_msgs_msg_dds__VelocityOverride__desc : cellguard_msg_VelocityOverride_desc;
    case Topic::kRobotState:
      return ros ? cellguard_msgs_msg_dds__RobotState__desc : cellguard_msg_RobotState_desc;
    case Topic::kObstacles:
      return ros ? cellguard_msgs_msg_dds__ObstacleFrame__desc : cellguard_msg_ObstacleFrame_desc;
    case Topic::kSkeletons:
    case Topic::kExternalSkeletons:
      return ros ? cellguard_msgs_msg_dds__SkeletonFrame__desc : cellguard_msg_SkeletonFrame_desc;
    case Topic::kNodeHealth:
      return ros ? cellguard_msgs_msg_dds__NodeHealth__desc : cellguard_msg_NodeHealth_desc;
    case Topic::kClockProbe:
      return ros ? cellguard_msgs_msg_dds__ClockProbe__desc : cellguard_msg_ClockProbe_desc;
    case Topic::kClockEcho:
      return ros ? cellguard_msgs_msg_dds__ClockEcho__desc : cellguard_msg_ClockEcho_desc;
    case Topic::kDiagnostics:
    case Topic::kCount:
      break;
  }
  return ros ? cellguard_msgs_msg_dds__Diagnostics__desc : cellguard_msg_Diagnostics_desc;
}

// The two namings share one IDL body, so a native struct is a valid sample of the ROS 2 type.
// These asserts catch a template edit that would make them diverge.
static_assert(sizeof(cellguard_msg_SafetyState) == sizeof(cellguard_msgs_msg_dds__SafetyState_));
static_assert(sizeof(cellguard_msg_VelocityOverride) == sizeof(cellguard_msgs_msg_dds__VelocityOverride_));
static_assert(sizeof(cellguard_msg_RobotState) == sizeof(cellguard_msgs_msg_dds__RobotState_));
static_assert(sizeof(cellguard_msg_ObstacleFrame) == sizeof(cellguard_msgs_msg_dds__ObstacleFrame_));
static_assert(sizeof(cellguard_msg_SkeletonFrame) == sizeof(cellguard_msgs_msg_dds__SkeletonFrame_));
static_assert(sizeof(cellguard_msg_Diagnostics) == sizeof(cellguard_msgs_msg_dds__Diagnostics_));
static_assert(sizeof(cellguard_msg_NodeHealth) == sizeof(cellguard_msgs_msg_dds__NodeHealth_));
static_assert(sizeof(cellguard_msg_ClockProbe) == sizeof(cellguard_msgs_msg_dds__ClockProbe_));
static_assert(sizeof(cellguard_msg_ClockEcho) == sizeof(cellguard_msgs_msg_dds__ClockEcho_));

}  // namespace cellguard::link
