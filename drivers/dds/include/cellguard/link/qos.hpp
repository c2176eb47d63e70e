#pragma once
// QoS of every topic, in one place (the choices are justified in drivers/dds/README.md).
#include <cstdint>
#include <memory>

#include "cellguard/link/params.hpp"
#include "cellguard/link/topics.hpp"

struct dds_qos;  // Cyclone's dds_qos_t

namespace cellguard::link {

enum class Role : unsigned char { kWriter, kReader };

struct QosDeleter {
  void operator()(dds_qos* q) const noexcept;
};
using QosPtr = std::unique_ptr<dds_qos, QosDeleter>;

/// History depth of a reader of the override stream: the robot interface takes every sample
/// in order (sequence check), applies the newest.
inline constexpr int32_t kOverrideReaderDepth = 8;
/// Writer history of sensor frames: a short burst survives a slow reader; older frames are
/// worthless to the tracker.
inline constexpr int32_t kFrameWriterDepth = 4;
inline constexpr int32_t kFrameReaderDepth = 8;
/// Longest a reliable write may block on a full writer history before it fails (counted).
inline constexpr std::int64_t kMaxBlockingNs = 1'000'000;

/// The QoS for a topic and role under these parameters. Not real-time (start-up).
[[nodiscard]] QosPtr make_qos(Topic t, Role r, const LinkParams& p);

}  // namespace cellguard::link
