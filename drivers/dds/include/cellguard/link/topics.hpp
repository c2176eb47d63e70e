#pragma once
// The topics of the link (SPEC §9): names and type descriptors per naming convention.
#include <cstdint>
#include <string>

#include "cellguard/link/params.hpp"

struct dds_topic_descriptor;  // Cyclone's dds_topic_descriptor_t

namespace cellguard::link {

enum class Topic : std::uint8_t {
  kSafetyState = 0,       ///< controller -> monitors, 1 kHz
  kVelocityOverride,      ///< controller -> robot interface, 1 kHz
  kRobotState,            ///< robot interface -> controller, every robot period
  kObstacles,             ///< camera node (local or remote) -> controller / monitors
  kSkeletons,             ///< Kinect node (local or remote) -> controller / monitors
  kExternalSkeletons,     ///< third-party body tracker -> controller
  kDiagnostics,           ///< controller -> monitors, 10 Hz
  kNodeHealth,            ///< sensor node -> controller / monitors, 10 Hz
  kClockProbe,            ///< any process -> its peers: clock offset request (10 Hz)
  kClockEcho,             ///< the answer to a clock probe
  kCount,
};
inline constexpr std::size_t kTopicCount = static_cast<std::size_t>(Topic::kCount);

/// Topic name without prefix, e.g. "cellguard/velocity_override" (static storage).
[[nodiscard]] const char* topic_base_name(Topic t) noexcept;

/// Topic name on the wire: base name, with "rt/" in front under the ROS 2 convention.
[[nodiscard]] std::string topic_name(Topic t, Naming n);

/// Type descriptor (type name, serialisation program) of a topic under a naming convention.
[[nodiscard]] const dds_topic_descriptor& topic_descriptor(Topic t, Naming n) noexcept;

}  // namespace cellguard::link
