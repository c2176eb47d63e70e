#pragma once
// Renders a sim::Scene (world-frame spheres, capsules, boxes, vertical cylinders, floor) into a
// Kinect-like 640x480 raw 11-bit depth frame, for the HIL and for tests (README "Synthetic
// depth"). Per pixel: the ray through the pixel centre (depth intrinsics, pose from the
// extrinsics) is intersected with every primitive whose projected bounding box covers the
// pixel; the nearest hit gives the depth along the optical axis. Then, in this order:
//   lateral noise    each pixel takes the depth of a neighbour offset by N(0, lateral_sigma_px)
//   projector shadow pixels the IR projector (offset along +x by projector_offset_m) cannot
//                    light, found with the disparity-order test on each row -> no depth
//   edge drop-out    pixels at a depth step > edge_jump_m lose their depth with a probability
//   random drop-out  dropout_fraction of the pixels lose their depth
//   axial noise      z += N(0, sigma_z(z)), sigma_z = a + b (z - z0)^2 (Nguyen et al. 2012)
//   quantisation     raw = round(b_raw - a_m / z) through the driver's DepthModel; outside
//                    [min_depth_m, max_depth_m] or not expressible -> 2047
// The noise comes from textures generated at init() from the seed and read at per-frame
// offsets, so frame k of a run is the same on every run. Not real-time code; no heap after
// init().
#include <cstdint>
#include <vector>

#include "cellguard/core/status.hpp"
#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::kinect {

class DepthRenderer {
 public:
  /// Stores the geometry and noise model and generates the noise textures. Errors:
  /// validate(p)'s (extrinsics, intrinsics, depth model, synthetic.*). Not real-time.
  [[nodiscard]] core::Status init(const KinectParams& p);

  /// Noise-free depth along the optical axis (metres, 0 = no surface hit) into z[640*480].
  /// Returns the number of primitives drawn. No heap.
  std::uint32_t render_true(const sim::Scene& scene, float* z) noexcept;

  /// The Kinect-like frame (raw 11-bit codes, 2047 = no depth) into raw[640*480];
  /// frame_index selects the noise sample. No heap.
  void render(const sim::Scene& scene, std::uint64_t frame_index, std::uint16_t* raw) noexcept;

  [[nodiscard]] const DepthModel& depth_model() const noexcept { return camera_.model; }
  [[nodiscard]] bool ready() const noexcept { return ready_; }

 private:
  struct Ray {
    double ox, oy, oz, dx, dy, dz;
  };
  void bbox(const double lo[3], const double hi[3], int& u0, int& v0, int& u1, int& v1) const noexcept;
  [[nodiscard]] Ray ray(int u, int v) const noexcept;

  KinectParams p_{};
  DepthCamera camera_{};
  double r_[9]{};  // world_from_kinect rotation, row-major
  double t_[3]{};  // Kinect position in the world
  bool ready_{false};
  std::vector<float> ztrue_;
  std::vector<float> zwork_;
  // Noise textures, (W + kPad) x (H + kPad), read at a per-frame offset.
  std::vector<float> axial_;       // N(0, 1)
  std::vector<std::int8_t> lat_u_; // lateral offsets, pixels
  std::vector<std::int8_t> lat_v_;
  std::vector<std::uint16_t> uni_a_;  // uniform 0..65535 (random drop-out)
  std::vector<std::uint16_t> uni_b_;  // uniform 0..65535 (edge drop-out)
};

}  // namespace cellguard::kinect
