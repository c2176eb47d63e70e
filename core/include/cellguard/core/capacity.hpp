#pragma once
// Named fixed capacities of cellguard's records and state (STYLE 8).
// Everything the control loop touches is sized by these at compile time.
#include <cstddef>

namespace cellguard::core {

inline constexpr std::size_t kMaxObstacles = 16;   ///< overhead-camera blobs per frame
inline constexpr std::size_t kMaxPersons = 4;      ///< persons per skeleton frame / tracked
inline constexpr std::size_t kMaxJoints = 15;      ///< joints per person (JointId::kCount)
inline constexpr std::size_t kMaxCapsules = 8;     ///< robot link capsules in RobotState
inline constexpr std::size_t kMaxSkeletonFramesPerTick = 4;  ///< skeleton frames one tick may ingest

// Speed and separation monitoring (SPEC §7, SR-03): every human point against every robot point.
/// Human primitives of one person: every valid joint (a point) and every bone between two valid
/// joints (a segment): 15 + 15 (enumerated over every validity pattern in tests/core/test_ssm.cpp).
inline constexpr std::size_t kMaxHumanPrimitives = kMaxJoints + 15;
/// Robot primitives: the link capsules, or the TCP point when the robot publishes none.
inline constexpr std::size_t kMaxRobotPrimitives = kMaxCapsules;
/// Persons of unknown speed kept from skeleton frames (over the tracker's capacity, or every
/// joint below the confidence floor): SPEC §7 "Unknown is human".
inline constexpr std::size_t kMaxUnknownPersons = kMaxPersons;
/// SSM pairs in one tick at most: tracked and unknown persons' primitives against every robot
/// primitive, plus camera blobs taken for humans against every robot primitive.
inline constexpr std::size_t kMaxSsmPairs =
    (kMaxPersons + kMaxUnknownPersons) * kMaxHumanPrimitives * kMaxRobotPrimitives + kMaxObstacles * kMaxRobotPrimitives;
/// Each pair constrains the command along its direction and along that direction tilted by its
/// uncertainty (ssm_monitor.cpp): two constraints per pair at most.
inline constexpr std::size_t kMaxSsmConstraints = 2 * kMaxSsmPairs;
/// Every velocity constraint of one tick: "no approach" per non-human obstacle, plus SSM.
inline constexpr std::size_t kMaxConstraints = kMaxObstacles + kMaxSsmConstraints;

}  // namespace cellguard::core
