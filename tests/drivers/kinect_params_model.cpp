// Kinect parameters (validate(): YAML key paths, SR-09) and the raw 11-bit <-> metres model
// (drivers/kinect README "Depth model").
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/params.hpp"

namespace ck = cellguard::kinect;
using cellguard::core::StatusCode;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST(KinectParams, DefaultsAreValid) {
  const auto s = ck::validate(ck::KinectParams{});
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.reason;
}

// SR-09: a NaN anywhere is rejected with the YAML key that holds it.
TEST(KinectParams, Sr09NonFiniteNamesTheKey) {
  struct Case {
    void (*poke)(ck::KinectParams&);
    const char* field;
  };
  const Case cases[] = {
      {[](ck::KinectParams& p) { p.intrinsics.fx_px = kNaN; }, "kinect.intrinsics.fx_px"},
      {[](ck::KinectParams& p) { p.intrinsics.cy_px = kNaN; }, "kinect.intrinsics.cy_px"},
      {[](ck::KinectParams& p) { p.extrinsics.world_from_kinect[5] = kNaN; }, "kinect.extrinsics.world_from_kinect"},
      {[](ck::KinectParams& p) { p.depth_model.a_m = kNaN; }, "kinect.depth_model.a_m"},
      {[](ck::KinectParams& p) { p.depth_model.b_raw = std::numeric_limits<double>::infinity(); },
       "kinect.depth_model.b_raw"},
      {[](ck::KinectParams& p) { p.background.margin_m = kNaN; }, "kinect.background.margin_m"},
      {[](ck::KinectParams& p) { p.segmentation.link_gap_m = kNaN; }, "kinect.segmentation.link_gap_m"},
      {[](ck::KinectParams& p) { p.skeleton.head_radius_m = kNaN; }, "kinect.skeleton.head_radius_m"},
      {[](ck::KinectParams& p) { p.synthetic.lateral_sigma_px = kNaN; }, "kinect.synthetic.lateral_sigma_px"},
      {[](ck::KinectParams& p) { p.health.min_valid_fraction = kNaN; }, "kinect.health.min_valid_fraction"},
  };
  for (const auto& c : cases) {
    ck::KinectParams p;
    c.poke(p);
    const auto s = ck::validate(p);
    EXPECT_EQ(s.code, StatusCode::kNonFinite) << c.field;
    EXPECT_STREQ(s.field, c.field);
  }
}

TEST(KinectParams, Sr09RangesAndConsistency) {
  ck::KinectParams p;
  p.intrinsics.width_px = 320;
  EXPECT_STREQ(ck::validate(p).field, "kinect.intrinsics.width_px");
  p = {};
  p.intrinsics.fx_px = -5.0;
  EXPECT_EQ(ck::validate(p).code, StatusCode::kOutOfRange);
  p = {};
  p.depth_model.max_depth_m = 0.3;  // below min_depth_m
  EXPECT_STREQ(ck::validate(p).field, "kinect.depth_model.max_depth_m");
  p = {};
  p.extrinsics.world_from_kinect[0] = 2.0;  // not a rotation
  EXPECT_EQ(ck::validate(p).code, StatusCode::kInconsistent);
  p = {};
  // A reflection (det -1) is orthonormal but not a pose.
  p.extrinsics.world_from_kinect = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
  EXPECT_STREQ(ck::validate(p).reason, "rotation block must have determinant +1 (no reflection)");
  p = {};
  p.extrinsics.world_from_kinect[15] = 0.5;
  EXPECT_STREQ(ck::validate(p).reason, "bottom row must be 0 0 0 1");
  p = {};
  p.source.kind = ck::SourceKind::kFakenect;  // no dump named
  EXPECT_STREQ(ck::validate(p).field, "kinect.source.fakenect_dump");
  p = {};
  p.source.restart_timeout_ns = p.source.stall_timeout_ns - 1;
  EXPECT_STREQ(ck::validate(p).field, "kinect.source.restart_timeout_ms");
  p = {};
  p.segmentation.stride_px = 0;
  EXPECT_STREQ(ck::validate(p).field, "kinect.segmentation.stride_px");
  p = {};
  p.segmentation.crop_enabled = true;
  p.segmentation.crop_min_m = {1.0, 0.0, 0.0};
  p.segmentation.crop_max_m = {0.5, 1.0, 1.0};
  EXPECT_STREQ(ck::validate(p).field, "kinect.segmentation.crop_max_m");
}

