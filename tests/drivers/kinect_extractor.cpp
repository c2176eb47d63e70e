// The depth pipeline (SkeletonExtractor) on synthetic frames: bad frames are flagged (SR-01:
// all-invalid, mis-sized, frozen), segmentation with and without a learnt background, body
// parts on a rendered person within a few centimetres, NaN calibration rejected, and no heap
// allocation per frame after init.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>

#include "cellguard/kinect/depth_renderer.hpp"
#include "cellguard/kinect/skeleton_extractor.hpp"
#include "kinect_test_util.hpp"

namespace ck = cellguard::kinect;
namespace core = cellguard::core;
namespace sim = cellguard::sim;
namespace ku = cellguard::test::kinect_util;

// Heap allocations counted while g_count is set (this test binary only). operator new and
// delete forward to malloc/free, a matched pair GCC cannot see through once inlined.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> g_count{false};
std::atomic<long> g_allocs{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_count.load(std::memory_order_relaxed)) {
    g_allocs.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

void fill(ck::DepthFrame& f, std::uint16_t raw) {
  f.width = ck::kDepthWidth;
  f.height = ck::kDepthHeight;
  f.oversize = false;
  f.format = ck::DepthFormat::kRaw11;
  std::fill(f.data(), f.data() + ck::kDepthPixels, raw);
}

struct Rendered {
  ck::KinectParams params = ku::cell_params();
  ck::DepthRenderer renderer;
  Rendered() { EXPECT_TRUE(renderer.init(params).ok()); }
  void render(const sim::Scene& s, std::uint64_t k, ck::DepthFrame& f) {
    f.width = ck::kDepthWidth;
    f.height = ck::kDepthHeight;
    f.oversize = false;
    f.format = ck::DepthFormat::kRaw11;
    f.seq = k + 1;
    f.stamp_ns = static_cast<std::int64_t>(k) * 33'333'333;
    renderer.render(s, k, f.data());
  }
};

const core::Joint& joint(const core::SkeletonFrame& r, std::size_t p, core::JointId id) {
  return r.persons[p].joints[static_cast<std::size_t>(id)];
}

}  // namespace

// SR-01: a frame that is all 2047 (covered lens, laser off) is flagged bad, not "no person".
TEST(SkeletonExtractor, Sr01AllInvalidDepthIsABadFrame) {
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(ku::cell_params()).ok());
  ck::DepthFrame f;
  fill(f, ck::kRawNoDepth);
  f.stamp_ns = 42;
  core::SkeletonFrame out;
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kInvalid);
  EXPECT_NE(out.flags & core::kSkeletonFrameBad, 0U);
  EXPECT_EQ(out.count, 0U);
  EXPECT_EQ(out.stamp_ns, 42);
  fill(f, 1090);  // codes beyond b: no depth either
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kInvalid);
}

TEST(SkeletonExtractor, Sr01MisSizedFramesAreBad) {
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(ku::cell_params()).ok());
  ck::DepthFrame f;
  fill(f, 800);
  core::SkeletonFrame out;
  f.width = 320;
  f.height = 240;
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kBadSize);
  EXPECT_NE(out.flags & core::kSkeletonFrameBad, 0U);
  f.width = 640;
  f.height = 480;
  f.oversize = true;  // a larger frame the source could not hold
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kBadSize);
  f.oversize = false;
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kOk);
}

TEST(SkeletonExtractor, Sr01FrozenContentIsFlagged) {
  Rendered r;
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(r.params).ok());
  ck::DepthFrame f;
  core::SkeletonFrame out;
  r.render(s, 0, f);
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kOk);
  EXPECT_EQ(out.count, 1U);
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kFrozen) << "the same bits again";
  EXPECT_NE(out.flags & core::kSkeletonFrozen, 0U);
  EXPECT_EQ(out.count, 0U) << "no persons from stale data";
  r.render(s, 1, f);  // new noise: a live sensor
  EXPECT_EQ(ex.process(f, out), ck::FrameVerdict::kOk);
  EXPECT_EQ(out.flags, 0U);
}

