#include "cellguard/kinect/extractor/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::kinect {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint64_t kMaxPairChecks = 120'000;  // boundary pairs per piece pair
constexpr std::uint32_t kOcclusionAdjacentPx = 6;  // "touching in the image" for occlusion links

}  // namespace

void Segmentation::init(const SegmentationParams& p, std::uint32_t nodes) {
  p_ = p;
  n_ = nodes;
  piece_of_.assign(nodes, -1);
  person_node_.assign(nodes, -1);
  queue_.assign(nodes, 0);
  boundary_.assign(nodes, 0);
  piece_count_ = 0;
  bridge_count_ = 0;
}

void Segmentation::clear_persons() noexcept { std::fill(person_node_.begin(), person_node_.end(), -1); }

std::uint32_t Segmentation::label(const DepthGrid& grid, const BodyAxes& axes) noexcept {
  std::fill(piece_of_.begin(), piece_of_.end(), -1);
  piece_count_ = 0;
  const auto w = static_cast<std::int32_t>(grid.width());
  const auto h = static_cast<std::int32_t>(grid.height());
  const float* px = grid.xs();
  const float* py = grid.ys();
  const float* pz = grid.zs();
  const float spacing_per_m = grid.spacing_per_m();
  for (std::int32_t start = 0; start < w * h; ++start) {
    const auto su = static_cast<std::size_t>(start);
    if (!grid.foreground(static_cast<std::uint32_t>(start)) || piece_of_[su] >= 0) {
      continue;
    }
    if (piece_count_ >= kMaxComponents) {
      continue;  // the remaining nodes belong to no piece (never a person)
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
      const Vec3f p{px[iu], py[iu], pz[iu]};
      ++pc.nodes;
      const double cell = static_cast<double>(p.z * spacing_per_m);
      pc.area_m2 += cell * cell;
      pc.lo[0] = std::min(pc.lo[0], p.x);
      pc.hi[0] = std::max(pc.hi[0], p.x);
      pc.lo[1] = std::min(pc.lo[1], p.y);
      pc.hi[1] = std::max(pc.hi[1], p.y);
      pc.lo[2] = std::min(pc.lo[2], p.z);
      pc.hi[2] = std::max(pc.hi[2], p.z);
      const float u = dot(p, axes.up);
      const float l = dot(p, axes.left);
      pc.up_lo = std::min(pc.up_lo, u);
      pc.up_hi = std::max(pc.up_hi, u);
      pc.lat_lo = std::min(pc.lat_lo, l);
      pc.lat_hi = std::max(pc.lat_hi, l);
      const std::uint8_t m = grid.links(iu);
      const std::int32_t gx = i % w;
      const std::int32_t gy = i / w;
      pc.gx_lo = std::min(pc.gx_lo, gx);
      pc.gx_hi = std::max(pc.gx_hi, gx);
      pc.gy_lo = std::min(pc.gy_lo, gy);
      pc.gy_hi = std::max(pc.gy_hi, gy);
      for (std::size_t k = 0; k < 8; ++k) {
        if ((m & (1U << k)) == 0) {
          continue;
        }
        const std::int32_t j = (gy + kNeighbourDy[k]) * w + (gx + kNeighbourDx[k]);
        const auto ju = static_cast<std::size_t>(j);
        if (piece_of_[ju] < 0) {
          piece_of_[ju] = id;
          queue_[tail++] = j;
        }
      }
    }
  }
  collect_boundaries(w, h);
  return piece_count_;
}

