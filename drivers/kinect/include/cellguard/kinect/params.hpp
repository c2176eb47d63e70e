#pragma once
// Parameters of the Kinect driver (SPEC §4), in SI units with the unit in each name (SPEC §2).
// Plain structs with the defaults cellguard ships with (justified in drivers/kinect/README.md).
// validate() is the single source of truth for ranges; its Status::field is the YAML key path
// under `kinect.` that config/ maps onto these members. Member names equal the YAML key names,
// except that durations are held in nanoseconds (`*_ns`) and written in YAML in milliseconds
// (`*_ms`), as in core/params.hpp; the comment on each member gives its YAML key.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "cellguard/core/status.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::kinect {

/// Kinect v1 depth stream geometry (FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT).
inline constexpr std::uint32_t kDepthWidth = 640;
inline constexpr std::uint32_t kDepthHeight = 480;
inline constexpr std::size_t kDepthPixels = static_cast<std::size_t>(kDepthWidth) * kDepthHeight;
inline constexpr std::size_t kDepthFrameBytes = kDepthPixels * sizeof(std::uint16_t);  ///< 614,400
/// FREENECT_DEPTH_RAW_NO_VALUE: the raw 11-bit value meaning "no depth".
inline constexpr std::uint16_t kRawNoDepth = 2047;
/// Number of raw 11-bit codes (size of the raw -> metres table).
inline constexpr std::size_t kRawCodes = 2048;

/// Where depth frames come from (kinect.source.kind).
enum class SourceKind : std::uint8_t {
  kFreenect = 0,   ///< "freenect": a real Kinect through libfreenect (helper process)
  kFakenect = 1,   ///< "fakenect": a fakenect dump played through fakenect's libfreenect
  kShm = 2,        ///< "shm": frames written into shared memory (HIL rig, frame bridge)
  kSynthetic = 3,  ///< "synthetic": rendered in-process from a sim::Scene (HIL, tests)
};

/// Background handling of the segmentation (kinect.background.mode).
enum class BackgroundMode : std::uint8_t {
  kNone = 0,   ///< "none": no learning phase; every valid pixel is a person candidate
  kLearn = 1,  ///< "learn": learn the empty scene first, then keep only what stands in front
};

