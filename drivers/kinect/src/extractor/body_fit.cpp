#include "cellguard/kinect/extractor/body_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::kinect {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Extremum features are measured within these geodesic radii of the tip.
constexpr float kFeatureRadiusM = 0.20F;
constexpr float kWidthRadiusM = 0.15F;
constexpr float kBorderRadiusM = 0.06F;
constexpr std::size_t kMaxPath = 4096;
constexpr float kSameArmM = 0.12F;       // an extremum this close to a hand's arm path is on that arm
constexpr float kOccluderStepM = 0.10F;  // a neighbour this much nearer is an occluder
constexpr std::uint32_t kMinCoreNodes = 8;

float clamp01(float v) noexcept { return v < 0.0F ? 0.0F : (v > 1.0F ? 1.0F : v); }

float dist2(const Vec3f& a, const Vec3f& b) noexcept {
  const float dx = a.x - b.x;
  const float dy = a.y - b.y;
  const float dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

Vec3f minus(const Vec3f& a, const Vec3f& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

}  // namespace

void BodyFit::init(const SkeletonParams& p, const DepthCamera& camera, const BodyAxes& axes, std::uint32_t nodes) {
  p_ = p;
  cam_ = camera.pinhole;
  t_wk_ = camera.world_from_kinect;
  axes_ = axes;
  members_.assign(nodes, 0);
  dist_src_.assign(nodes, kInf);
  dist_multi_.assign(nodes, kInf);
  pred_.assign(nodes, -1);
  path_.assign(kMaxPath, 0);
  path_len_.assign(kMaxPath, 0.0F);
}

bool BodyFit::in_core(std::int32_t node) const noexcept {
  return grid_->half_width_m(static_cast<std::size_t>(node)) >= static_cast<float>(p_.core_half_width_m);
}

void BodyFit::fit(const DepthGrid& grid, const Segmentation& seg, Geodesic& geo, std::uint32_t slot,
                  core::Person& person, PersonInfo& info) noexcept {
  grid_ = &grid;
  seg_ = &seg;
  geo_ = &geo;
  w_ = Work{};
  w_.slot = static_cast<std::int32_t>(slot);
  if (find_core()) {
    find_extrema();
    for (std::uint32_t e = 0; e < w_.extrema; ++e) {
      describe_extremum(e, info.extrema[e]);
    }
    info.extremum_count = w_.extrema;
    pick_head(info);
    pick_hands(info);
    info.head = w_.head;
    info.hand_left = w_.left;
    info.hand_right = w_.right;
    place_head_and_neck(info, person);
    place_shoulders(person);
    place_arm(0, info, person);
    place_arm(1, info, person);
    place_torso(person);
  }
  geo.reset_local();  // leave the shared per-node scratch clean for the next person
}

bool BodyFit::find_core() noexcept {
  // Members, the torso core (wider than core_half_width_m: arms are thinner) and its centre.
  const std::int32_t* person_of = seg_->person_of();
  const std::uint32_t n = grid_->nodes();
  std::uint32_t m = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (person_of[i] == w_.slot) {
      members_[m++] = static_cast<std::int32_t>(i);
    }
  }
  w_.members = m;
  const float* px = grid_->xs();
  const float* py = grid_->ys();
  const float* pz = grid_->zs();
  double cx = 0.0;
  double cy = 0.0;
  double cz = 0.0;
  std::uint32_t core_n = 0;
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    if (in_core(members_[t])) {
      cx += static_cast<double>(px[i]);
      cy += static_cast<double>(py[i]);
      cz += static_cast<double>(pz[i]);
      ++core_n;
    }
  }
  w_.have_core = core_n >= kMinCoreNodes;
  if (!w_.have_core) {
    cx = cy = cz = 0.0;
    for (std::uint32_t t = 0; t < m; ++t) {
      const auto i = static_cast<std::size_t>(members_[t]);
      cx += static_cast<double>(px[i]);
      cy += static_cast<double>(py[i]);
      cz += static_cast<double>(pz[i]);
    }
    core_n = m;
  }
  w_.core_nodes = core_n;
  w_.centre = {static_cast<float>(cx / core_n), static_cast<float>(cy / core_n), static_cast<float>(cz / core_n)};
  float unused = 0.0F;
  w_.source = nearest(w_.centre, w_.have_core, 10.0F, unused);
  return w_.source >= 0;
}

