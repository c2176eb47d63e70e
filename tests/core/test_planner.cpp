// The re-planner in the working plane (SR-05, issue 15). Every verdict is judged by geometry
// written here: a path is walked in 0.5 mm steps and no step may lie inside a box's interior;
// the path must start at the start and end at the target; its way points must be within reach.
// Optimality and completeness are held to an independent oracle: a breadth-first search on a
// 1 cm grid of conservatively free cells (a cell is free only when its whole square is outside
// every box), whose path is a real path, so the planner must find one at least as short (up to
// the grid's discretisation) whenever the grid does.
#include <gtest/gtest.h>

#include <cellguard/core/planner.hpp>

#include <cmath>
#include <numbers>
#include <queue>
#include <random>
#include <vector>

namespace {

using cellguard::core::Box2;
using cellguard::core::kMaxPlanBoxes;
using cellguard::core::PlanArea;
using cellguard::core::PlanBoxes;
using cellguard::core::PlanResult;
using cellguard::core::PlanStatus;
using cellguard::core::plan_path;
using V2 = Eigen::Vector2d;

bool inside(const Box2& b, const V2& p, double tol = 1e-5) {
  return p.x() > b.min_x + tol && p.x() < b.max_x - tol && p.y() > b.min_y + tol && p.y() < b.max_y - tol;
}

/// The test's own check: walk each leg in 0.5 mm steps; report the first point inside a box.
::testing::AssertionResult path_clear(const V2& start, const PlanResult& r, const std::vector<Box2>& boxes,
                                      const V2& target, const PlanArea& area, bool start_may_be_inside = false) {
  if (r.count == 0) return ::testing::AssertionFailure() << "no way points";
  if ((r.waypoints[r.count - 1] - target).norm() > 1e-9) {
    return ::testing::AssertionFailure() << "does not end at the target";
  }
  V2 from = start;
  double length = 0.0;
  for (std::size_t i = 0; i < r.count; ++i) {
    const V2 to = r.waypoints[i];
    const double len = (to - from).norm();
    length += len;
    const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.0005)));
    for (int k = 0; k <= steps; ++k) {
      const V2 p = from + (to - from) * (static_cast<double>(k) / steps);
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        // The first leg may leave a box that holds the start (its exit), never enter another one.
        if (start_may_be_inside && i == 0 && inside(boxes[b], start)) continue;
        if (inside(boxes[b], p)) {
          return ::testing::AssertionFailure() << "leg " << i << " enters box " << b << " at (" << p.x() << ", "
                                               << p.y() << ")";
        }
      }
    }
    if (i + 1 < r.count && (to - area.base).norm() > area.reach_max_m + 1e-9) {
      return ::testing::AssertionFailure() << "way point " << i << " beyond reach";
    }
    from = to;
  }
  if (std::abs(length - r.length_m) > 1e-6) {
    return ::testing::AssertionFailure() << "reported length " << r.length_m << " != " << length;
  }
  return ::testing::AssertionSuccess();
}

PlanBoxes to_plan(const std::vector<Box2>& v) {
  PlanBoxes b;
  for (const Box2& x : v) EXPECT_TRUE(b.add(x));
  return b;
}

/// The axis-aligned footprint of an arm (a segment of the given length through c at angle
/// theta, radius r) grown by margin: what the camera reports, as the supervisor grows it.
Box2 arm_box(const V2& c, double theta, double length, double r, double margin) {
  const V2 d(std::cos(theta) * length / 2.0, std::sin(theta) * length / 2.0);
  const V2 a = c - d;
  const V2 b = c + d;
  return {std::min(a.x(), b.x()) - r - margin, std::min(a.y(), b.y()) - r - margin,
          std::max(a.x(), b.x()) + r + margin, std::max(a.y(), b.y()) + r + margin};
}

