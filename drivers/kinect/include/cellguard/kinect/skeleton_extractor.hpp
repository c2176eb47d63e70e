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
// All buffers are allocated in init(); process() does not allocate, lock or throw (checked by
// the benchmark's allocation counter). Runs on the Kinect driver thread, not the loop.
#include <array>
#include <cstdint>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

inline constexpr std::size_t kMaxComponents = 1024;  ///< surface pieces tracked per frame
inline constexpr std::size_t kMaxBridges = 64;       ///< piece-to-piece links per frame
inline constexpr std::size_t kMaxExtrema = 8;        ///< geodesic extrema per person
inline constexpr std::size_t kMaxLinks = 512;        ///< candidate bridges considered per frame

/// What process() made of a frame.
enum class FrameVerdict : std::uint8_t {
  kOk = 0,        ///< analysed (persons may be 0)
  kLearning = 1,  ///< used for the background model; no persons reported
  kBadSize = 2,   ///< not 640x480 (kSkeletonFrameBad)
  kInvalid = 3,   ///< too few valid pixels, e.g. all 2047 (kSkeletonFrameBad)
  kFrozen = 4,    ///< identical to the previous frame(s) (kSkeletonFrozen)
};

/// Diagnostics of one extremum (tests, tuning, README figures).
struct ExtremumInfo {
  std::int32_t node{-1};
  float u_px{0.0F};
  float v_px{0.0F};
  float geodesic_m{0.0F};    ///< from the torso source
  float half_width_m{0.0F};  ///< widest silhouette half-width within 0.15 m of the tip
  float rise_m{0.0F};        ///< height above the torso centre (along up)
  float lateral_m{0.0F};     ///< offset from the torso centre (along the person's left)
  float head_score{0.0F};
  float hand_score{0.0F};
  std::int8_t side{0};       ///< +1 person's left (camera +x), -1 right, 0 unknown
  std::uint8_t on_border{0}; ///< touches the image border (body continues out of view)
  std::uint8_t occluded{0};  ///< next to a nearer surface (body may continue behind it)
};

/// Diagnostics of one person.
struct PersonInfo {
  std::uint32_t nodes{0};
  std::uint32_t pieces{0};
  float area_m2{0.0F};
  float height_m{0.0F};
  float width_m{0.0F};
  std::uint32_t extremum_count{0};
  std::array<ExtremumInfo, kMaxExtrema> extrema{};
  std::int32_t head{-1};  ///< index into extrema, -1 none
  std::int32_t hand_left{-1};
  std::int32_t hand_right{-1};
};

