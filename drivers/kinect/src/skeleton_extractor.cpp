#include "cellguard/kinect/skeleton_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace cellguard::kinect {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// 8-neighbourhood; neighbour k's opposite is 7 - k.
constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
constexpr float kDiag = 1.41421356F;
// Axial noise of a Kinect v1 (Nguyen, Izadi & Lovell 2012), for the background margin.
constexpr double kNoiseA = 0.0012;
constexpr double kNoiseB = 0.0019;
constexpr double kNoiseZ0 = 0.4;
// Extremum features are measured within these geodesic radii of the tip.
constexpr float kFeatureRadiusM = 0.20F;
constexpr float kWidthRadiusM = 0.15F;
constexpr float kBorderRadiusM = 0.06F;
constexpr std::size_t kMaxPath = 4096;
constexpr std::uint64_t kMaxPairChecks = 120'000;  // boundary pairs per piece pair
constexpr std::uint32_t kMaxHolePixels = 600;
constexpr std::uint32_t kOcclusionAdjacentPx = 6;
constexpr float kSameArmM = 0.12F;
constexpr float kOccluderStepM = 0.10F;  // a neighbour this much nearer is an occluder  // an extremum this close to a hand's arm path is on that arm  // "touching in the image" for occlusion links        // larger enclosed gaps are real (arm loop)

float clamp01(float v) noexcept { return v < 0.0F ? 0.0F : (v > 1.0F ? 1.0F : v); }
float dot(float ax, float ay, float az, float bx, float by, float bz) noexcept { return ax * bx + ay * by + az * bz; }

}  // namespace

core::Status SkeletonExtractor::init(const KinectParams& p) {
  ready_ = false;
  core::Status s = validate(p);
  if (!s.ok()) {
    return s;
  }
  s = model_.init(p.depth_model);
  if (!s.ok()) {
    return s;
  }
  p_ = p;
  cam_ = PinholeDepth::from(p.intrinsics);
  stride_ = p.segmentation.stride_px;
  gw_ = (kDepthWidth + stride_ - 1) / stride_;
  gh_ = (kDepthHeight + stride_ - 1) / stride_;
  n_ = gw_ * gh_;
  edge_max_m_ = static_cast<float>(p.segmentation.edge_max_m);
  spacing_per_m_ = static_cast<float>(stride_ / cam_.fx);
  t_wk_ = p.extrinsics.world_from_kinect;
  // World up (+z) seen from the Kinect: R^T e_z, the third row of R.
  up_ = {static_cast<float>(t_wk_[8]), static_cast<float>(t_wk_[9]), static_cast<float>(t_wk_[10])};
  // The person's left when facing the Kinect is the camera's +x, made orthogonal to up; for a
  // Kinect whose x axis is (nearly) vertical use optical-axis x up instead.
  float lx = 1.0F - up_.x * up_.x;
  float ly = -up_.x * up_.y;
  float lz = -up_.x * up_.z;
  float ln = std::sqrt(lx * lx + ly * ly + lz * lz);
  if (ln < 0.3F) {
    lx = -up_.y;  // e_z x up
    ly = up_.x;
    lz = 0.0F;
    ln = std::sqrt(lx * lx + ly * ly);
  }
  left_ = {lx / ln, ly / ln, lz / ln};

  ray_x_.assign(gw_, 0.0F);
  ray_y_.assign(gh_, 0.0F);
  for (std::uint32_t gx = 0; gx < gw_; ++gx) {
    ray_x_[gx] = static_cast<float>((static_cast<double>(gx * stride_) - cam_.cx) / cam_.fx);
  }
  for (std::uint32_t gy = 0; gy < gh_; ++gy) {
    ray_y_[gy] = static_cast<float>((static_cast<double>(gy * stride_) - cam_.cy) / cam_.fy);
  }
  px_.assign(n_, 0.0F);
  py_.assign(n_, 0.0F);
  pz_.assign(n_, 0.0F);
  sz_.assign(n_, 0.0F);
  fg_.assign(n_, 0);
  mask_.assign(n_, 0);
  piece_of_.assign(n_, -1);
  queue_.assign(n_, 0);
  boundary_.assign(n_, 0);
  dt_.assign(n_, 0.0F);
  dist_src_.assign(n_, kInf);
  dist_multi_.assign(n_, kInf);
  dist_local_.assign(n_, kInf);
  pred_.assign(n_, -1);
  members_.assign(n_, 0);
  touched_.assign(n_, 0);
  path_.assign(kMaxPath, 0);
  path_len_.assign(kMaxPath, 0.0F);
  heap_.assign(n_, HeapItem{0.0F, 0});
  heap_pos_.assign(n_, -1);
  heap_size_ = 0;
  w8_.assign(static_cast<std::size_t>(n_) * 8, 0.0F);
  person_node_.assign(n_, -1);
  hole_.assign(n_, 0);
  seen_.assign(n_, 0);
  bridge_mark_.assign(n_, 0);
  bg_sum_.assign(n_, 0.0F);
  bg_count_.assign(n_, 0);
  bg_z_.assign(n_, 0.0F);
  prev_.assign(kDepthPixels, 0);
  reset();
  ready_ = true;
  return core::Status::success();
}

void SkeletonExtractor::reset() noexcept {
  learned_ = 0;
  std::fill(bg_sum_.begin(), bg_sum_.end(), 0.0F);
  std::fill(bg_count_.begin(), bg_count_.end(), std::uint16_t{0});
  std::fill(bg_z_.begin(), bg_z_.end(), 0.0F);
  have_prev_ = false;
  repeats_ = 0;
}

bool SkeletonExtractor::learning() const noexcept {
  return p_.background.mode == BackgroundMode::kLearn && learned_ < p_.background.learn_frames;
}

std::int32_t SkeletonExtractor::person_of_node(std::uint32_t gx, std::uint32_t gy) const noexcept {
  if (gx >= gw_ || gy >= gh_) {
    return -1;
  }
  return person_node_[gy * gw_ + gx];
}

FrameVerdict SkeletonExtractor::process(const DepthFrame& frame, core::SkeletonFrame& out) noexcept {
  info_ = FrameInfo{};
  out = core::SkeletonFrame{};
  out.stamp_ns = frame.stamp_ns;
  out.seq = frame.seq;
  std::fill(person_node_.begin(), person_node_.end(), -1);
  if (!ready_) {
    out.flags |= core::kSkeletonFrameBad;
    info_.verdict = FrameVerdict::kBadSize;
    return info_.verdict;
  }
  if (frame.oversize || frame.width != kDepthWidth || frame.height != kDepthHeight) {
    out.flags |= core::kSkeletonFrameBad;
    info_.verdict = FrameVerdict::kBadSize;
    return info_.verdict;
  }
  // Frozen content: a live sensor never repeats a frame bit for bit.
  const bool same = have_prev_ && std::memcmp(prev_.data(), frame.data(), kDepthFrameBytes) == 0;
  repeats_ = same ? repeats_ + 1 : 0;
  std::memcpy(prev_.data(), frame.data(), kDepthFrameBytes);
  have_prev_ = true;
  info_.repeats = repeats_;

  const std::uint32_t valid = convert(frame);
  info_.valid_nodes = valid;
  if (static_cast<double>(valid) < p_.health.min_valid_fraction * static_cast<double>(n_) || valid == 0) {
    out.flags |= core::kSkeletonFrameBad;
    info_.verdict = FrameVerdict::kInvalid;
    return info_.verdict;
  }
  if (repeats_ >= p_.health.frozen_frames) {
    out.flags |= core::kSkeletonFrozen;
    info_.verdict = FrameVerdict::kFrozen;
    return info_.verdict;
  }
  if (!learn_or_subtract()) {
    out.flags |= core::kSkeletonLearning;  // alive but blind: the supervisor holds a stop
    info_.verdict = FrameVerdict::kLearning;
    return info_.verdict;
  }
  label_pieces();
  link_pieces();
  const std::uint32_t persons = pick_persons();
  if (info_.candidates > persons) {
    out.flags |= core::kSkeletonTruncated;
  }
  if (persons > 0) {
    smooth_depth();
    distance_transform();
  }
  for (std::uint32_t s = 0; s < persons; ++s) {
    fit_person(person_groups_[s], s, out.persons[s], info_.person[s]);
  }
  out.count = persons;
  info_.persons = persons;
  info_.verdict = FrameVerdict::kOk;
  return info_.verdict;
}

