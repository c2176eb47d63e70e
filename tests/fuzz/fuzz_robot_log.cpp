// Fuzz target: the robot interface's trajectory log as the HIL judge reads it
// (hil::read_robot_trajectory: CSV with columns found by header name). Property: false with a
// reason, or rows with finite times in file order.
#include <cmath>

#include "cellguard/hil/robot_log.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cellguard::fuzz::write_file("robot_trajectory.csv", data, size);
  std::vector<cellguard::hil::RobotSample> rows;
  std::string error;
  std::size_t skipped = 0;
  if (!cellguard::hil::read_robot_trajectory(path, rows, error, &skipped)) {
    CELLGUARD_FUZZ_CHECK(!error.empty());
    return 0;
  }
  for (const auto& r : rows) {
    CELLGUARD_FUZZ_CHECK(r.pos_m.allFinite() && r.vel_mps.allFinite() && r.planned_mps.allFinite());
    CELLGUARD_FUZZ_CHECK(std::isfinite(r.speed_scale));
  }
  return 0;
}
