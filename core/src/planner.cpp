// Visibility-graph planner in the working plane (planner.hpp).
#include "cellguard/core/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::core {

namespace {

/// Corners and exits sit this far outside their box, so an edge along a box side is clear.
constexpr double kCornerOffsetM = 1e-3;
/// A segment that only touches a box boundary (within this) does not cross its interior.
constexpr double kTouchM = 1e-6;

/// The boxes the planner tests: the caller's plus the base keep-out.
struct Obstacles {
  std::array<Box2, kMaxPlanBoxes + 1> box{};
  std::size_t count{0};
};

bool strictly_inside(const Box2& b, const Eigen::Vector2d& p) noexcept {
  return p.x() > b.min_x + kTouchM && p.x() < b.max_x - kTouchM && p.y() > b.min_y + kTouchM &&
         p.y() < b.max_y - kTouchM;
}

/// The segment crosses the interior of b (the box shrunk by the touch tolerance).
bool crosses(const Box2& b, const Eigen::Vector2d& a, const Eigen::Vector2d& c) noexcept {
  const Box2 inner = grow(b, -kTouchM);
  if (!(inner.min_x < inner.max_x) || !(inner.min_y < inner.max_y)) {
    return false;  // degenerate (thinner than the tolerance): nothing inside to cross
  }
  return segment_hits(inner, a, c);
}

bool inside_any(const Obstacles& obs, const Eigen::Vector2d& p) noexcept {
  for (std::size_t i = 0; i < obs.count; ++i) {
    if (strictly_inside(obs.box[i], p)) {
      return true;
    }
  }
  return false;
}

/// Clear of every box except those in skip_mask (bit i: box i).
bool clear(const Obstacles& obs, const Eigen::Vector2d& a, const Eigen::Vector2d& c, std::uint32_t skip_mask) noexcept {
  for (std::size_t i = 0; i < obs.count; ++i) {
    if ((skip_mask & (1U << i)) == 0U && crosses(obs.box[i], a, c)) {
      return false;
    }
  }
  return true;
}

bool reachable(const PlanArea& area, const Eigen::Vector2d& p) noexcept {
  return (p - area.base).norm() <= area.reach_max_m;
}

}  // namespace

bool segment_blocked(const PlanBoxes& boxes, const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  for (std::size_t i = 0; i < boxes.count && i < boxes.items.size(); ++i) {
    if (crosses(boxes.items[i], a, b)) {
      return true;
    }
  }
  return false;
}

