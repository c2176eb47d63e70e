#pragma once
// Parameters of the Kinect driver (SPEC §4), in SI units with the unit in each name (SPEC §2).
// Plain structs with the defaults cellguard ships with (justified in drivers/kinect/README.md).
// Every YAML key under `kinect.` has one row in kKinectTable below (core/param_table.hpp: key,
// member, range, unit, meaning), which drives validate()'s range checks, the config loader and
// config/REFERENCE.md. Member names equal the YAML key names, except that durations are held
// in nanoseconds (`*_ns`) and written in YAML in milliseconds (`*_ms`).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "cellguard/core/param_table.hpp"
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

// ---- the tables (one per struct; a row per YAML key) -----------------------------------------

inline constexpr core::EnumName kSourceKindNameList[] = {
    {static_cast<std::int64_t>(SourceKind::kFreenect), "freenect"},
    {static_cast<std::int64_t>(SourceKind::kFakenect), "fakenect"},
    {static_cast<std::int64_t>(SourceKind::kShm), "shm"},
    {static_cast<std::int64_t>(SourceKind::kSynthetic), "synthetic"},
};
inline constexpr core::EnumNames kSourceKindNames{kSourceKindNameList};
inline constexpr core::EnumName kBackgroundModeNameList[] = {
    {static_cast<std::int64_t>(BackgroundMode::kNone), "none"},
    {static_cast<std::int64_t>(BackgroundMode::kLearn), "learn"},
};
inline constexpr core::EnumNames kBackgroundModeNames{kBackgroundModeNameList};

inline constexpr core::Param kSourceRows[] = {
    core::choice<&SourceParams::kind>("kinect.source.kind", kSourceKindNames, "where depth frames come from"),
    core::number<&SourceParams::device_index>("kinect.source.device_index", 0, 15, "", "libfreenect device (freenect)"),
    core::text<&SourceParams::freenect_library>("kinect.source.freenect_library",
                                                "libfreenect shared object the helper dlopen()s"),
    core::text<&SourceParams::fakenect_library>("kinect.source.fakenect_library",
                                                "fakenect's build of libfreenect (plays a dump)"),
    core::text<&SourceParams::fakenect_dump>("kinect.source.fakenect_dump",
                                             "fakenect dump folder (fakenect; relative to the YAML file)"),
    core::text<&SourceParams::host_executable>("kinect.source.host_executable",
                                               "cellguard-kinect-host to run; \"\" = find it (README)"),
    core::text<&SourceParams::shm_name>("kinect.source.shm_name", "shared-memory segment (shm)"),
    core::duration_ms<&SourceParams::start_timeout_ns>("kinect.source.start_timeout_ms", 10, 120'000,
                                                       "longest wait for the first frame"),
    core::duration_ms<&SourceParams::stall_timeout_ns>("kinect.source.stall_timeout_ms", 10, 10'000,
                                                       "no frame this long: stalled"),
    core::duration_ms<&SourceParams::restart_timeout_ns>("kinect.source.restart_timeout_ms", 10, 60'000,
                                                         "no frame this long: the source is reopened (>= stall)"),
    core::duration_ms<&SourceParams::reopen_backoff_ns>("kinect.source.reopen_backoff_ms", 0, 60'000,
                                                        "wait between open attempts"),
    core::duration_ms<&SourceParams::max_index_gap_ns>("kinect.source.max_index_gap_ms", 1, 60'000,
                                                       "largest time step in a fakenect index (fakenect sleeps it)"),
};
inline constexpr core::ParamTable kSourceTable{kSourceRows};

inline constexpr core::Param kDepthModelRows[] = {
    core::number<&DepthModelParams::a_m>("kinect.depth_model.a_m", 10.0, 10'000.0, "m",
                                         "z = a_m / (b_raw - raw): metres x raw counts"),
    core::number<&DepthModelParams::b_raw>("kinect.depth_model.b_raw", 100.0, 2047.0, "",
                                           "raw counts; codes >= b_raw are invalid"),
    core::number<&DepthModelParams::min_depth_m>("kinect.depth_model.min_depth_m", 0.05, 20.0, "m",
                                                 "nearer readings are invalid"),
    core::number<&DepthModelParams::max_depth_m>("kinect.depth_model.max_depth_m", 0.1, 20.0, "m",
                                                 "farther readings are invalid"),
};
inline constexpr core::ParamTable kDepthModelTable{kDepthModelRows};

