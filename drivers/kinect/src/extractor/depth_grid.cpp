#include "cellguard/kinect/extractor/depth_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::kinect {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kDiag = 1.41421356F;
constexpr std::uint32_t kMaxHolePixels = 600;  // larger enclosed gaps are real (an arm loop)

}  // namespace

BodyAxes BodyAxes::from(const std::array<double, 16>& t) noexcept {
  BodyAxes a;
  // World up (+z) seen from the Kinect: R^T e_z, the third row of R.
  a.up = {static_cast<float>(t[8]), static_cast<float>(t[9]), static_cast<float>(t[10])};
  float lx = 1.0F - a.up.x * a.up.x;
  float ly = -a.up.x * a.up.y;
  float lz = -a.up.x * a.up.z;
  float ln = std::sqrt(lx * lx + ly * ly + lz * lz);
  if (ln < 0.3F) {
    lx = -a.up.y;  // e_z x up
    ly = a.up.x;
    lz = 0.0F;
    ln = std::sqrt(lx * lx + ly * ly);
  }
  a.left = {lx / ln, ly / ln, lz / ln};
  return a;
}

void DepthGrid::init(std::uint32_t stride_px, const PinholeDepth& cam) {
  stride_ = stride_px;
  gw_ = (kDepthWidth + stride_ - 1) / stride_;
  gh_ = (kDepthHeight + stride_ - 1) / stride_;
  n_ = gw_ * gh_;
  spacing_per_m_ = static_cast<float>(stride_ / cam.fx);
  ray_x_.assign(gw_, 0.0F);
  ray_y_.assign(gh_, 0.0F);
  for (std::uint32_t gx = 0; gx < gw_; ++gx) {
    ray_x_[gx] = static_cast<float>((static_cast<double>(gx * stride_) - cam.cx) / cam.fx);
  }
  for (std::uint32_t gy = 0; gy < gh_; ++gy) {
    ray_y_[gy] = static_cast<float>((static_cast<double>(gy * stride_) - cam.cy) / cam.fy);
  }
  px_.assign(n_, 0.0F);
  py_.assign(n_, 0.0F);
  pz_.assign(n_, 0.0F);
  sz_.assign(n_, 0.0F);
  fg_.assign(n_, 0);
  mask_.assign(n_, 0);
  w8_.assign(static_cast<std::size_t>(n_) * 8, 0.0F);
  dt_.assign(n_, 0.0F);
  hole_.assign(n_, 0);
  seen_.assign(n_, 0);
  queue_.assign(n_, 0);
}

std::uint32_t DepthGrid::convert(const DepthFrame& frame, const DepthModel& model) noexcept {
  const std::uint16_t* data = frame.data();
  const bool mm = frame.format == DepthFormat::kMm;
  const float lo = static_cast<float>(model.params().min_depth_m);
  const float hi = static_cast<float>(model.params().max_depth_m);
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
        z = model.raw_to_m(raw);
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

std::uint32_t DepthGrid::crop(const SegmentationParams& sp, const std::array<double, 16>& t) noexcept {
  std::uint32_t count = 0;
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (fg_[i] == 0) {
      continue;
    }
    if (sp.crop_enabled) {
      const double x = px_[i];
      const double y = py_[i];
      const double z = pz_[i];
      const double wx = t[0] * x + t[1] * y + t[2] * z + t[3];
      const double wy = t[4] * x + t[5] * y + t[6] * z + t[7];
      const double wz = t[8] * x + t[9] * y + t[10] * z + t[11];
      if (wx < sp.crop_min_m.x || wx > sp.crop_max_m.x || wy < sp.crop_min_m.y || wy > sp.crop_max_m.y ||
          wz < sp.crop_min_m.z || wz > sp.crop_max_m.z) {
        fg_[i] = 0;
        continue;
      }
    }
    ++count;
  }
  return count;
}

void DepthGrid::link(float edge_max_m) noexcept {
  std::fill(mask_.begin(), mask_.end(), std::uint8_t{0});
  const float lim2 = edge_max_m * edge_max_m;
  const float lim2_diag = lim2 * 2.0F;
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const std::int32_t i = y * w + x;
      const auto iu = static_cast<std::size_t>(i);
      if (fg_[iu] == 0) {
        continue;
      }
      // Only the forward half (k = 4..7) is computed; the reverse bit is set on the neighbour.
      for (std::size_t k = 4; k < 8; ++k) {
        const std::int32_t nx = x + kNeighbourDx[k];
        const std::int32_t ny = y + kNeighbourDy[k];
        if (nx < 0 || nx >= w || ny >= h) {
          continue;
        }
        const auto ju = static_cast<std::size_t>(ny * w + nx);
        if (fg_[ju] == 0) {
          continue;
        }
        const float dx = px_[iu] - px_[ju];
        const float dy = py_[iu] - py_[ju];
        const float dz = pz_[iu] - pz_[ju];
        const float d2 = dx * dx + dy * dy + dz * dz;
        const bool diag = kNeighbourDx[k] != 0 && kNeighbourDy[k] != 0;
        if (d2 <= (diag ? lim2_diag : lim2)) {
          mask_[iu] |= static_cast<std::uint8_t>(1U << k);
          mask_[ju] |= static_cast<std::uint8_t>(1U << (7 - k));
        }
      }
    }
  }
}