TEST(SkeletonExtractor, FindsTheBodyPartsOfARenderedPerson) {
  Rendered r;
  sim::Scene s;
  const ku::PersonTruth t = ku::add_person(s, 2.0, 0.1);
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(r.params).ok());
  ck::DepthFrame f;
  core::SkeletonFrame out;
  int checked = 0;
  for (std::uint64_t k = 0; k < 5; ++k) {  // five noise samples
    r.render(s, k, f);
    ASSERT_EQ(ex.process(f, out), ck::FrameVerdict::kOk);
    ASSERT_EQ(out.count, 1U) << "frame " << k << ": the floor is not a person";
    const auto& head = joint(out, 0, core::JointId::kHead);
    const auto& hl = joint(out, 0, core::JointId::kHandLeft);
    const auto& hr = joint(out, 0, core::JointId::kHandRight);
    ASSERT_TRUE(head.valid && hl.valid && hr.valid) << k;
    // Joints are surface points: within ~a radius of the part's centre.
    EXPECT_LT(ku::dist(head.pos_m, t.head), 0.15) << k;
    EXPECT_LT(ku::dist(hl.pos_m, t.hand_left), 0.10) << k;
    EXPECT_LT(ku::dist(hr.pos_m, t.hand_right), 0.10) << k;
    EXPECT_GT(head.confidence, 0.5F);
    for (const auto id : {core::JointId::kNeck, core::JointId::kTorso, core::JointId::kShoulderLeft,
                          core::JointId::kShoulderRight, core::JointId::kElbowLeft, core::JointId::kElbowRight}) {
      EXPECT_TRUE(joint(out, 0, id).valid) << static_cast<int>(id);
    }
    EXPECT_LT(ku::dist(joint(out, 0, core::JointId::kElbowLeft).pos_m, t.elbow_left), 0.15) << k;
    EXPECT_LT(ku::dist(joint(out, 0, core::JointId::kElbowRight).pos_m, t.elbow_right), 0.15) << k;
    // Pixel coordinates are the projection of the Kinect-frame point.
    EXPECT_GE(head.u_px, 0.0F);
    EXPECT_LT(head.u_px, 640.0F);
    for (const auto& j : out.persons[0].joints) {
      EXPECT_TRUE(!j.valid || (j.confidence >= 0.0F && j.confidence <= 1.0F));
    }
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(SkeletonExtractor, TwoPeopleAreTwoPersons) {
  Rendered r;
  sim::Scene s;
  const ku::PersonTruth a = ku::add_person(s, 2.2, 0.75, false);
  const ku::PersonTruth b = ku::add_person(s, 2.6, -0.75, false);
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(r.params).ok());
  ck::DepthFrame f;
  core::SkeletonFrame out;
  r.render(s, 0, f);
  ASSERT_EQ(ex.process(f, out), ck::FrameVerdict::kOk);
  ASSERT_EQ(out.count, 2U);
  int matched = 0;
  for (std::size_t p = 0; p < 2; ++p) {
    const auto& head = joint(out, p, core::JointId::kHead);
    ASSERT_TRUE(head.valid);
    matched += ku::dist(head.pos_m, a.head) < 0.15 || ku::dist(head.pos_m, b.head) < 0.15 ? 1 : 0;
  }
  EXPECT_EQ(matched, 2);
}

// The live-cell case: an empty cell with a crate is learnt first; afterwards only what stands
// in front of it is a candidate. A background that looks person-sized (the crate) is removed.
TEST(SkeletonExtractor, LearntBackgroundRemovesTheCell) {
  Rendered r;
  ck::KinectParams p = r.params;
  p.background.mode = ck::BackgroundMode::kLearn;
  p.background.learn_frames = 5;
  sim::Scene cell;
  cell.add(sim::Box{{3.0, -0.3, 0.0}, {3.4, 0.3, 1.6}, {}});  // person-sized crate
  ck::SkeletonExtractor with_bg;
  ck::SkeletonExtractor without_bg;
  ASSERT_TRUE(with_bg.init(p).ok());
  ASSERT_TRUE(without_bg.init(r.params).ok());
  ck::DepthFrame f;
  core::SkeletonFrame out;
  for (std::uint64_t k = 0; k < 5; ++k) {
    r.render(cell, k, f);
    EXPECT_TRUE(with_bg.learning());
    EXPECT_EQ(with_bg.process(f, out), ck::FrameVerdict::kLearning);
  }
  EXPECT_FALSE(with_bg.learning());
  r.render(cell, 10, f);
  EXPECT_EQ(with_bg.process(f, out), ck::FrameVerdict::kOk);
  EXPECT_EQ(out.count, 0U) << "the learnt cell holds nobody";
  EXPECT_EQ(without_bg.process(f, out), ck::FrameVerdict::kOk);
  EXPECT_EQ(out.count, 1U) << "without a background the crate passes the size checks";
  sim::Scene busy = cell;
  const ku::PersonTruth t = ku::add_person(busy, 2.0, 0.5);
  r.render(busy, 11, f);
  ASSERT_EQ(with_bg.process(f, out), ck::FrameVerdict::kOk);
  ASSERT_EQ(out.count, 1U);
  EXPECT_LT(ku::dist(joint(out, 0, core::JointId::kHead).pos_m, t.head), 0.15);
  with_bg.reset();
  EXPECT_TRUE(with_bg.learning());
}