TEST(KinectParams, EnumNamesRoundTrip) {
  for (const auto k : {ck::SourceKind::kFreenect, ck::SourceKind::kFakenect, ck::SourceKind::kShm,
                       ck::SourceKind::kSynthetic}) {
    ck::SourceKind back = ck::SourceKind::kShm;
    ASSERT_TRUE(ck::parse_source_kind(ck::to_string(k), back));
    EXPECT_EQ(back, k);
  }
  ck::SourceKind unchanged = ck::SourceKind::kShm;
  EXPECT_FALSE(ck::parse_source_kind("kinect2", unchanged));
  EXPECT_EQ(unchanged, ck::SourceKind::kShm);
  ck::BackgroundMode m = ck::BackgroundMode::kNone;
  ASSERT_TRUE(ck::parse_background_mode("learn", m));
  EXPECT_EQ(m, ck::BackgroundMode::kLearn);
  EXPECT_FALSE(ck::parse_background_mode("auto", m));
}

// The closed form reproduces libfreenect's freenect_raw_to_mm() (registration.c) with the
// default zero-plane constants: ref distance 120 cm, pixel 0.1042 mm, emitter 7.5 cm, shift 200.
TEST(DepthModel, MatchesLibfreenectConstants) {
  ck::DepthModel m;
  ASSERT_TRUE(m.init(ck::DepthModelParams{}).ok());
  for (int raw = 300; raw <= 1050; raw += 25) {
    const double fixed_ref_x = (raw - 4.0 * 200.0) / 4.0 - 0.375;  // continuous (no int division)
    const double metric = fixed_ref_x * 0.1042;
    const double mm = 10.0 * (metric * 120.0 / (7.5 - metric) + 120.0);
    EXPECT_NEAR(m.model_m(raw) * 1000.0, mm, 0.01 * mm / 100.0 + 0.5) << raw;
  }
  // KINECT-FACTS.md's worked example: 1200 mm <-> raw ~ 801.5.
  EXPECT_NEAR(m.model_m(801.5), 1.2, 0.002);
  EXPECT_TRUE(m.m_to_raw(1.2) == 801 || m.m_to_raw(1.2) == 802);
}

TEST(DepthModel, RoundTripWithinOneStep) {
  ck::DepthModel m;
  ASSERT_TRUE(m.init(ck::DepthModelParams{}).ok());
  for (std::uint16_t mm = 500; mm <= 4500; mm += 7) {
    const std::uint16_t raw = m.mm_to_raw(mm);
    ASSERT_NE(raw, ck::kRawNoDepth) << mm;
    const double back = m.raw_to_m(raw);
    const double z = mm / 1000.0;
    EXPECT_NEAR(back, z, 0.5 * m.step_m(z) * 1.05 + 1e-6) << mm;
  }
}

TEST(DepthModel, InvalidCodesAndDepths) {
  ck::DepthModel m;
  ASSERT_TRUE(m.init(ck::DepthModelParams{}).ok());
  EXPECT_EQ(m.raw_to_m(ck::kRawNoDepth), 0.0F);
  EXPECT_EQ(m.raw_to_m(1090), 0.0F);   // >= b: behind infinity
  EXPECT_EQ(m.raw_to_m(4000), 0.0F);   // not an 11-bit code
  EXPECT_EQ(m.raw_to_m(0), 0.0F);      // 0.317 m: nearer than min_depth_m
  EXPECT_EQ(m.mm_to_raw(0), ck::kRawNoDepth);
  EXPECT_EQ(m.mm_to_raw(200), ck::kRawNoDepth);  // nearer than raw 0 can express
  EXPECT_EQ(m.m_to_raw(std::numeric_limits<double>::quiet_NaN()), ck::kRawNoDepth);
  EXPECT_EQ(m.m_to_raw(-1.0), ck::kRawNoDepth);
  // Far but expressible: code < b, kept by the inverse even beyond max_depth_m.
  EXPECT_LT(m.m_to_raw(20.0), 1090);
}

TEST(DepthModel, RejectsBadParameters) {
  ck::DepthModel m;
  ck::DepthModelParams p;
  p.a_m = kNaN;
  const auto s = m.init(p);
  EXPECT_EQ(s.code, StatusCode::kNonFinite);
  EXPECT_STREQ(s.field, "kinect.depth_model.a_m");
  EXPECT_FALSE(m.ready());
}
