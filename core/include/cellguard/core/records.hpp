#pragma once
// Fixed-size records exchanged between drivers, the control loop, the robot link and the log.
// All are trivially copyable aggregates with explicit widths, so they travel through SPSC rings,
// the binary record log and DDS unchanged (SPEC §1, §9). Units are in the field names (SPEC §2);
// every stamp is CLOCK_MONOTONIC nanoseconds of the *capture* of the underlying sensor data.
#include <array>
#include <cstdint>
#include <type_traits>

#include "cellguard/core/capacity.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::core {

// ---------------------------------------------------------------------------------------------
// Streams and their health
// ---------------------------------------------------------------------------------------------

/// Input streams of the control loop.
enum class StreamId : std::uint8_t {
  kCamera = 0,            ///< overhead camera obstacles (global vision)
  kKinect = 1,            ///< built-in Kinect skeletons
  kRobot = 2,             ///< robot state from the robot interface
  kExternalSkeleton = 3,  ///< optional skeletons from an external tracker over DDS
  kCount = 4,
};
inline constexpr std::size_t kStreamCount = static_cast<std::size_t>(StreamId::kCount);

/// Health of one stream as seen by the watchdogs (rt) and by the supervisor's own checks.
enum class StreamHealth : std::uint8_t {
  kOk = 0,
  kDisabled = 1,  ///< not configured for this cell; ignored
  kMissing = 2,   ///< nothing received yet
  kStale = 3,     ///< newest record older than the stream's maximum age
  kFrozen = 4,    ///< sequence or content not advancing
  kInvalid = 5,   ///< non-finite, out of range, time going backwards
  kNotReady = 6,  ///< driver alive but not yet able to see (e.g. background still learning)
};

/// Severity order of stream health, defined once for core and rt:
/// Ok = Disabled < NotReady < Missing < Stale < Frozen < Invalid.
constexpr int severity(StreamHealth h) noexcept {
  switch (h) {
    case StreamHealth::kOk:
    case StreamHealth::kDisabled:
      return 0;
    case StreamHealth::kNotReady:
      return 1;
    case StreamHealth::kMissing:
      return 2;
    case StreamHealth::kStale:
      return 3;
    case StreamHealth::kFrozen:
      return 4;
    case StreamHealth::kInvalid:
      return 5;
  }
  return 5;  // a value outside the enum is the worst case
}

/// The worse of two healths (the first on a tie).
constexpr StreamHealth worse(StreamHealth a, StreamHealth b) noexcept { return severity(a) >= severity(b) ? a : b; }

/// Why a record was rejected for its content (SPEC §8, SR-01), by the source that received it
/// (a DDS receiver, a driver) or by the supervisor's own checks. Counted per stream and reason
/// (SupervisorCounters::invalid_by_reason, the diagnostics), the newest in SafetyState.
enum class InvalidReason : std::uint8_t {
  kNone = 0,
  kNonFinite = 1,      ///< NaN or Inf somewhere in the record
  kOutOfRange = 2,     ///< position, speed, ratio, confidence or stamp beyond its limit
  kBadCode = 3,        ///< an enum code or flag that is not defined
  kCapacity = 4,       ///< a count larger than the fixed capacity
  kInconsistent = 5,   ///< fields that contradict each other
  kSequence = 6,       ///< sequence number not increasing (a repeated or replayed record)
  kStamp = 7,          ///< capture stamp <= 0, in the future, or going backwards
  kSourceFlagged = 8,  ///< the driver flagged the frame bad (empty, mis-sized, all-invalid depth, unmappable blob)
  kCount = 9,
};
inline constexpr std::size_t kInvalidReasonCount = static_cast<std::size_t>(InvalidReason::kCount);

/// Short name of a reason ("non_finite", ...; static storage).
constexpr const char* to_string(InvalidReason r) noexcept {
  switch (r) {
    case InvalidReason::kNone: return "none";
    case InvalidReason::kNonFinite: return "non_finite";
    case InvalidReason::kOutOfRange: return "out_of_range";
    case InvalidReason::kBadCode: return "bad_code";
    case InvalidReason::kCapacity: return "capacity";
    case InvalidReason::kInconsistent: return "inconsistent";
    case InvalidReason::kSequence: return "sequence";
    case InvalidReason::kStamp: return "stamp";
    case InvalidReason::kSourceFlagged: return "source_flagged";
    case InvalidReason::kCount: break;
  }
  return "unknown";
}

