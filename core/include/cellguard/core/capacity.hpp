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

}  // namespace cellguard::core
