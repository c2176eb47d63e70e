#pragma once
// Parameters of the robot link (Cyclone DDS), mapped from the `link:` section of the cell YAML
// by config/. Durations in ns (YAML in ms). Every key has a row in kLinkTable below
// (core/param_table.hpp), which drives validate()'s range checks, the loader and the reference.
#include <cstdint>
#include <string>

#include "cellguard/core/param_table.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/link/security_params.hpp"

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
  /// DDS Security (SR-13): authentication, access control and signed/encrypted topics.
  SecurityParams security{};
};

inline constexpr core::EnumName kNamingNameList[] = {
    {static_cast<std::int64_t>(Naming::kCellguard), "cellguard"},
    {static_cast<std::int64_t>(Naming::kRos2), "ros2"},
};
/// link.naming's names.
inline constexpr core::EnumNames kNamingNames{kNamingNameList};

inline constexpr core::Param kLinkRows[] = {
    // DDSI maps a domain id to UDP ports; 232 is the largest id the default port mapping allows.
    core::number<&LinkParams::domain_id>("link.domain_id", 0, 232, "", "DDS domain: one cell per domain, or..."),
    core::text<&LinkParams::partition>("link.partition", "...one cell per partition (<= 63 characters, no wildcards)"),
    core::choice<&LinkParams::naming>("link.naming", kNamingNames,
                                      "topic and type names: cellguard, or ros2 (rt/cellguard/..., cellguard_msgs::msg::dds_::X_)"),
    core::text<&LinkParams::dds_config>("link.dds_config",
                                        "Cyclone XML or file:// URI; \"\" = Cyclone's defaults / CYCLONEDDS_URI"),
    core::duration_ms<&LinkParams::override_deadline_ns>("link.override_deadline_ms", 1, 1'000,
                                                         "the robot stops when no override arrives for this long (SR-02)"),
    core::duration_ms<&LinkParams::override_lease_ns>("link.override_lease_ms", 1, 10'000,
                                                      "MANUAL_BY_TOPIC liveliness lease of the override (>= deadline)"),
    core::duration_ms<&LinkParams::robot_state_deadline_ns>("link.robot_state_deadline_ms", 1, 1'000,
                                                            "requested deadline on robot state (diagnostics)"),
    core::duration_ms<&LinkParams::diagnostics_period_ns>("link.diagnostics_period_ms", 10, 60'000,
                                                          "diagnostics publication period; 0 = off", core::kParamZeroIsOff),
    core::flag<&LinkParams::publish_safety_state>("link.publish_safety_state", "publish cellguard/safety_state"),
    core::flag<&LinkParams::publish_obstacles>("link.publish_obstacles", "publish local camera frames (monitoring)"),
    core::flag<&LinkParams::publish_skeletons>("link.publish_skeletons", "publish local Kinect frames (monitoring)"),
    core::flag<&LinkParams::subscribe_obstacles>("link.subscribe_obstacles", "camera stream from a remote camera node"),
    core::flag<&LinkParams::subscribe_skeletons>("link.subscribe_skeletons", "Kinect stream from a remote Kinect node"),
    core::flag<&LinkParams::subscribe_external_skeletons>("link.subscribe_external_skeletons",
                                                          "third-party body tracker stream"),
    core::flag<&LinkParams::shared_clock>("link.shared_clock",
                                          "DDS peers share this host's monotonic clock (same host, PTP): keep their stamps"),
    core::section<&LinkParams::security>("link.security", kSecurityTable),
};
/// Every YAML key under link.
inline constexpr core::ParamTable kLinkTable{kLinkRows};

/// Checks every row's range (kLinkTable), then the consistency between keys (cross-checks
/// against the loop and the SSM reaction time are in config/). field = YAML key path.
[[nodiscard]] core::Status validate(const LinkParams& p) noexcept;

}  // namespace cellguard::link
