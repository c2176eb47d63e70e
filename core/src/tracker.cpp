#include "cellguard/core/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cellguard/core/time.hpp"

namespace cellguard::core {

namespace {
constexpr double kNsToS = 1e-9;

double axis_of(const Vec3& v, std::size_t i) noexcept { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }

/// Weight of the newest normalised innovation in the running mean (about 16 measurements,
/// half a second at 30 Hz): long enough to average, short enough to follow a change of source.
constexpr double kNisWeight = 1.0 / 16.0;

constexpr std::size_t kHead = static_cast<std::size_t>(JointId::kHead);

/// The slow trigger filter speaks of a sustained motion only after this long since its
/// (re-)initialisation (its first velocities are differences of a few noisy positions).
constexpr std::int64_t kSlowWarmupNs = 500'000'000;

/// The innovations have shown a joint's real noise (nis) after about as many measurements as the
/// running mean averages (1 / kNisWeight): before that a noisier source than R looks like motion.
constexpr std::uint32_t kNoiseShownAfter = 16;

/// Gated measurements (issue 9). The gate cannot tell a fast limb from an outlier, and the
/// restart comes only at the reinit_after_rejects-th: ~100 ms in which the filter holds a fast
/// limb where it was. Which it is depends on the source: on a joint whose measurements the gate
/// has passed (its recent rejected fraction below kTrustedRejectRate, i.e. no rejection in about
/// the last 0.6 s at 30 Hz; the gate's own false rate is 0.1 %), a gated measurement is most
/// likely a motion the filter's model did not expect, so SSM must assume the joint is there. On a
/// joint whose source keeps producing outliers (the depth extractor's single-frame joint jumps of
/// ~0.25 m, several per second in scenario 22), a single one is not evidence of motion; a second
/// one that progresses is: the same way (within ~37 degrees) and farther than the first by more
/// than the noise of two measurements (sqrt(2R)). A joint put elsewhere for two frames sits at the
/// same offset: not a motion.
constexpr double kTrustedRejectRate = 0.02;

/// Restart after gated measurements (issue 9): the velocity three consecutive gated measurements
/// z1, z2, z3 (times t1 < t2 < t3) show, or nothing when they show no motion a filter may start
/// from. A fast limb leaves the white-acceleration gate within a frame or two, and a restart at
/// rest then lags it by ~200 ms; but a still joint of a noisy source is gated too, and a velocity
/// taken from its noise moves a still person (the depth path: ~60 mm joint noise, ~2 m/s between
/// two frames). The physics separates them: a real motion over 2-3 frames (67-100 ms) is a
/// straight, steady progress (a hand cannot reverse within it), noise is not. So the velocity is
/// the three points' fit over the span T = t3 - t1, v = (z3 - z1) / T (per axis variance 2R / T²,
/// half a two-point difference's sigma at equal spacing), with R the noise the joint's innovations
/// have shown (R x max(1, NIS): the depth path's real noise, not the configured 20 mm), and it is
/// taken only when
///  - it is significant: |v|² T² / 2R > gate_chi2 (the same 3-axis chi² level at which the gate
///    calls a measurement an outlier: a still joint passes this by noise at p = 1 - 0.999),
///  - the middle point lies on the line: |z2 - ((1-l) z1 + l z3)|² / ((1 + (1-l)² + l²) R) <=
///    gate_chi2, l = (t2 - t1) / T (a steady motion; three scattered noise points fail it),
///  - both steps go the same way as v ((z2 - z1).v > 0, (z3 - z2).v > 0: no reversal),
///  - and |v| <= limits.max_input_speed_mps (a motion a person can make).
/// Otherwise the restart is at rest, as the paper starts a joint. So is a joint whose noise the
/// innovations have not shown yet (fewer than kNoiseShownAfter accepted measurements, ~0.5 s at
/// 30 Hz): a new track of the depth path has nis ~1 while its noise is ~9 R, and 60 mm noise
/// passes the three tests above as 20 mm motion in ~20 % of its restarts (test
/// AStillJointWithTheDepthPathsNoiseRestartsAtRest_SR03); a joint that new has no rest to leave.
struct GatedMotion {
  bool moving{false};
  Eigen::Vector3d v{Eigen::Vector3d::Zero()};
  double span_s{0.0};
};
GatedMotion gated_motion(const Vec3& z1, std::int64_t t1, const Vec3& z2, std::int64_t t2, const Vec3& z3, std::int64_t t3,
                         double r_m2, double chi2, double v_max) noexcept {
  GatedMotion g;
  const double t12 = static_cast<double>(sat_sub_ns(t2, t1)) * kNsToS;
  const double t23 = static_cast<double>(sat_sub_ns(t3, t2)) * kNsToS;
  if (!(t12 > 0.0) || !(t23 > 0.0) || !(r_m2 > 0.0)) {
    return g;
  }
  const double span = t12 + t23;
  const Eigen::Vector3d a = to_eigen(z1);
  const Eigen::Vector3d b = to_eigen(z2);
  const Eigen::Vector3d c = to_eigen(z3);
  const Eigen::Vector3d v = (c - a) / span;
  if (!is_finite(v) || !(v.norm() <= v_max)) {
    return g;
  }
  const bool significant = v.squaredNorm() * span * span / (2.0 * r_m2) > chi2;
  const double l = t12 / span;
  const Eigen::Vector3d mid = b - ((1.0 - l) * a + l * c);
  const bool straight = mid.squaredNorm() / ((1.0 + (1.0 - l) * (1.0 - l) + l * l) * r_m2) <= chi2;
  const bool onward = (b - a).dot(v) > 0.0 && (c - b).dot(v) > 0.0;
  if (significant && straight && onward) {
    g = {true, v, span};
  }
  return g;
}
}  // namespace

void PersonTracker::configure(const TrackerParams& p, const LimitParams& limits) noexcept {
  p_ = p;
  slow_p_ = p;
  slow_p_.noise_model = ProcessNoiseModel::kWhiteAcceleration;
  slow_p_.sigma_accel_mps2 = p.trigger_sigma_accel_mps2;
  limits_ = limits;
  r_m2_ = p.meas_sigma_m * p.meas_sigma_m;
  reset();
}

void PersonTracker::reset() noexcept {
  tracks_ = {};
  next_track_id_ = 1;
}

std::size_t PersonTracker::active_count() const noexcept {
  return static_cast<std::size_t>(std::count_if(tracks_.begin(), tracks_.end(), [](const PersonTrack& t) { return t.active; }));
}

bool PersonTracker::joint_measurement_ok(const Joint& j) const noexcept {
  if (j.valid == 0 || !(j.confidence >= static_cast<float>(p_.min_confidence))) {
    return false;
  }
  return is_finite(j.pos_m) && std::abs(j.pos_m.x) <= limits_.max_position_m &&
         std::abs(j.pos_m.y) <= limits_.max_position_m && std::abs(j.pos_m.z) <= limits_.max_position_m;
}

void PersonTracker::init_joint(JointTrack& jt, const Vec3& z, std::int64_t stamp_ns) noexcept {
  for (std::size_t i = 0; i < 3; ++i) {
    jt.axis[i] = axis_init(axis_of(z, i), p_);
    jt.slow[i] = jt.axis[i];
  }
  if (!jt.active) {
    jt.nis = 1.0;  // a new joint: noise as configured; a re-initialised one keeps what its innovations showed
    jt.nis_slow = 1.0;
    jt.accepted = 0;
  }
  jt.last_update_ns = stamp_ns;
  jt.init_ns = stamp_ns;
  jt.consecutive_rejects = 0;
  jt.active = true;
}

void PersonTracker::reinit_after_gating(JointTrack& jt, const Vec3& z, std::int64_t stamp_ns) noexcept {
  // Restart after gated measurements: see gated_motion(). Only with two stored rejections before
  // this one (reinit_after_rejects >= 3); the noise the joint has shown is read before the restart.
  const double r_eff = r_m2_ * std::max(1.0, jt.nis);
  const GatedMotion g = jt.consecutive_rejects >= 3 && jt.accepted >= kNoiseShownAfter
                            ? gated_motion(jt.reject_pos_m[0], jt.reject_ns[0], jt.reject_pos_m[1], jt.reject_ns[1], z,
                                           stamp_ns, r_eff, p_.gate_chi2, limits_.max_input_speed_mps)
                            : GatedMotion{};
  init_joint(jt, z, stamp_ns);
  if (!g.moving) {
    return;
  }
  // x = z3, v = (z3 - z1) / T: P = [[R, R/T], [R/T, 2R/T²]] per axis (R the shown noise). The
  // slow (head trigger) filter keeps the paper's start: it speaks only after its warm-up.
  for (std::size_t i = 0; i < 3; ++i) {
    AxisState& s = jt.axis[i];
    s.v = g.v[static_cast<Eigen::Index>(i)];
    s.p00 = r_eff;
    s.p01 = r_eff / g.span_s;
    s.p11 = 2.0 * r_eff / (g.span_s * g.span_s);
  }
}

double PersonTracker::association_cost(const PersonTrack& t, const Person& p, std::int64_t stamp_ns) const noexcept {
  double sum = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    const JointTrack& jt = t.joints[j];
    if (!jt.active || !joint_measurement_ok(p.joints[j])) {
      continue;
    }
    const double dt = std::clamp(static_cast<double>(sat_sub_ns(stamp_ns, jt.last_update_ns)) * kNsToS, 0.0, p_.max_update_dt_s);
    double d2 = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const double pred = jt.axis[i].x + dt * jt.axis[i].v;
      const double e = axis_of(p.joints[j].pos_m, i) - pred;
      d2 += e * e;
    }
    sum += std::sqrt(d2);
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
}

