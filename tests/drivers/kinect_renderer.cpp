// Synthetic Kinect depth (DepthRenderer, used by the HIL): exact geometry without noise,
// noise statistics as configured (Nguyen et al. 2012 axial model + 11-bit quantisation),
// projector shadows, drop-outs, determinism, and bad primitives ignored without a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "cellguard/kinect/depth_renderer.hpp"
#include "kinect_test_util.hpp"

namespace ck = cellguard::kinect;
namespace sim = cellguard::sim;
namespace ku = cellguard::test::kinect_util;

namespace {

constexpr int kW = 640;

ck::KinectParams quiet_params() {
  ck::KinectParams p = ku::cell_params();
  p.synthetic.axial_sigma_a_m = 0.0;
  p.synthetic.axial_sigma_b_per_m = 0.0;
  p.synthetic.lateral_sigma_px = 0.0;
  p.synthetic.dropout_fraction = 0.0;
  p.synthetic.edge_dropout_fraction = 0.0;
  p.synthetic.projector_shadow = false;
  p.synthetic.render_floor = false;
  return p;
}

// A wall (thin box) across the whole view at distance x_m.
sim::Scene wall(double x_m) {
  sim::Scene s;
  s.add(sim::Box{{x_m, -10.0, -10.0}, {x_m + 0.1, 10.0, 10.0}, {}});
  return s;
}

}  // namespace

TEST(DepthRenderer, NoiseFreeGeometryIsExact) {
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(quiet_params()).ok());
  std::vector<float> z(ck::kDepthPixels);
  // A plane perpendicular to the optical axis: depth 2.5 m at every pixel.
  sim::Scene s = wall(2.5);
  r.render_true(s, z.data());
  for (const std::size_t i : {std::size_t{0}, std::size_t{1000}, std::size_t{240 * kW + 320}, ck::kDepthPixels - 1}) {
    EXPECT_NEAR(z[i], 2.5F, 1e-4F) << i;
  }
  // A sphere on the optical axis (Kinect at z 1.3): nearest point at distance d - r.
  sim::Scene b;
  b.add(sim::Sphere{{2.0, 0.0, 1.3}, 0.2, {}});
  r.render_true(b, z.data());
  const int cu = static_cast<int>(std::lround(339.5));
  const int cv = static_cast<int>(std::lround(242.7));
  EXPECT_NEAR(z[static_cast<std::size_t>(cv * kW + cu)], 1.8F, 0.002F);
  EXPECT_EQ(z[0], 0.0F) << "nothing hit: no depth";
  // The floor seen from 1.3 m: depth along the axis for the bottom row.
  ck::KinectParams with_floor = quiet_params();
  with_floor.synthetic.render_floor = true;
  ASSERT_TRUE(r.init(with_floor).ok());
  sim::Scene floor;
  r.render_true(floor, z.data());
  const double yn = (479.0 - 242.7) / 591.04;  // the bottom row's ray slope
  EXPECT_NEAR(z[static_cast<std::size_t>(479 * kW + 320)], 1.3 / yn, 0.01);
}

TEST(DepthRenderer, QuantisedThroughTheDepthModel) {
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(quiet_params()).ok());
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  r.render(wall(2.0), 0, raw.data());
  const std::uint16_t want = r.depth_model().m_to_raw(2.0);
  EXPECT_EQ(raw[240 * kW + 320], want);
  EXPECT_NEAR(r.depth_model().raw_to_m(want), 2.0, r.depth_model().step_m(2.0));
  // Beyond max_depth_m: no depth.
  r.render(wall(7.0), 0, raw.data());
  EXPECT_EQ(raw[240 * kW + 320], ck::kRawNoDepth);
}

