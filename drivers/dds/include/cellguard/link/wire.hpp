#pragma once
// The generated wire types (idl/cellguard_types.idl.in) under short C++ names. Both namings
// (native and ROS 2) are generated from one IDL body, so their C structs and serialisation
// programs are identical; cellguard always uses the native structs and picks the descriptor
// (which carries the type name) per naming at topic creation (topics.hpp).
#include "cellguard_types.h"
#include "cellguard_types_ros2.h"

namespace cellguard::link::wire {

using Vec3 = cellguard_msg_Vec3;
using Quaternion = cellguard_msg_Quaternion;
using SafetyState = cellguard_msg_SafetyState;
using VelocityOverride = cellguard_msg_VelocityOverride;
using Capsule = cellguard_msg_Capsule;
using RobotState = cellguard_msg_RobotState;
using Obstacle = cellguard_msg_Obstacle;
using ObstacleFrame = cellguard_msg_ObstacleFrame;
using Joint = cellguard_msg_Joint;
using Person = cellguard_msg_Person;
using SkeletonFrame = cellguard_msg_SkeletonFrame;
using Diagnostics = cellguard_msg_Diagnostics;
using NodeHealth = cellguard_msg_NodeHealth;
using ClockProbe = cellguard_msg_ClockProbe;
using ClockEcho = cellguard_msg_ClockEcho;

}  // namespace cellguard::link::wire