std::uint32_t SkeletonExtractor::convert(const DepthFrame& frame) noexcept {
  const std::uint16_t* data = frame.data();
  const bool mm = frame.format == DepthFormat::kMm;
  const float lo = static_cast<float>(p_.depth_model.min_depth_m);
  const float hi = static_cast<float>(p_.depth_model.max_depth_m);
  std::uint32_t valid = 0;
  for (std::uint32_t gy = 0; gy < gh_; ++gy) {
    const std::uint16_t* row = data + static_cast<std::size_t>(gy * stride_) * kDepthWidth;
    const float ry = ray_y_[gy];
    for (std::uint32_t gx = 0; gx < gw_; ++gx) {
      const std::size_t i = static_cast<std::size_t>(gy) * gw_ + gx;
      const std::uint16_t raw = row[gx * stride_];
      float z = 0.0F;
      if (mm) {
        z = static_cast<float>(raw) * 0.001F;
        if (z < lo || z > hi) {
          z = 0.0F;
        }
      } else {
        z = model_.raw_to_m(raw);
      }
      if (z > 0.0F) {
        pz_[i] = z;
        px_[i] = ray_x_[gx] * z;
        py_[i] = ry * z;
        fg_[i] = 1;
        ++valid;
      } else {
        pz_[i] = 0.0F;
        px_[i] = 0.0F;
        py_[i] = 0.0F;
        fg_[i] = 0;
      }
    }
  }
  return valid;
}

bool SkeletonExtractor::learn_or_subtract() noexcept {
  const BackgroundParams& bg = p_.background;
  if (bg.mode == BackgroundMode::kLearn) {
    if (learned_ < bg.learn_frames) {
      for (std::uint32_t i = 0; i < n_; ++i) {
        if (fg_[i] != 0 && bg_count_[i] < 0xFFFF) {
          bg_sum_[i] += pz_[i];
          ++bg_count_[i];
        }
      }
      ++learned_;
      if (learned_ == bg.learn_frames) {
        const double need = bg.min_valid_fraction * static_cast<double>(bg.learn_frames);
        for (std::uint32_t i = 0; i < n_; ++i) {
          const bool known = bg_count_[i] > 0 && static_cast<double>(bg_count_[i]) >= need;
          bg_z_[i] = known ? bg_sum_[i] / static_cast<float>(bg_count_[i]) : 0.0F;
        }
      }
      return false;
    }
    for (std::uint32_t i = 0; i < n_; ++i) {
      const float b = bg_z_[i];
      if (fg_[i] == 0 || b <= 0.0F) {
        continue;  // no background known here: anything seen is a candidate
      }
      const double dz = static_cast<double>(b) - kNoiseZ0;
      const double sigma = kNoiseA + kNoiseB * dz * dz;
      const double margin = std::max(bg.margin_m, bg.margin_sigmas * sigma);
      if (static_cast<double>(pz_[i]) >= static_cast<double>(b) - margin) {
        fg_[i] = 0;
      }
    }
  }
  const SegmentationParams& sp = p_.segmentation;
  std::uint32_t count = 0;
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (fg_[i] == 0) {
      continue;
    }
    if (sp.crop_enabled) {
      const double x = px_[i];
      const double y = py_[i];
      const double z = pz_[i];
      const double wx = t_wk_[0] * x + t_wk_[1] * y + t_wk_[2] * z + t_wk_[3];
      const double wy = t_wk_[4] * x + t_wk_[5] * y + t_wk_[6] * z + t_wk_[7];
      const double wz = t_wk_[8] * x + t_wk_[9] * y + t_wk_[10] * z + t_wk_[11];
      if (wx < sp.crop_min_m.x || wx > sp.crop_max_m.x || wy < sp.crop_min_m.y || wy > sp.crop_max_m.y ||
          wz < sp.crop_min_m.z || wz > sp.crop_max_m.z) {
        fg_[i] = 0;
        continue;
      }
    }
    ++count;
  }
  info_.foreground_nodes = count;
  return true;
}

