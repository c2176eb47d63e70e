#include "cellguard/robot/params.hpp"

#include <cmath>

namespace cellguard::robot {

namespace {
using core::Status;
using core::StatusCode;
}  // namespace

Status validate(const RobotInterfaceParams& p) noexcept {
  if (const Status s = core::check_table(kRobotInterfaceTable, &p); !s.ok()) return s;
  if (!(p.state_period_ns == 0 || p.state_period_ns >= p.period_ns)) {
    return Status::error(StatusCode::kOutOfRange, "robot_interface.state_period_ms",
                         "must be 0 (off) or between robot_interface.period_ms and 60000 ms");
  }
  const SimParams& s = p.sim;
  if (s.nominal_speed_mps > p.max_tcp_speed_mps) {
    return Status::error(StatusCode::kInconsistent, "robot_interface.sim.nominal_speed_mps",
                         "must not exceed robot_interface.max_tcp_speed_mps");
  }
  const double dx = s.target_m.x - s.start_m.x;
  const double dy = s.target_m.y - s.start_m.y;
  const double dz = s.target_m.z - s.start_m.z;
  if (std::sqrt(dx * dx + dy * dy + dz * dz) < 1e-3) {
    return Status::error(StatusCode::kInconsistent, "robot_interface.sim.target_m",
                         "must be at least 1 mm from robot_interface.sim.start_m");
  }
  return Status::success();
}

}  // namespace cellguard::robot