/// Diagnostics of the last frame.
struct FrameInfo {
  FrameVerdict verdict{FrameVerdict::kOk};
  std::uint32_t valid_nodes{0};
  std::uint32_t foreground_nodes{0};
  std::uint32_t components{0};
  std::uint32_t candidates{0};  ///< groups that passed the person checks (before capacity)
  std::uint32_t persons{0};
  std::uint32_t repeats{0};     ///< consecutive identical frames so far
  std::array<PersonInfo, core::kMaxPersons> person{};
};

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
  [[nodiscard]] bool learning() const noexcept;
  [[nodiscard]] const FrameInfo& info() const noexcept { return info_; }
  [[nodiscard]] const DepthModel& depth_model() const noexcept { return model_; }
  [[nodiscard]] std::uint32_t grid_width() const noexcept { return gw_; }
  [[nodiscard]] std::uint32_t grid_height() const noexcept { return gh_; }
  /// Person index (0..persons-1) of each grid node in the last frame, -1 for none (tests).
  [[nodiscard]] std::int32_t person_of_node(std::uint32_t gx, std::uint32_t gy) const noexcept;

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
  struct Bridge {
    std::int32_t a{-1};
    std::int32_t b{-1};
    float length_m{0.0F};
  };
  struct HeapItem {
    float d;
    std::int32_t node;
  };
  struct Vec {
    float x{0.0F};
    float y{0.0F};
    float z{0.0F};
  };

  std::uint32_t convert(const DepthFrame& frame) noexcept;  // returns valid nodes
  bool learn_or_subtract() noexcept;                          // false while learning
  void label_pieces() noexcept;
  void link_pieces() noexcept;
  std::uint32_t pick_persons() noexcept;
  void smooth_depth() noexcept;
  void mark_holes() noexcept;
  void distance_transform() noexcept;
  void fit_person(std::int32_t group, std::uint32_t slot, core::Person& person, PersonInfo& pi) noexcept;

  // Geodesic machinery on the grid, restricted to the nodes of person slot_.
  void run_dijkstra(float* dist, std::int32_t* pred, float limit_m, bool track) noexcept;
  std::uint32_t gather_local(std::int32_t source, float radius_m) noexcept;
  [[nodiscard]] float edge_m(std::int32_t a, std::int32_t b) const noexcept;
  [[nodiscard]] Vec point(std::int32_t n) const noexcept {
    const auto i = static_cast<std::size_t>(n);
    return {px_[i], py_[i], pz_[i]};
  }
  void heap_push(float d, std::int32_t node) noexcept;  // insert or decrease
  HeapItem heap_pop() noexcept;
  void heap_clear() noexcept;
  std::int32_t find(std::int32_t piece) noexcept;
  void set_joint(core::Person& person, core::JointId id, const Vec& p_cam, float conf) const noexcept;

  KinectParams p_{};
  DepthModel model_{};
  PinholeDepth cam_{};
  bool ready_{false};
  std::uint32_t stride_{2};
  std::uint32_t gw_{0};
  std::uint32_t gh_{0};
  std::uint32_t n_{0};
  float edge_max_m_{0.05F};
  float spacing_per_m_{0.0F};  // grid spacing (m) per metre of depth: stride / fx
  Vec up_{};                    // world up in the Kinect frame
  Vec left_{};                  // the person's left (camera +x, orthogonal to up)
  std::array<double, 16> t_wk_{};

  // Per-node buffers (size n_).
  std::vector<float> ray_x_;  // (u - cx) / fx per grid column
  std::vector<float> ray_y_;  // (v - cy) / fy per grid row
  std::vector<float> px_, py_, pz_;  // Kinect-frame point per node (smoothed for persons)
  std::vector<float> sz_;            // smoothing scratch
  std::vector<std::uint8_t> fg_;     // foreground
  std::vector<std::uint8_t> mask_;   // bit k: linked to neighbour k
  std::vector<std::int32_t> piece_of_;
  std::vector<std::int32_t> queue_;
  std::vector<std::int32_t> boundary_;
  std::vector<float> dt_;  // silhouette half-width, metres
  std::vector<float> dist_src_;
  std::vector<float> dist_multi_;
  std::vector<float> dist_local_;
  std::vector<std::int32_t> pred_;
  std::vector<std::int32_t> members_;
  std::vector<std::int32_t> touched_;
  std::uint32_t touched_count_{0};
  std::vector<std::int32_t> path_;
  std::vector<float> path_len_;
  std::vector<HeapItem> heap_;            // indexed binary heap (capacity n_)
  std::vector<std::int32_t> heap_pos_;    // node -> heap index, -1 when not queued
  std::size_t heap_size_{0};
  std::vector<float> w8_;                 // edge length to each of the 8 neighbours
  std::vector<std::int32_t> person_node_;  // person slot per node (-1)
  std::vector<std::uint8_t> bridge_mark_;  // node is a bridge end
  std::vector<std::uint8_t> hole_;         // small enclosed drop-out next to a person
  std::vector<std::uint8_t> seen_;         // flood-fill scratch
  std::int32_t slot_{-1};                  // person the geodesic functions work on

  // Background model (mode learn).
  std::vector<float> bg_sum_;
  std::vector<std::uint16_t> bg_count_;
  std::vector<float> bg_z_;
  std::uint32_t learned_{0};

  // Frozen-frame detection: previous frame's pixels.
  std::vector<std::uint16_t> prev_;
  bool have_prev_{false};
  std::uint32_t repeats_{0};

  std::array<Piece, kMaxComponents> pieces_{};
  std::uint32_t piece_count_{0};
  std::array<std::int32_t, kMaxComponents> parent_{};
  std::array<Link, kMaxLinks> links_{};
  std::array<Bridge, kMaxBridges> bridges_{};
  std::uint32_t bridge_count_{0};
  std::array<std::int32_t, kMaxComponents> person_groups_{};
  FrameInfo info_{};
};

}  // namespace cellguard::kinect