std::int32_t BodyFit::nearest(const Vec3f& q, bool core_only, float max_d, float& best_d) const noexcept {
  std::int32_t best = -1;
  float bd2 = max_d * max_d;
  for (std::uint32_t t = 0; t < w_.members; ++t) {
    if (core_only && !in_core(members_[t])) {
      continue;
    }
    const float d2 = dist2(grid_->point(members_[t]), q);
    if (d2 < bd2) {
      bd2 = d2;
      best = members_[t];
    }
  }
  best_d = std::sqrt(bd2);
  return best;
}

void BodyFit::find_extrema() noexcept {
  // Geodesic distances from the torso, then the farthest nodes one by one, each added as a
  // new zero-distance source (incremental Dijkstra).
  const std::uint32_t m = w_.members;
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    dist_src_[i] = kInf;
    pred_[i] = -1;
  }
  geo_->clear();
  dist_src_[static_cast<std::size_t>(w_.source)] = 0.0F;
  geo_->push(0.0F, w_.source);
  geo_->run(*grid_, dist_src_.data(), pred_.data(), kInf, false);
  for (std::uint32_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(members_[t]);
    dist_multi_[i] = dist_src_[i];
  }
  const std::uint32_t max_e = std::min<std::uint32_t>(p_.max_extrema, kMaxExtrema);
  while (w_.extrema < max_e) {
    std::int32_t best = -1;
    float bd = -1.0F;
    for (std::uint32_t t = 0; t < m; ++t) {
      const float d = dist_multi_[static_cast<std::size_t>(members_[t])];
      if (std::isfinite(d) && d > bd) {
        bd = d;
        best = members_[t];
      }
    }
    if (best < 0 || bd < static_cast<float>(p_.min_extremum_geodesic_m)) {
      break;
    }
    w_.ext[w_.extrema++] = best;
    dist_multi_[static_cast<std::size_t>(best)] = 0.0F;
    geo_->clear();
    geo_->push(0.0F, best);
    geo_->run(*grid_, dist_multi_.data(), nullptr, kInf, false);
  }
}