void PersonTracker::update_person(PersonTrack& t, const Person& p, std::int64_t stamp_ns, IngestResult& r) noexcept {
  bool touched = false;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    const Joint& m = p.joints[j];
    if (m.valid == 0) {
      continue;
    }
    if (!joint_measurement_ok(m)) {
      if (!is_finite(m.pos_m)) {
        ++r.invalid;
      }
      continue;
    }
    JointTrack& jt = t.joints[j];
    if (!jt.active) {
      init_joint(jt, m.pos_m, stamp_ns);
      ++r.measurements;
      touched = true;
      continue;
    }
    const double dt = static_cast<double>(sat_sub_ns(stamp_ns, jt.last_update_ns)) * kNsToS;
    if (!(dt > 0.0)) {
      ++r.stale;  // not newer than what the filter already holds
      continue;
    }
    if (dt > p_.max_update_dt_s) {
      init_joint(jt, m.pos_m, stamp_ns);
      ++r.reinitialised;
      touched = true;
      continue;
    }
    std::array<AxisState, 3> pred{};
    double d2 = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      pred[i] = axis_predict(jt.axis[i], dt, p_);
      const Innovation inn = axis_innovation(pred[i], axis_of(m.pos_m, i), r_m2_);
      d2 += inn.nu * inn.nu / inn.s;
    }
    // The gate allows for a source noisier than R, as its innovations have shown (NIS): an
    // outlier is judged against the noise the joint really has, or a noisy source would be
    // re-initialised over and over.
    if (!(d2 / std::max(1.0, jt.nis) <= p_.gate_chi2)) {
      ++r.gated;
      if (jt.consecutive_rejects == 0) {
        jt.reject_rate_before = jt.reject_rate;
      }
      jt.reject_rate += kNisWeight * (1.0 - jt.reject_rate);
      if (++jt.consecutive_rejects >= p_.reinit_after_rejects) {
        // The joint really moved (a fast limb is not an outlier) or a new person: restart, moving
        // when the gated measurements show a real motion, else at rest.
        reinit_after_gating(jt, m.pos_m, stamp_ns);
        ++r.reinitialised;
        touched = true;
      } else {
        jt.reject_excess = std::max(0.0, 1.0 - std::sqrt(p_.gate_chi2 * std::max(1.0, jt.nis) / d2));
        jt.reject_pos_m[0] = jt.reject_pos_m[1];
        jt.reject_ns[0] = jt.reject_ns[1];
        jt.reject_pos_m[1] = m.pos_m;
        jt.reject_ns[1] = stamp_ns;
      }
      continue;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      jt.axis[i] = axis_update(pred[i], axis_of(m.pos_m, i), r_m2_);
    }
    jt.nis += kNisWeight * (d2 / 3.0 - jt.nis);
    jt.reject_rate -= kNisWeight * jt.reject_rate;
    if (j == kHead) {
      double d2_slow = 0.0;
      for (std::size_t i = 0; i < 3; ++i) {
        const AxisState ps = axis_predict(jt.slow[i], dt, slow_p_);
        const Innovation inn = axis_innovation(ps, axis_of(m.pos_m, i), r_m2_);
        d2_slow += inn.nu * inn.nu / inn.s;
        jt.slow[i] = axis_update(ps, axis_of(m.pos_m, i), r_m2_);
      }
      jt.nis_slow += kNisWeight * (d2_slow / 3.0 - jt.nis_slow);
    }
    jt.last_update_ns = stamp_ns;
    jt.consecutive_rejects = 0;
    jt.accepted += jt.accepted < kNoiseShownAfter ? 1U : 0U;
    ++r.measurements;
    touched = true;
  }
  if (touched) {
    t.last_update_ns = std::max(t.last_update_ns, stamp_ns);
  }
  t.source_id = p.id;
}

