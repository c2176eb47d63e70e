#include "cellguard/core/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::core {

namespace {
constexpr double kNsToS = 1e-9;

double axis_of(const Vec3& v, std::size_t i) noexcept { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }
}  // namespace

void PersonTracker::configure(const TrackerParams& p, const LimitParams& limits) noexcept {
  p_ = p;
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
  }
  jt.last_update_ns = stamp_ns;
  jt.consecutive_rejects = 0;
  jt.active = true;
}

double PersonTracker::association_cost(const PersonTrack& t, const Person& p, std::int64_t stamp_ns) const noexcept {
  double sum = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    const JointTrack& jt = t.joints[j];
    if (!jt.active || !joint_measurement_ok(p.joints[j])) {
      continue;
    }
    const double dt = std::clamp(static_cast<double>(stamp_ns - jt.last_update_ns) * kNsToS, 0.0, p_.max_update_dt_s);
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
    const double dt = static_cast<double>(stamp_ns - jt.last_update_ns) * kNsToS;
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
    if (!(d2 <= p_.gate_chi2)) {
      ++r.gated;
      if (++jt.consecutive_rejects >= p_.reinit_after_rejects) {
        init_joint(jt, m.pos_m, stamp_ns);  // the joint really moved (or a new person): restart
        ++r.reinitialised;
        touched = true;
      }
      continue;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      jt.axis[i] = axis_update(pred[i], axis_of(m.pos_m, i), r_m2_);
    }
    jt.last_update_ns = stamp_ns;
    jt.consecutive_rejects = 0;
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
        continue;  // nothing measurable: no track for an empty person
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
    if (tracks_[k].active && now_ns - tracks_[k].last_update_ns > p_.track_timeout_ns) {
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
  if (!t.active || !jt.active || now_ns - jt.last_update_ns > p_.joint_timeout_ns) {
    return e;
  }
  const std::int64_t horizon_ns = std::clamp<std::int64_t>(now_ns - jt.last_update_ns, 0, p_.max_prediction_ns);
  const double dt = static_cast<double>(horizon_ns) * kNsToS;
  double var = 0.0;
  double pos[3];
  double vel[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisState s = dt > 0.0 ? axis_predict(jt.axis[i], dt, p_) : jt.axis[i];
    pos[i] = s.x;
    vel[i] = s.v;
    var = std::max(var, s.p00);
  }
  e.valid = true;
  e.pos_m = {pos[0], pos[1], pos[2]};
  e.vel_mps = {vel[0], vel[1], vel[2]};
  e.pos_sigma_m = std::sqrt(std::max(var, 0.0));
  return e;
}

}  // namespace cellguard::core