void BodyFit::describe_extremum(std::uint32_t e, ExtremumInfo& ei) noexcept {
  // Patches (head and hand centroids), half-width, border and occlusion, rise, side, scores.
  const auto w = static_cast<std::int32_t>(grid_->width());
  const auto h = static_cast<std::int32_t>(grid_->height());
  const auto stride = static_cast<std::int32_t>(grid_->stride());
  const float* px = grid_->xs();
  const float* py = grid_->ys();
  const float* pz = grid_->zs();
  const std::int32_t* person_of = seg_->person_of();
  const float head_r = static_cast<float>(p_.head_radius_m);
  const float hand_r = static_cast<float>(p_.hand_radius_m);
  const std::int32_t node = w_.ext[e];
  ei.node = node;
  ei.u_px = static_cast<float>((node % w) * stride);
  ei.v_px = static_cast<float>((node / w) * stride);
  ei.geodesic_m = dist_src_[static_cast<std::size_t>(node)];
  const Vec3f tip = grid_->point(node);
  w_.tip[e] = tip;
  const std::uint32_t cnt = geo_->gather_local(*grid_, node, std::max({kFeatureRadiusM, head_r, hand_r}));
  const std::int32_t* touched = geo_->touched();
  const float* dist_local = geo_->local_distance();
  double hx = 0.0, hy = 0.0, hz = 0.0, ax = 0.0, ay = 0.0, az = 0.0;
  std::uint32_t hn = 0;
  std::uint32_t an = 0;
  float hw = 0.0F;
  bool border = false;
  bool occluded = false;
  for (std::uint32_t t = 0; t < cnt; ++t) {
    const std::int32_t j = touched[t];
    const auto ju = static_cast<std::size_t>(j);
    const float d = dist_local[ju];
    if (d <= head_r) {
      hx += static_cast<double>(px[ju]);
      hy += static_cast<double>(py[ju]);
      hz += static_cast<double>(pz[ju]);
      ++hn;
    }
    if (d <= hand_r) {
      ax += static_cast<double>(px[ju]);
      ay += static_cast<double>(py[ju]);
      az += static_cast<double>(pz[ju]);
      ++an;
    }
    if (d <= kWidthRadiusM) {
      hw = std::max(hw, grid_->half_width_m(ju));
    }
    if (d <= kBorderRadiusM) {
      const std::int32_t gx = j % w;
      const std::int32_t gy = j / w;
      const bool at_edge = gx == 0 || gy == 0 || gx + 1 == w || gy + 1 == h;
      border = border || at_edge;
      // A nearer surface of something else right next to the tip: the outline there is an
      // occlusion edge and the body may go on behind it.
      for (std::size_t k = 0; k < 8 && !at_edge && !occluded; ++k) {
        const auto nu = static_cast<std::size_t>(j + kNeighbourDy[k] * w + kNeighbourDx[k]);
        occluded = pz[nu] > 0.0F && person_of[nu] != w_.slot && pz[nu] < pz[ju] - kOccluderStepM;
      }
    }
  }
  w_.head_patch[e] =
      hn > 0 ? Vec3f{static_cast<float>(hx / hn), static_cast<float>(hy / hn), static_cast<float>(hz / hn)} : tip;
  w_.hand_patch[e] =
      an > 0 ? Vec3f{static_cast<float>(ax / an), static_cast<float>(ay / an), static_cast<float>(az / an)} : tip;
  ei.half_width_m = hw;
  ei.on_border = border ? 1 : 0;
  ei.occluded = occluded ? 1 : 0;
  const Vec3f r = minus(tip, w_.centre);
  ei.rise_m = dot(r, axes_.up);
  ei.lateral_m = dot(r, axes_.left);
  // Side: where the path from the tip enters the torso core (the shoulder it hangs from).
  std::int32_t q = node;
  std::uint32_t steps = 0;
  while (q >= 0 && !in_core(q) && steps < kMaxPath) {
    q = pred_[static_cast<std::size_t>(q)];
    ++steps;
  }
  float side_lat = ei.lateral_m;
  if (q >= 0 && q != w_.source) {
    side_lat = dot(minus(grid_->point(q), w_.centre), axes_.left);
  }
  ei.side = static_cast<std::int8_t>(side_lat > 0.03F ? 1 : (side_lat < -0.03F ? -1 : 0));
  const float border_term = border ? 0.5F : 1.0F;
  // Head cues (README "Confidences"): high above the torso, far from it along the surface,
  // central over it, head-wide (a soft cue: an occluded head looks narrow).
  const float rise_term = clamp01((ei.rise_m - static_cast<float>(p_.min_head_rise_m)) / 0.3F);
  const float reach_head = clamp01((ei.geodesic_m - 0.3F) / 0.2F);
  const float width_term = 0.3F + 0.7F * clamp01((hw - 0.035F) / 0.03F);
  const float central_term = std::max(0.1F, clamp01(1.0F - (std::fabs(ei.lateral_m) - 0.12F) / 0.25F));
  ei.head_score = rise_term * reach_head * width_term * central_term * border_term;
  const float max_hw = static_cast<float>(p_.max_hand_half_width_m);
  const float reach_term =
      ei.geodesic_m < static_cast<float>(p_.min_hand_geodesic_m) ? 0.0F : clamp01((ei.geodesic_m - 0.2F) / 0.3F);
  const float narrow_term = hw <= max_hw ? 1.0F : clamp01(1.0F - (hw - max_hw) / 0.03F);
  ei.hand_score = reach_term * narrow_term * border_term * (occluded ? 0.5F : 1.0F);
}

void BodyFit::pick_head(PersonInfo& info) noexcept {
  // The head is the highest of the central extrema: a central one well below it (a shoulder
  // or torso corner next to an occluder) is not a head.
  const std::uint32_t ne = w_.extrema;
  float top_rise = -kInf;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const ExtremumInfo& x = info.extrema[e];
    if (std::fabs(x.lateral_m) <= 0.25F && x.geodesic_m >= 0.3F) {
      top_rise = std::max(top_rise, x.rise_m);
    }
  }
  for (std::uint32_t e = 0; e < ne; ++e) {
    ExtremumInfo& x = info.extrema[e];
    if (std::isfinite(top_rise)) {
      x.head_score *= clamp01(1.0F - (top_rise - x.rise_m) / 0.4F);
    }
  }
  // The best head-like extremum.
  std::int32_t head = -1;
  for (std::uint32_t e = 0; e < ne; ++e) {
    if (info.extrema[e].head_score >= 0.2F &&
        (head < 0 || info.extrema[e].head_score > info.extrema[static_cast<std::size_t>(head)].head_score)) {
      head = static_cast<std::int32_t>(e);
    }
  }
  w_.head = head;
}

bool BodyFit::on_arm_path(std::int32_t from, const Vec3f& q) const noexcept {
  std::int32_t r = from;
  std::uint32_t steps = 0;
  while (r >= 0 && !in_core(r) && steps < kMaxPath) {
    if (dist2(grid_->point(r), q) < kSameArmM * kSameArmM) {
      return true;
    }
    r = pred_[static_cast<std::size_t>(r)];
    ++steps;
  }
  return false;
}