/// A record that a source rejected for its content still travels to the loop, as a marker:
/// bit 23 of its flags set, the reason in bits 24-31, its stamp the local receive time, nothing
/// else valid. It takes the same ring as a good record, so the rejection reaches the supervisor
/// in the same tick budget (the stream is invalid: protective stop, SR-01). The bits are the
/// same in ObstacleFrame, SkeletonFrame and RobotState flags; a record from outside carrying
/// them is itself rejected (bad code).
inline constexpr std::uint32_t kRecordRejected = 1U << 23;
inline constexpr std::uint32_t kRecordRejectMask = 0xFF800000U;  ///< bits 23-31
constexpr std::uint32_t rejected_flags(InvalidReason r) noexcept {
  return kRecordRejected | (static_cast<std::uint32_t>(r) << 24);
}
constexpr bool is_rejected(std::uint32_t flags) noexcept { return (flags & kRecordRejected) != 0U; }
constexpr InvalidReason rejected_reason(std::uint32_t flags) noexcept {
  const std::uint32_t code = flags >> 24;
  return code > 0 && code < kInvalidReasonCount ? static_cast<InvalidReason>(code) : InvalidReason::kBadCode;
}

/// Faults that are not tied to one stream. Bit flags.
enum InputFault : std::uint32_t {
  kFaultNone = 0,
  kFaultLoopOverrun = 1U << 0,      ///< consecutive deadline misses past the bound (SR-08)
  kFaultCameraHeartbeat = 1U << 1,  ///< camera driver thread stopped beating
  kFaultKinectHeartbeat = 1U << 2,  ///< Kinect driver thread stopped beating
  kFaultLinkHeartbeat = 1U << 3,    ///< robot-link receiver thread stopped beating
  kFaultAllocation = 1U << 4,       ///< heap allocation on the loop thread (strict mode)
  kFaultOperatorStop = 1U << 5,     ///< shutdown / operator request: final stop
  kFaultStartup = 1U << 6,          ///< runtime not fully started
};

/// What rt's watchdogs hand the supervisor each tick (SR-01).
struct InputHealth {
  std::array<StreamHealth, kStreamCount> stream{StreamHealth::kMissing, StreamHealth::kMissing,
                                                StreamHealth::kMissing, StreamHealth::kDisabled};
  std::uint32_t faults{kFaultNone};
};

// ---------------------------------------------------------------------------------------------
// Overhead camera (global vision, SPEC §3)
// ---------------------------------------------------------------------------------------------

struct PixelRect {
  std::int32_t x{0};
  std::int32_t y{0};
  std::int32_t w{0};
  std::int32_t h{0};
};

/// One blob: bounding rectangle of an external contour, in image pixels (input resolution)
/// and on the world working plane. The world footprint is the axis-aligned box (in the world
/// frame) enclosing the back-projected rectangle corners.
struct Obstacle {
  PixelRect px{};
  std::int32_t area_px{0};  ///< contour area at input resolution
  std::int32_t reserved{0};
  Vec3 center_m{};          ///< footprint centre on the plane z = plane_z_m
  double length_m{0.0};     ///< footprint extent along world x (paper's L)
  double width_m{0.0};      ///< footprint extent along world y (paper's W)
};

enum ObstacleFrameFlag : std::uint32_t {
  kObstacleFlagNone = 0,
  kObstacleTruncated = 1U << 0,  ///< more blobs than kMaxObstacles; largest kept, rest counted
  kObstacleFrozen = 1U << 1,     ///< frame content identical to the previous frame
  kObstacleLearning = 1U << 2,   ///< background model still being built: camera is blind
  kObstacleFrameBad = 1U << 3,   ///< empty or mis-sized frame
};

struct ObstacleFrame {
  std::int64_t stamp_ns{0};  ///< capture time
  std::uint64_t seq{0};      ///< driver frame counter, strictly increasing
  double threshold{0.0};     ///< difference threshold used (grey levels)
  std::uint32_t flags{kObstacleFlagNone};
  std::uint32_t count{0};    ///< valid entries in obstacles
  std::uint32_t dropped{0};  ///< blobs beyond capacity in this frame
  std::uint32_t reserved{0};
  std::array<Obstacle, kMaxObstacles> obstacles{};
};

// ---------------------------------------------------------------------------------------------
// Skeletons (SPEC §4)
// ---------------------------------------------------------------------------------------------

