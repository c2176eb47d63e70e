#pragma once
// Body parts of one segmented person from geodesic extrema (README "Pipeline" 7; Plagemann
// et al. 2010, the approach of Skeltrack): Dijkstra from the torso core, then the farthest
// nodes one by one (each a new source); each extremum is measured (half-width, rise, side,
// border, occlusion) and scored as head or hand; neck, shoulders, elbows, wrists and the torso
// follow from the geodesic paths and body proportions; joints go to the world frame through
// the extrinsics, each with a confidence (README "Confidences"). Heap-free after init().
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/extractor/depth_grid.hpp"
#include "cellguard/kinect/extractor/frame_info.hpp"
#include "cellguard/kinect/extractor/geodesic.hpp"
#include "cellguard/kinect/extractor/segmentation.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

class BodyFit {
 public:
  /// Keeps the body model, the camera and the body axes; allocates the per-node buffers.
  /// Not real-time.
  void init(const SkeletonParams& p, const DepthCamera& camera, const BodyAxes& axes, std::uint32_t nodes);

  /// Fits person `slot` of the segmentation (on a grid that was smoothed and distance
  /// transformed) into person, with diagnostics in info. No heap, no exceptions.
  void fit(const DepthGrid& grid, const Segmentation& seg, Geodesic& geo, std::uint32_t slot, core::Person& person,
           PersonInfo& info) noexcept;

 private:
  // What one fit() works on; reset per person.
  struct Work {
    std::int32_t slot{-1};
    std::uint32_t members{0};
    Vec3f centre{};  // torso core centre (or of every node without a core)
    bool have_core{false};
    std::uint32_t core_nodes{0};
    std::int32_t source{-1};  // Dijkstra source: the core node nearest the centre
    std::array<std::int32_t, kMaxExtrema> ext{};
    std::uint32_t extrema{0};
    std::array<Vec3f, kMaxExtrema> tip{};
    std::array<Vec3f, kMaxExtrema> head_patch{};
    std::array<Vec3f, kMaxExtrema> hand_patch{};
    std::int32_t head{-1};
    std::int32_t left{-1};
    std::int32_t right{-1};
    Vec3f neck{};
    bool have_neck{false};
    float neck_conf{0.0F};
    Vec3f shoulder[2]{};  // [0] left, [1] right
    float shoulder_conf[2]{0.0F, 0.0F};
  };

  bool find_core() noexcept;
  [[nodiscard]] std::int32_t nearest(const Vec3f& q, bool core_only, float max_d, float& best_d) const noexcept;
  void find_extrema() noexcept;
  void describe_extremum(std::uint32_t e, ExtremumInfo& ei) noexcept;
  void pick_head(PersonInfo& info) noexcept;
  void pick_hands(PersonInfo& info) noexcept;
  [[nodiscard]] bool on_arm_path(std::int32_t from, const Vec3f& q) const noexcept;
  void place_head_and_neck(const PersonInfo& info, core::Person& person) noexcept;
  void place_shoulders(core::Person& person) noexcept;
  void place_arm(int side, const PersonInfo& info, core::Person& person) noexcept;
  void place_torso(core::Person& person) const noexcept;
  void set_joint(core::Person& person, core::JointId id, const Vec3f& p_cam, float conf) const noexcept;
  [[nodiscard]] bool in_core(std::int32_t node) const noexcept;

  SkeletonParams p_{};
  PinholeDepth cam_{};
  std::array<double, 16> t_wk_{};
  BodyAxes axes_{};
  // The units of the current fit() call.
  const DepthGrid* grid_{nullptr};
  const Segmentation* seg_{nullptr};
  Geodesic* geo_{nullptr};
  Work w_{};
  std::vector<std::int32_t> members_;
  std::vector<float> dist_src_;    // geodesic distance from the torso source
  std::vector<float> dist_multi_;  // from the torso and every extremum found so far
  std::vector<std::int32_t> pred_; // predecessor on the path to the torso source
  std::vector<std::int32_t> path_;
  std::vector<float> path_len_;
};

}  // namespace cellguard::kinect
