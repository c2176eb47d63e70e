// Person/joint tracking (SPEC §5): association, gating, lifetime, latency compensation, bad
// input (non-finite, dt <= 0, huge dt, capacity).
#include <cellguard/core/tracker.hpp>
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace {

using namespace cgtest;

PersonTracker make_tracker(TrackerParams p = {}) {
  PersonTracker t;
  t.configure(p, LimitParams{});
  return t;
}

SkeletonFrame one_person(std::int64_t stamp, std::uint64_t seq, double x, double y, std::uint32_t id = 0) {
  SkeletonFrame f = skeleton_frame(stamp, seq);
  f.count = 1;
  f.persons[0] = person_at(x, y, id);
  return f;
}

constexpr std::size_t kHead = static_cast<std::size_t>(JointId::kHead);

TEST(Tracker, FirstMeasurementInitialisesAtRest) {
  PersonTracker t = make_tracker();
  const IngestResult r = t.ingest(one_person(kSec, 1, 1.0, 0.5));
  EXPECT_EQ(r.measurements, 5U);
  EXPECT_EQ(t.active_count(), 1U);
  const JointEstimate e = t.estimate(0, JointId::kHead, kSec);
  ASSERT_TRUE(e.valid);
  EXPECT_DOUBLE_EQ(e.pos_m.x, 1.0);
  EXPECT_DOUBLE_EQ(e.pos_m.y, 0.5);
  EXPECT_DOUBLE_EQ(e.vel_mps.x, 0.0);  // paper eq. 10: S(0) = (x0, 0)
  EXPECT_FALSE(t.estimate(0, JointId::kHandLeft, kSec).valid);  // never measured
}

TEST(Tracker, LatencyCompensatedPredictionDoesNotChangeTheFilter) {
  PersonTracker t = make_tracker();
  // A person walking +x at 0.6 m/s, 30 Hz, noise-free: velocity converges.
  for (int k = 0; k < 90; ++k) {
    t.ingest(one_person(kSec + k * kSec / 30, static_cast<std::uint64_t>(k + 1), 0.6 * k / 30.0, 0.0));
  }
  const std::int64_t last = kSec + 89 * kSec / 30;
  const JointEstimate at_meas = t.estimate(0, JointId::kHead, last);
  ASSERT_TRUE(at_meas.valid);
  EXPECT_NEAR(at_meas.vel_mps.x, 0.6, 0.01);
  // 20 ms later (a 1 kHz tick between frames): x + v * dt, filter state untouched.
  const JointEstimate later = t.estimate(0, JointId::kHead, last + 20 * kMs);
  EXPECT_NEAR(later.pos_m.x, at_meas.pos_m.x + at_meas.vel_mps.x * 0.020, 1e-12);
  const JointEstimate again = t.estimate(0, JointId::kHead, last);
  EXPECT_DOUBLE_EQ(again.pos_m.x, at_meas.pos_m.x);
  EXPECT_GT(later.pos_sigma_m, at_meas.pos_sigma_m);  // uncertainty grows with the horizon
  // The horizon is capped (max_prediction_ns = 200 ms), joints expire after joint_timeout.
  const JointEstimate capped = t.estimate(0, JointId::kHead, last + 250 * kMs);
  ASSERT_TRUE(capped.valid);
  EXPECT_NEAR(capped.pos_m.x, at_meas.pos_m.x + at_meas.vel_mps.x * 0.200, 1e-9);
  EXPECT_FALSE(t.estimate(0, JointId::kHead, last + 301 * kMs).valid);
}

TEST(Tracker, InnovationGateRejectsOutlierAndCounts) {
  PersonTracker t = make_tracker();
  for (int k = 0; k < 30; ++k) t.ingest(one_person(kSec + k * 33 * kMs, static_cast<std::uint64_t>(k + 1), 1.0, 0.0));
  // One frame with the head 0.8 m off: gated (the rest of the body is consistent).
  SkeletonFrame f = one_person(kSec + 30 * 33 * kMs, 31, 1.0, 0.0);
  f.persons[0].joints[kHead].pos_m.x = 1.8;
  const IngestResult r = t.ingest(f);
  EXPECT_EQ(r.gated, 1U);
  EXPECT_EQ(r.measurements, 4U);
  EXPECT_NEAR(t.estimate(0, JointId::kHead, f.stamp_ns).pos_m.x, 1.0, 0.01);
}

TEST(Tracker, RepeatedRejectionsReinitialiseTheJoint) {
  TrackerParams p;
  p.reinit_after_rejects = 3;
  PersonTracker t = make_tracker(p);
  for (int k = 0; k < 30; ++k) t.ingest(one_person(kSec + k * 33 * kMs, static_cast<std::uint64_t>(k + 1), 1.0, 0.0));
  std::uint32_t gated = 0;
  std::uint32_t reinit = 0;
  for (int k = 30; k < 33; ++k) {
    SkeletonFrame f = one_person(kSec + k * 33 * kMs, static_cast<std::uint64_t>(k + 1), 1.0, 0.0);
    f.persons[0].joints[kHead].pos_m.x = 2.0;  // the head really is elsewhere now
    const IngestResult r = t.ingest(f);
    gated += r.gated;
    reinit += r.reinitialised;
  }
  EXPECT_EQ(gated, 3U);
  EXPECT_EQ(reinit, 1U);
  EXPECT_DOUBLE_EQ(t.estimate(0, JointId::kHead, kSec + 32 * 33 * kMs).pos_m.x, 2.0);
}

TEST(Tracker, AssociatesBySourceIdThenByDistance) {
  PersonTracker t = make_tracker();
  SkeletonFrame f = skeleton_frame(kSec, 1);
  f.count = 2;
  f.persons[0] = person_at(0.0, 0.0);
  f.persons[1] = person_at(2.0, 0.0);
  t.ingest(f);
  ASSERT_EQ(t.active_count(), 2U);
  const std::uint32_t id_a = t.track(0).track_id;
  // Next frame lists them in the other order, moved slightly: identities follow positions.
  SkeletonFrame g = skeleton_frame(kSec + 33 * kMs, 2);
  g.count = 2;
  g.persons[0] = person_at(2.02, 0.0);
  g.persons[1] = person_at(0.02, 0.0);
  t.ingest(g);
  EXPECT_EQ(t.active_count(), 2U);
  EXPECT_EQ(t.track(0).track_id, id_a);
  EXPECT_NEAR(t.estimate(0, JointId::kHead, g.stamp_ns).pos_m.x, 0.02, 0.01);
  // A person far from every track starts a new one.
  SkeletonFrame h = skeleton_frame(kSec + 66 * kMs, 3);
  h.count = 1;
  h.persons[0] = person_at(5.0, 5.0);
  t.ingest(h);
  EXPECT_EQ(t.active_count(), 3U);
  // With source ids, the id wins even when the positions swap (source knows better).
  PersonTracker u = make_tracker();
  SkeletonFrame a = skeleton_frame(kSec, 1);
  a.count = 1;
  a.persons[0] = person_at(0.0, 0.0, 7);
  u.ingest(a);
  SkeletonFrame b = skeleton_frame(kSec + 33 * kMs, 2);
  b.count = 1;
  b.persons[0] = person_at(0.05, 0.0, 7);
  u.ingest(b);
  EXPECT_EQ(u.active_count(), 1U);
}

TEST(Tracker, CapacityExceededIsCountedNotCrashed) {
  PersonTracker t = make_tracker();
  for (std::size_t i = 0; i < kMaxPersons; ++i) {
    SkeletonFrame f = skeleton_frame(kSec, i + 1);
    f.count = 1;
    f.persons[0] = person_at(static_cast<double>(i) * 3.0, 0.0);
    t.ingest(f);
  }
  EXPECT_EQ(t.active_count(), kMaxPersons);
  SkeletonFrame extra = one_person(kSec + kMs, 99, 50.0 / 10.0, 9.0);
  const IngestResult r = t.ingest(extra);
  EXPECT_EQ(r.capacity, 1U);
  EXPECT_EQ(t.active_count(), kMaxPersons);
  // A frame claiming more persons than the record holds is clamped and counted.
  SkeletonFrame liar = skeleton_frame(kSec + 2 * kMs, 100);
  liar.count = 9;
  EXPECT_EQ(t.ingest(liar).capacity, 9U - kMaxPersons);
}

TEST(Tracker, NonFiniteAndOldMeasurementsAreSkipped) {
  PersonTracker t = make_tracker();
  t.ingest(one_person(kSec, 1, 1.0, 0.0));
  SkeletonFrame f = one_person(kSec + 33 * kMs, 2, 1.0, 0.0);
  f.persons[0].joints[kHead].pos_m.y = std::numeric_limits<double>::quiet_NaN();
  const IngestResult r = t.ingest(f);
  EXPECT_EQ(r.invalid, 1U);
  EXPECT_TRUE(std::isfinite(t.estimate(0, JointId::kHead, f.stamp_ns).pos_m.y));
  // dt <= 0: the same or an older capture time is not a new measurement.
  const IngestResult old = t.ingest(one_person(kSec + 10 * kMs, 3, 1.1, 0.0));
  EXPECT_GT(old.stale, 0U);
  EXPECT_EQ(old.measurements, 0U);
  // Huge dt: the filter restarts from the measurement instead of extrapolating a stale velocity.
  TrackerParams p;
  p.track_timeout_ns = 10 * kSec;
  p.joint_timeout_ns = 10 * kSec;
  p.max_update_dt_s = 1.0;
  PersonTracker u = make_tracker(p);
  u.ingest(one_person(kSec, 1, 1.0, 0.0));
  const IngestResult gap = u.ingest(one_person(kSec + 5 * kSec, 2, 1.3, 0.0));
  EXPECT_EQ(gap.reinitialised, 5U);
  EXPECT_DOUBLE_EQ(u.estimate(0, JointId::kHead, 6 * kSec).vel_mps.x, 0.0);
}

TEST(Tracker, TracksExpireAfterTimeout) {
  PersonTracker t = make_tracker();
  t.ingest(one_person(kSec, 1, 1.0, 0.0));
  EXPECT_EQ(t.expiring(kSec + 500 * kMs), 0U);
  EXPECT_EQ(t.expiring(kSec + 501 * kMs), 1U);
  t.drop(t.expiring(kSec + 501 * kMs));
  EXPECT_EQ(t.active_count(), 0U);
  EXPECT_FALSE(t.estimate(0, JointId::kHead, kSec + 501 * kMs).valid);
  EXPECT_FALSE(t.estimate(kMaxPersons + 3, JointId::kHead, kSec).valid);  // out-of-range index
}

TEST(Tracker, LowConfidenceJointsAreNotMeasurements) {
  PersonTracker t = make_tracker();
  SkeletonFrame f = one_person(kSec, 1, 1.0, 0.0);
  for (auto& j : f.persons[0].joints) j.confidence = 0.05F;
  const IngestResult r = t.ingest(f);
  EXPECT_EQ(r.measurements, 0U);
  EXPECT_EQ(t.active_count(), 0U);  // nothing measurable: no empty track
}

}  // namespace
