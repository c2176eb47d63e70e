#pragma once
// Person segmentation on the depth grid (README "Pipeline" 4-6): connected components of
// linked foreground nodes are surface pieces cut at depth jumps; pieces are joined, shortest
// link first (Kruskal with union-find), when their closest boundary points are within
// link_gap_m or when a small piece occludes another it touches in the image; each join leaves
// a bridge edge (the 3-D gap) so a group stays one graph. Groups that pass the size checks are
// persons, the largest kMaxPersons first. Fixed capacities, heap-free after init().
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/kinect/extractor/depth_grid.hpp"
#include "cellguard/kinect/extractor/frame_info.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

inline constexpr std::size_t kMaxComponents = 1024;  ///< surface pieces tracked per frame
inline constexpr std::size_t kMaxBridges = 64;       ///< piece-to-piece links per frame
inline constexpr std::size_t kMaxLinks = 512;        ///< candidate bridges considered per frame

/// An edge between two nodes of different pieces of one group, with its 3-D length.
struct Bridge {
  std::int32_t a{-1};
  std::int32_t b{-1};
  float length_m{0.0F};
};

class Segmentation {
 public:
  /// Allocates the per-node buffers for a grid of `nodes`. Not real-time.
  void init(const SegmentationParams& p, std::uint32_t nodes);

  /// Every node belongs to no person (start of a frame).
  void clear_persons() noexcept;
  /// Labels the pieces of the grid's linked foreground, their extents (Kinect frame, along
  /// the body axes, in the grid) and their boundary nodes. Returns the number of pieces.
  std::uint32_t label(const DepthGrid& grid, const BodyAxes& axes) noexcept;
  /// Joins pieces into groups through bridges (3-D gap and occlusion links).
  void join(const DepthGrid& grid) noexcept;
  /// Marks the nodes of the groups that pass the person checks, largest first, up to
  /// kMaxPersons; fills info.candidates and each person's size. Returns the persons.
  std::uint32_t pick_persons(FrameInfo& info) noexcept;

  /// Piece of each node (-1: none).
  [[nodiscard]] const std::int32_t* piece_of() const noexcept { return piece_of_.data(); }
  /// Person slot of each node (-1: none).
  [[nodiscard]] const std::int32_t* person_of() const noexcept { return person_node_.data(); }
  [[nodiscard]] const Bridge* bridges() const noexcept { return bridges_.data(); }
  [[nodiscard]] std::uint32_t bridge_count() const noexcept { return bridge_count_; }

 private:
  struct Piece {  // a connected surface component
    std::uint32_t nodes{0};
    std::uint32_t first_boundary{0};
    std::uint32_t boundary_count{0};
    double area_m2{0.0};
    float lo[3]{};  // Kinect-frame bounding box
    float hi[3]{};
    float up_lo{0.0F};
    float up_hi{0.0F};
    float lat_lo{0.0F};
    float lat_hi{0.0F};
    std::int32_t gx_lo{0};  // grid bounding box
    std::int32_t gx_hi{0};
    std::int32_t gy_lo{0};
    std::int32_t gy_hi{0};
    std::int32_t group{-1};
  };
  struct Link {  // candidate bridge between two pieces
    std::int32_t piece_a{-1};
    std::int32_t piece_b{-1};
    std::int32_t node_a{-1};
    std::int32_t node_b{-1};
    float length_m{0.0F};
  };

  void collect_boundaries(std::int32_t w, std::int32_t h) noexcept;
  /// The shortest link between pieces a and b, if there is one worth a bridge.
  bool best_link(const DepthGrid& grid, std::uint32_t a, std::uint32_t b, Link& out) const noexcept;
  std::int32_t find(std::int32_t piece) noexcept;  // union-find root, path halving

  SegmentationParams p_{};
  std::uint32_t n_{0};
  std::vector<std::int32_t> piece_of_;
  std::vector<std::int32_t> person_node_;
  std::vector<std::int32_t> queue_;
  std::vector<std::int32_t> boundary_;
  std::array<Piece, kMaxComponents> pieces_{};
  std::uint32_t piece_count_{0};
  std::array<std::int32_t, kMaxComponents> parent_{};
  std::array<Link, kMaxLinks> links_{};
  std::array<Bridge, kMaxBridges> bridges_{};
  std::uint32_t bridge_count_{0};
};

}  // namespace cellguard::kinect