// SR-09: NaN in the calibration is rejected at init, with the key.
TEST(SkeletonExtractor, Sr09NaNCalibrationIsRejected) {
  ck::KinectParams p = ku::cell_params();
  p.intrinsics.fx_px = std::numeric_limits<double>::quiet_NaN();
  ck::SkeletonExtractor ex;
  const auto s = ex.init(p);
  EXPECT_EQ(s.code, core::StatusCode::kNonFinite);
  EXPECT_STREQ(s.field, "kinect.intrinsics.fx_px");
  EXPECT_FALSE(ex.ready());
  p = ku::cell_params();
  p.extrinsics.world_from_kinect[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(ex.init(p).field, "kinect.extrinsics.world_from_kinect");
  // Used anyway: every frame is bad, nothing is reported.
  ck::DepthFrame f;
  fill(f, 800);
  core::SkeletonFrame out;
  ex.process(f, out);
  EXPECT_NE(out.flags & core::kSkeletonFrameBad, 0U);
  EXPECT_EQ(out.count, 0U);
}

TEST(SkeletonExtractor, WorldCoordinatesFollowTheExtrinsics) {
  Rendered r;
  sim::Scene s;
  const ku::PersonTruth t = ku::add_person(s, 2.0, 0.0);
  ck::DepthFrame f;
  r.render(s, 0, f);
  // Same frame, Kinect declared 0.5 m further along world y: every joint moves by +0.5 in y.
  ck::KinectParams shifted = r.params;
  shifted.extrinsics.world_from_kinect[7] = 0.5;
  ck::SkeletonExtractor a;
  ck::SkeletonExtractor b;
  ASSERT_TRUE(a.init(r.params).ok());
  ASSERT_TRUE(b.init(shifted).ok());
  core::SkeletonFrame ra;
  core::SkeletonFrame rb;
  a.process(f, ra);
  b.process(f, rb);
  ASSERT_EQ(ra.count, 1U);
  ASSERT_EQ(rb.count, 1U);
  const auto& ha = joint(ra, 0, core::JointId::kHead);
  const auto& hb = joint(rb, 0, core::JointId::kHead);
  EXPECT_NEAR(hb.pos_m.y - ha.pos_m.y, 0.5, 1e-9);
  EXPECT_NEAR(hb.pos_m.x, ha.pos_m.x, 1e-9);
  EXPECT_FLOAT_EQ(hb.u_px, ha.u_px);
  EXPECT_LT(ku::dist(ha.pos_m, t.head), 0.15);
}

// STYLE 8: after init, processing a frame allocates nothing (the benchmark reports the same).
TEST(SkeletonExtractor, NoHeapAllocationPerFrame) {
  Rendered r;
  sim::Scene s;
  ku::add_person(s, 2.0, 0.0);
  ku::add_person(s, 3.0, 1.0);
  ck::SkeletonExtractor ex;
  ASSERT_TRUE(ex.init(r.params).ok());
  ck::DepthFrame f;
  core::SkeletonFrame out;
  r.render(s, 0, f);
  ex.process(f, out);  // warm-up
  r.render(s, 1, f);
  // The counter itself works: one visible allocation is seen.
  g_allocs.store(0);
  g_count.store(true);
  int* probe = new int(1);
  g_count.store(false);
  delete probe;
  ASSERT_EQ(g_allocs.load(), 1);
  g_allocs.store(0);
  g_count.store(true);
  for (int i = 0; i < 3; ++i) {
    f.data()[i] ^= 1U;  // not frozen
    ex.process(f, out);
  }
  g_count.store(false);
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GE(out.count, 1U);
}