void BodyFit::pick_hands(PersonInfo& info) noexcept {
  // The best hand-like extrema away from the head, at most one per arm. A second extremum on
  // an arm (the elbow of a bent arm) lies on the first one's path to the torso.
  const std::uint32_t ne = w_.extrema;
  const std::int32_t head = w_.head;
  std::array<std::int32_t, kMaxExtrema> order{};
  std::uint32_t nc = 0;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const auto eu = static_cast<std::int32_t>(e);
    if (eu == head || info.extrema[e].hand_score < 0.15F) {
      continue;
    }
    if (head >= 0 && dist2(w_.tip[e], w_.head_patch[static_cast<std::size_t>(head)]) < 0.15F * 0.15F) {
      continue;  // chin, ear, hair: part of the head
    }
    order[nc++] = eu;
  }
  // Best first (insertion sort: at most kMaxExtrema entries).
  auto better = [&](std::int32_t x, std::int32_t y) noexcept {
    const ExtremumInfo& a = info.extrema[static_cast<std::size_t>(x)];
    const ExtremumInfo& b = info.extrema[static_cast<std::size_t>(y)];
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
      same = same || on_arm_path(w_.ext[o], w_.tip[e]) || on_arm_path(w_.ext[e], w_.tip[o]);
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
    const ExtremumInfo& x = info.extrema[static_cast<std::size_t>(hnd)];
    const int other = hnd == hand[0] ? hand[1] : hand[0];
    int side = x.side;
    if (other >= 0) {
      const ExtremumInfo& y = info.extrema[static_cast<std::size_t>(other)];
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
  w_.left = left;
  w_.right = right;
}

void BodyFit::place_head_and_neck(const PersonInfo& info, core::Person& person) noexcept {
  // Head: its patch centroid; neck: crown_to_neck_m along the head's path to the torso.
  if (w_.head < 0) {
    return;
  }
  const auto hu = static_cast<std::size_t>(w_.head);
  set_joint(person, core::JointId::kHead, w_.head_patch[hu], info.extrema[hu].head_score);
  std::int32_t q = w_.ext[hu];
  float len = 0.0F;
  std::uint32_t steps = 0;
  while (q >= 0 && q != w_.source && len < static_cast<float>(p_.crown_to_neck_m) && steps < kMaxPath) {
    const std::int32_t nq = pred_[static_cast<std::size_t>(q)];
    if (nq < 0) {
      break;
    }
    len += grid_->edge_m(q, nq);
    q = nq;
    ++steps;
  }
  if (q >= 0 && len >= static_cast<float>(p_.crown_to_neck_m) * 0.8F) {
    w_.neck = grid_->point(q);
    w_.have_neck = true;
    w_.neck_conf = info.extrema[hu].head_score;
    set_joint(person, core::JointId::kNeck, w_.neck, w_.neck_conf);
  }
}

void BodyFit::place_shoulders(core::Person& person) noexcept {
  // From the neck and body proportions, snapped onto the surface.
  if (!w_.have_neck) {
    return;
  }
  const Vec3f& up = axes_.up;
  const Vec3f& lf = axes_.left;
  const Vec3f& neck = w_.neck;
  for (int s = 0; s < 2; ++s) {
    const float sign = s == 0 ? 1.0F : -1.0F;
    const float hw = static_cast<float>(p_.shoulder_half_width_m);
    const float drop = static_cast<float>(p_.shoulder_drop_m);
    const Vec3f e{neck.x + sign * hw * lf.x - drop * up.x, neck.y + sign * hw * lf.y - drop * up.y,
                  neck.z + sign * hw * lf.z - drop * up.z};
    float d = 0.0F;
    const std::int32_t sn = nearest(e, false, static_cast<float>(p_.shoulder_snap_m), d);
    if (sn >= 0) {
      w_.shoulder[s] = grid_->point(sn);
      w_.shoulder_conf[s] = w_.neck_conf * clamp01(1.0F - d / static_cast<float>(p_.shoulder_snap_m));
      set_joint(person, s == 0 ? core::JointId::kShoulderLeft : core::JointId::kShoulderRight, w_.shoulder[s],
                w_.shoulder_conf[s]);
    }
  }
}

void BodyFit::place_arm(int s, const PersonInfo& info, core::Person& person) noexcept {
  // Hand, wrist and elbow of one side along the geodesic path from the hand back to the torso.
  using core::JointId;
  const std::int32_t hnd = s == 0 ? w_.left : w_.right;
  if (hnd < 0) {
    return;
  }
  const auto hu = static_cast<std::size_t>(hnd);
  const float hand_conf = info.extrema[hu].hand_score;
  set_joint(person, s == 0 ? JointId::kHandLeft : JointId::kHandRight, w_.hand_patch[hu], hand_conf);
  // The path, tip first, with cumulative lengths.
  std::uint32_t np = 0;
  std::int32_t q = w_.ext[hu];
  float len = 0.0F;
  while (q >= 0 && np < kMaxPath) {
    path_[np] = q;
    path_len_[np] = len;
    ++np;
    const std::int32_t nq = pred_[static_cast<std::size_t>(q)];
    if (nq < 0) {
      break;
    }
    len += grid_->edge_m(q, nq);
    q = nq;
  }
  // Wrist.
  for (std::uint32_t k = 0; k < np; ++k) {
    if (path_len_[k] >= static_cast<float>(p_.wrist_from_tip_m)) {
      set_joint(person, s == 0 ? JointId::kWristLeft : JointId::kWristRight, grid_->point(path_[k]), hand_conf * 0.8F);
      break;
    }
  }
  // Shoulder end of the arm: the path node nearest the shoulder (or where the path enters
  // the torso core when no shoulder was placed).
  std::uint32_t k_sh = 0;
  float sh_conf = 0.5F;
  if (w_.shoulder_conf[s] > 0.0F) {
    float best = kInf;
    for (std::uint32_t k = 0; k < np; ++k) {
      const float d2 = dist2(grid_->point(path_[k]), w_.shoulder[s]);
      if (d2 < best) {
        best = d2;
        k_sh = k;
      }
    }
    sh_conf = w_.shoulder_conf[s];
  } else {
    while (k_sh + 1 < np && !in_core(path_[k_sh])) {
      ++k_sh;
    }
  }
  const float arm = path_len_[k_sh];
  if (arm < 0.2F) {
    return;  // hand next to the shoulder: the elbow is not on the path
  }
  const Vec3f a = grid_->point(path_[0]);
  const Vec3f b = minus(grid_->point(path_[k_sh]), a);
  const float bl2 = std::max(1e-9F, dot(b, b));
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
    const Vec3f v = minus(grid_->point(path_[k]), a);
    const float tpar = dot(v, b) / bl2;
    const Vec3f ev{v.x - tpar * b.x, v.y - tpar * b.y, v.z - tpar * b.z};
    const float dev = dot(ev, ev);
    if (dev > best_dev) {
      best_dev = dev;
      k_el = k;
    }
  }
  // A bent arm shows its elbow as the point farthest from the hand-shoulder line; a straight
  // one has none, and the elbow sits a little past the middle (forearm + hand > upper arm).
  const std::uint32_t k_pick = best_dev >= 0.04F * 0.04F ? k_el : k_mid;
  const float el_conf = std::min(hand_conf, sh_conf) * clamp01(arm / 0.35F);
  set_joint(person, s == 0 ? JointId::kElbowLeft : JointId::kElbowRight, grid_->point(path_[k_pick]), el_conf);
}

