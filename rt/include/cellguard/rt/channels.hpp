#pragma once
// The rings and channels around the control loop, with their fixed capacities (STYLE 8).
// Producers: camera / Kinect driver threads, the DDS robot-state and external-skeleton
// receivers. Consumers of the loop's output: the DDS publisher, the record writer, the logger.
// All are large objects: create them once at start-up (e.g. std::make_unique) and keep them.
#include <cstddef>

#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/latest_value.hpp"
#include "cellguard/rt/loop_events.hpp"
#include "cellguard/rt/record_format.hpp"
#include "cellguard/rt/spsc_ring.hpp"

namespace cellguard::rt {

inline constexpr std::size_t kCameraRingCapacity = 8;     ///< 30 Hz: 260 ms of backlog
inline constexpr std::size_t kSkeletonRingCapacity = 16;  ///< 30 Hz: 530 ms
inline constexpr std::size_t kRobotRingCapacity = 64;     ///< up to 1 kHz: 64 ms
inline constexpr std::size_t kOutputRingCapacity = 256;   ///< 256 ticks for the publisher
inline constexpr std::size_t kRecordRingCapacity = 4096;  ///< about 1.5 s of entries at 1 kHz
inline constexpr std::size_t kEventRingCapacity = 512;    ///< state changes and faults

using CameraRing = SpscRing<core::ObstacleFrame, kCameraRingCapacity>;
using SkeletonRing = SpscRing<core::SkeletonFrame, kSkeletonRingCapacity>;
using RobotRing = SpscRing<core::RobotState, kRobotRingCapacity>;
/// Latest-value alternatives for the newest-only streams.
using CameraChannel = LatestValue<core::ObstacleFrame>;
using RobotChannel = LatestValue<core::RobotState>;

using OutputRing = SpscRing<core::TickOutputs, kOutputRingCapacity>;
using RecordRing = SpscRing<record::RecordSlot, kRecordRingCapacity>;
using EventRing = SpscRing<LoopEvent, kEventRingCapacity>;

}  // namespace cellguard::rt
