#pragma once
// The cell configuration (SPEC §9, SR-09): one YAML file per cell, plus calibration files in
// OpenCV FileStorage format referenced from it (paths relative to the YAML file). The loader is
// strict: every key must be known (a typo in a safety configuration is an error, not a default),
// values must have the right type and range, and combinations must be consistent. A rejected
// file yields the complete list of errors as `file:line:column: key: reason` and no config:
// nothing starts. Not real-time (start-up only); may allocate and throw internally, reports by
// value.
#include <optional>
#include <string>
#include <vector>

#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/params.hpp"
#include "cellguard/core/params.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/link/params.hpp"
#include "cellguard/robot/params.hpp"
#include "cellguard/rt/params.hpp"

namespace cellguard::config {

/// One problem found in a configuration. line and column are 1-based; 0 when unknown.
struct ConfigError {
  std::string file;
  int line{0};
  int column{0};
  std::string key;     ///< dotted YAML key path, e.g. "danger.rho_m"
  std::string reason;
  /// "file:line:column: key: reason"
  [[nodiscard]] std::string format() const;
};

/// The synthetic overhead camera of `camera.source: synthetic` (rendered from the simulated
/// cell). YAML: camera.synthetic.*
struct CameraSynthetic {
  double fps{30.0};          ///< camera.synthetic.fps
  double noise_sigma{2.0};   ///< camera.synthetic.noise_sigma: sensor noise, grey levels (a
                             ///< noise-free render repeats frames bit for bit: "frozen")
  std::uint64_t seed{1};     ///< camera.synthetic.seed
};

/// Everything a cellguard process needs, validated.
struct CellConfig {
  std::string name{"cell"};                 ///< cell.name
  std::string source_file{};                ///< the YAML file it came from ("<embedded>/cell.yaml")
  core::SupervisorParams supervisor{};      ///< loop.period_ms, watchdog, tracker, danger, strategy, ssm, limits
  rt::LoopParams loop{};                    ///< loop.*, evidence.*, record.*
  bool camera_enabled{true};                ///< camera.enabled
  camera::CameraParams camera{};            ///< camera.*
  camera::Calibration camera_calibration{}; ///< from camera.calibration_file (or the default)
  CameraSynthetic camera_synthetic{};       ///< camera.synthetic.*
  kinect::KinectParams kinect{};            ///< kinect.*
  link::LinkParams link{};                  ///< link.*
  robot::RobotInterfaceParams robot{};      ///< robot_interface.*
};

struct LoadResult {
  std::optional<CellConfig> config;  ///< set only when errors is empty
  std::vector<ConfigError> errors;
  [[nodiscard]] bool ok() const noexcept { return config.has_value(); }
};

/// Loads and validates a cell YAML file; relative calibration paths resolve against its folder.
[[nodiscard]] LoadResult load_file(const std::string& path);

/// Loads YAML text. `name` is used in error messages; relative paths resolve against base_dir.
[[nodiscard]] LoadResult load_string(const std::string& text, const std::string& name, const std::string& base_dir);

/// The embedded default (config/cell.yaml and its calibration files, compiled into the binary),
/// so cellguard runs with no files around. Relative paths resolve inside the embedded set.
[[nodiscard]] LoadResult load_default();

/// The embedded default YAML text (for `cellguard check-config --print-default`).
[[nodiscard]] const std::string& default_yaml();

}  // namespace cellguard::config
