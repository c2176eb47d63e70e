#pragma once
// The depth background (kinect.background.*, README "Pipeline" 3): in mode `learn` the first
// learn_frames frames build a per-node mean depth; afterwards a node is foreground only if it
// is nearer than its background by max(margin_m, margin_sigmas * sigma_z(z)), sigma_z the
// Kinect v1's axial noise (Nguyen, Izadi & Lovell 2012). Nodes without a background stay
// candidates. Mode `none` keeps every valid node. Heap-free after init(); driver thread.
#include <cstdint>
#include <vector>

#include "cellguard/kinect/extractor/depth_grid.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

class BackgroundModel {
 public:
  /// Allocates the model for a grid of `nodes`. Not real-time.
  void init(const BackgroundParams& p, std::uint32_t nodes);
  /// Forgets what was learnt (mode learn starts again).
  void reset() noexcept;
  /// Still learning (mode learn, fewer than learn_frames frames seen).
  [[nodiscard]] bool learning() const noexcept;
  /// Learns from the grid's valid nodes (returns false: the frame is used up) or, once
  /// learnt, removes the background from the grid's foreground (returns true).
  bool apply(DepthGrid& grid) noexcept;

 private:
  BackgroundParams p_{};
  std::vector<float> sum_;
  std::vector<std::uint16_t> count_;
  std::vector<float> z_;  // learnt depth, 0 = unknown
  std::uint32_t learned_{0};
};

}  // namespace cellguard::kinect