TEST(DepthRenderer, AxialNoiseHasTheConfiguredSpread) {
  ck::KinectParams p = quiet_params();
  p.synthetic.axial_sigma_a_m = 0.0012;
  p.synthetic.axial_sigma_b_per_m = 0.0019;
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(p).ok());
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  const double z0 = 2.5;
  r.render(wall(z0), 3, raw.data());
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < raw.size(); i += 7) {
    if (raw[i] == ck::kRawNoDepth) {
      continue;
    }
    const double e = static_cast<double>(r.depth_model().raw_to_m(raw[i])) - z0;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  ASSERT_GT(n, 30000);
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  const double sigma = 0.0012 + 0.0019 * (z0 - 0.4) * (z0 - 0.4);  // 9.6 mm
  const double step = r.depth_model().step_m(z0);                  // ~18 mm
  const double expect = std::sqrt(sigma * sigma + step * step / 12.0);
  EXPECT_NEAR(sd, expect, 0.2 * expect) << "sd " << sd << " expected " << expect;
  EXPECT_LT(std::fabs(mean), 0.3 * step);
}

TEST(DepthRenderer, ProjectorShadowAndDropOuts) {
  ck::KinectParams p = quiet_params();
  p.synthetic.projector_shadow = true;
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(p).ok());
  // A post in front of a wall: the projector (at +x) leaves a shadow on the wall at one side.
  sim::Scene s = wall(3.0);
  s.add(sim::Box{{1.5, -0.1, -5.0}, {1.6, 0.1, 5.0}, {}});
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  r.render(s, 0, raw.data());
  const std::size_t row = 240 * kW;
  int holes = 0;
  for (int u = 0; u < kW; ++u) {
    holes += raw[row + static_cast<std::size_t>(u)] == ck::kRawNoDepth ? 1 : 0;
  }
  // Shadow width on the wall: f b (1/z_post - 1/z_wall) = 594 * 0.075 * (1/1.5 - 1/3) px.
  const double width = 594.21 * 0.075 * (1.0 / 1.5 - 1.0 / 3.0);
  EXPECT_NEAR(holes, width, 3.0);
  // Random drop-outs at the configured rate.
  p.synthetic.projector_shadow = false;
  p.synthetic.dropout_fraction = 0.05;
  ck::DepthRenderer d;
  ASSERT_TRUE(d.init(p).ok());
  d.render(wall(2.0), 0, raw.data());
  std::size_t none = 0;
  for (const auto v : raw) {
    none += v == ck::kRawNoDepth ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(none) / static_cast<double>(raw.size()), 0.05, 0.005);
}

TEST(DepthRenderer, DeterministicPerFrameIndex) {
  ck::DepthRenderer a;
  ck::DepthRenderer b;
  ASSERT_TRUE(a.init(ku::cell_params()).ok());
  ASSERT_TRUE(b.init(ku::cell_params()).ok());
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  std::vector<std::uint16_t> f1(ck::kDepthPixels);
  std::vector<std::uint16_t> f2(ck::kDepthPixels);
  a.render(s, 7, f1.data());
  b.render(s, 7, f2.data());
  EXPECT_EQ(std::memcmp(f1.data(), f2.data(), ck::kDepthFrameBytes), 0);
  b.render(s, 8, f2.data());
  EXPECT_NE(std::memcmp(f1.data(), f2.data(), ck::kDepthFrameBytes), 0) << "noise changes frame to frame";
}

TEST(DepthRenderer, BadPrimitivesAreSkipped) {
  ck::DepthRenderer r;
  ASSERT_TRUE(r.init(quiet_params()).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  sim::Scene s;
  s.add(sim::Sphere{{nan, 0.0, 1.0}, 0.2, {}});
  s.add(sim::Capsule{{2.0, 0.0, 1.0}, {2.0, 0.0, 2.0}, -1.0, {}});
  s.add(sim::Box{{3.0, 0.0, 0.0}, {2.0, 1.0, 1.0}, {}});  // min > max
  s.add(sim::Cylinder{{2.0, 0.0, 0.0}, 0.2, nan, {}});
  s.add(sim::Sphere{{-1.0, 0.0, 1.3}, 0.5, {}});  // behind the Kinect
  std::vector<float> z(ck::kDepthPixels);
  r.render_true(s, z.data());
  for (const float v : z) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_EQ(v, 0.0F);
  }
  // Uninitialised renderer: all no-depth, no crash.
  ck::DepthRenderer idle;
  std::vector<std::uint16_t> raw(ck::kDepthPixels, 5);
  idle.render(s, 0, raw.data());
  EXPECT_EQ(raw[12345], ck::kRawNoDepth);
}