void SkeletonExtractor::label_pieces() noexcept {
  std::fill(piece_of_.begin(), piece_of_.end(), -1);
  std::fill(mask_.begin(), mask_.end(), std::uint8_t{0});
  piece_count_ = 0;
  const float lim2 = edge_max_m_ * edge_max_m_;
  const float lim2_diag = lim2 * 2.0F;
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  // Neighbour links first (symmetric), so labelling, smoothing and Dijkstra agree.
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const std::int32_t i = y * w + x;
      if (fg_[static_cast<std::size_t>(i)] == 0) {
        continue;
      }
      // Only the forward half (k = 4..7) is computed; the reverse bit is set on the neighbour.
      for (int k = 4; k < 8; ++k) {
        const std::int32_t nx = x + kDx[k];
        const std::int32_t ny = y + kDy[k];
        if (nx < 0 || nx >= w || ny >= h) {
          continue;
        }
        const std::int32_t j = ny * w + nx;
        if (fg_[static_cast<std::size_t>(j)] == 0) {
          continue;
        }
        const float dx = px_[static_cast<std::size_t>(i)] - px_[static_cast<std::size_t>(j)];
        const float dy = py_[static_cast<std::size_t>(i)] - py_[static_cast<std::size_t>(j)];
        const float dz = pz_[static_cast<std::size_t>(i)] - pz_[static_cast<std::size_t>(j)];
        const float d2 = dx * dx + dy * dy + dz * dz;
        const bool diag = kDx[k] != 0 && kDy[k] != 0;
        if (d2 <= (diag ? lim2_diag : lim2)) {
          mask_[static_cast<std::size_t>(i)] |= static_cast<std::uint8_t>(1U << k);
          mask_[static_cast<std::size_t>(j)] |= static_cast<std::uint8_t>(1U << (7 - k));
        }
      }
    }
  }
  std::uint32_t overflow = 0;
  for (std::int32_t start = 0; start < w * h; ++start) {
    const auto su = static_cast<std::size_t>(start);
    if (fg_[su] == 0 || piece_of_[su] >= 0) {
      continue;
    }
    if (piece_count_ >= kMaxComponents) {
      ++overflow;  // remaining pixels belong to no piece (counted, never a person)
      continue;
    }
    const auto id = static_cast<std::int32_t>(piece_count_++);
    Piece& pc = pieces_[static_cast<std::size_t>(id)];
    pc = Piece{};
    pc.lo[0] = pc.lo[1] = pc.lo[2] = kInf;
    pc.hi[0] = pc.hi[1] = pc.hi[2] = -kInf;
    pc.up_lo = pc.lat_lo = kInf;
    pc.up_hi = pc.lat_hi = -kInf;
    pc.gx_lo = pc.gy_lo = std::numeric_limits<std::int32_t>::max();
    pc.gx_hi = pc.gy_hi = -1;
    std::size_t head = 0;
    std::size_t tail = 0;
    queue_[tail++] = start;
    piece_of_[su] = id;
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const auto iu = static_cast<std::size_t>(i);
      const float x = px_[iu];
      const float yv = py_[iu];
      const float z = pz_[iu];
      ++pc.nodes;
      const double cell = static_cast<double>(z * spacing_per_m_);
      pc.area_m2 += cell * cell;
      pc.lo[0] = std::min(pc.lo[0], x);
      pc.hi[0] = std::max(pc.hi[0], x);
      pc.lo[1] = std::min(pc.lo[1], yv);
      pc.hi[1] = std::max(pc.hi[1], yv);
      pc.lo[2] = std::min(pc.lo[2], z);
      pc.hi[2] = std::max(pc.hi[2], z);
      const float u = dot(x, yv, z, up_.x, up_.y, up_.z);
      const float l = dot(x, yv, z, left_.x, left_.y, left_.z);
      pc.up_lo = std::min(pc.up_lo, u);
      pc.up_hi = std::max(pc.up_hi, u);
      pc.lat_lo = std::min(pc.lat_lo, l);
      pc.lat_hi = std::max(pc.lat_hi, l);
      const std::uint8_t m = mask_[iu];
      const std::int32_t gx = i % w;
      const std::int32_t gy = i / w;
      pc.gx_lo = std::min(pc.gx_lo, gx);
      pc.gx_hi = std::max(pc.gx_hi, gx);
      pc.gy_lo = std::min(pc.gy_lo, gy);
      pc.gy_hi = std::max(pc.gy_hi, gy);
      for (int k = 0; k < 8; ++k) {
        if ((m & (1U << k)) == 0) {
          continue;
        }
        const std::int32_t j = (gy + kDy[k]) * w + (gx + kDx[k]);
        const auto ju = static_cast<std::size_t>(j);
        if (piece_of_[ju] < 0) {
          piece_of_[ju] = id;
          queue_[tail++] = j;
        }
      }
    }
  }
  info_.components = piece_count_;
  (void)overflow;

  // Boundary nodes of each piece (a 4-neighbour outside the piece), grouped by piece.
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    pieces_[k].boundary_count = 0;
  }
  auto is_boundary = [&](std::int32_t i) noexcept {
    const std::int32_t gx = i % w;
    const std::int32_t gy = i / w;
    const std::int32_t id = piece_of_[static_cast<std::size_t>(i)];
    const std::int32_t nb[4] = {gx > 0 ? i - 1 : -1, gx + 1 < w ? i + 1 : -1, gy > 0 ? i - w : -1,
                                gy + 1 < h ? i + w : -1};
    for (const std::int32_t j : nb) {
      if (j >= 0 && piece_of_[static_cast<std::size_t>(j)] != id) {
        return true;
      }
    }
    return false;
  };
  for (std::int32_t i = 0; i < w * h; ++i) {
    const std::int32_t id = piece_of_[static_cast<std::size_t>(i)];
    if (id >= 0 && is_boundary(i)) {
      ++pieces_[static_cast<std::size_t>(id)].boundary_count;
    }
  }
  std::uint32_t offset = 0;
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    pieces_[k].first_boundary = offset;
    offset += pieces_[k].boundary_count;
    pieces_[k].boundary_count = 0;
  }
  for (std::int32_t i = 0; i < w * h; ++i) {
    const std::int32_t id = piece_of_[static_cast<std::size_t>(i)];
    if (id >= 0 && is_boundary(i)) {
      Piece& pc = pieces_[static_cast<std::size_t>(id)];
      boundary_[pc.first_boundary + pc.boundary_count++] = i;
    }
  }
}

std::int32_t SkeletonExtractor::find(std::int32_t piece) noexcept {
  auto k = static_cast<std::size_t>(piece);
  while (parent_[k] != static_cast<std::int32_t>(k)) {
    parent_[k] = parent_[static_cast<std::size_t>(parent_[k])];  // path halving
    k = static_cast<std::size_t>(parent_[k]);
  }
  return static_cast<std::int32_t>(k);
}

void SkeletonExtractor::link_pieces() noexcept {
  // Candidate links between pieces, then the shortest first (Kruskal), so each group is joined
  // by its shortest bridges. Two kinds of link:
  //  - 3-D gap: closest boundary points within link_gap_m (an arm behind a thin gap);
  //  - occlusion: a small piece touching another in the image and in front of it by at most
  //    occlusion_depth_m (a fist pointed at the Kinect hides its own forearm).
  bridge_count_ = 0;
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    parent_[k] = static_cast<std::int32_t>(k);
  }
  const SegmentationParams& sp = p_.segmentation;
  const float gap = static_cast<float>(sp.link_gap_m);
  const float gap2 = gap * gap;
  const float occ_depth = static_cast<float>(sp.occlusion_depth_m);
  const auto adj = static_cast<std::int32_t>((kOcclusionAdjacentPx + stride_ - 1) / stride_);
  const auto w = static_cast<std::int32_t>(gw_);
  std::uint32_t nl = 0;
  for (std::uint32_t a = 0; a < piece_count_; ++a) {
    const Piece& pa = pieces_[a];
    if (pa.nodes < sp.min_fragment_nodes) {
      continue;
    }
    for (std::uint32_t b = a + 1; b < piece_count_; ++b) {
      const Piece& pb = pieces_[b];
      if (pb.nodes < sp.min_fragment_nodes) {
        continue;
      }
      float box2 = 0.0F;
      for (int ax = 0; ax < 3; ++ax) {
        const float d = std::max({0.0F, pb.lo[ax] - pa.hi[ax], pa.lo[ax] - pb.hi[ax]});
        box2 += d * d;
      }
      const bool small_a = pa.area_m2 <= sp.occluder_max_area_m2;
      const bool small_b = pb.area_m2 <= sp.occluder_max_area_m2;
      const bool grid_near = pa.gx_lo <= pb.gx_hi + adj && pb.gx_lo <= pa.gx_hi + adj &&
                             pa.gy_lo <= pb.gy_hi + adj && pb.gy_lo <= pa.gy_hi + adj;
      const bool try_gap = box2 <= gap2;
      const bool try_occ = occ_depth > 0.0F && grid_near && (small_a || small_b);
      if (!try_gap && !try_occ) {
        continue;
      }
      // Closest boundary pair; large pairs are sub-sampled to bound the work.
      const std::uint64_t pairs = static_cast<std::uint64_t>(pa.boundary_count) * pb.boundary_count;
      std::uint32_t step = 1;
      while (pairs > kMaxPairChecks &&
             static_cast<std::uint64_t>(pa.boundary_count / step + 1) * (pb.boundary_count / step + 1) >
                 kMaxPairChecks) {
        ++step;
      }
      float best = kInf;
      std::int32_t best_a = -1;
      std::int32_t best_b = -1;
      float occ_best = kInf;
      std::int32_t occ_a = -1;
      std::int32_t occ_b = -1;
      for (std::uint32_t i = 0; i < pa.boundary_count; i += step) {
        const std::int32_t na = boundary_[pa.first_boundary + i];
        const auto nau = static_cast<std::size_t>(na);
        const std::int32_t ax = na % w;
        const std::int32_t ay = na / w;
        for (std::uint32_t j = 0; j < pb.boundary_count; j += step) {
          const std::int32_t nb = boundary_[pb.first_boundary + j];
          const auto nbu = static_cast<std::size_t>(nb);
          const float dx = px_[nau] - px_[nbu];
          const float dy = py_[nau] - py_[nbu];
          const float dz = pz_[nau] - pz_[nbu];
          const float d2 = dx * dx + dy * dy + dz * dz;
          if (d2 < best) {
            best = d2;
            best_a = na;
            best_b = nb;
          }
          if (try_occ && d2 < occ_best) {
            const std::int32_t ddx = std::abs(ax - nb % w);
            const std::int32_t ddy = std::abs(ay - nb / w);
            // The small piece must be the nearer one: it hides the connection behind it.
            const bool a_front = small_a && pz_[nau] < pz_[nbu];
            const bool b_front = small_b && pz_[nbu] < pz_[nau];
            if (ddx <= adj && ddy <= adj && (a_front || b_front) && std::fabs(dz) <= occ_depth) {
              occ_best = d2;
              occ_a = na;
              occ_b = nb;
            }
          }
        }
      }
      Link cand{};
      if (best_a >= 0 && best <= gap2) {
        cand = Link{static_cast<std::int32_t>(a), static_cast<std::int32_t>(b), best_a, best_b, std::sqrt(best)};
      } else if (occ_a >= 0) {
        cand = Link{static_cast<std::int32_t>(a), static_cast<std::int32_t>(b), occ_a, occ_b, std::sqrt(occ_best)};
      } else {
        continue;
      }
      if (nl < kMaxLinks) {
        links_[nl++] = cand;
      }
    }
  }
  std::sort(links_.begin(), links_.begin() + nl, [](const Link& x, const Link& y) { return x.length_m < y.length_m; });
  for (std::uint32_t l = 0; l < nl && bridge_count_ < kMaxBridges; ++l) {
    const std::int32_t ra = find(links_[l].piece_a);
    const std::int32_t rb = find(links_[l].piece_b);
    if (ra == rb) {
      continue;
    }
    parent_[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    bridges_[bridge_count_++] = Bridge{links_[l].node_a, links_[l].node_b, links_[l].length_m};
  }
}

