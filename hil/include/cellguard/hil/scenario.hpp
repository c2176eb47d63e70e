#pragma once
// A HIL scenario (hil/README.md "Scenario files"): the robot's programme, the scene (non-human
// obstacles, people with joint trajectories, lighting), a timeline of faults, and the
// expectations that decide the verdict. Parsed strictly from YAML: unknown keys, wrong types,
// values out of range and inconsistent combinations are errors reported as
// file:line:column: key: reason (yaml-cpp marks). Not real-time code.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cellguard/config/config.hpp"
#include "cellguard/core/param_table.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/hil/track.hpp"
#include "cellguard/sim/scene.hpp"

namespace YAML {
class Node;
}

namespace cellguard::hil {

/// How the Kinect side of the cell is fed (scenario key `kinect`).
enum class KinectMode : std::uint8_t {
  kSkeleton = 0,  ///< noisy skeleton records on the external-skeleton DDS topic
  kDepth = 1,     ///< synthetic depth frames into the Kinect driver's shared-memory segment
};

/// Robot programme for the simulated robot (cellguard-robot, adapter sim).
struct RobotSpec {
  Eigen::Vector3d start_m{0.3, -0.3, 0.4};
  Eigen::Vector3d target_m{0.6, 0.3, 0.4};
  double speed_mps{0.25};
  double accel_mps2{1.0};
  bool repeat{false};           ///< shuttle start <-> target (default: one move)
  double dwell_s{0.5};
  double tool_radius_m{0.05};   ///< radius of the TCP ball used by the collision judge
  double reach_tolerance_m{0.02};  ///< "reached the target": TCP within this of the target
};

enum class ShapeKind : std::uint8_t { kSphere, kCapsule, kBox, kCylinder };

/// A non-human obstacle. `path` moves its reference point: sphere centre, capsule end a
/// (b = a + axis_m), box centre of its bottom face, cylinder centre of its bottom disc.
struct ObstacleSpec {
  std::string name;
  ShapeKind shape{ShapeKind::kCylinder};
  double radius_m{0.1};
  double height_m{1.0};
  Eigen::Vector3d size_m{0.2, 0.2, 0.2};  ///< box extents
  Eigen::Vector3d axis_m{0.0, 0.0, 0.3};  ///< capsule: b - a
  sim::Colour colour{sim::grey(220)};
  Track path;
  double from_s{-1e9};   ///< present from this scenario time...
  double until_s{1e9};   ///< ...until this one
};

/// A person: scripted torso, head, hands (and optionally elbows); the other joints follow
/// from body proportions (body.hpp). Rendered as spheres and capsules.
struct PersonSpec {
  std::string name;
  std::uint32_t id{0};        ///< person id in skeleton records (0 = none)
  sim::Colour colour{sim::grey(200)};
  std::optional<double> facing_deg;  ///< yaw the person faces (0 = +x); default: towards the robot base
  Track torso;                ///< required
  Track head;                 ///< default: above the torso
  Track hand_left;            ///< default: hanging beside the body
  Track hand_right;
  Track elbow_left;           ///< default: between shoulder and hand
  Track elbow_right;
  double from_s{-1e9};
  double until_s{1e9};
  /// The Kinect does not see the person in [hidden_from_s, hidden_until_s) (occluded; skeleton
  /// path only): `kinect_hidden: {from_s, until_s}`.
  double hidden_from_s{1e9};
  double hidden_until_s{1e9};
};

/// People a scenario may script: more than the skeleton record holds (kMaxPersons), so the
/// "over capacity" case can be tested; the skeleton feeder reports the first kMaxPersons it sees
/// and flags the frame truncated.
inline constexpr std::size_t kMaxScenarioPeople = 8;

/// Light gain keys: the gain steps to `gain` at t_s (over ramp_s, linearly, when > 0).
struct LightKey {
  double t_s{0.0};
  double gain{1.0};
  double ramp_s{0.0};
};

enum class FaultKind : std::uint8_t {
  kDrop = 0,          ///< a sensor stream writes nothing
  kFreeze = 1,        ///< a sensor stream repeats its last frame (same content / same sequence)
  kDelay = 2,         ///< a sensor stream delivers its frames delay_ms late (stamped at capture)
  kCorrupt = 3,       ///< a sensor stream delivers corrupt frames (wrong size / invalid values)
  kRobotStateLoss = 4,  ///< robot state stops reaching the controller (link relay drops it)
  kKillController = 5,  ///< kill -9 the controller
  kHangController = 6,  ///< SIGSTOP the controller (SIGCONT after duration_s when > 0)
  kLighting = 7,        ///< the light gain changes to `gain` (a light switched)
};

enum class StreamSel : std::uint8_t { kNone = 0, kCamera = 1, kKinect = 2 };

struct FaultSpec {
  FaultKind kind{FaultKind::kDrop};
  double t_s{0.0};
  double duration_s{0.0};  ///< 0 = until the end of the scenario
  StreamSel stream{StreamSel::kNone};
  double delay_ms{0.0};    ///< kDelay
  double gain{1.0};        ///< kLighting
  int line{0};             ///< where it was written (messages)
};

/// A timing expectation: the raw figure must be <= max_ms + allowance_ms. max_ms < 0 = derive
/// it from the configuration ("auto"); `set` false = not judged (still reported).
struct TimingExpect {
  bool set{false};
  double max_ms{-1.0};
  double allowance_ms{0.0};
};

/// Tracking-error experiment (paper §5.1): RMSE of the raw skeleton measurements and of the
/// controller's Kalman estimates against the scripted trajectory.
struct TrackingExpect {
  bool set{false};
  double max_rmse_m{0.05};
  std::vector<core::JointId> joints{core::JointId::kHead};
  int axis{0};  ///< 0 = x, 1 = y, 2 = z (the paper's X_r axis = 0); 3-D RMSE is reported too
  std::string person;  ///< person whose joints are judged ("" = the first)
};

struct Expectations {
  int max_collisions{0};
  /// A contact of the TCP ball with the robot at standstill (every sample of the contact at
  /// <= 1 mm/s; a person walking into a robot at rest): ISO/TS 15066 SSM promises standstill at
  /// contact, not that no contact happens. Counted apart from collisions (a contact while the
  /// robot moves) and, like them, a failure unless the scenario allows it with a reason
  /// (`contact_at_rest: {allowed: true, reason: "..."}`; hil/README.md "Judging").
  bool contact_at_rest_allowed{false};
  std::string contact_at_rest_reason;
  std::optional<double> min_separation_m;
  std::optional<bool> reached_target;
  std::vector<core::SafetyMode> modes_seen;      ///< each must occur (applied by the robot)
  std::vector<core::SafetyMode> modes_not_seen;  ///< none may occur after the scenario started
  std::vector<core::SafetyMode> modes_any;       ///< at least one of them must occur
  bool hazard_expected{true};                    ///< a hazard enters rho: reaction is judged
  TimingExpect reaction{true, -1.0, 0.0};        ///< auto: one sensor frame period + 5 ms
  /// Modes that count as the reaction (empty: any hazard mode, i.e. not normal/protective stop).
  std::vector<core::SafetyMode> reaction_modes;
  std::string hazard_of;                         ///< onset from this obstacle/person only ("" = any)
  std::optional<core::BodyPart> hazard_part;     ///< ...and this body part of a person
  /// Ground-truth onset of the hazard (README "Judging"): kWithinRho = a hazard primitive
  /// within rho (planar) of the TCP; kInView = and the overhead camera sees the obstacle or
  /// person; kDangerIndex = and the true closing speed exceeds F (head) / F_h (arm).
  enum class Onset : std::uint8_t { kWithinRho, kInView, kDangerIndex } onset{Onset::kWithinRho};
  TimingExpect e2e_p99{true, 5.0, 0.0};
  TimingExpect stop_after_fault{true, -1.0, 0.0};  ///< auto: per fault (README)
  TrackingExpect tracking;
  /// ISO/TS 15066 judged against the truth (SR-03): the longest time a closing robot point may
  /// spend inside S_p, judged with the human-speed model of the run's cell. On by default
  /// wherever people are present (`ssm: off` to report only).
  struct SsmExpect {
    bool set{true};
    double max_violation_ms{0.0};
  } ssm;
  /// Camera obstacles per frame must be within [min, max] in at least `fraction` of the
  /// camera frames of the scenario (no invented blobs, none lost: the lighting scenario).
  struct CameraObstacles {
    bool set{false};
    std::uint32_t min{0};
    std::uint32_t max{core::kMaxObstacles};
    double fraction{0.98};
  } camera_obstacles;
  /// Phantom check (issue 15): in at least `fraction` of the trusted camera frames, the total
  /// blob area (sum of the obstacles' contour areas, input px) is at most max_area_ratio x the
  /// truth's projected area (each present primitive's bounding box projected into the image)
  /// + margin_px. One giant blob from a light change fails it; blind frames (flagged
  /// learning / lighting unknown: the controller stops) are counted and reported, not phantoms.
  struct CameraPhantom {
    bool set{false};
    double max_area_ratio{1.5};
    double margin_px{2000.0};
    double fraction{0.98};
  } camera_phantom;
};

struct SkeletonNoise {
  double sigma_m{0.02};       ///< isotropic Gaussian joint noise (Kinect v1 skeletons: 10-30 mm)
  double dropout{0.0};        ///< probability a joint is missing in a frame
  double confidence{0.9};
};

struct Scenario {
  std::string name;
  std::string description;
  std::string reference;      ///< e.g. "paper §5.2.1"
  std::string file;           ///< path it was read from
  double duration_s{10.0};
  std::uint64_t seed{1};
  KinectMode kinect{KinectMode::kSkeleton};
  SkeletonNoise skeleton_noise{};
  RobotSpec robot{};
  std::vector<LightKey> lighting;  ///< sorted by t_s; empty = gain 1
  std::vector<ObstacleSpec> obstacles;
  std::vector<PersonSpec> people;
  std::vector<FaultSpec> faults;   ///< sorted by t_s
  Expectations expect{};
  std::string controller_config_yaml;  ///< YAML map merged over the derived cell YAML ("" = none)
  std::string allowance_note;          ///< why a timing allowance is granted (reported)
  /// `requirements: [SR-04, SR-03]`: the SPEC §10 requirements this scenario verifies
  /// (CONVENTIONS 1; the audit's requirement -> test matrix). Each entry is "SR-" and two digits.
  std::vector<std::string> requirements;