/// Grid oracle: BFS over 1 cm cells whose whole square is free and within reach; returns the
/// path length along cell centres from the start's cell to the target's (8-connected, with
/// diagonal moves only between free cells) or -1 when the grid finds none.
double grid_length(const V2& s, const V2& t, const std::vector<Box2>& boxes, const PlanArea& area) {
  const double h = 0.01;
  const double lo = -area.reach_max_m - h;
  const int n = static_cast<int>(std::ceil(2.0 * (area.reach_max_m + h) / h));
  auto centre = [&](int i, int j) { return V2(lo + (i + 0.5) * h, lo + (j + 0.5) * h); };
  auto ix = [n](int i, int j) { return static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j); };
  std::vector<char> free(ix(n, 0), 0);
  std::vector<Box2> all = boxes;
  if (area.reach_min_m > 0.0) {
    all.push_back({area.base.x() - area.reach_min_m, area.base.y() - area.reach_min_m, area.base.x() + area.reach_min_m,
                   area.base.y() + area.reach_min_m});
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const V2 c = centre(i, j);
      bool ok = (c - area.base).norm() + h <= area.reach_max_m;
      for (const Box2& b : all) {
        // the cell square [c - h/2, c + h/2] must not overlap the box
        if (c.x() + h / 2 > b.min_x && c.x() - h / 2 < b.max_x && c.y() + h / 2 > b.min_y && c.y() - h / 2 < b.max_y) {
          ok = false;
        }
      }
      free[ix(i, j)] = ok ? 1 : 0;
    }
  }
  auto cell_of = [&](const V2& p) { return std::pair<int, int>{static_cast<int>((p.x() - lo) / h), static_cast<int>((p.y() - lo) / h)}; };
  const auto [si, sj] = cell_of(s);
  const auto [ti, tj] = cell_of(t);
  auto at = [&](int i, int j) { return i >= 0 && j >= 0 && i < n && j < n && free[ix(i, j)] != 0; };
  if (!at(si, sj) || !at(ti, tj)) return -1.0;
  // Dijkstra on the 8-connected grid.
  std::vector<double> dist(ix(n, 0), 1e18);
  using Item = std::pair<double, std::pair<int, int>>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[ix(si, sj)] = 0.0;
  q.push({0.0, {si, sj}});
  while (!q.empty()) {
    const auto [d, cell] = q.top();
    q.pop();
    const int i = cell.first;
    const int j = cell.second;
    if (d > dist[ix(i, j)]) continue;
    if (i == ti && j == tj) break;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        if ((di == 0 && dj == 0) || !at(i + di, j + dj)) continue;
        if (di != 0 && dj != 0 && (!at(i + di, j) || !at(i, j + dj))) continue;
        const double w = (di != 0 && dj != 0) ? h * std::numbers::sqrt2 : h;
        const std::size_t m = ix(i + di, j + dj);
        if (d + w < dist[m]) {
          dist[m] = d + w;
          q.push({d + w, {i + di, j + dj}});
        }
      }
    }
  }
  const double d = dist[ix(ti, tj)];
  return d < 1e17 ? d + (s - centre(si, sj)).norm() + (t - centre(ti, tj)).norm() : -1.0;
}

PlanArea cell_area() {
  PlanArea a;
  a.reach_max_m = 1.3;
  a.reach_min_m = 0.15;
  return a;
}

}  // namespace

TEST(Planner, ClearStraightPathIsDirect_SR05) {
  const PlanArea area = cell_area();
  const std::vector<Box2> boxes{{0.5, 0.3, 0.7, 0.5}};
  const PlanResult r = plan_path({0.3, -0.5}, {0.3, 0.6}, to_plan(boxes), area);
  EXPECT_EQ(r.status, PlanStatus::kDirect);
  EXPECT_TRUE(path_clear({0.3, -0.5}, r, boxes, {0.3, 0.6}, area));
  EXPECT_NEAR(r.length_m, 1.1, 1e-12);
}