std::uint32_t SkeletonExtractor::pick_persons() noexcept {
  const SegmentationParams& sp = p_.segmentation;
  struct Group {
    std::uint32_t nodes;
    std::uint32_t pieces;
    double area;
    float up_lo, up_hi, lat_lo, lat_hi;
  };
  // Groups are indexed by their root piece; accumulate in the roots' slots.
  static_assert(kMaxComponents <= 4096);
  std::array<Group, kMaxComponents> g{};  // on the stack: fixed size, no heap
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    g[k] = Group{0, 0, 0.0, kInf, -kInf, kInf, -kInf};
  }
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    const Piece& pc = pieces_[k];
    if (pc.nodes < sp.min_fragment_nodes) {
      pieces_[k].group = -1;
      continue;
    }
    const auto r = static_cast<std::size_t>(find(static_cast<std::int32_t>(k)));
    pieces_[k].group = static_cast<std::int32_t>(r);
    Group& gr = g[r];
    gr.nodes += pc.nodes;
    ++gr.pieces;
    gr.area += pc.area_m2;
    gr.up_lo = std::min(gr.up_lo, pc.up_lo);
    gr.up_hi = std::max(gr.up_hi, pc.up_hi);
    gr.lat_lo = std::min(gr.lat_lo, pc.lat_lo);
    gr.lat_hi = std::max(gr.lat_hi, pc.lat_hi);
  }
  std::uint32_t cand = 0;
  std::array<std::int32_t, kMaxComponents> order{};
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    const Group& gr = g[k];
    if (gr.nodes == 0) {
      continue;
    }
    const double height = static_cast<double>(gr.up_hi - gr.up_lo);
    const double width = static_cast<double>(gr.lat_hi - gr.lat_lo);
    if (gr.area >= sp.min_person_area_m2 && height >= sp.min_person_height_m && height <= sp.max_person_height_m &&
        width <= sp.max_person_width_m) {
      order[cand++] = static_cast<std::int32_t>(k);
    }
  }
  info_.candidates = cand;
  // Largest surfaces first: with more candidates than capacity the biggest are kept.
  std::sort(order.begin(), order.begin() + cand, [&](std::int32_t x, std::int32_t y) {
    return g[static_cast<std::size_t>(x)].area > g[static_cast<std::size_t>(y)].area;
  });
  const auto persons = static_cast<std::uint32_t>(std::min<std::size_t>(cand, core::kMaxPersons));
  std::array<std::int8_t, kMaxComponents> slot_of{};
  std::fill(slot_of.begin(), slot_of.begin() + piece_count_, std::int8_t{-1});
  for (std::uint32_t s = 0; s < persons; ++s) {
    const auto r = static_cast<std::size_t>(order[s]);
    person_groups_[s] = order[s];
    slot_of[r] = static_cast<std::int8_t>(s);
    PersonInfo& pi = info_.person[s];
    pi.nodes = g[r].nodes;
    pi.pieces = g[r].pieces;
    pi.area_m2 = static_cast<float>(g[r].area);
    pi.height_m = g[r].up_hi - g[r].up_lo;
    pi.width_m = g[r].lat_hi - g[r].lat_lo;
  }
  for (std::uint32_t i = 0; i < n_; ++i) {
    const std::int32_t pc = piece_of_[i];
    if (pc < 0) {
      continue;
    }
    const std::int32_t gr = pieces_[static_cast<std::size_t>(pc)].group;
    if (gr >= 0) {
      person_node_[i] = slot_of[static_cast<std::size_t>(gr)];
    }
  }
  return persons;
}

void SkeletonExtractor::smooth_depth() noexcept {
  // One pass of a 3x3 mean over linked neighbours (never across a depth jump): Kinect noise and
  // 11-bit quantisation otherwise lengthen every geodesic by tens of percent.
  const auto w = static_cast<std::int32_t>(gw_);
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_node_[i] < 0) {
      sz_[i] = pz_[i];
      continue;
    }
    float sum = pz_[i];
    float cnt = 1.0F;
    const std::uint8_t m = mask_[i];
    const auto ii = static_cast<std::int32_t>(i);
    for (int k = 0; k < 8; ++k) {
      if ((m & (1U << k)) != 0) {
        sum += pz_[static_cast<std::size_t>(ii + kDy[k] * w + kDx[k])];
        cnt += 1.0F;
      }
    }
    sz_[i] = sum / cnt;
  }
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_node_[i] < 0 || pz_[i] <= 0.0F) {
      continue;
    }
    const float s = sz_[i] / pz_[i];
    px_[i] *= s;
    py_[i] *= s;
    pz_[i] = sz_[i];
  }
  // Edge lengths once, for every Dijkstra run of this frame.
  for (std::uint32_t i = 0; i < n_; ++i) {
    const std::uint8_t m = mask_[i];
    if (person_node_[i] < 0 || m == 0) {
      continue;
    }
    const auto ii = static_cast<std::int32_t>(i);
    for (int k = 0; k < 8; ++k) {
      if ((m & (1U << k)) != 0) {
        w8_[static_cast<std::size_t>(i) * 8 + static_cast<std::size_t>(k)] = edge_m(ii, ii + kDy[k] * w + kDx[k]);
      }
    }
  }
}

void SkeletonExtractor::mark_holes() noexcept {
  // Small regions without depth that the image border cannot reach (Kinect drop-outs on a
  // shirt or in hair) are holes, not silhouette: the half-width ignores them.
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  const std::uint32_t max_hole = std::max<std::uint32_t>(1, kMaxHolePixels / (stride_ * stride_));
  std::fill(hole_.begin(), hole_.end(), std::uint8_t{0});
  std::fill(seen_.begin(), seen_.end(), std::uint8_t{0});
  for (std::int32_t start = 0; start < w * h; ++start) {
    const auto su = static_cast<std::size_t>(start);
    if (person_node_[su] >= 0 || seen_[su] != 0) {
      continue;
    }
    std::size_t head = 0;
    std::size_t tail = 0;
    queue_[tail++] = start;
    seen_[su] = 1;
    bool border = false;
    bool touches_person = false;
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const std::int32_t gx = i % w;
      const std::int32_t gy = i / w;
      border = border || gx == 0 || gy == 0 || gx + 1 == w || gy + 1 == h;
      const std::int32_t nb[4] = {gx > 0 ? i - 1 : -1, gx + 1 < w ? i + 1 : -1, gy > 0 ? i - w : -1,
                                  gy + 1 < h ? i + w : -1};
      for (const std::int32_t j : nb) {
        if (j < 0) {
          continue;
        }
        const auto ju = static_cast<std::size_t>(j);
        if (person_node_[ju] >= 0) {
          touches_person = true;
        } else if (seen_[ju] == 0) {
          seen_[ju] = 1;
          queue_[tail++] = j;
        }
      }
    }
    if (!border && touches_person && tail <= max_hole) {
      for (std::size_t t = 0; t < tail; ++t) {
        hole_[static_cast<std::size_t>(queue_[t])] = 1;
      }
    }
  }
}

