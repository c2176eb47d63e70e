#pragma once
// Parameters of the global-vision driver (SPEC §3), SI units / pixels with the unit in each
// name. Defaults are what cellguard ships with (justified in drivers/camera/README.md).
// validate() is the single source of truth for ranges; its Status::field is the YAML key path
// under `camera.` so the config loader (config/) can report file:line:column: key: reason.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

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
  ThresholdTable table{};              ///< camera.threshold.table.*
  int morph_kernel_px{3};              ///< camera.morphology.kernel_px: odd, at pyramid resolution
  KernelShape morph_shape{KernelShape::kRect};  ///< camera.morphology.shape
  int morph_iterations{1};             ///< camera.morphology.iterations: erode n, then dilate n
  int min_area_px{150};                ///< camera.min_area_px: contour area, input resolution
  double plane_z_m{0.0};               ///< camera.plane_z_m: working plane for image -> world

  // Health and recovery.
  std::uint32_t frozen_frames_limit{2};   ///< camera.health.frozen_frames: identical in a row -> unhealthy
  std::uint32_t empty_frames_limit{3};    ///< camera.health.empty_frames: empty in a row -> reopen
  std::int64_t stall_timeout_ns{500'000'000};     ///< camera.health.stall_timeout_ms
  std::int64_t reopen_backoff_min_ns{100'000'000};  ///< camera.health.reopen_backoff_min_ms
  std::int64_t reopen_backoff_max_ns{5'000'000'000};  ///< camera.health.reopen_backoff_max_ms

  /// Checks every range and relation; the first violation is returned with its YAML key path.
  /// Not real-time (called at configuration time).
  [[nodiscard]] core::Status validate() const noexcept;
};

/// "fixed" / "table" / "otsu" <-> enum. parse returns false for an unknown name.
bool parse_threshold_policy(const std::string& name, ThresholdPolicy& out) noexcept;
const char* to_string(ThresholdPolicy p) noexcept;
/// "rect" / "ellipse" / "cross" <-> enum.
bool parse_kernel_shape(const std::string& name, KernelShape& out) noexcept;
const char* to_string(KernelShape s) noexcept;

}  // namespace cellguard::camera