PlanResult plan_path(const Eigen::Vector2d& start, const Eigen::Vector2d& target, const PlanBoxes& boxes,
                     const PlanArea& area) noexcept {
  PlanResult out;
  if (!start.allFinite() || !target.allFinite()) {
    return out;  // kNoPath
  }
  Obstacles obs;
  for (std::size_t i = 0; i < boxes.count && i < kMaxPlanBoxes; ++i) {
    obs.box[obs.count++] = boxes.items[i];
  }
  if (area.reach_min_m > 0.0) {
    const Box2 keep_out{area.base.x(), area.base.y(), area.base.x(), area.base.y()};
    obs.box[obs.count++] = grow(keep_out, area.reach_min_m);
  }
  if (inside_any(obs, target)) {
    out.status = PlanStatus::kTargetBlocked;
    return out;
  }
  std::uint32_t start_in = 0;  // boxes holding the start
  for (std::size_t i = 0; i < obs.count; ++i) {
    if (strictly_inside(obs.box[i], start)) {
      start_in |= 1U << i;
    }
  }
  if (start_in == 0U && clear(obs, start, target, 0U)) {
    out.status = PlanStatus::kDirect;
    out.waypoints[0] = target;
    out.count = 1;
    out.length_m = (target - start).norm();
    return out;
  }

  // ---- nodes: 0 start, 1 target, then box corners, then exits from the boxes holding the start
  std::array<Eigen::Vector2d, kMaxPlanNodes> node{};
  std::array<bool, kMaxPlanNodes> is_exit{};
  std::size_t n = 0;
  node[n++] = start;
  node[n++] = target;
  for (std::size_t i = 0; i < obs.count; ++i) {
    const Box2 g = grow(obs.box[i], kCornerOffsetM);
    const std::array<Eigen::Vector2d, 4> corners{Eigen::Vector2d(g.min_x, g.min_y), Eigen::Vector2d(g.max_x, g.min_y),
                                                 Eigen::Vector2d(g.max_x, g.max_y), Eigen::Vector2d(g.min_x, g.max_y)};
    for (const Eigen::Vector2d& c : corners) {
      if (!inside_any(obs, c) && reachable(area, c)) {
        node[n++] = c;
      }
    }
  }
  for (std::size_t i = 0; i < obs.count; ++i) {
    if ((start_in & (1U << i)) == 0U) {
      continue;
    }
    // Leave by a side facing away from the box's centre (never across the box), straight out.
    const Box2& b = obs.box[i];
    const double cx = 0.5 * (b.min_x + b.max_x);
    const double cy = 0.5 * (b.min_y + b.max_y);
    const std::array<Eigen::Vector2d, 2> exits{
        Eigen::Vector2d(start.x() <= cx ? b.min_x - kCornerOffsetM : b.max_x + kCornerOffsetM, start.y()),
        Eigen::Vector2d(start.x(), start.y() <= cy ? b.min_y - kCornerOffsetM : b.max_y + kCornerOffsetM)};
    for (const Eigen::Vector2d& e : exits) {
      if (!inside_any(obs, e) && reachable(area, e) && clear(obs, start, e, start_in)) {
        is_exit[n] = true;
        node[n++] = e;
      }
    }
  }

  // ---- A* from node 0 to node 1 (Euclidean heuristic: admissible and consistent) ------------
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::array<double, kMaxPlanNodes> g{};
  std::array<std::uint8_t, kMaxPlanNodes> prev{};
  std::array<bool, kMaxPlanNodes> closed{};
  g.fill(kInf);
  g[0] = 0.0;
  for (std::size_t iter = 0; iter < n; ++iter) {
    std::size_t u = n;
    double best_f = kInf;
    for (std::size_t k = 0; k < n; ++k) {
      if (!closed[k] && g[k] < kInf) {
        const double f = g[k] + (target - node[k]).norm();
        if (f < best_f) {
          best_f = f;
          u = k;
        }
      }
    }
    if (u == n) {
      break;  // nothing reachable left
    }
    closed[u] = true;
    if (u == 1) {
      break;
    }
    for (std::size_t v = 1; v < n; ++v) {
      if (closed[v]) {
        continue;
      }
      // From the start inside boxes only its exits lead out; exits are reached from the start only.
      if (u == 0 ? (start_in != 0U && !is_exit[v]) : is_exit[v]) {
        continue;
      }
      const double w = (node[v] - node[u]).norm();
      if (!(g[u] + w < g[v])) {
        continue;  // no improvement: spare the edge test
      }
      if (u == 0 && start_in != 0U) {
        // start -> exit: tested against the other boxes when the exit was made
      } else if (!clear(obs, node[u], node[v], 0U)) {
        continue;
      }
      g[v] = g[u] + w;
      prev[v] = static_cast<std::uint8_t>(u);
    }
  }
  if (!closed[1]) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  // ---- way points: walk back from the target, then reverse ---------------------------------
  std::array<std::uint8_t, kMaxPlanNodes> rev{};
  std::size_t m = 0;
  for (std::size_t k = 1; k != 0 && m < kMaxPlanNodes; k = prev[k]) {
    rev[m++] = static_cast<std::uint8_t>(k);
  }
  out.count = std::min(m, kMaxPlanWaypoints);
  for (std::size_t i = 0; i < out.count; ++i) {
    out.waypoints[i] = node[rev[m - 1 - i]];
  }
  out.length_m = g[1];
  out.status = PlanStatus::kPath;
  return out;
}

}  // namespace cellguard::core