void SkeletonExtractor::distance_transform() noexcept {
  // Chamfer distance (1, sqrt 2) to the silhouette edge of each node's own piece, in grid
  // steps; the image border and small holes are not edges (a body cut by the border goes on;
  // a drop-out is not an outline). Then metres.
  mark_holes();
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  for (std::uint32_t i = 0; i < n_; ++i) {
    dt_[i] = (person_node_[i] >= 0 || hole_[i] != 0) ? kInf : 0.0F;
  }
  auto relax = [&](std::int32_t x, std::int32_t y, std::int32_t nx, std::int32_t ny, float wgt) noexcept {
    if (nx < 0 || nx >= w || ny < 0 || ny >= h) {
      return;
    }
    const auto i = static_cast<std::size_t>(y * w + x);
    const auto j = static_cast<std::size_t>(ny * w + nx);
    const bool inside = hole_[j] != 0 || hole_[i] != 0 ? (dt_[j] != 0.0F)
                                                        : (piece_of_[j] == piece_of_[i]);
    const float c = (inside ? dt_[j] : 0.0F) + wgt;
    if (c < dt_[i]) {
      dt_[i] = c;
    }
  };
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      if (dt_[static_cast<std::size_t>(y * w + x)] == 0.0F) {
        continue;
      }
      relax(x, y, x - 1, y, 1.0F);
      relax(x, y, x - 1, y - 1, kDiag);
      relax(x, y, x, y - 1, 1.0F);
      relax(x, y, x + 1, y - 1, kDiag);
    }
  }
  for (std::int32_t y = h - 1; y >= 0; --y) {
    for (std::int32_t x = w - 1; x >= 0; --x) {
      if (dt_[static_cast<std::size_t>(y * w + x)] == 0.0F) {
        continue;
      }
      relax(x, y, x + 1, y, 1.0F);
      relax(x, y, x + 1, y + 1, kDiag);
      relax(x, y, x, y + 1, 1.0F);
      relax(x, y, x - 1, y + 1, kDiag);
    }
  }
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_node_[i] >= 0) {
      // A piece without any edge in reach (whole image) keeps a large, finite width.
      const float steps = std::isfinite(dt_[i]) ? dt_[i] : static_cast<float>(gw_ + gh_);
      dt_[i] = steps * pz_[i] * spacing_per_m_;
    }
  }
}

