#pragma once
// Geodesic distances on a person's surface graph (README "Pipeline" 7): Dijkstra with an
// indexed binary heap over the depth grid's links (their precomputed 3-D lengths) and the
// segmentation's bridges. Runs only reach the nodes of the sources' group: links stay inside
// a piece, bridges inside a group. Heap-free after init(); driver thread.
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/kinect/extractor/depth_grid.hpp"
#include "cellguard/kinect/extractor/segmentation.hpp"

namespace cellguard::kinect {

class Geodesic {
 public:
  /// Allocates the heap and the local-search buffers for a grid of `nodes`. Not real-time.
  void init(std::uint32_t nodes);
  /// The bridges of this frame (the segmentation's; must stay valid while runs use them).
  void set_bridges(const Segmentation& seg) noexcept;

  /// Empties the queue.
  void clear() noexcept;
  /// Queues node at distance d (insert, or decrease its key).
  void push(float d, std::int32_t node) noexcept;
  /// Dijkstra from what is queued, relaxing dist (and pred, when not nullptr) in place, up to
  /// limit_m; with track, every node first reached is appended to touched(). Empties the queue.
  void run(const DepthGrid& grid, float* dist, std::int32_t* pred, float limit_m, bool track) noexcept;

  /// Local search: forgets the previous one, then explores up to radius_m from source.
  /// Returns how many nodes it reached (touched()[0..n), with local_distance()).
  std::uint32_t gather_local(const DepthGrid& grid, std::int32_t source, float radius_m) noexcept;
  /// Forgets the last local search (leaves the buffers clean for the next person).
  void reset_local() noexcept;
  [[nodiscard]] const std::int32_t* touched() const noexcept { return touched_.data(); }
  [[nodiscard]] const float* local_distance() const noexcept { return dist_local_.data(); }

 private:
  struct HeapItem {
    float d;
    std::int32_t node;
  };
  HeapItem pop() noexcept;
  void relax(float* dist, std::int32_t* pred, bool track, std::int32_t from, std::int32_t to, float d) noexcept;

  std::vector<HeapItem> heap_;          // indexed binary heap (capacity: every node)
  std::vector<std::int32_t> heap_pos_;  // node -> heap index, -1 when not queued
  std::size_t heap_size_{0};
  std::vector<std::uint8_t> bridge_end_;  // node is an end of a bridge of this frame
  std::array<std::int32_t, 2 * kMaxBridges> marked_{};  // the nodes marked in bridge_end_
  std::uint32_t marked_count_{0};
  const Bridge* bridges_{nullptr};
  std::uint32_t bridge_count_{0};
  std::vector<float> dist_local_;
  std::vector<std::int32_t> touched_;
  std::uint32_t touched_count_{0};
};

}  // namespace cellguard::kinect