void Segmentation::collect_boundaries(std::int32_t w, std::int32_t h) noexcept {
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

std::int32_t Segmentation::find(std::int32_t piece) noexcept {
  auto k = static_cast<std::size_t>(piece);
  while (parent_[k] != static_cast<std::int32_t>(k)) {
    parent_[k] = parent_[static_cast<std::size_t>(parent_[k])];  // path halving
    k = static_cast<std::size_t>(parent_[k]);
  }
  return static_cast<std::int32_t>(k);
}

bool Segmentation::best_link(const DepthGrid& grid, std::uint32_t a, std::uint32_t b, Link& out) const noexcept {
  // Two kinds of link:
  //  - 3-D gap: closest boundary points within link_gap_m (an arm behind a thin gap);
  //  - occlusion: a small piece touching another in the image and in front of it by at most
  //    occlusion_depth_m (a fist pointed at the Kinect hides its own forearm).
  const Piece& pa = pieces_[a];
  const Piece& pb = pieces_[b];
  const float gap = static_cast<float>(p_.link_gap_m);
  const float gap2 = gap * gap;
  const float occ_depth = static_cast<float>(p_.occlusion_depth_m);
  const std::uint32_t stride = grid.stride();
  const auto adj = static_cast<std::int32_t>((kOcclusionAdjacentPx + stride - 1) / stride);
  const auto w = static_cast<std::int32_t>(grid.width());
  const float* px = grid.xs();
  const float* py = grid.ys();
  const float* pz = grid.zs();
  float box2 = 0.0F;
  for (int ax = 0; ax < 3; ++ax) {
    const float d = std::max({0.0F, pb.lo[ax] - pa.hi[ax], pa.lo[ax] - pb.hi[ax]});
    box2 += d * d;
  }
  const bool small_a = pa.area_m2 <= p_.occluder_max_area_m2;
  const bool small_b = pb.area_m2 <= p_.occluder_max_area_m2;
  const bool grid_near = pa.gx_lo <= pb.gx_hi + adj && pb.gx_lo <= pa.gx_hi + adj && pa.gy_lo <= pb.gy_hi + adj &&
                         pb.gy_lo <= pa.gy_hi + adj;
  const bool try_gap = box2 <= gap2;
  const bool try_occ = occ_depth > 0.0F && grid_near && (small_a || small_b);
  if (!try_gap && !try_occ) {
    return false;
  }
  // Closest boundary pair; large pairs are sub-sampled to bound the work.
  const std::uint64_t pairs = static_cast<std::uint64_t>(pa.boundary_count) * pb.boundary_count;
  std::uint32_t step = 1;
  while (pairs > kMaxPairChecks &&
         static_cast<std::uint64_t>(pa.boundary_count / step + 1) * (pb.boundary_count / step + 1) > kMaxPairChecks) {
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
      const float dx = px[nau] - px[nbu];
      const float dy = py[nau] - py[nbu];
      const float dz = pz[nau] - pz[nbu];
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
        const bool a_front = small_a && pz[nau] < pz[nbu];
        const bool b_front = small_b && pz[nbu] < pz[nau];
        if (ddx <= adj && ddy <= adj && (a_front || b_front) && std::fabs(dz) <= occ_depth) {
          occ_best = d2;
          occ_a = na;
          occ_b = nb;
        }
      }
    }
  }
  const auto ia = static_cast<std::int32_t>(a);
  const auto ib = static_cast<std::int32_t>(b);
  if (best_a >= 0 && best <= gap2) {
    out = Link{ia, ib, best_a, best_b, std::sqrt(best)};
    return true;
  }
  if (occ_a >= 0) {
    out = Link{ia, ib, occ_a, occ_b, std::sqrt(occ_best)};
    return true;
  }
  return false;
}

void Segmentation::join(const DepthGrid& grid) noexcept {
  // Candidate links between pieces, then the shortest first (Kruskal), so each group is joined
  // by its shortest bridges.
  bridge_count_ = 0;
  for (std::uint32_t k = 0; k < piece_count_; ++k) {
    parent_[k] = static_cast<std::int32_t>(k);
  }
  std::uint32_t nl = 0;
  for (std::uint32_t a = 0; a < piece_count_; ++a) {
    if (pieces_[a].nodes < p_.min_fragment_nodes) {
      continue;
    }
    for (std::uint32_t b = a + 1; b < piece_count_; ++b) {
      if (pieces_[b].nodes < p_.min_fragment_nodes) {
        continue;
      }
      Link cand{};
      if (best_link(grid, a, b, cand) && nl < kMaxLinks) {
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

std::uint32_t Segmentation::pick_persons(FrameInfo& info) noexcept {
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
    if (pc.nodes < p_.min_fragment_nodes) {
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
    if (gr.area >= p_.min_person_area_m2 && height >= p_.min_person_height_m && height <= p_.max_person_height_m &&
        width <= p_.max_person_width_m) {
      order[cand++] = static_cast<std::int32_t>(k);
    }
  }
  info.candidates = cand;
  // Largest surfaces first: with more candidates than capacity the biggest are kept.
  std::sort(order.begin(), order.begin() + cand, [&](std::int32_t x, std::int32_t y) {
    return g[static_cast<std::size_t>(x)].area > g[static_cast<std::size_t>(y)].area;
  });
  const auto persons = static_cast<std::uint32_t>(std::min<std::size_t>(cand, core::kMaxPersons));
  std::array<std::int8_t, kMaxComponents> slot_of{};
  std::fill(slot_of.begin(), slot_of.begin() + piece_count_, std::int8_t{-1});
  for (std::uint32_t s = 0; s < persons; ++s) {
    const auto r = static_cast<std::size_t>(order[s]);
    slot_of[r] = static_cast<std::int8_t>(s);
    PersonInfo& pi = info.person[s];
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

}  // namespace cellguard::kinect