TEST(Planner, ArmAcrossThePathAtSeveralAnglesIsGoneAround_SR05) {
  // Path along +y at x = 0.3; a forearm 0.45 m long, 4 cm radius, centred on the path at
  // y = 0.1, at 0..150 degrees to the x axis (90, along the path, would cover the target);
  // grown by the re-plan margin 0.25 m.
  const PlanArea area = cell_area();
  const V2 s(0.3, -0.6);
  const V2 t(0.3, 0.6);
  for (const int deg : {0, 30, 45, 60, 120, 135, 150}) {
    const Box2 b = arm_box({0.3, 0.1}, deg * std::numbers::pi / 180.0, 0.45, 0.04, 0.25);
    ASSERT_TRUE(inside(b, {0.3, 0.1}));
    const std::vector<Box2> boxes{b};
    const PlanResult r = plan_path(s, t, to_plan(boxes), area);
    ASSERT_EQ(r.status, PlanStatus::kPath) << deg << " deg";
    EXPECT_TRUE(path_clear(s, r, boxes, t, area)) << deg << " deg";
    const double grid = grid_length(s, t, boxes, area);
    ASSERT_GT(grid, 0.0) << deg << " deg: the oracle finds a way too";
    EXPECT_LE(r.length_m, grid + 0.03) << deg << " deg: not the shortest way around";
    EXPECT_GE(r.length_m, (t - s).norm());
  }
}

TEST(Planner, TwoArmsAcrossThePathAreGoneAroundAsOneUnion_SR05) {
  // Two forearms side by side across the path, their grown boxes overlapping: neither box's
  // corners alone give a clear two-leg path; the union is gone around.
  const PlanArea area = cell_area();
  const V2 s(0.3, -0.6);
  const V2 t(0.3, 0.6);
  const std::vector<Box2> boxes{arm_box({0.15, 0.0}, 0.0, 0.4, 0.04, 0.25), arm_box({0.55, 0.1}, 0.3, 0.4, 0.04, 0.25)};
  const PlanResult r = plan_path(s, t, to_plan(boxes), area);
  ASSERT_EQ(r.status, PlanStatus::kPath);
  EXPECT_TRUE(path_clear(s, r, boxes, t, area));
  EXPECT_GE(r.count, 3U) << "around a union takes more than one via point";
  const double grid = grid_length(s, t, boxes, area);
  ASSERT_GT(grid, 0.0);
  EXPECT_LE(r.length_m, grid + 0.03);
}

TEST(Planner, ArmNearTheTargetStillReachesIt_SR05) {
  const PlanArea area = cell_area();
  const V2 s(0.3, -0.6);
  const V2 t(0.3, 0.6);
  const Box2 b = arm_box({0.3, 0.35}, 0.0, 0.3, 0.04, 0.2);  // ends 0.01 m short of the target
  ASSERT_FALSE(inside(b, t));
  ASSERT_LT(t.y() - b.max_y, 0.02);
  const std::vector<Box2> boxes{b};
  const PlanResult r = plan_path(s, t, to_plan(boxes), area);
  ASSERT_EQ(r.status, PlanStatus::kPath);
  EXPECT_TRUE(path_clear(s, r, boxes, t, area));
}

TEST(Planner, TargetInsideABoxIsBlockedNotCircled_SR05) {
  const PlanArea area = cell_area();
  const Box2 b = arm_box({0.3, 0.55}, 0.0, 0.3, 0.04, 0.25);
  ASSERT_TRUE(inside(b, {0.3, 0.6}));
  const PlanResult r = plan_path({0.3, -0.6}, {0.3, 0.6}, to_plan({b}), area);
  EXPECT_EQ(r.status, PlanStatus::kTargetBlocked);
  EXPECT_EQ(r.count, 0U);
}