inline constexpr core::Param kIntrinsicsRows[] = {
    core::number<&IntrinsicsParams::width_px>("kinect.intrinsics.width_px", kDepthWidth, kDepthWidth, "px",
                                              "FREENECT_RESOLUTION_MEDIUM"),
    core::number<&IntrinsicsParams::height_px>("kinect.intrinsics.height_px", kDepthHeight, kDepthHeight, "px",
                                               "FREENECT_RESOLUTION_MEDIUM"),
    core::number<&IntrinsicsParams::fx_px>("kinect.intrinsics.fx_px", 100.0, 5000.0, "px", "focal length x"),
    core::number<&IntrinsicsParams::fy_px>("kinect.intrinsics.fy_px", 100.0, 5000.0, "px", "focal length y"),
    core::number<&IntrinsicsParams::cx_px>("kinect.intrinsics.cx_px", 0.0, kDepthWidth, "px", "principal point x"),
    core::number<&IntrinsicsParams::cy_px>("kinect.intrinsics.cy_px", 0.0, kDepthHeight, "px", "principal point y"),
};
inline constexpr core::ParamTable kIntrinsicsTable{kIntrinsicsRows};

inline constexpr core::Param kExtrinsicsRows[] = {
    core::numbers<&ExtrinsicsParams::world_from_kinect>("kinect.extrinsics.world_from_kinect", -1e6, 1e6, "m",
                                                        "row-major 4x4, p_world = T p_kinect (rigid, translation <= 100 m)"),
};
inline constexpr core::ParamTable kExtrinsicsTable{kExtrinsicsRows};

