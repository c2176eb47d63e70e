#pragma once
// The synthetic overhead camera (cellguard::camera_sim, the simulator's half of the camera):
// scenes rendered through sim::CameraRenderer with the calibrated camera model, and the cell's
// source factory that adds `camera.source: synthetic` to make_frame_source(). Linked by what
// uses the simulator (the apps, the HIL rig, tests), never by the production camera library.
// Not real-time code.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "cellguard/camera/frame_source.hpp"
#include "cellguard/camera/params.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/sim/camera_renderer.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::camera {

/// Scene generator for the synthetic source: fills scene for frame `index` (1, 2, ...) at
/// capture time stamp_ns; returns false to end the stream.
using SceneFn = std::function<bool(std::int64_t stamp_ns, std::uint64_t index, sim::Scene& scene)>;

struct SyntheticOptions {
  double fps{30.0};
  bool real_time{true};          ///< pace frames at fps on CLOCK_MONOTONIC; false: as fast as asked,
                                 ///< stamps start_stamp_ns + (index - 1) / fps
  std::int64_t start_stamp_ns{0};
  sim::CameraRenderOptions render{};
};

/// Renders scene_fn's scenes through sim::CameraRenderer with the given camera. live() is
/// real_time. Errors (camera not ready, bad options) are reported by open().
std::unique_ptr<FrameSource> make_synthetic_source(const core::CameraModel& camera, SceneFn scene_fn,
                                                   const SyntheticOptions& options);

/// The cell's camera source from camera.source: "synthetic" renders scene_fn's scenes (an
/// empty scene_fn: the empty cell, floor only) with `synthetic`; anything else is
/// make_frame_source(camera.source). nullptr with a reason for an unusable source string.
std::unique_ptr<FrameSource> make_cell_frame_source(const CameraParams& camera, const core::CameraModel& model,
                                                    const SyntheticOptions& synthetic, SceneFn scene_fn,
                                                    std::string& error);

}  // namespace cellguard::camera
