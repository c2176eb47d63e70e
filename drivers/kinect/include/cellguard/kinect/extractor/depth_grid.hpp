#pragma once
// The skeleton extractor's depth grid (README "Pipeline" 2, 4 and 7): every stride-th pixel of
// a depth frame back-projected into the Kinect frame, its foreground flag, the links between
// grid neighbours that are closer than edge_max_m in 3-D (the surface graph every later step
// walks), and what the body fit measures on that surface: depth smoothed over linked
// neighbours, the 3-D length of every link, and the silhouette half-width of each node
// (a chamfer distance transform). Buffers are allocated in init(); every other call is
// heap-free and lock-free. Kinect driver thread, never the control loop.
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

/// 8-neighbourhood of a grid node; neighbour k's opposite is 7 - k.
inline constexpr std::array<int, 8> kNeighbourDx{-1, 0, 1, -1, 1, -1, 0, 1};
inline constexpr std::array<int, 8> kNeighbourDy{-1, -1, -1, 0, 0, 1, 1, 1};

/// A point or direction in the Kinect frame (metres), single precision as the grid.
struct Vec3f {
  float x{0.0F};
  float y{0.0F};
  float z{0.0F};
};

[[nodiscard]] inline float dot(const Vec3f& a, const Vec3f& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// The person's frame as seen from the Kinect: world up, and the person's left when they face
/// the Kinect (the camera's +x made orthogonal to up; for a Kinect whose x axis is nearly
/// vertical, optical-axis x up instead).
struct BodyAxes {
  Vec3f up{};
  Vec3f left{};
  [[nodiscard]] static BodyAxes from(const std::array<double, 16>& world_from_kinect) noexcept;
};

class DepthGrid {
 public:
  /// Sizes the grid for 640x480 frames at stride_px and allocates every buffer. Not real-time.
  void init(std::uint32_t stride_px, const PinholeDepth& cam);

  /// Back-projects every stride-th pixel; foreground = every valid depth (raw codes through
  /// model, millimetres inside [min_depth_m, max_depth_m]). Returns the valid nodes.
  std::uint32_t convert(const DepthFrame& frame, const DepthModel& model) noexcept;
  /// Clears the foreground outside the world box kinect.segmentation.crop_* when it is
  /// enabled; returns the foreground nodes left.
  std::uint32_t crop(const SegmentationParams& sp, const std::array<double, 16>& world_from_kinect) noexcept;
  /// Links foreground neighbours closer than edge_max_m (x sqrt 2 diagonally), symmetrically.
  void link(float edge_max_m) noexcept;
  /// For the nodes of persons (person_of[i] >= 0): one 3x3 mean of depth over linked
  /// neighbours (never across a depth jump), then the 3-D length of every link.
  void smooth(const std::int32_t* person_of) noexcept;
  /// Half-width of every person node: chamfer distance to the silhouette edge of its own piece
  /// (metres); the image border and small enclosed drop-outs are not edges.
  void distance_transform(const std::int32_t* piece_of, const std::int32_t* person_of) noexcept;

  void clear_foreground(std::uint32_t i) noexcept { fg_[i] = 0; }

  [[nodiscard]] std::uint32_t width() const noexcept { return gw_; }
  [[nodiscard]] std::uint32_t height() const noexcept { return gh_; }
  [[nodiscard]] std::uint32_t nodes() const noexcept { return n_; }
  [[nodiscard]] std::uint32_t stride() const noexcept { return stride_; }
  /// Grid spacing (m) per metre of depth: stride / fx.
  [[nodiscard]] float spacing_per_m() const noexcept { return spacing_per_m_; }
  [[nodiscard]] const float* xs() const noexcept { return px_.data(); }
  [[nodiscard]] const float* ys() const noexcept { return py_.data(); }
  [[nodiscard]] const float* zs() const noexcept { return pz_.data(); }
  [[nodiscard]] Vec3f point(std::int32_t n) const noexcept {
    const auto i = static_cast<std::size_t>(n);
    return {px_[i], py_[i], pz_[i]};
  }
  [[nodiscard]] bool foreground(std::uint32_t i) const noexcept { return fg_[i] != 0; }
  /// Bit k: linked to neighbour k.
  [[nodiscard]] std::uint8_t links(std::size_t i) const noexcept { return mask_[i]; }
  /// Lengths of node i's 8 links (valid where linked, after smooth()).
  [[nodiscard]] const float* link_lengths(std::size_t i) const noexcept { return &w8_[i * 8]; }
  /// 3-D distance between two nodes.
  [[nodiscard]] float edge_m(std::int32_t a, std::int32_t b) const noexcept;
  [[nodiscard]] float half_width_m(std::size_t i) const noexcept { return dt_[i]; }

 private:
  void mark_holes(const std::int32_t* person_of) noexcept;

  std::uint32_t stride_{2};
  std::uint32_t gw_{0};
  std::uint32_t gh_{0};
  std::uint32_t n_{0};
  float spacing_per_m_{0.0F};
  std::vector<float> ray_x_;  // (u - cx) / fx per grid column
  std::vector<float> ray_y_;  // (v - cy) / fy per grid row
  std::vector<float> px_, py_, pz_;  // Kinect-frame point per node (smoothed for persons)
  std::vector<float> sz_;            // smoothing scratch
  std::vector<std::uint8_t> fg_;     // foreground
  std::vector<std::uint8_t> mask_;   // bit k: linked to neighbour k
  std::vector<float> w8_;            // length of each of the 8 links
  std::vector<float> dt_;            // silhouette half-width, metres
  std::vector<std::uint8_t> hole_;   // small enclosed drop-out next to a person
  std::vector<std::uint8_t> seen_;   // flood-fill scratch
  std::vector<std::int32_t> queue_;  // flood-fill queue
};

}  // namespace cellguard::kinect