void BodyFit::place_torso(core::Person& person) const noexcept {
  // On the core, below the neck (or the core centre without a neck); its confidence is how
  // much torso core there was.
  const float torso_conf = w_.have_core ? clamp01(static_cast<float>(w_.core_nodes) / 50.0F) : 0.3F;
  Vec3f target = w_.centre;
  if (w_.have_neck) {
    const float dn = static_cast<float>(p_.torso_below_neck_m);
    target = {w_.neck.x - dn * axes_.up.x, w_.neck.y - dn * axes_.up.y, w_.neck.z - dn * axes_.up.z};
  }
  float d = 0.0F;
  const std::int32_t tn = nearest(target, w_.have_core, 10.0F, d);
  if (tn >= 0) {
    set_joint(person, core::JointId::kTorso, grid_->point(tn), torso_conf * (w_.have_neck ? 1.0F : 0.7F));
  }
}

void BodyFit::set_joint(core::Person& person, core::JointId id, const Vec3f& p, float conf) const noexcept {
  core::Joint& j = person.joints[static_cast<std::size_t>(id)];
  double x = p.x;
  double y = p.y;
  double z = p.z;
  double u = 0.0;
  double v = 0.0;
  if (!cam_.project(x, y, z, u, v)) {
    return;
  }
  const double off = p_.joint_depth_offset_m;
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

}  // namespace cellguard::kinect