/// The joints cellguard tracks: NiTE's upper-body set with wrists in place of feet, since an
/// overhead robot cell cares about hands and wrists, not feet.
enum class JointId : std::uint8_t {
  kHead = 0,
  kNeck,
  kTorso,
  kShoulderLeft,
  kShoulderRight,
  kElbowLeft,
  kElbowRight,
  kWristLeft,
  kWristRight,
  kHandLeft,
  kHandRight,
  kHipLeft,
  kHipRight,
  kKneeLeft,
  kKneeRight,
  kCount,
};
static_assert(static_cast<std::size_t>(JointId::kCount) == kMaxJoints);

/// Body part used to pick a strategy (SPEC §4 classification).
enum class BodyPart : std::uint8_t { kHead, kArm, kBody };

constexpr BodyPart body_part_of(JointId j) noexcept {
  switch (j) {
    case JointId::kHead:
      return BodyPart::kHead;
    case JointId::kElbowLeft:
    case JointId::kElbowRight:
    case JointId::kWristLeft:
    case JointId::kWristRight:
    case JointId::kHandLeft:
    case JointId::kHandRight:
      return BodyPart::kArm;
    default:
      return BodyPart::kBody;
  }
}

struct Joint {
  Vec3 pos_m{};           ///< world frame
  float u_px{0.0F};       ///< depth-image column (diagnostics, detect output)
  float v_px{0.0F};       ///< depth-image row
  float confidence{0.0F}; ///< 0..1
  std::uint8_t valid{0};  ///< 1 when found in this frame
  std::uint8_t reserved[3]{};
};

struct Person {
  std::uint32_t id{0};  ///< source's person id (0 = unknown); the tracker associates anyway
  std::uint32_t reserved{0};
  std::array<Joint, kMaxJoints> joints{};
};

enum SkeletonFrameFlag : std::uint32_t {
  kSkeletonFlagNone = 0,
  kSkeletonTruncated = 1U << 0,  ///< more persons than kMaxPersons
  kSkeletonFrozen = 1U << 1,     ///< depth content identical to the previous frame
  kSkeletonFrameBad = 1U << 2,   ///< all-invalid or mis-sized depth
  kSkeletonLearning = 1U << 3,   ///< depth background still being learnt: the Kinect is blind
};

struct SkeletonFrame {
  std::int64_t stamp_ns{0};
  std::uint64_t seq{0};
  std::uint32_t flags{kSkeletonFlagNone};
  std::uint32_t count{0};  ///< valid entries in persons
  std::array<Person, kMaxPersons> persons{};
};

// ---------------------------------------------------------------------------------------------
// Robot
// ---------------------------------------------------------------------------------------------

/// 3x3 row-major matrix: a link end point's velocity per unit commanded TCP velocity.
using VelocityMap = std::array<double, 9>;

enum CapsuleFlag : std::uint32_t {
  kCapsuleFlagNone = 0,
  /// map_a/map_b are the robot's own (J_end J_tcp^+) and vel_a/vel_b are measured. Without it
  /// core assumes every point of the link moves as the TCP does (map = I, velocity = TCP's).
  kCapsuleMapsValid = 1U << 0,
};

/// A robot link as a capsule (segment a-b swept by a sphere of radius_m), with the measured
/// velocity of each end and its velocity map (convention 2). A point at fraction t along a-b
/// moves with (1 - t) vel_a + t vel_b (exact for a rigid link), and approximately with
/// ((1 - t) map_a + t map_b) V_tcp under a commanded TCP velocity V_tcp.
struct Capsule {
  Vec3 a_m{};
  Vec3 b_m{};
  double radius_m{0.0};
  Vec3 vel_a_mps{};
  Vec3 vel_b_mps{};
  VelocityMap map_a{};
  VelocityMap map_b{};
  std::uint32_t flags{kCapsuleFlagNone};
  std::uint32_t reserved{0};
};

/// The identity velocity map (a point that moves as the TCP does).
inline constexpr VelocityMap kIdentityMap{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};

enum RobotStateFlag : std::uint32_t {
  kRobotFlagNone = 0,
  kRobotAtTarget = 1U << 0,
  kRobotStopped = 1U << 1,         ///< robot interface holds a protective stop of its own
  kRobotVelocityCapable = 1U << 2, ///< accepts a Cartesian TCP velocity, not only a speed ratio
};

