#include "cellguard/link/params.hpp"

namespace cellguard::link {

core::Status validate(const LinkParams& p) noexcept {
  using core::Status;
  using core::StatusCode;
  if (const Status s = core::check_table(kLinkTable, &p); !s.ok()) return s;
  if (p.partition.size() > 63) {
    return Status::error(StatusCode::kOutOfRange, "link.partition", "must be at most 63 characters");
  }
  for (char c : p.partition) {
    // DDS partition names are patterns: wildcards would silently join other cells.
    if (c == '*' || c == '?' || c == '[' || c == ']' || c == '\\') {
      return Status::error(StatusCode::kOutOfRange, "link.partition",
                           "must not contain wildcard characters (* ? [ ] \\)");
    }
  }
  if (p.override_lease_ns < p.override_deadline_ns) {
    return Status::error(StatusCode::kInconsistent, "link.override_lease_ms",
                         "must be at least link.override_deadline_ms and at most 10000 ms");
  }
  if (p.publish_obstacles && p.subscribe_obstacles) {
    return Status::error(StatusCode::kInconsistent, "link.publish_obstacles",
                         "a controller that takes its camera stream from DDS has no local frames to publish");
  }
  if (p.publish_skeletons && p.subscribe_skeletons) {
    return Status::error(StatusCode::kInconsistent, "link.publish_skeletons",
                         "a controller that takes its Kinect stream from DDS has no local frames to publish");
  }
  if (const Status s = validate(p.security); !s.ok()) return s;
  // Cyclone's access-control plugin reads domain ids up to 230 in governance and permissions.
  if (p.security.enabled && p.domain_id > 230) {
    return Status::error(StatusCode::kOutOfRange, "link.domain_id", "must be in [0, 230] when link.security.enabled is true");
  }
  return Status::success();
}

}  // namespace cellguard::link
