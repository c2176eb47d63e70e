#pragma once
// What the skeleton extractor made of the last frame: its verdict and, per person and per
// geodesic extremum, the measurements the body fit scored (tests, tuning, README figures).
#include <array>
#include <cstdint>

#include "cellguard/core/capacity.hpp"

namespace cellguard::kinect {

inline constexpr std::size_t kMaxExtrema = 8;  ///< geodesic extrema per person

/// What SkeletonExtractor::process() made of a frame.
enum class FrameVerdict : std::uint8_t {
  kOk = 0,        ///< analysed (persons may be 0)
  kLearning = 1,  ///< used for the background model; no persons reported
  kBadSize = 2,   ///< not 640x480 (kSkeletonFrameBad)
  kInvalid = 3,   ///< too few valid pixels, e.g. all 2047 (kSkeletonFrameBad)
  kFrozen = 4,    ///< identical to the previous frame(s) (kSkeletonFrozen)
};

/// Diagnostics of one extremum.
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

}  // namespace cellguard::kinect