IngestResult PersonTracker::ingest(const SkeletonFrame& frame) noexcept {
  IngestResult r;
  const std::size_t n = std::min<std::size_t>(frame.count, kMaxPersons);
  if (frame.count > kMaxPersons) {
    r.capacity += frame.count - static_cast<std::uint32_t>(kMaxPersons);
  }
  std::array<bool, kMaxPersons> assigned{};
  for (std::size_t i = 0; i < n; ++i) {
    const Person& person = frame.persons[i];
    std::size_t best = kMaxPersons;
    if (person.id != 0) {
      for (std::size_t k = 0; k < kMaxPersons; ++k) {
        if (tracks_[k].active && !assigned[k] && tracks_[k].source_id == person.id) {
          best = k;
          break;
        }
      }
    }
    if (best == kMaxPersons) {
      double best_cost = p_.association_gate_m;
      for (std::size_t k = 0; k < kMaxPersons; ++k) {
        if (!tracks_[k].active || assigned[k]) {
          continue;
        }
        const double c = association_cost(tracks_[k], person, frame.stamp_ns);
        if (c <= best_cost) {
          best_cost = c;
          best = k;
        }
      }
    }
    if (best == kMaxPersons) {
      bool any_joint = false;
      for (const Joint& j : person.joints) {
        any_joint = any_joint || joint_measurement_ok(j);
      }
      if (!any_joint) {
        // Nothing measurable: no track for it; the caller treats it as a human of unknown speed
        // when it has any valid joint at all (SPEC §7 "Unknown is human").
        r.unmeasurable_mask |= 1U << i;
        continue;
      }
      for (std::size_t k = 0; k < kMaxPersons; ++k) {
        if (!tracks_[k].active) {
          tracks_[k] = PersonTrack{};
          tracks_[k].active = true;
          tracks_[k].track_id = next_track_id_++;
          tracks_[k].created_ns = frame.stamp_ns;
          tracks_[k].last_update_ns = frame.stamp_ns;
          best = k;
          break;
        }
      }
    }
    if (best == kMaxPersons) {
      ++r.capacity;
      r.untracked_mask |= 1U << i;
      continue;
    }
    assigned[best] = true;
    update_person(tracks_[best], person, frame.stamp_ns, r);
  }
  return r;
}