inline constexpr core::Param kBackgroundRows[] = {
    core::choice<&BackgroundParams::mode>("kinect.background.mode", kBackgroundModeNames,
                                          "none: every valid pixel is a candidate; learn: learn the empty scene first"),
    core::number<&BackgroundParams::learn_frames>("kinect.background.learn_frames", 1, 10'000, "", "frames learnt"),
    core::number<&BackgroundParams::margin_m>("kinect.background.margin_m", 0.0, 1.0, "m",
                                              "least distance in front of the background"),
    core::number<&BackgroundParams::margin_sigmas>("kinect.background.margin_sigmas", 0.0, 20.0, "",
                                                   "margin in axial-noise sigmas (the larger margin applies)"),
    core::number<&BackgroundParams::min_valid_fraction>("kinect.background.min_valid_fraction", 0.0, 1.0, "",
                                                        "a pixel valid in fewer learning frames has no background"),
};
inline constexpr core::ParamTable kBackgroundTable{kBackgroundRows};

inline constexpr core::Param kSegmentationRows[] = {
    core::number<&SegmentationParams::stride_px>("kinect.segmentation.stride_px", 1, 8, "px", "grid step"),
    core::number<&SegmentationParams::edge_max_m>("kinect.segmentation.edge_max_m", 0.005, 0.5, "m",
                                                  "longest neighbour link (x sqrt 2 diagonally)"),
    core::number<&SegmentationParams::min_fragment_nodes>("kinect.segmentation.min_fragment_nodes", 1, 100'000, "",
                                                          "smaller pieces are ignored"),
    core::number<&SegmentationParams::link_gap_m>("kinect.segmentation.link_gap_m", 0.0, 1.0, "m",
                                                  "pieces closer than this in 3-D are joined"),
    core::number<&SegmentationParams::occlusion_depth_m>("kinect.segmentation.occlusion_depth_m", 0.0, 2.0, "m",
                                                         "a small piece in front of one it touches joins it up to this step"),
    core::number<&SegmentationParams::occluder_max_area_m2>("kinect.segmentation.occluder_max_area_m2", 0.0, 1.0, "m^2",
                                                            "largest piece that counts as an occluder"),
    core::number<&SegmentationParams::min_person_area_m2>("kinect.segmentation.min_person_area_m2", 0.0, 10.0, "m^2",
                                                          "least surface of a person"),
    core::number<&SegmentationParams::min_person_height_m>("kinect.segmentation.min_person_height_m", 0.0, 5.0, "m",
                                                           "least height of a person (along up)"),
    core::number<&SegmentationParams::max_person_height_m>("kinect.segmentation.max_person_height_m", 0.1, 10.0, "m",
                                                           "greatest height of a person"),
    core::number<&SegmentationParams::max_person_width_m>("kinect.segmentation.max_person_width_m", 0.1, 10.0, "m",
                                                          "greatest width of a person (walls and floor fail it)"),
    core::flag<&SegmentationParams::crop_enabled>("kinect.segmentation.crop_enabled",
                                                  "keep only what lies inside the world box crop_min_m..crop_max_m"),
    core::number<&SegmentationParams::crop_min_m>("kinect.segmentation.crop_min_m", -1e6, 1e6, "m",
                                                  "world box, lower corner [x, y, z]", core::kParamPerAxis),
    core::number<&SegmentationParams::crop_max_m>("kinect.segmentation.crop_max_m", -1e6, 1e6, "m",
                                                  "world box, upper corner [x, y, z]", core::kParamPerAxis),
};
inline constexpr core::ParamTable kSegmentationTable{kSegmentationRows};

inline constexpr core::Param kSkeletonRows[] = {
    core::number<&SkeletonParams::max_extrema>("kinect.skeleton.max_extrema", 1, 8, "", "geodesic extrema per person"),
    core::number<&SkeletonParams::min_extremum_geodesic_m>("kinect.skeleton.min_extremum_geodesic_m", 0.01, 2.0, "m",
                                                           "nearer extrema end the search"),
    core::number<&SkeletonParams::core_half_width_m>("kinect.skeleton.core_half_width_m", 0.01, 0.5, "m",
                                                     "the torso core is wider than this"),
    core::number<&SkeletonParams::head_radius_m>("kinect.skeleton.head_radius_m", 0.01, 0.5, "m", "crown -> head patch"),
    core::number<&SkeletonParams::hand_radius_m>("kinect.skeleton.hand_radius_m", 0.01, 0.5, "m", "tip -> hand patch"),
    core::number<&SkeletonParams::min_head_rise_m>("kinect.skeleton.min_head_rise_m", 0.0, 1.0, "m",
                                                   "a head rises this far above the torso centre"),
    core::number<&SkeletonParams::max_hand_half_width_m>("kinect.skeleton.max_hand_half_width_m", 0.01, 0.5, "m",
                                                         "a hand is at most this wide"),
    core::number<&SkeletonParams::min_hand_geodesic_m>("kinect.skeleton.min_hand_geodesic_m", 0.0, 2.0, "m",
                                                       "a hand is at least this far from the torso along the surface"),
    core::number<&SkeletonParams::crown_to_neck_m>("kinect.skeleton.crown_to_neck_m", 0.05, 0.6, "m",
                                                   "neck: this far along the head's path"),
    core::number<&SkeletonParams::shoulder_half_width_m>("kinect.skeleton.shoulder_half_width_m", 0.05, 0.5, "m",
                                                         "shoulders: neck +- this sideways"),
    core::number<&SkeletonParams::shoulder_drop_m>("kinect.skeleton.shoulder_drop_m", 0.0, 0.5, "m",
                                                   "shoulders: this far below the neck"),
    core::number<&SkeletonParams::shoulder_snap_m>("kinect.skeleton.shoulder_snap_m", 0.01, 0.5, "m",
                                                   "shoulder snap search radius"),
    core::number<&SkeletonParams::wrist_from_tip_m>("kinect.skeleton.wrist_from_tip_m", 0.0, 0.5, "m",
                                                    "wrist: this far along the hand's path"),
    core::number<&SkeletonParams::torso_below_neck_m>("kinect.skeleton.torso_below_neck_m", 0.05, 1.0, "m",
                                                      "torso joint: this far below the neck"),
    core::number<&SkeletonParams::joint_depth_offset_m>("kinect.skeleton.joint_depth_offset_m", 0.0, 0.3, "m",
                                                        "joints pushed this far behind the seen surface (0: surface)"),
};
inline constexpr core::ParamTable kSkeletonTable{kSkeletonRows};

inline constexpr core::Param kHealthRows[] = {
    core::number<&HealthParams::min_valid_fraction>("kinect.health.min_valid_fraction", 0.0, 1.0, "",
                                                    "frames with fewer valid pixels are bad"),
    core::number<&HealthParams::frozen_frames>("kinect.health.frozen_frames", 1, 1000, "",
                                               "identical repeats in a row that make a frame frozen"),
};
inline constexpr core::ParamTable kHealthTable{kHealthRows};

inline constexpr core::Param kSyntheticRows[] = {
    core::number<&SyntheticParams::axial_sigma_a_m>("kinect.synthetic.axial_sigma_a_m", 0.0, 0.5, "m",
                                                    "axial noise a + b (z - z0)^2: a"),
    core::number<&SyntheticParams::axial_sigma_b_per_m>("kinect.synthetic.axial_sigma_b_per_m", 0.0, 1.0, "1/m",
                                                        "axial noise: b"),
    core::number<&SyntheticParams::axial_sigma_z0_m>("kinect.synthetic.axial_sigma_z0_m", 0.0, 5.0, "m",
                                                     "axial noise: z0"),
    core::number<&SyntheticParams::lateral_sigma_px>("kinect.synthetic.lateral_sigma_px", 0.0, 10.0, "px",
                                                     "lateral noise"),
    core::number<&SyntheticParams::dropout_fraction>("kinect.synthetic.dropout_fraction", 0.0, 1.0, "",
                                                     "random holes"),
    core::number<&SyntheticParams::edge_dropout_fraction>("kinect.synthetic.edge_dropout_fraction", 0.0, 1.0, "",
                                                          "holes at depth edges"),
    core::number<&SyntheticParams::edge_jump_m>("kinect.synthetic.edge_jump_m", 0.001, 5.0, "m",
                                                "a depth step this large is a silhouette edge"),
    core::flag<&SyntheticParams::projector_shadow>("kinect.synthetic.projector_shadow", "render the projector shadow"),
    core::number<&SyntheticParams::projector_offset_m>("kinect.synthetic.projector_offset_m", -0.5, 0.5, "m",
                                                       "IR projector offset along +x"),
    core::flag<&SyntheticParams::render_floor>("kinect.synthetic.render_floor", "render the floor"),
    core::duration_ms<&SyntheticParams::period_ns>("kinect.synthetic.period_ms", 1, 10'000, "frame period"),
    core::number<&SyntheticParams::seed>("kinect.synthetic.seed", 0, std::numeric_limits<double>::infinity(), "",
                                         "noise seed (frame k is the same on every run)"),
};
inline constexpr core::ParamTable kSyntheticTable{kSyntheticRows};

inline constexpr core::Param kKinectRows[] = {
    core::flag<&KinectParams::enabled>("kinect.enabled", "run the built-in Kinect driver"),
    core::section<&KinectParams::source>("kinect.source", kSourceTable),
    core::section<&KinectParams::depth_model>("kinect.depth_model", kDepthModelTable),
    core::section<&KinectParams::intrinsics>("kinect.intrinsics", kIntrinsicsTable),
    core::section<&KinectParams::extrinsics>("kinect.extrinsics", kExtrinsicsTable),
    core::section<&KinectParams::background>("kinect.background", kBackgroundTable),
    core::section<&KinectParams::segmentation>("kinect.segmentation", kSegmentationTable),
    core::section<&KinectParams::skeleton>("kinect.skeleton", kSkeletonTable),
    core::section<&KinectParams::health>("kinect.health", kHealthTable),
    core::section<&KinectParams::synthetic>("kinect.synthetic", kSyntheticTable),
};
/// Every YAML key under kinect.
inline constexpr core::ParamTable kKinectTable{kKinectRows};

/// Checks every row's range (kKinectTable), then the consistency between keys. Returns the
/// first problem; `field` is the YAML key path (e.g. "kinect.intrinsics.fx_px"). Non-finite
/// numbers give kNonFinite. Not real-time relevant (start-up); noexcept, no allocation.
[[nodiscard]] core::Status validate(const KinectParams& p) noexcept;

/// YAML spelling <-> enum (kSourceKindNames, kBackgroundModeNames). parse_* return false (out
/// unchanged) for an unknown name.
[[nodiscard]] inline bool parse_source_kind(std::string_view name, SourceKind& out) noexcept {
  return core::parse_enum(kSourceKindNames, name.data(), name.size(), out);
}
[[nodiscard]] inline bool parse_background_mode(std::string_view name, BackgroundMode& out) noexcept {
  return core::parse_enum(kBackgroundModeNames, name.data(), name.size(), out);
}
[[nodiscard]] inline const char* to_string(SourceKind k) noexcept { return core::enum_name(kSourceKindNames, k); }
[[nodiscard]] inline const char* to_string(BackgroundMode m) noexcept { return core::enum_name(kBackgroundModeNames, m); }

}  // namespace cellguard::kinect