struct RobotState {
  std::int64_t stamp_ns{0};   ///< time the state was sampled on the robot side
  std::uint64_t seq{0};
  Vec3 tcp_pos_m{};
  Vec3 tcp_vel_mps{};         ///< measured TCP velocity
  Vec3 planned_vel_mps{};     ///< what the robot's own program would command now, unscaled (V_r)
  Vec3 path_start_m{};        ///< current motion's start P
  Vec3 path_target_m{};       ///< current motion's target P'
  /// Deceleration the robot guarantees in a protective stop for every link point (m/s^2);
  /// 0 = unknown (core uses ssm.a_stop_mps2 alone). Below ssm.a_stop_mps2 is a fault.
  double stop_decel_mps2{0.0};
  std::uint32_t flags{kRobotFlagNone};
  std::uint32_t capsule_count{0};
  std::array<Capsule, kMaxCapsules> capsules{};
  std::uint64_t applied_override_seq{0};  ///< last override the robot applied (0 = none)
};

// ---------------------------------------------------------------------------------------------
// Outputs (SPEC §7, §9)
// ---------------------------------------------------------------------------------------------

/// Safety mode, in ascending priority (SPEC §7 combination order).
enum class SafetyMode : std::uint8_t {
  kNormal = 0,
  kReplan = 1,          ///< following a re-planned path to the original target (arm, SR-05)
  kSsmReduced = 2,      ///< speed towards a human capped (SR-03)
  kAvoidObstacle = 3,   ///< non-human avoidance (SR-06)
  kArmDeflect = 4,      ///< arm deflection (SR-05)
  kHeadRetreat = 5,     ///< head retreat (SR-04)
  kHold = 6,            ///< V = 0 while a head/person is in the movement area (SR-04)
  kProtectiveStop = 7,  ///< fault: override 0, speed scale 0 (SR-01, SR-08, SR-10)
};

/// Obstacle class (SPEC §4).
enum class ObstacleClass : std::uint8_t {
  kNone = 0,
  kNonHuman = 1,
  kHumanBody = 2,
  kHumanArm = 3,
  kHumanHead = 4,
};

/// Why the supervisor is in its mode. Bit flags (64 bits); several may hold at once.
enum Reason : std::uint64_t {
  kReasonNone = 0,
  // stream faults: 4 bits per stream, at bit 4*stream
  kReasonStreamMissing = 1ULL << 0,
  kReasonStreamStale = 1ULL << 1,
  kReasonStreamFrozen = 1ULL << 2,
  kReasonStreamInvalid = 1ULL << 3,
  // bits 0..15 used by stream_reason(); others from 16
  kReasonStreamNotReady = 1ULL << 16,  ///< any required stream not ready (learning)
  kReasonLoopOverrun = 1ULL << 17,
  kReasonHeartbeat = 1ULL << 18,
  kReasonAllocation = 1ULL << 19,
  kReasonOperatorStop = 1ULL << 20,
  kReasonStartup = 1ULL << 21,
  kReasonOutputInvalid = 1ULL << 22,     ///< strategy produced something invalid (SR-10)
  kReasonRecovering = 1ULL << 23,        ///< fault cleared; waiting the recovery hold-off
  kReasonSsmStop = 1ULL << 24,           ///< separation below C + Z_d + Z_r
  kReasonSsmCap = 1ULL << 25,            ///< speed towards a human capped
  kReasonHeadDanger = 1ULL << 26,        ///< head with DI > F
  kReasonHeadInArea = 1ULL << 27,        ///< head in the movement area (hold)
  kReasonArmDanger = 1ULL << 28,         ///< arm with DI > F_h
  kReasonObstacle = 1ULL << 29,          ///< non-human obstacle approached
  kReasonObstacleEscape = 1ULL << 30,    ///< inside the escape distance: retreat
  kReasonTrackLostInZone = 1ULL << 31,   ///< person lost while in the danger zone (hold)
  kReasonHoldOff = 1ULL << 32,           ///< area clear, waiting the hold-off before resuming
  kReasonCapacity = 1ULL << 33,          ///< some input exceeded a capacity (ignored, counted)
  kReasonHumanUnseenByCamera = 1ULL << 34,  ///< Kinect sees a person near the robot, camera not
  kReasonRobotNotVelocityCapable = 1ULL << 35,  ///< deflection reduced to a speed ratio
  kReasonGateRejected = 1ULL << 36,      ///< an outlier measurement was gated this tick
  kReasonClockFault = 1ULL << 37,        ///< tick time went backwards
  kReasonSsmSpeedStop = 1ULL << 38,      ///< measured robot speed above the SSM cap: stop (SR-03)
  kReasonUnknownHuman = 1ULL << 39,      ///< a human of unknown speed (lost, over capacity, low confidence, unseen hand)
  kReasonRobotStopDecel = 1ULL << 40,    ///< robot publishes a stop deceleration below ssm.a_stop_mps2
  kReasonStaleRecord = 1ULL << 41,       ///< a record older than its stream's max age was rejected
  kReasonReplanNoPath = 1ULL << 42,      ///< arm: no path to the target within reach (hold, SR-05)
};