float SkeletonExtractor::edge_m(std::int32_t a, std::int32_t b) const noexcept {
  const auto au = static_cast<std::size_t>(a);
  const auto bu = static_cast<std::size_t>(b);
  const float dx = px_[au] - px_[bu];
  const float dy = py_[au] - py_[bu];
  const float dz = pz_[au] - pz_[bu];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void SkeletonExtractor::heap_push(float d, std::int32_t node) noexcept {
  // Indexed binary heap: a node is in it at most once; a shorter distance moves it up.
  auto i = heap_pos_[static_cast<std::size_t>(node)];
  if (i < 0) {
    if (heap_size_ >= heap_.size()) {
      return;  // cannot happen: capacity = all nodes
    }
    i = static_cast<std::int32_t>(heap_size_++);
  } else if (d >= heap_[static_cast<std::size_t>(i)].d) {
    return;
  }
  while (i > 0) {
    const std::int32_t parent = (i - 1) / 2;
    const HeapItem& pi = heap_[static_cast<std::size_t>(parent)];
    if (pi.d <= d) {
      break;
    }
    heap_[static_cast<std::size_t>(i)] = pi;
    heap_pos_[static_cast<std::size_t>(pi.node)] = i;
    i = parent;
  }
  heap_[static_cast<std::size_t>(i)] = HeapItem{d, node};
  heap_pos_[static_cast<std::size_t>(node)] = i;
}

SkeletonExtractor::HeapItem SkeletonExtractor::heap_pop() noexcept {
  const HeapItem top = heap_[0];
  heap_pos_[static_cast<std::size_t>(top.node)] = -1;
  --heap_size_;
  if (heap_size_ > 0) {
    const HeapItem last = heap_[heap_size_];
    std::size_t i = 0;
    for (;;) {
      std::size_t c = 2 * i + 1;
      if (c >= heap_size_) {
        break;
      }
      if (c + 1 < heap_size_ && heap_[c + 1].d < heap_[c].d) {
        ++c;
      }
      if (heap_[c].d >= last.d) {
        break;
      }
      heap_[i] = heap_[c];
      heap_pos_[static_cast<std::size_t>(heap_[i].node)] = static_cast<std::int32_t>(i);
      i = c;
    }
    heap_[i] = last;
    heap_pos_[static_cast<std::size_t>(last.node)] = static_cast<std::int32_t>(i);
  }
  return top;
}

void SkeletonExtractor::heap_clear() noexcept {
  for (std::size_t i = 0; i < heap_size_; ++i) {
    heap_pos_[static_cast<std::size_t>(heap_[i].node)] = -1;
  }
  heap_size_ = 0;
}

void SkeletonExtractor::run_dijkstra(float* dist, std::int32_t* pred, float limit_m, bool track) noexcept {
  // Dijkstra over the person's graph: linked grid neighbours (same piece, hence same person)
  // with their precomputed 3-D lengths, plus bridges between pieces.
  const auto w = static_cast<std::int32_t>(gw_);
  const std::int32_t offs[8] = {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};
  while (heap_size_ > 0) {
    const HeapItem top = heap_pop();
    if (top.d > limit_m) {
      break;
    }
    const auto iu = static_cast<std::size_t>(top.node);
    const std::uint8_t m = mask_[iu];
    const float* wt = &w8_[iu * 8];
    for (int k = 0; k < 8; ++k) {
      if ((m & (1U << k)) == 0) {
        continue;
      }
      const std::int32_t j = top.node + offs[k];
      const auto ju = static_cast<std::size_t>(j);
      const float nd = top.d + wt[k];
      if (nd < dist[ju]) {
        if (track && !std::isfinite(dist[ju])) {
          touched_[touched_count_++] = j;
        }
        dist[ju] = nd;
        if (pred != nullptr) {
          pred[ju] = top.node;
        }
        heap_push(nd, j);
      }
    }
    if (bridge_mark_[iu] != 0) {
      for (std::uint32_t b = 0; b < bridge_count_; ++b) {
        const Bridge& br = bridges_[b];
        const std::int32_t j = br.a == top.node ? br.b : (br.b == top.node ? br.a : -1);
        if (j < 0) {
          continue;
        }
        const auto ju = static_cast<std::size_t>(j);
        const float nd = top.d + br.length_m;
        if (nd < dist[ju]) {
          if (track && !std::isfinite(dist[ju])) {
            touched_[touched_count_++] = j;
          }
          dist[ju] = nd;
          if (pred != nullptr) {
            pred[ju] = top.node;
          }
          heap_push(nd, j);
        }
      }
    }
  }
  heap_clear();
}

std::uint32_t SkeletonExtractor::gather_local(std::int32_t source, float radius_m) noexcept {
  // Resets the previous local search, then explores up to radius_m from source.
  for (std::uint32_t t = 0; t < touched_count_; ++t) {
    dist_local_[static_cast<std::size_t>(touched_[t])] = kInf;
  }
  touched_count_ = 0;
  heap_clear();
  dist_local_[static_cast<std::size_t>(source)] = 0.0F;
  touched_[touched_count_++] = source;
  heap_push(0.0F, source);
  run_dijkstra(dist_local_.data(), nullptr, radius_m, true);
  return touched_count_;
}

void SkeletonExtractor::set_joint(core::Person& person, core::JointId id, const Vec& p, float conf) const noexcept {
  core::Joint& j = person.joints[static_cast<std::size_t>(id)];
  double x = p.x;
  double y = p.y;
  double z = p.z;
  double u = 0.0;
  double v = 0.0;
  if (!cam_.project(x, y, z, u, v)) {
    return;
  }
  const double off = p_.skeleton.joint_depth_offset_m;
  if (off > 0.0) {
    const double r = std::sqrt(x * x + y * y + z * z);
    const double s = (r + off) / r;
    x *= s;
    y *= s;
    z *= s;
  }
  const auto& t = t_wk_;
  j.pos_m = {t[0] * x + t[1] * y + t[2] * z + t[3], t[4] * x + t[5] * y + t[6] * z + t[7],
             t[8] * x + t[9] * y + t[10] * z + t[11]};
  j.u_px = static_cast<float>(u);
  j.v_px = static_cast<float>(v);
  j.confidence = clamp01(conf);
  j.valid = core::is_finite(j.pos_m) ? 1 : 0;
}

void SkeletonExtractor::fit_person(std::int32_t /*group*/, std::uint32_t slot, core::Person& person,
                                   PersonInfo& pi) noexcept {
  const SkeletonParams& sk = p_.skeleton;
  slot_ = static_cast<std::int32_t>(slot);
  const auto w = static_cast<std::int32_t>(gw_);

  // Members, bridges touching them, torso core and its centre.
  std::uint32_t m = 0;
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_node_[i] == slot_) {
      members_[m++] = static_cast<std::int32_t>(i);
    }
  }
  for (std::uint32_t b = 0; b < bridge_count_; ++b) {
    bridge_mark_[static_cast<std::size_t>(bridges_[b].a)] = 1;
    bridge_mark_[static_cast<std::size_t>(bridges_[b].b)] = 1;
  }
  const float core_w = static_cast<float>(sk.core_half_width_m);
  double cx = 0.0;
  double cy = 0.0;
  double cz = 0.0;
  std::uint32_t core_n = 0;
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    if (dt_[i] >= core_w) {
      cx += static_cast<double>(px_[i]);
      cy += static_cast<double>(py_[i]);
      cz += static_cast<double>(pz_[i]);
      ++core_n;
    }
  }
  const bool have_core = core_n >= 8;
  if (!have_core) {
    cx = cy = cz = 0.0;
    for (std::uint32_t t = 0; t < m; ++t) {
      const auto i = static_cast<std::size_t>(members_[t]);
      cx += static_cast<double>(px_[i]);
      cy += static_cast<double>(py_[i]);
      cz += static_cast<double>(pz_[i]);
    }
    core_n = m;
  }
  const Vec c{static_cast<float>(cx / core_n), static_cast<float>(cy / core_n), static_cast<float>(cz / core_n)};
  auto nearest = [&](const Vec& q, bool core_only, float max_d, float& best_d) noexcept {
    std::int32_t best = -1;
    float bd2 = max_d * max_d;
    for (std::uint32_t t = 0; t < m; ++t) {
      const auto i = static_cast<std::size_t>(members_[t]);
      if (core_only && dt_[i] < core_w) {
        continue;
      }
      const float dx = px_[i] - q.x;
      const float dy = py_[i] - q.y;
      const float dz = pz_[i] - q.z;
      const float d2 = dx * dx + dy * dy + dz * dz;
      if (d2 < bd2) {
        bd2 = d2;
        best = members_[t];
      }
    }
    best_d = std::sqrt(bd2);
    return best;
  };
  float dummy = 0.0F;
  const std::int32_t source = nearest(c, have_core, 10.0F, dummy);
  if (source < 0) {
    return;
  }

  // Geodesic distances from the torso, then extrema one by one (each becomes a source).
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    dist_src_[i] = kInf;
    pred_[i] = -1;
  }
  heap_clear();
  dist_src_[static_cast<std::size_t>(source)] = 0.0F;
  heap_push(0.0F, source);
  run_dijkstra(dist_src_.data(), pred_.data(), kInf, false);
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    dist_multi_[i] = dist_src_[i];
  }
  std::array<std::int32_t, kMaxExtrema> ext{};
  std::uint32_t ne = 0;
  const std::uint32_t max_e = std::min<std::uint32_t>(sk.max_extrema, kMaxExtrema);
  while (ne < max_e) {
    std::int32_t best = -1;
    float bd = -1.0F;
    for (std::uint32_t t = 0; t < m; ++t) {
      const auto i = static_cast<std::size_t>(members_[t]);
      const float d = dist_multi_[i];
      if (std::isfinite(d) && d > bd) {
        bd = d;
        best = members_[t];
      }
    }
    if (best < 0 || bd < static_cast<float>(sk.min_extremum_geodesic_m)) {
      break;
    }
    ext[ne++] = best;
    dist_multi_[static_cast<std::size_t>(best)] = 0.0F;
    heap_clear();
    heap_push(0.0F, best);
    run_dijkstra(dist_multi_.data(), nullptr, kInf, false);
  }

  // Features of each extremum: patches, half-width, rise, side, scores.
  std::array<Vec, kMaxExtrema> head_patch{};
  std::array<Vec, kMaxExtrema> hand_patch{};
  std::array<Vec, kMaxExtrema> tip{};
  const float head_r = static_cast<float>(sk.head_radius_m);
  const float hand_r = static_cast<float>(sk.hand_radius_m);
  for (std::uint32_t e = 0; e < ne; ++e) {
    ExtremumInfo& ei = pi.extrema[e];
    const std::int32_t node = ext[e];
    const auto nu = static_cast<std::size_t>(node);
    ei.node = node;
    ei.u_px = static_cast<float>((node % w) * static_cast<std::int32_t>(stride_));
    ei.v_px = static_cast<float>((node / w) * static_cast<std::int32_t>(stride_));
    ei.geodesic_m = dist_src_[nu];
    tip[e] = point(node);
    const std::uint32_t cnt = gather_local(node, std::max({kFeatureRadiusM, head_r, hand_r}));
    double hx = 0.0, hy = 0.0, hz = 0.0, ax = 0.0, ay = 0.0, az = 0.0;
    std::uint32_t hn = 0;
    std::uint32_t an = 0;
    float hw = 0.0F;
    bool border = false;
    bool occluded = false;
    for (std::uint32_t t = 0; t < cnt; ++t) {
      const std::int32_t j = touched_[t];
      const auto ju = static_cast<std::size_t>(j);
      const float d = dist_local_[ju];
      if (d <= head_r) {
        hx += static_cast<double>(px_[ju]);
        hy += static_cast<double>(py_[ju]);
        hz += static_cast<double>(pz_[ju]);
        ++hn;
      }
      if (d <= hand_r) {
        ax += static_cast<double>(px_[ju]);
        ay += static_cast<double>(py_[ju]);
        az += static_cast<double>(pz_[ju]);
        ++an;
      }
      if (d <= kWidthRadiusM) {
        hw = std::max(hw, dt_[ju]);
      }
      if (d <= kBorderRadiusM) {
        const std::int32_t gx = j % w;
        const std::int32_t gy = j / w;
        const bool at_edge = gx == 0 || gy == 0 || gx + 1 == w || gy + 1 == static_cast<std::int32_t>(gh_);
        border = border || at_edge;
        // A nearer surface of something else right next to the tip: the outline there is an
        // occlusion edge and the body may go on behind it.
        for (int k = 0; k < 8 && !at_edge && !occluded; ++k) {
          const auto nu2 = static_cast<std::size_t>(j + kDy[k] * w + kDx[k]);
          occluded = pz_[nu2] > 0.0F && person_node_[nu2] != slot_ && pz_[nu2] < pz_[ju] - kOccluderStepM;
        }
      }
    }
    head_patch[e] = hn > 0 ? Vec{static_cast<float>(hx / hn), static_cast<float>(hy / hn), static_cast<float>(hz / hn)}
                           : tip[e];
    hand_patch[e] = an > 0 ? Vec{static_cast<float>(ax / an), static_cast<float>(ay / an), static_cast<float>(az / an)}
                           : tip[e];
    ei.half_width_m = hw;
    ei.on_border = border ? 1 : 0;
    ei.occluded = occluded ? 1 : 0;
    const float rx = tip[e].x - c.x;
    const float ry = tip[e].y - c.y;
    const float rz = tip[e].z - c.z;
    ei.rise_m = dot(rx, ry, rz, up_.x, up_.y, up_.z);
    ei.lateral_m = dot(rx, ry, rz, left_.x, left_.y, left_.z);
    // Side: where the path from the tip enters the torso core (the shoulder it hangs from).
    std::int32_t q = node;
    std::uint32_t steps = 0;
    while (q >= 0 && dt_[static_cast<std::size_t>(q)] < core_w && steps < kMaxPath) {
      q = pred_[static_cast<std::size_t>(q)];
      ++steps;
    }
    float side_lat = ei.lateral_m;
    if (q >= 0 && q != source) {
      const Vec pq = point(q);
      side_lat = dot(pq.x - c.x, pq.y - c.y, pq.z - c.z, left_.x, left_.y, left_.z);
    }
    ei.side = static_cast<std::int8_t>(side_lat > 0.03F ? 1 : (side_lat < -0.03F ? -1 : 0));
    const float border_term = border ? 0.5F : 1.0F;
    // Head cues (README "Confidences"): high above the torso, far from it along the surface,
    // central over it, head-wide (a soft cue: an occluded head looks narrow).
    const float rise_term = clamp01((ei.rise_m - static_cast<float>(sk.min_head_rise_m)) / 0.3F);
    const float reach_head = clamp01((ei.geodesic_m - 0.3F) / 0.2F);
    const float width_term = 0.3F + 0.7F * clamp01((hw - 0.035F) / 0.03F);
    const float central_term = std::max(0.1F, clamp01(1.0F - (std::fabs(ei.lateral_m) - 0.12F) / 0.25F));
    ei.head_score = rise_term * reach_head * width_term * central_term * border_term;
    const float max_hw = static_cast<float>(sk.max_hand_half_width_m);
    const float reach_term =
        ei.geodesic_m < static_cast<float>(sk.min_hand_geodesic_m) ? 0.0F : clamp01((ei.geodesic_m - 0.2F) / 0.3F);
    const float narrow_term = hw <= max_hw ? 1.0F : clamp01(1.0F - (hw - max_hw) / 0.03F);
    ei.hand_score = reach_term * narrow_term * border_term * (occluded ? 0.5F : 1.0F);
  }
  pi.extremum_count = ne;
  // The head is the highest of the central extrema: a central one well below it (a shoulder
  // or torso corner next to an occluder) is not a head.
  float top_rise = -kInf;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const ExtremumInfo& x = pi.extrema[e];
    if (std::fabs(x.lateral_m) <= 0.25F && x.geodesic_m >= 0.3F) {
      top_rise = std::max(top_rise, x.rise_m);
    }
  }
  for (std::uint32_t e = 0; e < ne; ++e) {
    ExtremumInfo& x = pi.extrema[e];
    if (std::isfinite(top_rise)) {
      x.head_score *= clamp01(1.0F - (top_rise - x.rise_m) / 0.4F);
    }
  }

  // Head: the best head-like extremum.
  std::int32_t head = -1;
  for (std::uint32_t e = 0; e < ne; ++e) {
    if (pi.extrema[e].head_score >= 0.2F &&
        (head < 0 || pi.extrema[e].head_score > pi.extrema[static_cast<std::size_t>(head)].head_score)) {
      head = static_cast<std::int32_t>(e);
    }
  }
  // Hands: the best hand-like extrema away from the head, at most one per arm. A second
  // extremum on an arm (the elbow of a bent arm) lies on the first one's path to the torso.
  auto on_arm_path = [&](std::int32_t from, const Vec& q) noexcept {
    std::int32_t r = from;
    std::uint32_t steps = 0;
    while (r >= 0 && dt_[static_cast<std::size_t>(r)] < core_w && steps < kMaxPath) {
      const Vec pr = point(r);
      const float dx = pr.x - q.x;
      const float dy = pr.y - q.y;
      const float dz = pr.z - q.z;
      if (dx * dx + dy * dy + dz * dz < kSameArmM * kSameArmM) {
        return true;
      }
      r = pred_[static_cast<std::size_t>(r)];
      ++steps;
    }
    return false;
  };
  std::array<std::int32_t, kMaxExtrema> order{};
  std::uint32_t nc = 0;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const auto eu = static_cast<std::int32_t>(e);
    if (eu == head || pi.extrema[e].hand_score < 0.15F) {
      continue;
    }
    if (head >= 0) {
      const Vec& hp = head_patch[static_cast<std::size_t>(head)];
      const float dx = tip[e].x - hp.x;
      const float dy = tip[e].y - hp.y;
      const float dz = tip[e].z - hp.z;
      if (dx * dx + dy * dy + dz * dz < 0.15F * 0.15F) {
        continue;  // chin, ear, hair: part of the head
      }
    }
    order[nc++] = eu;
  }
  // Best first (insertion sort: at most kMaxExtrema entries).
  auto better = [&](std::int32_t x, std::int32_t y) noexcept {
    const ExtremumInfo& a = pi.extrema[static_cast<std::size_t>(x)];
    const ExtremumInfo& b = pi.extrema[static_cast<std::size_t>(y)];
    return a.hand_score != b.hand_score ? a.hand_score > b.hand_score : a.geodesic_m > b.geodesic_m;
  };
  for (std::uint32_t i = 1; i < nc; ++i) {
    const std::int32_t key = order[i];
    std::uint32_t j = i;
    while (j > 0 && better(key, order[j - 1])) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = key;
  }
  std::int32_t hand[2] = {-1, -1};
  std::uint32_t nh = 0;
  for (std::uint32_t oi = 0; oi < nc && nh < 2; ++oi) {
    const auto e = static_cast<std::size_t>(order[oi]);
    bool same = false;
    for (std::uint32_t k = 0; k < nh; ++k) {
      const auto o = static_cast<std::size_t>(hand[k]);
      same = same || on_arm_path(ext[o], tip[e]) || on_arm_path(ext[e], tip[o]);
    }
    if (!same) {
      hand[nh++] = order[oi];
    }
  }
  // Person's left / right: by the side the arm hangs from; lateral position when unclear.
  std::int32_t left = -1;
  std::int32_t right = -1;
  for (const std::int32_t hnd : hand) {
    if (hnd < 0) {
      continue;
    }
    const ExtremumInfo& x = pi.extrema[static_cast<std::size_t>(hnd)];
    const int other = hnd == hand[0] ? hand[1] : hand[0];
    int side = x.side;
    if (other >= 0) {
      const ExtremumInfo& y = pi.extrema[static_cast<std::size_t>(other)];
      if (side == 0 || side == y.side) {
        side = x.lateral_m >= y.lateral_m ? 1 : -1;
      }
    } else if (side == 0) {
      side = x.lateral_m >= 0.0F ? 1 : -1;
    }
    if (side > 0 && left < 0) {
      left = hnd;
    } else if (side < 0 && right < 0) {
      right = hnd;
    } else if (left < 0) {
      left = hnd;
    } else {
      right = hnd;
    }
  }
  pi.head = head;
  pi.hand_left = left;
  pi.hand_right = right;

  using core::JointId;
  // Torso joint confidence: how much torso core there was.
  const float torso_conf = have_core ? clamp01(static_cast<float>(core_n) / 50.0F) : 0.3F;

  // Head and neck.
  float neck_conf = 0.0F;
  Vec neck{};
  bool have_neck = false;
  if (head >= 0) {
    const auto hu = static_cast<std::size_t>(head);
    set_joint(person, JointId::kHead, head_patch[hu], pi.extrema[hu].head_score);
    std::int32_t q = ext[hu];
    float len = 0.0F;
    std::uint32_t steps = 0;
    while (q >= 0 && q != source && len < static_cast<float>(sk.crown_to_neck_m) && steps < kMaxPath) {
      const std::int32_t nq = pred_[static_cast<std::size_t>(q)];
      if (nq < 0) {
        break;
      }
      len += edge_m(q, nq);
      q = nq;
      ++steps;
    }
    if (q >= 0 && len >= static_cast<float>(sk.crown_to_neck_m) * 0.8F) {
      neck = point(q);
      have_neck = true;
      neck_conf = pi.extrema[hu].head_score;
      set_joint(person, JointId::kNeck, neck, neck_conf);
    }
  }

  // Shoulders from the neck and body proportions, snapped onto the surface.
  Vec shoulder[2]{};  // [0] left, [1] right
  float shoulder_conf[2] = {0.0F, 0.0F};
  if (have_neck) {
    for (int s = 0; s < 2; ++s) {
      const float sign = s == 0 ? 1.0F : -1.0F;
      const float hw = static_cast<float>(sk.shoulder_half_width_m);
      const float drop = static_cast<float>(sk.shoulder_drop_m);
      const Vec e{neck.x + sign * hw * left_.x - drop * up_.x, neck.y + sign * hw * left_.y - drop * up_.y,
                  neck.z + sign * hw * left_.z - drop * up_.z};
      float d = 0.0F;
      const std::int32_t sn = nearest(e, false, static_cast<float>(sk.shoulder_snap_m), d);
      if (sn >= 0) {
        shoulder[s] = point(sn);
        shoulder_conf[s] = neck_conf * clamp01(1.0F - d / static_cast<float>(sk.shoulder_snap_m));
        set_joint(person, s == 0 ? JointId::kShoulderLeft : JointId::kShoulderRight, shoulder[s], shoulder_conf[s]);
      }
    }
  }

  // Hands, wrists and elbows along the geodesic path from each hand back to the torso.
  for (int s = 0; s < 2; ++s) {
    const std::int32_t hnd = s == 0 ? left : right;
    if (hnd < 0) {
      continue;
    }
    const auto hu = static_cast<std::size_t>(hnd);
    const float hand_conf = pi.extrema[hu].hand_score;
    set_joint(person, s == 0 ? JointId::kHandLeft : JointId::kHandRight, hand_patch[hu], hand_conf);
    // The path, tip first, with cumulative lengths.
    std::uint32_t np = 0;
    std::int32_t q = ext[hu];
    float len = 0.0F;
    while (q >= 0 && np < kMaxPath) {
      path_[np] = q;
      path_len_[np] = len;
      ++np;
      const std::int32_t nq = pred_[static_cast<std::size_t>(q)];
      if (nq < 0) {
        break;
      }
      len += edge_m(q, nq);
      q = nq;
    }
    // Wrist.
    for (std::uint32_t k = 0; k < np; ++k) {
      if (path_len_[k] >= static_cast<float>(sk.wrist_from_tip_m)) {
        set_joint(person, s == 0 ? JointId::kWristLeft : JointId::kWristRight, point(path_[k]), hand_conf * 0.8F);
        break;
      }
    }
    // Shoulder end of the arm: the path node nearest the shoulder (or where the path enters
    // the torso core when no shoulder was placed).
    std::uint32_t k_sh = 0;
    float sh_conf = 0.5F;
    if (shoulder_conf[s] > 0.0F) {
      float best = kInf;
      for (std::uint32_t k = 0; k < np; ++k) {
        const Vec pk = point(path_[k]);
        const float dx = pk.x - shoulder[s].x;
        const float dy = pk.y - shoulder[s].y;
        const float dz = pk.z - shoulder[s].z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best) {
          best = d2;
          k_sh = k;
        }
      }
      sh_conf = shoulder_conf[s];
    } else {
      while (k_sh + 1 < np && dt_[static_cast<std::size_t>(path_[k_sh])] < core_w) {
        ++k_sh;
      }
    }
    const float arm = path_len_[k_sh];
    if (arm < 0.2F) {
      continue;  // hand next to the shoulder: the elbow is not on the path
    }
    const Vec a = point(path_[0]);
    const Vec b = point(path_[k_sh]);
    const float bx = b.x - a.x;
    const float by = b.y - a.y;
    const float bz = b.z - a.z;
    const float bl2 = std::max(1e-9F, bx * bx + by * by + bz * bz);
    std::uint32_t k_el = 0;
    float best_dev = -1.0F;
    std::uint32_t k_mid = 0;
    float mid_err = kInf;
    for (std::uint32_t k = 0; k <= k_sh; ++k) {
      const float f = path_len_[k] / arm;
      if (std::fabs(f - 0.55F) < mid_err) {
        mid_err = std::fabs(f - 0.55F);
        k_mid = k;
      }
      if (f < 0.25F || f > 0.8F) {
        continue;
      }
      const Vec pk = point(path_[k]);
      const float vx = pk.x - a.x;
      const float vy = pk.y - a.y;
      const float vz = pk.z - a.z;
      const float tpar = (vx * bx + vy * by + vz * bz) / bl2;
      const float ex = vx - tpar * bx;
      const float ey = vy - tpar * by;
      const float ez = vz - tpar * bz;
      const float dev = ex * ex + ey * ey + ez * ez;
      if (dev > best_dev) {
        best_dev = dev;
        k_el = k;
      }
    }
    // A bent arm shows its elbow as the point farthest from the hand-shoulder line; a straight
    // one has none, and the elbow sits a little past the middle (forearm + hand > upper arm).
    const std::uint32_t k_pick = best_dev >= 0.04F * 0.04F ? k_el : k_mid;
    const float el_conf = std::min(hand_conf, sh_conf) * clamp01(arm / 0.35F);
    set_joint(person, s == 0 ? JointId::kElbowLeft : JointId::kElbowRight, point(path_[k_pick]), el_conf);
  }

  // Torso: on the core, below the neck (or the core centre without a neck).
  {
    Vec target = c;
    if (have_neck) {
      const float dn = static_cast<float>(sk.torso_below_neck_m);
      target = {neck.x - dn * up_.x, neck.y - dn * up_.y, neck.z - dn * up_.z};
    }
    float d = 0.0F;
    const std::int32_t tn = nearest(target, have_core, 10.0F, d);
    if (tn >= 0) {
      set_joint(person, JointId::kTorso, point(tn), torso_conf * (have_neck ? 1.0F : 0.7F));
    }
  }

  // Leave the shared per-node scratch clean for the next person.
  for (std::uint32_t b = 0; b < bridge_count_; ++b) {
    bridge_mark_[static_cast<std::size_t>(bridges_[b].a)] = 0;
    bridge_mark_[static_cast<std::size_t>(bridges_[b].b)] = 0;
  }
  for (std::uint32_t t = 0; t < touched_count_; ++t) {
    dist_local_[static_cast<std::size_t>(touched_[t])] = kInf;
  }
  touched_count_ = 0;
}

}  // namespace cellguard::kinect
