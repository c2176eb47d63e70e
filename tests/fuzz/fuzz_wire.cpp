// Fuzz target: every received DDS sample type (link::from_wire for VelocityOverride, RobotState,
// ObstacleFrame, SkeletonFrame, SafetyState) and the robot interface's override monitor fed a
// stream of such overrides. The wire types are fixed-size structs of numbers and fixed arrays
// (no strings, sequences or pointers), so every sample Cyclone's CDR deserialiser can deliver is
// some byte pattern of the struct: fuzzing the struct's bytes covers them all. Properties (the
// receivers' contract, SR-01/SR-10): an accepted sample is finite and within the limits; the
// monitor's applied command is always finite, within the robot's speed limit and scale [0, 1].
#include <cmath>
#include <cstring>

#include "cellguard/link/mapping.hpp"
#include "cellguard/robot/override_monitor.hpp"
#include "fuzz_target.hpp"

namespace {

using namespace cellguard;

template <class W>
bool fill(W& w, const std::uint8_t* data, std::size_t size) {
  std::memset(&w, 0, sizeof w);
  std::memcpy(&w, data, std::min(size, sizeof w));
  return size >= sizeof w;
}

bool finite(const core::Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
double norm(const core::Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
bool within(const core::Vec3& v, double m) { return std::fabs(v.x) <= m && std::fabs(v.y) <= m && std::fabs(v.z) <= m; }
/// The speed limit as from_wire() applies it: a relative tolerance of 1e-9 for a velocity
/// clamped exactly to the limit (drivers/dds/src/mapping.cpp).
bool under_limit(const core::Vec3& v, double limit) { return norm(v) <= limit * (1.0 + 1e-9); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t kind = data[0] % 6;
  ++data;
  --size;
  const link::InputLimits lim{2.0, 3.0, false};
  const link::OverrideLimits olim{1.0};
  switch (kind) {
    case 0: {
      link::wire::VelocityOverride w;
      fill(w, data, size);
      core::VelocityOverride v;
      if (link::from_wire(w, olim, v) == link::RxError::kNone) {
        CELLGUARD_FUZZ_CHECK(finite(v.tcp_vel_mps) && under_limit(v.tcp_vel_mps, olim.max_tcp_speed_mps));
        CELLGUARD_FUZZ_CHECK(v.speed_scale >= 0.0 && v.speed_scale <= 1.0);
      }
      break;
    }
    case 1: {
      link::wire::RobotState w;
      fill(w, data, size);
      core::RobotState r;
      if (link::from_wire(w, lim, r) == link::RxError::kNone) {
        CELLGUARD_FUZZ_CHECK(finite(r.tcp_pos_m) && within(r.tcp_pos_m, lim.max_position_m));
        CELLGUARD_FUZZ_CHECK(finite(r.tcp_vel_mps));
        CELLGUARD_FUZZ_CHECK(r.capsule_count <= core::kMaxCapsules);
      }
      break;
    }
    case 2: {
      link::wire::ObstacleFrame w;
      fill(w, data, size);
      core::ObstacleFrame f;
      if (link::from_wire(w, lim, f) == link::RxError::kNone) {
        CELLGUARD_FUZZ_CHECK(f.count <= core::kMaxObstacles);
        for (std::uint32_t i = 0; i < f.count; ++i) {
          const core::Obstacle& o = f.obstacles[i];
          CELLGUARD_FUZZ_CHECK(finite(o.center_m) && within(o.center_m, lim.max_position_m));
          CELLGUARD_FUZZ_CHECK(std::isfinite(o.length_m) && o.length_m >= 0.0 && std::isfinite(o.width_m) && o.width_m >= 0.0);
        }
      }
      break;
    }
    case 3: {
      link::wire::SkeletonFrame w;
      fill(w, data, size);
      core::SkeletonFrame f;
      if (link::from_wire(w, lim, f) == link::RxError::kNone) {
        CELLGUARD_FUZZ_CHECK(f.count <= core::kMaxPersons);
        for (std::uint32_t i = 0; i < f.count; ++i) {
          for (const core::Joint& j : f.persons[i].joints) {
            if (j.valid == 0) continue;
            CELLGUARD_FUZZ_CHECK(finite(j.pos_m) && within(j.pos_m, lim.max_position_m));
            CELLGUARD_FUZZ_CHECK(j.confidence >= 0.0F && j.confidence <= 1.0F);
          }
        }
      }
      break;
    }
    case 4: {
      link::wire::SafetyState w;
      fill(w, data, size);
      core::SafetyState s;
      (void)link::from_wire(w, s);
      break;
    }
    default: {
      // A stream of overrides into the robot interface's monitor, 1 ms apart, ticked each time.
      robot::OverrideMonitor m(robot::MonitorParams{20'000'000, 5'000'000, olim});
      std::int64_t t = 1'000'000;
      for (std::size_t at = 0; at < size; at += sizeof(link::wire::VelocityOverride)) {
        link::wire::VelocityOverride w;
        fill(w, data + at, size - at);
        m.on_sample(w, t);
        for (int k = 0; k < 4; ++k) {
          const robot::AppliedCommand c = m.tick(t);
          CELLGUARD_FUZZ_CHECK(finite(c.tcp_vel_mps) && under_limit(c.tcp_vel_mps, olim.max_tcp_speed_mps));
          CELLGUARD_FUZZ_CHECK(c.speed_scale >= 0.0 && c.speed_scale <= 1.0);
          if (c.protective_stop) CELLGUARD_FUZZ_CHECK(c.speed_scale == 0.0 && norm(c.tcp_vel_mps) == 0.0);
          t += 1'000'000;
        }
        robot::MonitorEvent e;
        while (m.pop_event(e)) {
        }
      }
      break;
    }
  }
  return 0;
}