  /// Light gain at scenario time t_s (lighting keys and kLighting faults).
  [[nodiscard]] double light_gain(double t_s) const noexcept;
  /// True when the scenario contains a fault of that kind.
  [[nodiscard]] bool has_fault(FaultKind k) const noexcept;
};

/// One problem of a scenario file: file, 1-based line and column (0 when unknown), key and
/// reason; format() gives "file:line:column: key: reason" (the configuration's error type: both
/// are read by the same strict YAML reader).
using ScenarioError = config::ConfigError;

// ---- the names of the scenario's enums (one table each) -------------------------------------

inline constexpr core::EnumName kKinectModeNameList[] = {
    {static_cast<std::int64_t>(KinectMode::kSkeleton), "skeleton"},
    {static_cast<std::int64_t>(KinectMode::kDepth), "depth"},
};
inline constexpr core::EnumNames kKinectModeNames{kKinectModeNameList};
inline constexpr core::EnumName kShapeKindNameList[] = {
    {static_cast<std::int64_t>(ShapeKind::kSphere), "sphere"},
    {static_cast<std::int64_t>(ShapeKind::kCapsule), "capsule"},
    {static_cast<std::int64_t>(ShapeKind::kBox), "box"},
    {static_cast<std::int64_t>(ShapeKind::kCylinder), "cylinder"},
};
inline constexpr core::EnumNames kShapeKindNames{kShapeKindNameList};
inline constexpr core::EnumName kFaultKindNameList[] = {
    {static_cast<std::int64_t>(FaultKind::kDrop), "drop"},
    {static_cast<std::int64_t>(FaultKind::kFreeze), "freeze"},
    {static_cast<std::int64_t>(FaultKind::kDelay), "delay"},
    {static_cast<std::int64_t>(FaultKind::kCorrupt), "corrupt"},
    {static_cast<std::int64_t>(FaultKind::kRobotStateLoss), "robot_state_loss"},
    {static_cast<std::int64_t>(FaultKind::kKillController), "kill_controller"},
    {static_cast<std::int64_t>(FaultKind::kHangController), "hang_controller"},
    {static_cast<std::int64_t>(FaultKind::kLighting), "lighting"},
};
inline constexpr core::EnumNames kFaultKindNames{kFaultKindNameList};
inline constexpr core::EnumName kStreamSelNameList[] = {
    {static_cast<std::int64_t>(StreamSel::kNone), "none"},
    {static_cast<std::int64_t>(StreamSel::kCamera), "camera"},
    {static_cast<std::int64_t>(StreamSel::kKinect), "kinect"},
};
inline constexpr core::EnumNames kStreamSelNames{kStreamSelNameList};
/// The streams a sensor fault may name (kStreamSelNames without "none").
inline constexpr core::EnumNames kSensorStreamNames{kStreamSelNameList + 1, 2};
inline constexpr core::EnumName kOnsetNameList[] = {
    {static_cast<std::int64_t>(Expectations::Onset::kWithinRho), "within_rho"},
    {static_cast<std::int64_t>(Expectations::Onset::kInView), "in_view"},
    {static_cast<std::int64_t>(Expectations::Onset::kDangerIndex), "danger_index"},
};
inline constexpr core::EnumNames kOnsetNames{kOnsetNameList};

struct ScenarioResult {
  std::optional<Scenario> scenario;  ///< set only when errors is empty
  std::vector<ScenarioError> errors;
  [[nodiscard]] bool ok() const noexcept { return scenario.has_value(); }
};

/// Parses a scenario file. The scenario's name defaults to the file's stem.
[[nodiscard]] ScenarioResult parse_scenario_file(const std::string& path);
/// Parses scenario text; `file` is used in messages and for the default name.
[[nodiscard]] ScenarioResult parse_scenario_string(const std::string& text, const std::string& file);

/// YAML spellings of modes and joints ("avoid_obstacle", "hand_right", ...).
[[nodiscard]] const char* mode_name(core::SafetyMode m) noexcept;
[[nodiscard]] bool parse_mode(const std::string& s, core::SafetyMode& out) noexcept;
[[nodiscard]] const char* joint_name(core::JointId j) noexcept;
[[nodiscard]] bool parse_joint(const std::string& s, core::JointId& out) noexcept;
[[nodiscard]] const char* fault_name(FaultKind k) noexcept;
[[nodiscard]] const char* stream_name(StreamSel s) noexcept;

}  // namespace cellguard::hil
