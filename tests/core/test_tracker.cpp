// Person/joint tracking (SPEC §5): association, gating, lifetime, latency compensation, bad
// input (non-finite, dt <= 0, huge dt, capacity).
#include <cellguard/core/tracker.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// ---- restart after gated measurements (issue 9: a fast limb vs a still joint's noise) ----------

/// A head joint scripted by x(t), y(t) = 0, z = 1.6 at 30 Hz with Gaussian noise sigma per axis;
/// the rest of the body still and noise-free. Records each restart: moving or at rest, its speed.
struct Restart {
  std::int64_t stamp{0};
  JointEstimate e;      ///< at the restart
  JointEstimate ahead;  ///< predicted 100 ms on from the restart, before any later measurement
  double nis{0.0};      ///< the joint's innovation consistency then
};
template <class X>
std::vector<Restart> track_head(PersonTracker& t, X x_of, double sigma, int frames, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<Restart> out;
  for (int k = 0; k < frames; ++k) {
    const std::int64_t stamp = kSec + k * 33 * kMs;
    SkeletonFrame f = one_person(stamp, static_cast<std::uint64_t>(k + 1), 1.0, 0.0);
    Vec3& h = f.persons[0].joints[kHead].pos_m;
    h = {x_of(stamp) + n(rng), n(rng), 1.60 + n(rng)};
    if (t.ingest(f).reinitialised > 0) {
      out.push_back({stamp, t.estimate(0, JointId::kHead, stamp), t.estimate(0, JointId::kHead, stamp + 100 * kMs),
                     t.track(0).joints[kHead].nis});
    }
  }
  return out;
}

TEST(Tracker, AFastLimbRestartsAtTheSpeedItsGatedMeasurementsShow_SR03) {
  // A head still for 1 s, then moving +x at 2.5 m/s (a thrust faster than ISO 13855's 2.0 m/s and
  // than the filter's acceleration model expects), the skeleton path's noise (20 mm per axis = R).
  // The gate rejects the first frames of the thrust; the restart must start at the speed they
  // show. Oracle: the scripted truth (2.5 m/s along +x) and the physics of a three-point fit: the
  // velocity of three measurements over T = 66 ms has sigma sqrt(2) sigma_z / T per axis. Every
  // seed: one restart, moving, within 4 sigma on every axis; then the filter follows the thrust.
  TrackerParams p;
  const double v_true = 2.5;
  const double sigma_z = p.meas_sigma_m;
  const std::int64_t t_start = kSec + 30 * 33 * kMs + 10 * kMs;
  auto x_of = [&](std::int64_t stamp) {
    return 1.0 + (stamp > t_start ? v_true * static_cast<double>(stamp - t_start) * 1e-9 : 0.0);
  };
  const double sigma_v = std::sqrt(2.0) * sigma_z / 0.066;
  int gated_seeds = 0;
  int moving = 0;
  constexpr int kSeeds = 500;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    PersonTracker t = make_tracker(p);
    std::vector<Restart> during;
    for (const Restart& r : track_head(t, x_of, sigma_z, 45, static_cast<std::uint32_t>(seed))) {
      if (r.stamp > t_start) during.push_back(r);
    }
    if (during.empty()) continue;  // the filter followed the thrust without a rejection streak
    ++gated_seeds;
    const Restart& r = during.front();
    ASSERT_TRUE(r.e.valid);
    if (r.e.vel_mps.x == 0.0 && r.e.vel_mps.y == 0.0 && r.e.vel_mps.z == 0.0) continue;  // at rest: counted below
    ++moving;
    EXPECT_NEAR(r.e.vel_mps.x, v_true, 4.0 * sigma_v) << "seed " << seed;
    EXPECT_NEAR(r.e.vel_mps.y, 0.0, 4.0 * sigma_v) << "seed " << seed;
    EXPECT_NEAR(r.e.vel_mps.z, 0.0, 4.0 * sigma_v) << "seed " << seed;
    // It says how uncertain it is: the fit's sigma for the noise the joint has shown (R x NIS).
    EXPECT_NEAR(r.e.vel_sigma_mps, sigma_v * std::sqrt(std::max(1.0, r.nis)), 1e-9) << "seed " << seed;
    EXPECT_EQ(during.size(), 1U) << "seed " << seed << ": the restarted filter does not follow the thrust";
    // Predicted 100 ms on, the estimate is where the thrust is (a restart at rest lags 0.25 m
    // there): within 4 sigma of the fit carried forward.
    EXPECT_NEAR(r.ahead.pos_m.x, x_of(r.stamp + 100 * kMs), 4.0 * (sigma_z + 0.1 * sigma_v)) << "seed " << seed;
  }
  // A 2.5 m/s thrust against the 1.71 m/s significance threshold (4.03 sigma of 0.42 m/s, more
  // where NIS > 1 inflates R) is missed when the noise takes 0.8 m/s or more off it: measured
  // 354 of 375 gated seeds (94.4 %) restart moving; the rest restart at rest (the paper's start).
  std::printf("fast limb: %d of %d seeds gated, %d restarts moving\n", gated_seeds, kSeeds, moving);
  ASSERT_GE(gated_seeds, kSeeds / 2) << "the thrust is rarely gated: the test shows little";
  EXPECT_GE(moving, gated_seeds * 90 / 100) << moving << " of " << gated_seeds << " restarts moving";
}

