#include "cellguard/link/mapping.hpp"

#include <cmath>
#include <cstring>

namespace cellguard::link {

namespace {

using core::Vec3;

wire::Vec3 w(const Vec3& v) noexcept { return {v.x, v.y, v.z}; }
Vec3 c(const wire::Vec3& v) noexcept { return {v.x, v.y, v.z}; }

bool finite(const wire::Vec3& v) noexcept {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
double norm(const wire::Vec3& v) noexcept { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
bool within(const wire::Vec3& v, double max_abs) noexcept {
  return std::fabs(v.x) <= max_abs && std::fabs(v.y) <= max_abs && std::fabs(v.z) <= max_abs;
}

// Position check: finite first (so NaN is reported as such), then the range.
RxError check_pos(const wire::Vec3& v, double max_abs) noexcept {
  if (!finite(v)) return RxError::kNonFinite;
  return within(v, max_abs) ? RxError::kNone : RxError::kOutOfRange;
}
RxError check_vel(const wire::Vec3& v, double max_speed) noexcept {
  if (!finite(v)) return RxError::kNonFinite;
  return norm(v) <= max_speed ? RxError::kNone : RxError::kOutOfRange;
}

// First failure wins; finite-ness problems anywhere take precedence over range problems so the
// counters tell a NaN from a wild value.
struct Verdict {
  RxError first{RxError::kNone};
  bool non_finite{false};
  void add(RxError e) noexcept {
    if (e == RxError::kNonFinite) non_finite = true;
    if (first == RxError::kNone) first = e;
  }
  [[nodiscard]] RxError result() const noexcept { return non_finite ? RxError::kNonFinite : first; }
};

// A link point moving 100x faster than the commanded TCP velocity is not a plausible map entry;
// no robot brakes harder than 1000 m/s^2.
constexpr double kMaxMapEntry = 100.0;
constexpr double kMaxStopDecelMps2 = 1000.0;

constexpr bool valid_mode(std::uint8_t m) noexcept {
  return m <= static_cast<std::uint8_t>(core::SafetyMode::kProtectiveStop);
}
constexpr bool valid_command(std::uint8_t m) noexcept {
  return m <= static_cast<std::uint8_t>(core::OverrideCommand::kVelocity);
}
constexpr bool valid_class(std::uint8_t m) noexcept {
  return m <= static_cast<std::uint8_t>(core::ObstacleClass::kHumanHead);
}

}  // namespace

const char* to_string(RxError e) noexcept {
  switch (e) {
    case RxError::kNone: return "none";
    case RxError::kNonFinite: return "non_finite";
    case RxError::kOutOfRange: return "out_of_range";
    case RxError::kBadCode: return "bad_code";
    case RxError::kCapacity: return "capacity";
    case RxError::kInconsistent: return "inconsistent";
    case RxError::kSequence: return "sequence";
    case RxError::kNoClock: return "no_clock";
    case RxError::kCount: break;
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// core -> wire
// ---------------------------------------------------------------------------------------------

void to_wire(const core::SafetyState& in, wire::SafetyState& out) noexcept {
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.mode = static_cast<std::uint8_t>(in.mode);
  out.dominant_class = static_cast<std::uint8_t>(in.dominant_class);
  out.replanning = in.replanning;
  out.person_count = in.person_count;
  out.reasons = in.reasons;
  out.danger_index_mps = in.danger_index_mps;
  out.intended_danger_index_mps = in.intended_danger_index_mps;
  out.min_separation_m = in.min_separation_m;
  out.min_obstacle_distance_m = in.min_obstacle_distance_m;
  out.ssm_cap_mps = in.ssm_cap_mps;
  out.obstacle_count = in.obstacle_count;
  out.gated_total = in.gated_total;
  out.via_point_m = w(in.via_point_m);
  out.newest_input_stamp_ns = in.newest_input_stamp_ns;
}

void to_wire(const core::VelocityOverride& in, wire::VelocityOverride& out) noexcept {
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.tcp_vel_mps = w(in.tcp_vel_mps);
  out.speed_scale = in.speed_scale;
  out.command = static_cast<std::uint8_t>(in.command);
  out.mode = static_cast<std::uint8_t>(in.mode);
  out.source_stamp_ns = in.source_stamp_ns;
}

void to_wire(const core::RobotState& in, wire::RobotState& out) noexcept {
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.tcp_pos_m = w(in.tcp_pos_m);
  out.tcp_orientation = {0.0, 0.0, 0.0, 1.0};  // core carries no orientation
  out.tcp_vel_mps = w(in.tcp_vel_mps);
  out.planned_vel_mps = w(in.planned_vel_mps);
  out.path_start_m = w(in.path_start_m);
  out.path_target_m = w(in.path_target_m);
  out.flags = in.flags;
  const std::uint32_t n = in.capsule_count <= core::kMaxCapsules
                              ? in.capsule_count
                              : static_cast<std::uint32_t>(core::kMaxCapsules);
  out.capsule_count = n;
  for (std::size_t i = 0; i < core::kMaxCapsules; ++i) {
    const core::Capsule& k = in.capsules[i];
    wire::Capsule& o = out.capsules[i];
    o = wire::Capsule{};
    if (i >= n) continue;
    o.a_m = w(k.a_m);
    o.b_m = w(k.b_m);
    o.radius_m = k.radius_m;
    o.vel_a_mps = w(k.vel_a_mps);
    o.vel_b_mps = w(k.vel_b_mps);
    std::memcpy(o.map_a, k.map_a.data(), sizeof o.map_a);
    std::memcpy(o.map_b, k.map_b.data(), sizeof o.map_b);
    o.flags = k.flags;
  }
  out.stop_decel_mps2 = in.stop_decel_mps2;
  out.applied_override_seq = in.applied_override_seq;
}

void to_wire(const core::ObstacleFrame& in, wire::ObstacleFrame& out) noexcept {
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.threshold = in.threshold;
  out.flags = in.flags;
  const std::uint32_t n = in.count <= core::kMaxObstacles ? in.count : static_cast<std::uint32_t>(core::kMaxObstacles);
  out.count = n;
  out.dropped = in.dropped;
  for (std::size_t i = 0; i < core::kMaxObstacles; ++i) {
    const core::Obstacle& o = in.obstacles[i];
    wire::Obstacle& d = out.obstacles[i];
    if (i < n) {
      d.px = {o.px.x, o.px.y, o.px.w, o.px.h};
      d.area_px = o.area_px;
      d.center_m = w(o.center_m);
      d.length_m = o.length_m;
      d.width_m = o.width_m;
    } else {
      d = wire::Obstacle{};
    }
  }
}

void to_wire(const core::SkeletonFrame& in, wire::SkeletonFrame& out) noexcept {
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.flags = in.flags;
  const std::uint32_t n = in.count <= core::kMaxPersons ? in.count : static_cast<std::uint32_t>(core::kMaxPersons);
  out.count = n;
  for (std::size_t p = 0; p < core::kMaxPersons; ++p) {
    wire::Person& d = out.persons[p];
    if (p >= n) {
      d = wire::Person{};
      continue;
    }
    const core::Person& s = in.persons[p];
    d.id = s.id;
    for (std::size_t j = 0; j < core::kMaxJoints; ++j) {
      const core::Joint& sj = s.joints[j];
      d.joints[j] = wire::Joint{w(sj.pos_m), sj.u_px, sj.v_px, sj.confidence, sj.valid != 0};
    }
  }
}

// ---------------------------------------------------------------------------------------------
// wire -> core, with validation
// ---------------------------------------------------------------------------------------------

RxError from_wire(const wire::VelocityOverride& in, const OverrideLimits& lim,
                  core::VelocityOverride& out) noexcept {
  if (!finite(in.tcp_vel_mps) || !std::isfinite(in.speed_scale)) return RxError::kNonFinite;
  if (!valid_command(in.command) || !valid_mode(in.mode)) return RxError::kBadCode;
  // A relative tolerance of 1e-9 absorbs the rounding of a velocity clamped exactly to the limit.
  if (norm(in.tcp_vel_mps) > lim.max_tcp_speed_mps * (1.0 + 1e-9)) return RxError::kOutOfRange;
  if (!(in.speed_scale >= 0.0 && in.speed_scale <= 1.0)) return RxError::kOutOfRange;
  const auto cmd = static_cast<core::OverrideCommand>(in.command);
  const auto mode = static_cast<core::SafetyMode>(in.mode);
  if (mode == core::SafetyMode::kProtectiveStop && cmd != core::OverrideCommand::kStop) {
    return RxError::kInconsistent;
  }
  out = core::VelocityOverride{};
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.tcp_vel_mps = c(in.tcp_vel_mps);
  out.speed_scale = in.speed_scale;
  out.command = cmd;
  out.mode = mode;
  out.source_stamp_ns = in.source_stamp_ns;
  return RxError::kNone;
}

RxError from_wire(const wire::RobotState& in, const InputLimits& lim, core::RobotState& out) noexcept {
  Verdict v;
  v.add(check_pos(in.tcp_pos_m, lim.max_position_m));
  v.add(check_vel(in.tcp_vel_mps, lim.max_speed_mps));
  v.add(check_vel(in.planned_vel_mps, lim.max_speed_mps));
  v.add(check_pos(in.path_start_m, lim.max_position_m));
  v.add(check_pos(in.path_target_m, lim.max_position_m));
  const wire::Quaternion& q = in.tcp_orientation;
  if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w))) {
    v.add(RxError::kNonFinite);
  } else if (std::fabs(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) - 1.0) > 1e-3) {
    v.add(RxError::kOutOfRange);
  }
  if (in.capsule_count > core::kMaxCapsules) {
    v.add(RxError::kCapacity);
  } else {
    for (std::uint32_t i = 0; i < in.capsule_count; ++i) {
      const wire::Capsule& k = in.capsules[i];
      v.add(check_pos(k.a_m, lim.max_position_m));
      v.add(check_pos(k.b_m, lim.max_position_m));
      if (!std::isfinite(k.radius_m)) {
        v.add(RxError::kNonFinite);
      } else if (!(k.radius_m >= 0.0 && k.radius_m <= lim.max_position_m)) {
        v.add(RxError::kOutOfRange);
      }
      v.add(check_vel(k.vel_a_mps, lim.max_speed_mps));
      v.add(check_vel(k.vel_b_mps, lim.max_speed_mps));
      for (const double* m : {k.map_a, k.map_b}) {
        for (int e = 0; e < 9; ++e) {
          if (!std::isfinite(m[e])) {
            v.add(RxError::kNonFinite);
          } else if (std::fabs(m[e]) > kMaxMapEntry) {
            v.add(RxError::kOutOfRange);
          }
        }
      }
    }
  }
  if (!std::isfinite(in.stop_decel_mps2)) {
    v.add(RxError::kNonFinite);
  } else if (!(in.stop_decel_mps2 >= 0.0 && in.stop_decel_mps2 <= kMaxStopDecelMps2)) {
    v.add(RxError::kOutOfRange);
  }
  if ((in.flags & core::kRecordRejectMask) != 0U) v.add(RxError::kBadCode);  // the loop's marker bits
  if (const RxError e = v.result(); e != RxError::kNone) return e;
  out = core::RobotState{};
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.tcp_pos_m = c(in.tcp_pos_m);
  out.tcp_vel_mps = c(in.tcp_vel_mps);
  out.planned_vel_mps = c(in.planned_vel_mps);
  out.path_start_m = c(in.path_start_m);
  out.path_target_m = c(in.path_target_m);
  out.flags = in.flags;
  out.capsule_count = in.capsule_count;
  for (std::uint32_t i = 0; i < in.capsule_count; ++i) {
    const wire::Capsule& k = in.capsules[i];
    core::Capsule& o = out.capsules[i];
    o.a_m = c(k.a_m);
    o.b_m = c(k.b_m);
    o.radius_m = k.radius_m;
    o.vel_a_mps = c(k.vel_a_mps);
    o.vel_b_mps = c(k.vel_b_mps);
    std::memcpy(o.map_a.data(), k.map_a, sizeof k.map_a);
    std::memcpy(o.map_b.data(), k.map_b, sizeof k.map_b);
    o.flags = k.flags;
  }
  out.stop_decel_mps2 = in.stop_decel_mps2;
  out.applied_override_seq = in.applied_override_seq;
  return RxError::kNone;
}

RxError from_wire(const wire::ObstacleFrame& in, const InputLimits& lim, core::ObstacleFrame& out) noexcept {
  Verdict v;
  if (!std::isfinite(in.threshold)) v.add(RxError::kNonFinite);
  if (in.count > core::kMaxObstacles) return RxError::kCapacity;
  for (std::uint32_t i = 0; i < in.count; ++i) {
    const wire::Obstacle& o = in.obstacles[i];
    v.add(check_pos(o.center_m, lim.max_position_m));
    for (double e : {o.length_m, o.width_m}) {
      if (!std::isfinite(e)) {
        v.add(RxError::kNonFinite);
      } else if (!(e >= 0.0 && e <= 2.0 * lim.max_position_m)) {
        v.add(RxError::kOutOfRange);
      }
    }
    if (o.px.w < 0 || o.px.h < 0 || o.area_px < 0) v.add(RxError::kOutOfRange);
  }
  if ((in.flags & core::kRecordRejectMask) != 0U) v.add(RxError::kBadCode);  // the loop's marker bits
  if (const RxError e = v.result(); e != RxError::kNone) return e;
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.threshold = in.threshold;
  out.flags = in.flags;
  out.count = in.count;
  out.dropped = in.dropped;
  out.reserved = 0;
  for (std::size_t i = 0; i < core::kMaxObstacles; ++i) {
    core::Obstacle& d = out.obstacles[i];
    if (i < in.count) {
      const wire::Obstacle& o = in.obstacles[i];
      d.px = {o.px.x, o.px.y, o.px.w, o.px.h};
      d.area_px = o.area_px;
      d.reserved = 0;
      d.center_m = c(o.center_m);
      d.length_m = o.length_m;
      d.width_m = o.width_m;
    } else {
      d = core::Obstacle{};
    }
  }
  return RxError::kNone;
}

namespace {
/// An IDL boolean as its byte (0 or 1). Cyclone's CDR check refuses other values on the
/// network, but a sample that bypasses it (shared memory delivers the writer's bytes) could
/// hold any byte, and reading that as a bool is undefined behaviour (found by fuzzing, SR-14).
constexpr std::uint8_t kBadBool = 0xFF;
std::uint8_t wire_bool(const bool& b) noexcept {
  std::uint8_t v = 0;
  std::memcpy(&v, &b, 1);
  return v <= 1 ? v : kBadBool;
}
}  // namespace

RxError from_wire(const wire::SkeletonFrame& in, const InputLimits& lim, core::SkeletonFrame& out) noexcept {
  if (in.count > core::kMaxPersons) return RxError::kCapacity;
  Verdict v;
  for (std::uint32_t p = 0; p < in.count; ++p) {
    for (const wire::Joint& j : in.persons[p].joints) {
      if (wire_bool(j.valid) == kBadBool) v.add(RxError::kBadCode);
      if (!(std::isfinite(j.u_px) && std::isfinite(j.v_px) && std::isfinite(j.confidence))) {
        v.add(RxError::kNonFinite);
      } else if (!(j.confidence >= 0.0F && j.confidence <= 1.0F)) {
        v.add(RxError::kOutOfRange);
      }
      if (wire_bool(j.valid) == 1) v.add(check_pos(j.pos_m, lim.max_position_m));
    }
  }
  if ((in.flags & core::kRecordRejectMask) != 0U) v.add(RxError::kBadCode);  // the loop's marker bits
  if (const RxError e = v.result(); e != RxError::kNone) return e;
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.flags = in.flags;
  out.count = in.count;
  for (std::size_t p = 0; p < core::kMaxPersons; ++p) {
    core::Person& d = out.persons[p];
    d = core::Person{};
    if (p >= in.count) continue;
    const wire::Person& s = in.persons[p];
    d.id = s.id;
    for (std::size_t j = 0; j < core::kMaxJoints; ++j) {
      const wire::Joint& sj = s.joints[j];
      core::Joint& dj = d.joints[j];
      // An invalid joint's position is not used; zero it so garbage never travels further.
      const bool valid = wire_bool(sj.valid) == 1;
      dj.pos_m = valid ? c(sj.pos_m) : Vec3{};
      dj.u_px = sj.u_px;
      dj.v_px = sj.v_px;
      dj.confidence = sj.confidence;
      dj.valid = valid ? 1 : 0;
    }
  }
  return RxError::kNone;
}

RxError from_wire(const wire::SafetyState& in, core::SafetyState& out) noexcept {
  for (double d : {in.danger_index_mps, in.intended_danger_index_mps, in.min_separation_m,
                   in.min_obstacle_distance_m, in.ssm_cap_mps}) {
    if (!std::isfinite(d)) return RxError::kNonFinite;
  }
  if (!finite(in.via_point_m)) return RxError::kNonFinite;
  if (!valid_mode(in.mode) || !valid_class(in.dominant_class)) return RxError::kBadCode;
  out = core::SafetyState{};
  out.stamp_ns = in.stamp_ns;
  out.seq = in.seq;
  out.mode = static_cast<core::SafetyMode>(in.mode);
  out.dominant_class = static_cast<core::ObstacleClass>(in.dominant_class);
  out.replanning = in.replanning;
  out.person_count = in.person_count;
  out.reasons = in.reasons;
  out.danger_index_mps = in.danger_index_mps;
  out.intended_danger_index_mps = in.intended_danger_index_mps;
  out.min_separation_m = in.min_separation_m;
  out.min_obstacle_distance_m = in.min_obstacle_distance_m;
  out.ssm_cap_mps = in.ssm_cap_mps;
  out.obstacle_count = in.obstacle_count;
  out.gated_total = in.gated_total;
  out.via_point_m = c(in.via_point_m);
  out.newest_input_stamp_ns = in.newest_input_stamp_ns;
  return RxError::kNone;
}

}  // namespace cellguard::link
