#include "cellguard/robot/params.hpp"

#include <cmath>

namespace cellguard::robot {

namespace {
using core::Status;
using core::StatusCode;

bool finite(const core::Vec3& v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool within(const core::Vec3& v, double m) noexcept {
  return std::fabs(v.x) <= m && std::fabs(v.y) <= m && std::fabs(v.z) <= m;
}
constexpr double kMaxCoordM = 10.0;  // the same plausibility bound as core's limits default

#define CG_RANGE(expr, lo, hi, name, why)                                                       \
  do {                                                                                          \
    const double v_ = static_cast<double>(expr);                                                \
    if (!std::isfinite(v_)) return Status::error(StatusCode::kNonFinite, name, "must be a finite number"); \
    if (!(v_ >= (lo) && v_ <= (hi))) return Status::error(StatusCode::kOutOfRange, name, why);  \
  } while (false)

#define CG_POINT(v, name)                                                                     \
  do {                                                                                        \
    if (!finite(v)) return Status::error(StatusCode::kNonFinite, name, "must be finite");     \
    if (!within(v, kMaxCoordM)) return Status::error(StatusCode::kOutOfRange, name, "coordinates must be within +-10 m"); \
  } while (false)
}  // namespace

Status validate(const RobotInterfaceParams& p) noexcept {
  CG_RANGE(p.period_ns, 1e5, 1e8, "robot_interface.period_ms", "must be in [0.1, 100] ms");
  CG_RANGE(p.resume_holdoff_ns, 0.0, 60e9, "robot_interface.resume_holdoff_ms", "must be in [0, 60000] ms");
  CG_RANGE(p.max_tcp_speed_mps, 1e-3, 10.0, "robot_interface.max_tcp_speed_mps", "must be in [0.001, 10] m/s");
  if (!(p.state_period_ns == 0 || (p.state_period_ns >= p.period_ns && p.state_period_ns <= 60'000'000'000))) {
    return Status::error(StatusCode::kOutOfRange, "robot_interface.state_period_ms",
                         "must be 0 (off) or between robot_interface.period_ms and 60000 ms");
  }
  const SimParams& s = p.sim;
  CG_POINT(s.start_m, "robot_interface.sim.start_m");
  CG_POINT(s.target_m, "robot_interface.sim.target_m");
  CG_POINT(s.base_m, "robot_interface.sim.base_m");
  CG_RANGE(s.nominal_speed_mps, 1e-3, 10.0, "robot_interface.sim.nominal_speed_mps", "must be in [0.001, 10] m/s");
  if (s.nominal_speed_mps > p.max_tcp_speed_mps) {
    return Status::error(StatusCode::kInconsistent, "robot_interface.sim.nominal_speed_mps",
                         "must not exceed robot_interface.max_tcp_speed_mps");
  }
  CG_RANGE(s.accel_mps2, 1e-2, 100.0, "robot_interface.sim.accel_mps2", "must be in [0.01, 100] m/s^2");
  CG_RANGE(s.stop_decel_mps2, 1e-2, 100.0, "robot_interface.sim.stop_decel_mps2", "must be in [0.01, 100] m/s^2");
  CG_RANGE(s.dwell_ns, 0.0, 60e9, "robot_interface.sim.dwell_ms", "must be in [0, 60000] ms");
  CG_RANGE(s.link_radius_m, 0.0, 1.0, "robot_interface.sim.link_radius_m", "must be in [0, 1] m");
  CG_RANGE(s.tool_radius_m, 0.0, 1.0, "robot_interface.sim.tool_radius_m", "must be in [0, 1] m");
  const double dx = s.target_m.x - s.start_m.x;
  const double dy = s.target_m.y - s.start_m.y;
  const double dz = s.target_m.z - s.start_m.z;
  if (std::sqrt(dx * dx + dy * dy + dz * dz) < 1e-3) {
    return Status::error(StatusCode::kInconsistent, "robot_interface.sim.target_m",
                         "must be at least 1 mm from robot_interface.sim.start_m");
  }
  CG_POINT(p.log.tcp_pos_m, "robot_interface.log.tcp_pos_m");
  return Status::success();
}

#undef CG_RANGE
#undef CG_POINT

bool parse_adapter_kind(const std::string& name, AdapterKind& out) noexcept {
  if (name == "sim") {
    out = AdapterKind::kSim;
    return true;
  }
  if (name == "log") {
    out = AdapterKind::kLogOnly;
    return true;
  }
  return false;
}

const char* to_string(AdapterKind k) noexcept {
  switch (k) {
    case AdapterKind::kSim: return "sim";
    case AdapterKind::kLogOnly: return "log";
  }
  return "unknown";
}

}  // namespace cellguard::robot
