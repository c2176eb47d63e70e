#pragma once
// Parameters of the global-vision driver (SPEC §3), SI units / pixels with the unit in each
// name. Defaults are what cellguard ships with (justified in drivers/camera/README.md). Every
// YAML key under `camera.` has a row in kCameraTable below (core/param_table.hpp), which drives
// validate()'s range checks, the config loader and config/REFERENCE.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "cellguard/core/param_table.hpp"
#include "cellguard/core/status.hpp"

namespace cellguard::camera {

inline constexpr int kMaxPyramidLevels = 4;
inline constexpr std::size_t kMaxLightLevels = 8;
inline constexpr std::uint32_t kMaxBackgroundFrames = 1000;

/// How the difference image is thresholded (SPEC §3.4).
enum class ThresholdPolicy : std::uint8_t {
  kFixed = 0,  ///< threshold.fixed for every frame
  kTable = 1,  ///< the paper's Table 1: threshold per lighting level, level from mean brightness
  kOtsu = 2,   ///< Otsu per frame, never below threshold.otsu_floor (default)
};

enum class KernelShape : std::uint8_t { kRect = 0, kEllipse = 1, kCross = 2 };

/// Table policy: level i applies while the frame's mean brightness (grey, 0..255, at pyramid
/// resolution) is below brightness_max[i] (levels in ascending brightness; the last band
/// should reach 256). The paper's levels are light counts 2/3/4 with thresholds 90/86/78; the
/// brightness bands depend on the cell and are measured at commissioning (defaults below are
/// placeholders that split 0..255 evenly).
struct ThresholdTable {
  std::uint32_t count{3};  ///< levels used (1..kMaxLightLevels)
  std::array<double, kMaxLightLevels> brightness_max{85.0, 170.0, 256.0};
  std::array<double, kMaxLightLevels> threshold{90.0, 86.0, 78.0};
  std::array<std::uint32_t, kMaxLightLevels> light_count{2, 3, 4};  ///< label (paper's light number)
};

struct CameraParams {
  // Source (used by the application, not by the pipeline).
  std::string source;            ///< camera.source: device, GStreamer pipeline, file, pattern, shm:NAME
  std::string calibration_file;  ///< camera.calibration_file: OpenCV FileStorage (intrinsics + extrinsics)
  double capture_latency_ms{0.0};  ///< camera.capture_latency_ms: subtracted from live read stamps

  // Pipeline (SPEC §3.2-3.6).
  int pyramid_levels{1};               ///< camera.pyramid_levels: pyrDown steps (1: 1280x960 -> 640x480)
  std::uint32_t background_frames{30}; ///< camera.background.frames: N of eq. 4
  std::uint32_t background_skip{0};    ///< camera.background.skip: good frames ignored before learning
  std::uint32_t background_stride{1};  ///< camera.background.stride: average every k-th good frame
  ThresholdPolicy threshold_policy{ThresholdPolicy::kOtsu};  ///< camera.threshold.policy
  double fixed_threshold{30.0};        ///< camera.threshold.fixed: grey levels of the difference
  double otsu_floor{25.0};             ///< camera.threshold.otsu_floor: lower bound on Otsu's value
  double otsu_ceiling{30.0};           ///< camera.threshold.otsu_ceiling: upper bound on Otsu's value (254: none)
  ThresholdTable table{};              ///< camera.threshold.table.*
  int morph_kernel_px{3};              ///< camera.morphology.kernel_px: odd, at pyramid resolution
  KernelShape morph_shape{KernelShape::kRect};  ///< camera.morphology.shape
  int morph_iterations{1};             ///< camera.morphology.iterations: erode n, then dilate n
  int min_area_px{150};                ///< camera.min_area_px: contour area, input resolution
  double plane_z_m{0.0};               ///< camera.plane_z_m: working plane for image -> world

  // Background upkeep after learning (drivers/camera/README.md "Background upkeep and lighting").
  double background_update_rate{0.02};  ///< camera.background.update_rate: running-average weight per frame at
                                        ///< pixels outside every detection (0: learned once, never updated)
  int background_guard_px{5};           ///< camera.background.guard_px: the detection mask grown by this
                                        ///< square (working px) is never learned; also excluded from the gain
  bool lighting_compensate{true};       ///< camera.lighting.compensate: a global gain change is measured per
                                        ///< frame and applied to the whole background (objects stay detected)
  double lighting_agreement{0.7};       ///< camera.lighting.agreement: share of background samples a global gain
                                        ///< must explain; below it the frame is "lighting unknown" (blind: stop)
  double lighting_global_fraction{0.5}; ///< camera.lighting.global_fraction: foreground share of the frame above
                                        ///< which the frame is "lighting unknown" (blind), not one giant obstacle