TEST(Tracker, AMovingRestartCoversWhereTheLimbWasLastMeasured_SR03) {
  // The thrust of the test above, but the limb stops dead at the restart's frame. Until the next
  // accepted measurement the estimate runs ahead at the restart's velocity; SSM must still cover
  // the point where the limb is (its last measurement): Z_d's gated term >= the run-ahead.
  // Oracle: the scripted truth stops at the restart; measurement noise 4 sigma_z.
  TrackerParams p;
  const double sigma_z = p.meas_sigma_m;
  const std::int64_t t_start = kSec + 30 * 33 * kMs + 10 * kMs;
  int checked = 0;
  for (int seed = 1; seed <= 200; ++seed) {
    PersonTracker t = make_tracker(p);
    std::int64_t stop = -1;  // the restart's stamp, once it came
    auto x_of = [&](std::int64_t stamp) {
      const std::int64_t until = stop >= 0 ? std::min(stamp, stop) : stamp;
      return 1.0 + (until > t_start ? 2.5 * static_cast<double>(until - t_start) * 1e-9 : 0.0);
    };
    for (const Restart& r : track_head(t, x_of, sigma_z, 45, static_cast<std::uint32_t>(seed))) {
      if (r.stamp <= t_start || stop >= 0) continue;
      stop = r.stamp;
      if (r.e.vel_mps.x == 0.0) break;  // restarted at rest: nothing runs ahead
      const JointEstimate& a = r.ahead;  // 100 ms on, not measured since
      const double run_ahead = std::abs(a.pos_m.x - x_of(r.stamp));
      EXPECT_GT(run_ahead, 0.08) << seed;  // the case exists (0.13-0.3 m)
      EXPECT_LE(run_ahead, a.gated_offset_m + 4.0 * sigma_z) << "seed " << seed;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Tracker, AGatedMeasurementsOffsetIsFromThePredictionToNow_SR03) {
  // A hand moving sideways (+y) at 1 m/s, tracked, then thrust along +x at 2.5 m/s, first seen
  // 0.1 m on (a frame it was hidden in): two gated measurements that progress. Queried 50 ms after the second, SSM centres the joint at the
  // prediction to now; the gated term must reach the gated measurement from there (the filter's
  // sideways velocity carries the centre 5 cm on from the prediction to the gated time).
  // Noise-free, so the oracle is the geometry of the two points.
  TrackerParams p;
  PersonTracker t = make_tracker(p);
  const std::int64_t t_start = kSec + 30 * 33 * kMs + 10 * kMs;
  Vec3 last{};
  std::int64_t last_stamp = 0;
  int rejects = 0;
  for (int k = 0; k < 40 && rejects < 2; ++k) {
    const std::int64_t stamp = kSec + k * 33 * kMs;
    const double ts = static_cast<double>(stamp - kSec) * 1e-9;
    const double thrust = stamp > t_start ? 0.1 + 2.5 * static_cast<double>(stamp - t_start) * 1e-9 : 0.0;
    SkeletonFrame f = one_person(stamp, static_cast<std::uint64_t>(k + 1), 1.0, 0.0);
    f.persons[0].joints[kHead].pos_m = {1.0 + thrust, 1.0 * ts, 1.6};
    const IngestResult r = t.ingest(f);
    if (r.gated > 0) {
      ++rejects;
      last = f.persons[0].joints[kHead].pos_m;
      last_stamp = stamp;
    }
  }
  ASSERT_EQ(rejects, 2) << "the thrust was not gated twice: the test shows nothing";
  const JointEstimate e = t.estimate(0, JointId::kHead, last_stamp + 50 * kMs);
  ASSERT_TRUE(e.valid);
  const double to_gated = std::hypot(std::hypot(e.pos_m.x - last.x, e.pos_m.y - last.y), e.pos_m.z - last.z);
  EXPECT_GT(e.vel_mps.y, 0.5);  // the filter carries the sideways motion
  EXPECT_LE(to_gated, e.gated_offset_m + 1e-9) << "centre " << e.pos_m.x << ", " << e.pos_m.y;
}

TEST(Tracker, AStillJointWithTheDepthPathsNoiseRestartsAtRest_SR03) {
  // A person standing still, joints as noisy as the depth path's (~60 mm per axis, three times
  // the configured 20 mm), from the first frame (a new track: the innovations have not yet shown
  // the noise). The gate rejects some of the noise; a restart must not take a velocity from it
  // (a two-point difference of 60 mm noise over 33 ms is ~2.6 m/s per axis: it moved a still
  // person in scenario 22 and split its track). Oracle: the truth is still, so every restart
  // that comes out moving is false. 400 seeds x 10 s.
  TrackerParams p;
  for (const double sigma : {0.060, p.meas_sigma_m}) {
  constexpr int kSeeds = 1000;
  int restarts = 0;
  int false_moving = 0;
  double worst = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    PersonTracker t = make_tracker(p);
    const std::vector<Restart> rs =
        track_head(t, [](std::int64_t) { return 1.0; }, sigma, 300, static_cast<std::uint32_t>(1000 + seed));
    for (const Restart& r : rs) {
      ++restarts;
      const double v = std::hypot(r.e.vel_mps.x, r.e.vel_mps.y, r.e.vel_mps.z);
      if (v > 0.0) {
        ++false_moving;
        worst = std::max(worst, v);
      }
    }
  }
  std::printf("still joint, %.0f mm noise: %d restarts in %d x 10 s, %d moving (%.2f %%), worst %.2f m/s\n", sigma * 1e3,
              restarts, kSeeds, false_moving, 100.0 * false_moving / std::max(restarts, 1), worst);
  if (sigma > p.meas_sigma_m) {
    ASSERT_GT(restarts, 100) << "the noise was never gated three times in a row: the test shows nothing";
  }
  // Three noise points pass significance, straightness and the same direction together rarely:
  // at most 1 % of the restarts (measured 0; before the noise-shown rule 20.7 % at 60 mm).
  EXPECT_LE(false_moving * 100, restarts * 1) << sigma;
  }
}

TEST(Tracker, GatedMeasurementsThatShowNoSteadyMotionRestartAtRest) {
  // Each condition of the restart's motion test on its own, noise-free, R = (20 mm)^2; three
  // gated head positions after 1 s still at x = 1.0 (33 ms apart). Oracle: the geometry of the
  // three points against the written thresholds (chi2 16.27, 10 m/s).
  struct Case {
    const char* what;
    double x1, x2, x3;
    bool moving;
  };
  const Case cases[] = {
      {"a steady 2.5 m/s", 1.30, 1.3825, 1.465, true},
      {"a jump and standing (another person took the id): no speed", 1.50, 1.50, 1.50, false},
      {"a steady 0.9 m/s, not significant against 20 mm noise (1.71 m/s needed)", 1.30, 1.33, 1.36, false},
      {"not straight: the middle point 130 mm off the line", 1.30, 1.58, 1.60, false},
      {"straight within the noise but backwards first: no steady progress", 1.30, 1.28, 1.45, false},
      {"15 m/s: no motion of a person", 2.00, 2.50, 3.00, false},
  };
  for (const Case& c : cases) {
    TrackerParams p;
    PersonTracker t = make_tracker(p);
    for (int k = 0; k < 30; ++k) t.ingest(one_person(kSec + k * 33 * kMs, static_cast<std::uint64_t>(k + 1), 1.0, 0.0));
    const double xs[3] = {c.x1, c.x2, c.x3};
    IngestResult r;
    for (int i = 0; i < 3; ++i) {
      SkeletonFrame f = one_person(kSec + (30 + i) * 33 * kMs, static_cast<std::uint64_t>(31 + i), 1.0, 0.0);
      f.persons[0].joints[kHead].pos_m.x = xs[i];
      r = t.ingest(f);
      ASSERT_EQ(r.gated, 1U) << c.what << ", frame " << i;
    }
    ASSERT_EQ(r.reinitialised, 1U) << c.what;
    const JointEstimate e = t.estimate(0, JointId::kHead, kSec + 32 * 33 * kMs);
    EXPECT_DOUBLE_EQ(e.pos_m.x, c.x3) << c.what;
    if (c.moving) {
      EXPECT_NEAR(e.vel_mps.x, (c.x3 - c.x1) / 0.066, 1e-9) << c.what;
    } else {
      EXPECT_DOUBLE_EQ(e.vel_mps.x, 0.0) << c.what;
      // ... with the uncertainty of a joint's first measurement (the paper's P(0)).
      PersonTracker fresh = make_tracker(p);
      fresh.ingest(one_person(kSec, 1, 1.0, 0.0));
      EXPECT_DOUBLE_EQ(e.vel_sigma_mps, fresh.estimate(0, JointId::kHead, kSec).vel_sigma_mps) << c.what;
    }
  }
  // With fewer than three rejections before the restart there is no three-point fit: at rest.
  TrackerParams p2;
  p2.reinit_after_rejects = 2;
  PersonTracker t2 = make_tracker(p2);
  for (int k = 0; k < 30; ++k) t2.ingest(one_person(kSec + k * 33 * kMs, static_cast<std::uint64_t>(k + 1), 1.0, 0.0));
  for (int i = 0; i < 2; ++i) {
    SkeletonFrame f = one_person(kSec + (30 + i) * 33 * kMs, static_cast<std::uint64_t>(31 + i), 1.0, 0.0);
    f.persons[0].joints[kHead].pos_m.x = 1.30 + 0.0825 * i;
    t2.ingest(f);
  }
  EXPECT_DOUBLE_EQ(t2.estimate(0, JointId::kHead, kSec + 31 * 33 * kMs).vel_mps.x, 0.0);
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