/// Stream fault reason bit for a stream and a health value (0 when healthy/disabled/not ready).
constexpr std::uint64_t stream_reason(StreamId s, StreamHealth h) noexcept {
  const unsigned shift = 4U * static_cast<unsigned>(s);
  switch (h) {
    case StreamHealth::kMissing:
      return kReasonStreamMissing << shift;
    case StreamHealth::kStale:
      return kReasonStreamStale << shift;
    case StreamHealth::kFrozen:
      return kReasonStreamFrozen << shift;
    case StreamHealth::kInvalid:
      return kReasonStreamInvalid << shift;
    default:
      return 0;
  }
}

/// Separation (metres) reported when no human or obstacle is known.
inline constexpr double kNoSeparation = 1000.0;

struct SafetyState {
  std::int64_t stamp_ns{0};  ///< tick time
  std::uint64_t seq{0};      ///< tick counter
  SafetyMode mode{SafetyMode::kProtectiveStop};
  ObstacleClass dominant_class{ObstacleClass::kNone};  ///< class behind the mode
  std::uint8_t replanning{0};                          ///< 1 while following a via point
  std::uint8_t invalid_reason{0};  ///< InvalidReason of the newest invalid record (any stream; 0 none yet)
  std::uint32_t person_count{0};    ///< persons tracked
  std::uint64_t reasons{kReasonNone};
  double danger_index_mps{0.0};     ///< max DI over persons on the measured TCP velocity (SPEC §6)
  double intended_danger_index_mps{0.0};  ///< max DI if the robot followed its programme (V_r)
  double min_separation_m{kNoSeparation};  ///< nearest human joint to the robot
  double min_obstacle_distance_m{kNoSeparation};  ///< nearest camera obstacle footprint
  double ssm_cap_mps{0.0};          ///< allowed speed towards the nearest human
  std::uint32_t obstacle_count{0};
  std::uint32_t gated_total{0};     ///< measurements rejected by the innovation gate so far
  Vec3 via_point_m{};               ///< re-plan via point (valid when replanning)
  std::int64_t newest_input_stamp_ns{0};  ///< capture time of the newest sensor datum used
};

/// How the robot is to use the override.
enum class OverrideCommand : std::uint8_t {
  kStop = 0,         ///< protective stop: zero velocity, speed scale 0
  kFollowPath = 1,   ///< run own program at speed_scale (tcp_vel_mps is informational)
  kVelocity = 2,     ///< move the TCP at tcp_vel_mps (speed_scale is the fallback ratio)
};

/// The velocity override (SPEC §9). Both fields are safe on their own: tcp_vel_mps for robots
/// that take a Cartesian velocity, speed_scale for robots that only take a speed ratio.
struct VelocityOverride {
  std::int64_t stamp_ns{0};  ///< tick time it was computed
  std::uint64_t seq{0};      ///< strictly increasing
  Vec3 tcp_vel_mps{};
  double speed_scale{0.0};   ///< [0, 1]
  OverrideCommand command{OverrideCommand::kStop};
  SafetyMode mode{SafetyMode::kProtectiveStop};
  std::uint8_t reserved[6]{};
  std::int64_t source_stamp_ns{0};  ///< capture time of the newest sensor datum it depends on
};

/// A source's rejection marker of record type R (ObstacleFrame, SkeletonFrame, RobotState):
/// everything zero but the flags (kRecordRejected + reason) and the local receive stamp.
template <class R>
constexpr R rejection_marker(InvalidReason reason, std::int64_t stamp_ns) noexcept {
  R r{};
  r.stamp_ns = stamp_ns;
  r.flags = rejected_flags(reason);
  return r;
}

static_assert(std::is_trivially_copyable_v<InputHealth>);
static_assert(std::is_trivially_copyable_v<ObstacleFrame>);
static_assert(std::is_trivially_copyable_v<SkeletonFrame>);
static_assert(std::is_trivially_copyable_v<RobotState>);
static_assert(std::is_trivially_copyable_v<SafetyState>);
static_assert(std::is_trivially_copyable_v<VelocityOverride>);

}  // namespace cellguard::core
