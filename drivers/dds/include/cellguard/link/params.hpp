#pragma once
// Parameters of the robot link (Cyclone DDS), mapped from the `link:` section of the cell YAML
// by config/. Durations in ns (YAML in ms). validate() names fields by their YAML key path.
#include <cstdint>
#include <string>

#include "cellguard/core/status.hpp"

namespace cellguard::link {

/// Type and topic naming on the wire (SPEC §9).
enum class Naming : std::uint8_t {
  kCellguard = 0,  ///< topics "cellguard/<name>", types cellguard::msg::<Name>
  kRos2 = 1,       ///< topics "rt/cellguard/<name>", types cellguard_msgs::msg::dds_::<Name>_
};

/// Everything both ends of the link must agree on, plus what this process publishes.
struct LinkParams {
  std::uint32_t domain_id{0};           ///< DDS domain; one cell per domain, or...
  std::string partition{"cell"};        ///< ...one cell per partition within a domain
  Naming naming{Naming::kCellguard};
  /// Optional Cyclone DDS XML configuration (network interface, peers). Empty: Cyclone's
  /// defaults, which honour the CYCLONEDDS_URI environment variable.
  std::string dds_config{};

  /// Override stream: the robot interface stops when no override arrives for this long
  /// (offered deadline of the controller's writer = requested deadline of the robot's reader).
  std::int64_t override_deadline_ns{20'000'000};
  /// MANUAL_BY_TOPIC liveliness lease of the override writer: every write asserts it, so a hung
  /// loop (no writes) loses liveliness even though the process is alive.
  std::int64_t override_lease_ns{50'000'000};
  /// Robot state stream: requested deadline on the controller's reader (diagnostics; the loop's
  /// own watchdog is watchdog.robot.max_age_ms).
  std::int64_t robot_state_deadline_ns{20'000'000};
  /// Diagnostics publication period (0 = not published).
  std::int64_t diagnostics_period_ns{100'000'000};

  bool publish_safety_state{true};
  bool publish_obstacles{false};   ///< local camera frames to cellguard/obstacles (monitoring)
  bool publish_skeletons{false};   ///< local Kinect frames to cellguard/skeletons (monitoring)
  bool subscribe_obstacles{false};           ///< camera stream from a remote camera node
  bool subscribe_skeletons{false};           ///< Kinect stream from a remote Kinect node
  bool subscribe_external_skeletons{false};  ///< third-party body tracker stream
  /// Peers stamp with this host's CLOCK_MONOTONIC (same host, or PTP-synchronised): keep their
  /// capture stamps instead of stamping on receipt (see InputLimits::peer_clock_shared).
  bool shared_clock{false};
};

/// Range checks of the link parameters on their own (cross-checks against the loop and the
/// SSM reaction time are in config/). field = YAML key path ("link.override_deadline_ms").
[[nodiscard]] core::Status validate(const LinkParams& p) noexcept;

}  // namespace cellguard::link