void DepthGrid::smooth(const std::int32_t* person_of) noexcept {
  // One pass of a 3x3 mean over linked neighbours (never across a depth jump): Kinect noise and
  // 11-bit quantisation otherwise lengthen every geodesic by tens of percent.
  const auto w = static_cast<std::int32_t>(gw_);
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_of[i] < 0) {
      sz_[i] = pz_[i];
      continue;
    }
    float sum = pz_[i];
    float cnt = 1.0F;
    const std::uint8_t m = mask_[i];
    const auto ii = static_cast<std::int32_t>(i);
    for (std::size_t k = 0; k < 8; ++k) {
      if ((m & (1U << k)) != 0) {
        sum += pz_[static_cast<std::size_t>(ii + kNeighbourDy[k] * w + kNeighbourDx[k])];
        cnt += 1.0F;
      }
    }
    sz_[i] = sum / cnt;
  }
  for (std::uint32_t i = 0; i < n_; ++i) {
    if (person_of[i] < 0 || pz_[i] <= 0.0F) {
      continue;
    }
    const float s = sz_[i] / pz_[i];
    px_[i] *= s;
    py_[i] *= s;
    pz_[i] = sz_[i];
  }
  // Link lengths once, for every Dijkstra run of this frame.
  for (std::uint32_t i = 0; i < n_; ++i) {
    const std::uint8_t m = mask_[i];
    if (person_of[i] < 0 || m == 0) {
      continue;
    }
    const auto ii = static_cast<std::int32_t>(i);
    for (std::size_t k = 0; k < 8; ++k) {
      if ((m & (1U << k)) != 0) {
        w8_[static_cast<std::size_t>(i) * 8 + k] = edge_m(ii, ii + kNeighbourDy[k] * w + kNeighbourDx[k]);
      }
    }
  }
}

void DepthGrid::mark_holes(const std::int32_t* person_of) noexcept {
  // Small regions without depth that the image border cannot reach (Kinect drop-outs on a
  // shirt or in hair) are holes, not silhouette: the half-width ignores them.
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  const std::uint32_t max_hole = std::max<std::uint32_t>(1, kMaxHolePixels / (stride_ * stride_));
  std::fill(hole_.begin(), hole_.end(), std::uint8_t{0});
  std::fill(seen_.begin(), seen_.end(), std::uint8_t{0});
  for (std::int32_t start = 0; start < w * h; ++start) {
    const auto su = static_cast<std::size_t>(start);
    if (person_of[su] >= 0 || seen_[su] != 0) {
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
        if (person_of[ju] >= 0) {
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

void DepthGrid::distance_transform(const std::int32_t* piece_of, const std::int32_t* person_of) noexcept {
  // Chamfer distance (1, sqrt 2) to the silhouette edge of each node's own piece, in grid
  // steps; the image border and small holes are not edges (a body cut by the border goes on;
  // a drop-out is not an outline). Then metres.
  mark_holes(person_of);
  const auto w = static_cast<std::int32_t>(gw_);
  const auto h = static_cast<std::int32_t>(gh_);
  for (std::uint32_t i = 0; i < n_; ++i) {
    dt_[i] = (person_of[i] >= 0 || hole_[i] != 0) ? kInf : 0.0F;
  }
  auto relax = [&](std::int32_t x, std::int32_t y, std::int32_t nx, std::int32_t ny, float wgt) noexcept {
    if (nx < 0 || nx >= w || ny < 0 || ny >= h) {
      return;
    }
    const auto i = static_cast<std::size_t>(y * w + x);
    const auto j = static_cast<std::size_t>(ny * w + nx);
    const bool inside = hole_[j] != 0 || hole_[i] != 0 ? (dt_[j] != 0.0F) : (piece_of[j] == piece_of[i]);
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
    if (person_of[i] >= 0) {
      // A piece without any edge in reach (whole image) keeps a large, finite width.
      const float steps = std::isfinite(dt_[i]) ? dt_[i] : static_cast<float>(gw_ + gh_);
      dt_[i] = steps * pz_[i] * spacing_per_m_;
    }
  }
}

float DepthGrid::edge_m(std::int32_t a, std::int32_t b) const noexcept {
  const auto au = static_cast<std::size_t>(a);
  const auto bu = static_cast<std::size_t>(b);
  const float dx = px_[au] - px_[bu];
  const float dy = py_[au] - py_[bu];
  const float dz = pz_[au] - pz_[bu];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace cellguard::kinect