TEST(Planner, StartInsideABoxLeavesItAwayFromItsCentreFirst_SR05) {
  // The TCP is inside the arm's grown box (the deflection circled inside it): the first leg
  // leaves the box straight out through a side facing away from the box's centre.
  const PlanArea area = cell_area();
  const Box2 b = arm_box({0.3, 0.1}, 0.0, 0.5, 0.04, 0.25);
  const V2 s(0.25, -0.12);  // inside, below and left of the centre
  ASSERT_TRUE(inside(b, s));
  const V2 t(0.3, 0.6);
  const std::vector<Box2> boxes{b};
  const PlanResult r = plan_path(s, t, to_plan(boxes), area);
  ASSERT_EQ(r.status, PlanStatus::kPath);
  EXPECT_TRUE(path_clear(s, r, boxes, t, area, true));
  const V2 first = r.waypoints[0];
  EXPECT_FALSE(inside(b, first));
  const V2 away = s - V2(0.5 * (b.min_x + b.max_x), 0.5 * (b.min_y + b.max_y));
  EXPECT_GE((first - s).dot(away), 0.0) << "the exit crosses towards the arm";
  EXPECT_TRUE(std::abs(first.x() - s.x()) < 1e-9 || std::abs(first.y() - s.y()) < 1e-9) << "not straight out";
}

TEST(Planner, NoPathWithinReachIsReported_SR05) {
  // A wall of boxes from the keep-out around the base to beyond the reach disc: the target on
  // the far side cannot be reached within reach, so the supervisor must hold.
  const PlanArea area = cell_area();
  const std::vector<Box2> boxes{{-0.1, 0.1, 1.5, 0.3}, {-1.5, 0.1, 0.1, 0.3}};
  const V2 s(0.3, -0.6);
  const V2 t(0.3, 0.6);
  ASSERT_LT(grid_length(s, t, boxes, area), 0.0);
  const PlanResult r = plan_path(s, t, to_plan(boxes), area);
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  // The same wall inside a larger reach has a way around its end.
  PlanArea wide = area;
  wide.reach_max_m = 2.5;
  const PlanResult w = plan_path(s, t, to_plan(boxes), wide);
  ASSERT_EQ(w.status, PlanStatus::kPath);
  EXPECT_TRUE(path_clear(s, w, boxes, t, wide));
}

TEST(Planner, RandomScenesAgreeWithTheGridOracle_SR05) {
  // Property: whenever the grid oracle finds a way, the planner finds one that is clear and no
  // longer than the grid's (up to its discretisation); whenever the planner finds one, it is clear.
  const PlanArea area = cell_area();
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> pos(-1.0, 1.0);
  std::uniform_real_distribution<double> size(0.05, 0.5);
  std::uniform_int_distribution<int> count(1, static_cast<int>(kMaxPlanBoxes));
  int paths = 0;
  int agreed_none = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Box2> boxes;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) {
      const double cx = pos(rng);
      const double cy = pos(rng);
      const double hx = size(rng) / 2;
      const double hy = size(rng) / 2;
      boxes.push_back({cx - hx, cy - hy, cx + hx, cy + hy});
    }
    V2 s(pos(rng), pos(rng));
    V2 t(pos(rng), pos(rng));
    if ((s - area.base).norm() > 1.2 || (t - area.base).norm() > 1.2) continue;
    bool in = false;
    for (const Box2& b : boxes) in = in || inside(b, s, -0.01) || inside(b, t, -0.01);
    if (in || std::max(std::abs(s.x()), std::abs(s.y())) < 0.17 || std::max(std::abs(t.x()), std::abs(t.y())) < 0.17) {
      continue;  // start/target in a box or the keep-out: covered by the tests above
    }
    const PlanResult r = plan_path(s, t, to_plan(boxes), area);
    const double grid = grid_length(s, t, boxes, area);
    if (r.status == PlanStatus::kDirect || r.status == PlanStatus::kPath) {
      EXPECT_TRUE(path_clear(s, r, boxes, t, area)) << "trial " << trial;
      if (grid > 0.0) {
        EXPECT_LE(r.length_m, grid + 0.03) << "trial " << trial;
      }
      ++paths;
    } else {
      EXPECT_LT(grid, 0.0) << "trial " << trial << ": the grid found a way the planner did not";
      ++agreed_none;
    }
  }
  EXPECT_GT(paths, 20);
  std::printf("random scenes: %d with a path, %d without\n", paths, agreed_none);
}

TEST(Planner, NonFiniteInputIsNoPath_SR05) {
  const PlanArea area = cell_area();
  const PlanResult r = plan_path({std::nan(""), 0.0}, {0.3, 0.6}, PlanBoxes{}, area);
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
}