/// Frame source and its helper process. YAML: kinect.source.*
struct SourceParams {
  SourceKind kind{SourceKind::kFreenect};  ///< kinect.source.kind: freenect|fakenect|shm|synthetic
  std::int32_t device_index{0};            ///< kinect.source.device_index (freenect)
  /// kinect.source.freenect_library: libfreenect shared object the helper dlopen()s.
  std::string freenect_library{"/usr/lib/x86_64-linux-gnu/libfreenect.so.0.5"};
  /// kinect.source.fakenect_library: fakenect's build of libfreenect (same API, plays a dump).
  std::string fakenect_library{"/usr/lib/x86_64-linux-gnu/fakenect/libfreenect.so.0.5"};
  std::string fakenect_dump{};    ///< kinect.source.fakenect_dump: dump folder (fakenect)
  std::string host_executable{};  ///< kinect.source.host_executable: "" = find it (README)
  std::string shm_name{"cellguard_kinect"};  ///< kinect.source.shm_name (shm)
  std::int64_t start_timeout_ns{10'000'000'000};  ///< kinect.source.start_timeout_ms: first frame
  std::int64_t stall_timeout_ns{200'000'000};     ///< kinect.source.stall_timeout_ms: -> stalled
  std::int64_t restart_timeout_ns{2'000'000'000}; ///< kinect.source.restart_timeout_ms: -> reopen
  std::int64_t reopen_backoff_ns{1'000'000'000};  ///< kinect.source.reopen_backoff_ms
  /// kinect.source.max_index_gap_ms: largest time step between two entries of a fakenect
  /// index; fakenect sleeps that long during playback, so larger gaps are rejected (no hang).
  std::int64_t max_index_gap_ns{5'000'000'000};
};

/// Raw 11-bit code -> depth, z_m = a_m / (b_raw - raw) (libfreenect's model, README).
/// YAML: kinect.depth_model.*
struct DepthModelParams {
  double a_m{345.489};     ///< kinect.depth_model.a_m (metres x raw counts)
  double b_raw{1089.41};   ///< kinect.depth_model.b_raw (raw counts); codes >= b_raw are invalid
  double min_depth_m{0.4}; ///< kinect.depth_model.min_depth_m: nearer readings are invalid
  double max_depth_m{5.0}; ///< kinect.depth_model.max_depth_m: farther readings are invalid
};

/// Depth camera intrinsics (pinhole, no distortion). YAML: kinect.intrinsics.*
struct IntrinsicsParams {
  std::uint32_t width_px{kDepthWidth};    ///< kinect.intrinsics.width_px (must be 640)
  std::uint32_t height_px{kDepthHeight};  ///< kinect.intrinsics.height_px (must be 480)
  double fx_px{594.21};  ///< kinect.intrinsics.fx_px
  double fy_px{591.04};  ///< kinect.intrinsics.fy_px
  double cx_px{339.5};   ///< kinect.intrinsics.cx_px
  double cy_px{242.7};   ///< kinect.intrinsics.cy_px
};

/// World-from-Kinect rigid transform, row-major 4x4 (p_world = T * p_kinect, metres).
/// Kinect frame: x right, y down, z along the optical axis (as libfreenect and OpenCV).
/// Default: Kinect at the world origin looking horizontally along world +x, upright
/// (world z up). YAML: kinect.extrinsics.world_from_kinect (16 numbers, row-major).
struct ExtrinsicsParams {
  std::array<double, 16> world_from_kinect{0.0, 0.0, 1.0, 0.0,   //
                                           -1.0, 0.0, 0.0, 0.0,  //
                                           0.0, -1.0, 0.0, 0.0,  //
                                           0.0, 0.0, 0.0, 1.0};
};

/// Empty-scene model. YAML: kinect.background.*
struct BackgroundParams {
  BackgroundMode mode{BackgroundMode::kNone};  ///< kinect.background.mode: none|learn
  std::uint32_t learn_frames{30};   ///< kinect.background.learn_frames
  double margin_m{0.04};            ///< kinect.background.margin_m: min distance in front of it
  double margin_sigmas{4.0};        ///< kinect.background.margin_sigmas: x axial noise sigma
  /// kinect.background.min_valid_fraction: a pixel valid in fewer learning frames has no
  /// background (anything seen there later is a candidate).
  double min_valid_fraction{0.5};
};

/// Person segmentation on a sub-sampled pixel grid. YAML: kinect.segmentation.*
struct SegmentationParams {
  std::uint32_t stride_px{3};       ///< kinect.segmentation.stride_px: grid step, pixels
  double edge_max_m{0.05};          ///< kinect.segmentation.edge_max_m: neighbour link length
  std::uint32_t min_fragment_nodes{6};  ///< kinect.segmentation.min_fragment_nodes
  double link_gap_m{0.30};          ///< kinect.segmentation.link_gap_m: fragments joined below
  /// kinect.segmentation.occlusion_depth_m: a small piece in front of a piece it touches in
  /// the image (a fist before its own forearm) joins it up to this depth step.
  double occlusion_depth_m{0.60};
  double occluder_max_area_m2{0.05};  ///< kinect.segmentation.occluder_max_area_m2
  double min_person_area_m2{0.05};  ///< kinect.segmentation.min_person_area_m2
  double min_person_height_m{0.35}; ///< kinect.segmentation.min_person_height_m (along up)
  double max_person_height_m{2.6};  ///< kinect.segmentation.max_person_height_m
  double max_person_width_m{2.5};   ///< kinect.segmentation.max_person_width_m
  bool crop_enabled{false};         ///< kinect.segmentation.crop_enabled: world box crop
  core::Vec3 crop_min_m{-10.0, -10.0, -10.0};  ///< kinect.segmentation.crop_min_m [x, y, z]
  core::Vec3 crop_max_m{10.0, 10.0, 10.0};     ///< kinect.segmentation.crop_max_m [x, y, z]
};

/// Body parts from geodesic extrema. YAML: kinect.skeleton.*
struct SkeletonParams {
  std::uint32_t max_extrema{6};         ///< kinect.skeleton.max_extrema (<= 8)
  double min_extremum_geodesic_m{0.12}; ///< kinect.skeleton.min_extremum_geodesic_m
  double core_half_width_m{0.075};      ///< kinect.skeleton.core_half_width_m: torso core
  double head_radius_m{0.10};           ///< kinect.skeleton.head_radius_m: crown -> head patch
  double hand_radius_m{0.07};           ///< kinect.skeleton.hand_radius_m: tip -> hand patch
  double min_head_rise_m{0.12};         ///< kinect.skeleton.min_head_rise_m: above torso
  double max_hand_half_width_m{0.065};  ///< kinect.skeleton.max_hand_half_width_m
  double min_hand_geodesic_m{0.30};     ///< kinect.skeleton.min_hand_geodesic_m: from torso
  double crown_to_neck_m{0.25};         ///< kinect.skeleton.crown_to_neck_m (geodesic)
  double shoulder_half_width_m{0.17};   ///< kinect.skeleton.shoulder_half_width_m
  double shoulder_drop_m{0.05};         ///< kinect.skeleton.shoulder_drop_m: below the neck
  double shoulder_snap_m{0.12};         ///< kinect.skeleton.shoulder_snap_m: search radius
  double wrist_from_tip_m{0.15};        ///< kinect.skeleton.wrist_from_tip_m (geodesic)
  double torso_below_neck_m{0.25};      ///< kinect.skeleton.torso_below_neck_m
  /// kinect.skeleton.joint_depth_offset_m: pushes joints this far behind the seen surface
  /// along the viewing ray (0 = report surface points, the conservative choice near a robot).
  double joint_depth_offset_m{0.0};
};

/// Bad-frame detection. YAML: kinect.health.*
struct HealthParams {
  /// kinect.health.min_valid_fraction: frames with fewer valid pixels are bad (all-invalid,
  /// covered lens, laser off). A live cell always shows floor or walls.
  double min_valid_fraction{0.01};
  /// kinect.health.frozen_frames: this many consecutive repeats of identical content -> frozen.
  /// A real Kinect never repeats a frame bit for bit (sensor noise), so 1 is the default.
  std::uint32_t frozen_frames{1};
};

/// Synthetic depth (HIL). Noise after Nguyen, Izadi & Lovell 2012 (KINECT-FACTS.md).
/// YAML: kinect.synthetic.*
struct SyntheticParams {
  double axial_sigma_a_m{0.0012};       ///< kinect.synthetic.axial_sigma_a_m
  double axial_sigma_b_per_m{0.0019};   ///< kinect.synthetic.axial_sigma_b_per_m: x (z - z0)^2
  double axial_sigma_z0_m{0.4};         ///< kinect.synthetic.axial_sigma_z0_m
  double lateral_sigma_px{0.8};         ///< kinect.synthetic.lateral_sigma_px
  double dropout_fraction{0.002};       ///< kinect.synthetic.dropout_fraction: random holes
  double edge_dropout_fraction{0.5};    ///< kinect.synthetic.edge_dropout_fraction
  double edge_jump_m{0.10};             ///< kinect.synthetic.edge_jump_m: silhouette edge
  bool projector_shadow{true};          ///< kinect.synthetic.projector_shadow
  double projector_offset_m{0.075};     ///< kinect.synthetic.projector_offset_m (along +x)
  bool render_floor{true};              ///< kinect.synthetic.render_floor
  std::int64_t period_ns{33'333'333};   ///< kinect.synthetic.period_ms (30 Hz)
  std::uint64_t seed{1};                ///< kinect.synthetic.seed
};

/// Everything the Kinect driver needs. YAML: kinect.*
struct KinectParams {
  bool enabled{true};  ///< kinect.enabled
  SourceParams source{};
  DepthModelParams depth_model{};
  IntrinsicsParams intrinsics{};
  ExtrinsicsParams extrinsics{};
  BackgroundParams background{};
  SegmentationParams segmentation{};
  SkeletonParams skeleton{};
  HealthParams health{};
  SyntheticParams synthetic{};
};

/// Checks ranges and consistency of every member. Returns the first problem; `field` is the
/// YAML key path (e.g. "kinect.intrinsics.fx_px"). Non-finite numbers give kNonFinite.
/// Not real-time relevant (start-up); noexcept, no allocation.
[[nodiscard]] core::Status validate(const KinectParams& p) noexcept;

/// YAML spelling <-> enum. parse_* return false (out unchanged) for an unknown name.
[[nodiscard]] bool parse_source_kind(std::string_view name, SourceKind& out) noexcept;
[[nodiscard]] bool parse_background_mode(std::string_view name, BackgroundMode& out) noexcept;
[[nodiscard]] const char* to_string(SourceKind k) noexcept;
[[nodiscard]] const char* to_string(BackgroundMode m) noexcept;

}  // namespace cellguard::kinect