  // Health and recovery.
  std::uint32_t frozen_frames_limit{2};   ///< camera.health.frozen_frames: identical in a row -> unhealthy
  std::uint32_t empty_frames_limit{3};    ///< camera.health.empty_frames: empty in a row -> reopen
  std::int64_t stall_timeout_ns{500'000'000};     ///< camera.health.stall_timeout_ms
  std::int64_t reopen_backoff_min_ns{100'000'000};  ///< camera.health.reopen_backoff_min_ms
  std::int64_t reopen_backoff_max_ns{5'000'000'000};  ///< camera.health.reopen_backoff_max_ms

  /// Checks every row's range (kCameraTable), then the relations between keys; the first
  /// violation is returned with its YAML key path. Not real-time (configuration time).
  [[nodiscard]] core::Status validate() const noexcept;
};

// ---- the tables (one per struct; a row per YAML key) -----------------------------------------

inline constexpr core::EnumName kThresholdPolicyNameList[] = {
    {static_cast<std::int64_t>(ThresholdPolicy::kFixed), "fixed"},
    {static_cast<std::int64_t>(ThresholdPolicy::kTable), "table"},
    {static_cast<std::int64_t>(ThresholdPolicy::kOtsu), "otsu"},
};
/// camera.threshold.policy's names.
inline constexpr core::EnumNames kThresholdPolicyNames{kThresholdPolicyNameList};
inline constexpr core::EnumName kKernelShapeNameList[] = {
    {static_cast<std::int64_t>(KernelShape::kRect), "rect"},
    {static_cast<std::int64_t>(KernelShape::kEllipse), "ellipse"},
    {static_cast<std::int64_t>(KernelShape::kCross), "cross"},
};
/// camera.morphology.shape's names.
inline constexpr core::EnumNames kKernelShapeNames{kKernelShapeNameList};

inline constexpr core::Param kThresholdTableRows[] = {
    core::list<&ThresholdTable::brightness_max, &ThresholdTable::count>(
        "camera.threshold.table.brightness_max", 0.0, 256.0, "",
        "upper mean brightness of each level, strictly increasing, the last 256"),
    core::list<&ThresholdTable::threshold, &ThresholdTable::count>("camera.threshold.table.threshold", 1.0, 254.0, "",
                                                                   "threshold of each level (grey levels)"),
    core::list<&ThresholdTable::light_count, &ThresholdTable::count>(
        "camera.threshold.table.light_count", 0.0, 1'000.0, "", "label of each level (the paper's light number)"),
};
inline constexpr core::ParamTable kThresholdTableTable{kThresholdTableRows};

inline constexpr core::Param kCameraRows[] = {
    core::text<&CameraParams::source>("camera.source",
                                      "synthetic, /dev/videoN, v4l2:N, gst:PIPELINE, file:VIDEO, PATTERN%06d.png, shm:NAME"),
    core::text<&CameraParams::calibration_file>(
        "camera.calibration_file", "OpenCV FileStorage with intrinsics and camera_from_world (relative to the YAML)"),
    core::number<&CameraParams::capture_latency_ms>("camera.capture_latency_ms", 0.0, 1'000.0, "ms",
                                                    "subtracted from live read stamps"),
    core::number<&CameraParams::pyramid_levels>("camera.pyramid_levels", 0, kMaxPyramidLevels, "",
                                                "pyrDown steps (1: 1280x960 -> 640x480)"),
    core::number<&CameraParams::background_frames>("camera.background.frames", 1, kMaxBackgroundFrames, "",
                                                   "N of eq. 4: frames averaged into the background"),
    core::number<&CameraParams::background_skip>("camera.background.skip", 0, 10'000, "",
                                                 "good frames ignored before learning"),
    core::number<&CameraParams::background_stride>("camera.background.stride", 1, 100, "",
                                                   "average every k-th good frame"),
    core::choice<&CameraParams::threshold_policy>("camera.threshold.policy", kThresholdPolicyNames,
                                                  "fixed, the paper's Table 1 per lighting level, or Otsu with a floor"),
    core::number<&CameraParams::fixed_threshold>("camera.threshold.fixed", 1.0, 254.0, "",
                                                 "policy fixed: grey levels of the difference"),
    core::number<&CameraParams::otsu_floor>("camera.threshold.otsu_floor", 0.0, 254.0, "",
                                            "policy otsu: lower bound on Otsu's value"),
    core::number<&CameraParams::otsu_ceiling>("camera.threshold.otsu_ceiling", 1.0, 254.0, "",
                                              "policy otsu: upper bound on Otsu's value (>= otsu_floor; 254: none)"),
    core::section<&CameraParams::table>("camera.threshold.table", kThresholdTableTable),
    core::number<&CameraParams::morph_kernel_px>("camera.morphology.kernel_px", 1, 31, "px",
                                                 "opening kernel, odd, at pyramid resolution"),
    core::choice<&CameraParams::morph_shape>("camera.morphology.shape", kKernelShapeNames, "opening kernel shape"),
    core::number<&CameraParams::morph_iterations>("camera.morphology.iterations", 0, 10, "",
                                                  "erode n times, then dilate n times"),
    core::number<&CameraParams::min_area_px>("camera.min_area_px", 0, 10'000'000, "px",
                                             "smaller contours (input resolution) are interference"),
    core::number<&CameraParams::plane_z_m>("camera.plane_z_m", -100.0, 100.0, "m",
                                           "working plane for image -> world (the TCP's height)"),
    core::number<&CameraParams::background_update_rate>("camera.background.update_rate", 0.0, 0.5, "",
                                                        "running-average weight per frame outside detections (0: never)"),
    core::number<&CameraParams::background_guard_px>("camera.background.guard_px", 0, 31, "px",
                                                     "detections grown by this (working px) are never learned"),
    core::flag<&CameraParams::lighting_compensate>("camera.lighting.compensate",
                                                   "measure a global gain per frame and apply it to the background"),
    core::number<&CameraParams::lighting_agreement>("camera.lighting.agreement", 0.0, 1.0, "",
                                                    "share of background samples the gain must explain, else blind"),
    core::number<&CameraParams::lighting_global_fraction>("camera.lighting.global_fraction", 0.01, 1.0, "",
                                                          "foreground share above which the frame is blind, not an obstacle"),
    core::number<&CameraParams::frozen_frames_limit>("camera.health.frozen_frames", 1, 1'000, "",
                                                     "identical frames in a row -> unhealthy"),
    core::number<&CameraParams::empty_frames_limit>("camera.health.empty_frames", 1, 1'000, "",
                                                    "empty frames in a row -> reopen"),
    core::duration_ms<&CameraParams::stall_timeout_ns>("camera.health.stall_timeout_ms", 10, 60'000,
                                                       "no frame this long: stalled"),
    core::duration_ms<&CameraParams::reopen_backoff_min_ns>("camera.health.reopen_backoff_min_ms", 1, 60'000,
                                                            "first wait before reopening"),
    core::duration_ms<&CameraParams::reopen_backoff_max_ns>("camera.health.reopen_backoff_max_ms", 1, 600'000,
                                                            "longest wait before reopening (>= min)"),
};
/// Every YAML key of CameraParams (camera.*; camera.enabled and camera.synthetic.* belong to the
/// cell configuration, config/config.hpp).
inline constexpr core::ParamTable kCameraTable{kCameraRows};

/// "fixed" / "table" / "otsu" <-> enum (kThresholdPolicyNames). parse returns false for an
/// unknown name.
inline bool parse_threshold_policy(const std::string& name, ThresholdPolicy& out) noexcept {
  return core::parse_enum(kThresholdPolicyNames, name.c_str(), out);
}
inline const char* to_string(ThresholdPolicy p) noexcept { return core::enum_name(kThresholdPolicyNames, p); }
/// "rect" / "ellipse" / "cross" <-> enum (kKernelShapeNames).
inline bool parse_kernel_shape(const std::string& name, KernelShape& out) noexcept {
  return core::parse_enum(kKernelShapeNames, name.c_str(), out);
}
inline const char* to_string(KernelShape s) noexcept { return core::enum_name(kKernelShapeNames, s); }

}  // namespace cellguard::camera
