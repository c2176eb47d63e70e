#pragma once
// The cell configuration (SPEC §9, SR-09): one YAML file per cell, plus calibration files in
// OpenCV FileStorage format referenced from it (paths relative to the YAML file). The loader is
// strict: every key must be known (a typo in a safety configuration is an error, not a default),
// values must have the right type and range, and combinations must be consistent. A rejected
// file yields the complete list of errors as `file:line:column: key: reason` and no config:
// nothing starts. Not real-time (start-up only); may allocate and throw internally, reports by
// value.
#include <cstdint>
#include <limits>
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
  std::string kinect_extrinsics_file{};     ///< kinect.extrinsics_file (read into kinect.extrinsics)
  link::LinkParams link{};                  ///< link.*
  robot::RobotInterfaceParams robot{};      ///< robot_interface.*
};

/// What a load checks beyond the file itself.
struct LoadOptions {
  /// DDS Security identities whose credentials (link.security files with "{role}" replaced)
  /// must be present and valid: `cellguard run` asks for "controller", `cellguard-robot` for
  /// "robot", `check-config` for both (or --role). Problems are reported at the link.security
  /// key of the file at fault. Empty: the files are not looked at.
  std::vector<std::string> credential_roles{};
  /// Seconds since the epoch for certificate validity (0: now).
  std::int64_t now_unix_s{0};
};

// ---- the cell's key table: every YAML key of a cell file (config/REFERENCE.md) --------------

inline constexpr core::Param kCameraSyntheticRows[] = {
    core::number<&CameraSynthetic::fps>("camera.synthetic.fps", 1.0, 240.0, "Hz", "frame rate (source synthetic)"),
    core::number<&CameraSynthetic::noise_sigma>("camera.synthetic.noise_sigma", 0.0, 50.0, "",
                                                "sensor noise, grey levels (noise-free frames repeat: frozen)"),
    core::number<&CameraSynthetic::seed>("camera.synthetic.seed", 0, std::numeric_limits<double>::infinity(), "",
                                         "noise seed"),
};
inline constexpr core::ParamTable kCameraSyntheticTable{kCameraSyntheticRows};

inline constexpr core::Param kCellRows[] = {
    core::text<&CellConfig::name>("cell.name", "the cell's name (logs, evidence; not empty)"),
    core::section<&CellConfig::loop>("loop, evidence, record", rt::kLoopTable),
    core::section<&CellConfig::supervisor>("watchdog, tracker, danger, strategy, ssm, limits", core::kSupervisorTable),
    core::flag<&CellConfig::camera_enabled>("camera.enabled", "run the overhead camera driver"),
    core::section<&CellConfig::camera>("camera", camera::kCameraTable),
    core::section<&CellConfig::camera_synthetic>("camera.synthetic", kCameraSyntheticTable),
    core::section<&CellConfig::kinect>("kinect", kinect::kKinectTable),
    core::text<&CellConfig::kinect_extrinsics_file>(
        "kinect.extrinsics_file", "OpenCV FileStorage with world_from_kinect (instead of kinect.extrinsics)"),
    core::section<&CellConfig::link>("link", link::kLinkTable),
    core::section<&CellConfig::robot>("robot_interface", robot::kRobotInterfaceTable),
};
/// Every key of a cell file, in file order; drives the loader and config/REFERENCE.md.
inline constexpr core::ParamTable kCellTable{kCellRows};

struct LoadResult {
  std::optional<CellConfig> config;  ///< set only when errors is empty
  std::vector<ConfigError> errors;
  [[nodiscard]] bool ok() const noexcept { return config.has_value(); }
};

/// Loads and validates a cell YAML file; relative calibration paths resolve against its folder.
[[nodiscard]] LoadResult load_file(const std::string& path);
[[nodiscard]] LoadResult load_file(const std::string& path, const LoadOptions& options);

/// Loads YAML text. `name` is used in error messages; relative paths resolve against base_dir.
[[nodiscard]] LoadResult load_string(const std::string& text, const std::string& name, const std::string& base_dir);
[[nodiscard]] LoadResult load_string(const std::string& text, const std::string& name, const std::string& base_dir,
                                     const LoadOptions& options);

/// The embedded default (config/cell.yaml and its calibration files, compiled into the binary),
/// so cellguard runs with no files around. Relative paths resolve inside the embedded set,
/// except the link.security files: they resolve against default_config_dir() (the PKI is made
/// per cell and never embedded).
[[nodiscard]] LoadResult load_default();
[[nodiscard]] LoadResult load_default(const LoadOptions& options);

/// The folder the embedded default cell stands for: its link.security paths resolve here
/// (build option CELLGUARD_DEFAULT_CONFIG_DIR: the source tree's config/, or /etc/cellguard in
/// a package).
[[nodiscard]] const char* default_config_dir() noexcept;

/// The embedded default YAML text (for `cellguard check-config --print-default`).
[[nodiscard]] const std::string& default_yaml();

/// config/REFERENCE.md: every key of kCellTable with its type, default, range, unit, meaning
/// and the value the shipped cell.yaml gives it (`cellguard check-config --print-reference`;
/// a test compares it with the committed file).
[[nodiscard]] std::string reference_markdown();

}  // namespace cellguard::config
