#include "cellguard/link/params.hpp"

namespace cellguard::link {

core::Status validate(const LinkParams& p) noexcept {
  using core::Status;
  using core::StatusCode;
  // DDSI maps a domain id to UDP ports; 232 is the largest id the default port mapping allows.
  if (p.domain_id > 232) {
    return Status::error(StatusCode::kOutOfRange, "link.domain_id", "must be in [0, 232]");
  }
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
  if (!(p.override_deadline_ns >= 1'000'000 && p.override_deadline_ns <= 1'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "link.override_deadline_ms", "must be in [1, 1000] ms");
  }
  if (!(p.override_lease_ns >= p.override_deadline_ns && p.override_lease_ns <= 10'000'000'000)) {
    return Status::error(StatusCode::kInconsistent, "link.override_lease_ms",
                         "must be at least link.override_deadline_ms and at most 10000 ms");
  }
  if (!(p.robot_state_deadline_ns >= 1'000'000 && p.robot_state_deadline_ns <= 1'000'000'000)) {
    return Status::error(StatusCode::kOutOfRange, "link.robot_state_deadline_ms", "must be in [1, 1000] ms");
  }
  if (!(p.diagnostics_period_ns == 0 ||
        (p.diagnostics_period_ns >= 10'000'000 && p.diagnostics_period_ns <= 60'000'000'000))) {
    return Status::error(StatusCode::kOutOfRange, "link.diagnostics_period_ms",
                         "must be 0 (off) or in [10, 60000] ms");
  }
  if (p.publish_obstacles && p.subscribe_obstacles) {
    return Status::error(StatusCode::kInconsistent, "link.publish_obstacles",
                         "a controller that takes its camera stream from DDS has no local frames to publish");
  }
  if (p.publish_skeletons && p.subscribe_skeletons) {
    return Status::error(StatusCode::kInconsistent, "link.publish_skeletons",
                         "a controller that takes its Kinect stream from DDS has no local frames to publish");
  }
  return Status::success();
}

}  // namespace cellguard::link