std::uint32_t PersonTracker::expiring(std::int64_t now_ns) const noexcept {
  std::uint32_t mask = 0;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    if (tracks_[k].active && sat_sub_ns(now_ns, tracks_[k].last_update_ns) > p_.track_timeout_ns) {
      mask |= 1U << k;
    }
  }
  return mask;
}

void PersonTracker::drop(std::uint32_t mask) noexcept {
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    if ((mask & (1U << k)) != 0U) {
      tracks_[k] = PersonTrack{};
    }
  }
}

JointEstimate PersonTracker::estimate(std::size_t person, JointId j, std::int64_t now_ns) const noexcept {
  JointEstimate e;
  if (person >= kMaxPersons) {
    return e;
  }
  const PersonTrack& t = tracks_[person];
  const JointTrack& jt = t.joints[static_cast<std::size_t>(j)];
  const std::int64_t age_ns = std::max<std::int64_t>(0, sat_sub_ns(now_ns, jt.last_update_ns));
  if (!t.active || !jt.active || age_ns > p_.joint_timeout_ns) {
    return e;
  }
  const std::int64_t horizon_ns = std::min<std::int64_t>(age_ns, p_.max_prediction_ns);
  const double dt = static_cast<double>(horizon_ns) * kNsToS;
  double var = 0.0;
  double var_v = 0.0;
  double pos[3];
  double vel[3];
  double vvar[3];
  const double inflate = std::max(1.0, jt.nis);
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisState s = dt > 0.0 ? axis_predict(jt.axis[i], dt, p_) : jt.axis[i];
    pos[i] = s.x;
    vel[i] = s.v;
    vvar[i] = std::max(s.p11, 0.0) * inflate;
    var = std::max(var, s.p00);
    var_v = std::max(var_v, s.p11);
  }
  e.vel_var_m2ps2 = {vvar[0], vvar[1], vvar[2]};
  if (static_cast<std::size_t>(j) == kHead && sat_sub_ns(now_ns, jt.init_ns) >= kSlowWarmupNs) {
    const double inflate_slow = std::max(1.0, jt.nis_slow);
    double sv[3];
    double svar[3];
    for (std::size_t i = 0; i < 3; ++i) {
      const AxisState s = dt > 0.0 ? axis_predict(jt.slow[i], dt, slow_p_) : jt.slow[i];
      sv[i] = s.v;
      svar[i] = std::max(s.p11, 0.0) * inflate_slow;
    }
    e.slow_valid = true;
    e.slow_vel_mps = {sv[0], sv[1], sv[2]};
    e.slow_vel_var_m2ps2 = {svar[0], svar[1], svar[2]};
  }
  e.valid = true;
  e.pos_m = {pos[0], pos[1], pos[2]};
  e.vel_mps = {vel[0], vel[1], vel[2]};
  e.pos_sigma_m = std::sqrt(std::max(var, 0.0));
  e.vel_sigma_mps = std::sqrt(std::max(var_v, 0.0));
  e.age_ns = age_ns;
  e.since_init_ns = std::max<std::int64_t>(0, sat_sub_ns(now_ns, jt.init_ns));
  const double speed = std::sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
  if (jt.last_update_ns == jt.init_ns) {
    // Not measured since its (re)start: a joint restarted moving (reinit_after_gating) may have
    // stopped where it was last measured, so the estimate's run-ahead from there, |v| dt, counts
    // as position uncertainty until the next accepted measurement (0 for a start at rest).
    e.gated_offset_m = speed * dt;
  }
  if (jt.consecutive_rejects > 0) {
    // The newest gated measurement (reject slot 1) against the filter's prediction to its time;
    // confirmed when the one before (slot 0, same streak) was displaced the same way.
    const double max_dt = static_cast<double>(p_.max_prediction_ns) * kNsToS;
    auto dt_of = [&](std::size_t slot) noexcept {  // the filter's prediction time to reject slot `slot`
      return std::clamp(static_cast<double>(sat_sub_ns(jt.reject_ns[slot], jt.last_update_ns)) * kNsToS, 0.0, max_dt);
    };
    auto offset_of = [&](std::size_t slot) noexcept {
      const double dt_slot = dt_of(slot);
      Eigen::Vector3d d;
      for (std::size_t i = 0; i < 3; ++i) {
        d[static_cast<Eigen::Index>(i)] = axis_of(jt.reject_pos_m[slot], i) - (jt.axis[i].x + dt_slot * jt.axis[i].v);
      }
      return d;
    };
    // See kTrustedRejectRate.
    const Eigen::Vector3d d1 = offset_of(1);
    const double n1 = d1.norm();
    bool progressing = false;
    if (jt.consecutive_rejects >= 2) {
      const Eigen::Vector3d d0 = offset_of(0);
      const double n0 = d0.norm();
      progressing = n0 > 0.0 && d0.dot(d1) >= 0.8 * n0 * n1 && n1 - n0 > std::sqrt(2.0 * r_m2_ * std::max(1.0, jt.nis));
    }
    // A clean joint's single gated measurement: the part of its displacement beyond the gate (what
    // the noise cannot explain; a Gaussian tail beyond 4 sigma adds ~sigma/4, a fast limb all of
    // its motion past the gate).
    const bool clean = jt.reject_rate_before < kTrustedRejectRate;
    const double shown = progressing ? n1 : (clean ? n1 * jt.reject_excess : 0.0);
    // n1 is measured from the prediction to the gated measurement's time; SSM centres the joint
    // at the prediction to now, |v| (now - t_rej) further on: the offset covers both.
    e.gated_offset_m = std::max(e.gated_offset_m, shown > 0.0 ? shown + speed * std::abs(dt - dt_of(1)) : 0.0);
    const double dt_g = static_cast<double>(sat_sub_ns(jt.reject_ns[1], jt.last_update_ns)) * kNsToS;
    // Its speed is the whole displacement's: the measured model's speed evidence (a still joint's
    // Gaussian outlier beyond 4 sigma is rare on a clean source: 0.1 %).
    e.gated_speed_mps = (progressing || clean) && dt_g > 0.0 ? n1 / dt_g : 0.0;
  }
  return e;
}

}  // namespace cellguard::core
