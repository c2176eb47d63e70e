#pragma once
// Depth frame -> fixed-size core::SkeletonFrame (SPEC §4): raw -> metres, frame checks
// (size, all-invalid, frozen), background, person segmentation and body parts from geodesic
// extrema (Plagemann et al. 2010; the approach of Skeltrack). README "Pipeline" explains each
// step; in short:
//   1. A sub-sampled grid (every stride_px-th pixel) is back-projected to 3-D (Kinect frame).
//   2. Foreground = valid depth in range, in front of the learnt background (mode learn) or any
//      valid depth (mode none), optionally inside a world crop box.
//   3. Grid neighbours closer than edge_max_m in 3-D are linked; connected components are
//      surface pieces cut at depth jumps. Pieces whose 3-D gap is below link_gap_m are joined
//      (an arm cut off by its own fist, a person split by an occluder) through bridge edges.
//      A joined group that passes the size checks is a person.
//   4. Per person: Dijkstra from the torso core over 3-D edge lengths, then the farthest
//      points one by one (each added as a new source) = geodesic extrema. Each extremum is
//      scored as head (above the torso, wide, central) or hand (far, narrow); neck, shoulders,
//      elbows and wrists follow from the geodesic paths and body proportions; each joint gets
//      a confidence in [0, 1]; joints not found are invalid.
//   5. Joints go to the world frame through the extrinsics.
// Each step is a unit of its own (extractor/): DepthGrid (grid, links, smoothing, half-width),
// BackgroundModel, Segmentation (pieces, union-find, bridges, persons), Geodesic (heap,
// Dijkstra) and BodyFit (extrema, head and neck, shoulders, arms, torso); this class runs them
// in order and checks the frame. All buffers are allocated in init(); process() does not
// allocate, lock or throw (checked by the benchmark's allocation counter). Runs on the Kinect
// driver thread, not the loop.
#include <cstdint>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/extractor/background_model.hpp"
#include "cellguard/kinect/extractor/body_fit.hpp"
#include "cellguard/kinect/extractor/depth_grid.hpp"
#include "cellguard/kinect/extractor/frame_info.hpp"
#include "cellguard/kinect/extractor/geodesic.hpp"
#include "cellguard/kinect/extractor/segmentation.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

class SkeletonExtractor {
 public:
  SkeletonExtractor() = default;

  /// Validates p and allocates every buffer. Errors: validate(p)'s. Not real-time.
  [[nodiscard]] core::Status init(const KinectParams& p);

  /// Analyses one frame into out (stamp, seq = frame.seq, flags, persons). Returns the
  /// verdict (also in info()). No heap, no locks, no exceptions. Requires a successful init().
  FrameVerdict process(const DepthFrame& frame, core::SkeletonFrame& out) noexcept;

  /// Restarts background learning (mode learn) and the frozen-frame detector.
  void reset() noexcept;

  [[nodiscard]] bool ready() const noexcept { return ready_; }
  [[nodiscard]] bool learning() const noexcept { return background_.learning(); }
  [[nodiscard]] const FrameInfo& info() const noexcept { return info_; }
  [[nodiscard]] const DepthModel& depth_model() const noexcept { return camera_.model; }
  [[nodiscard]] std::uint32_t grid_width() const noexcept { return grid_.width(); }
  [[nodiscard]] std::uint32_t grid_height() const noexcept { return grid_.height(); }
  /// Person index (0..persons-1) of each grid node in the last frame, -1 for none (tests).
  [[nodiscard]] std::int32_t person_of_node(std::uint32_t gx, std::uint32_t gy) const noexcept;

 private:
  /// Frozen content: a live sensor never repeats a frame bit for bit. Returns the repeats.
  std::uint32_t count_repeats(const DepthFrame& frame) noexcept;

  KinectParams p_{};
  DepthCamera camera_{};
  BodyAxes axes_{};
  bool ready_{false};
  DepthGrid grid_{};
  BackgroundModel background_{};
  Segmentation segmentation_{};
  Geodesic geodesic_{};
  BodyFit body_{};
  // Frozen-frame detection: previous frame's pixels.
  std::vector<std::uint16_t> prev_;
  bool have_prev_{false};
  std::uint32_t repeats_{0};
  FrameInfo info_{};
};

}  // namespace cellguard::kinect
