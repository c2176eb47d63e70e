#pragma once
// Log-only adapter: moves nothing; reports a stationary robot at a configured position and
// hands every change of the applied command to a callback (the process prints it as JSON).
#include <functional>

#include "cellguard/robot/adapter.hpp"
#include "cellguard/robot/params.hpp"

namespace cellguard::robot {

class LogOnlyRobot final : public RobotAdapter {
 public:
  /// on_change is called from step() when the command kind, the stop flag or the speed scale
  /// changes. It may be empty.
  using ChangeFn = std::function<void(const AppliedCommand&, std::int64_t now_ns)>;
  LogOnlyRobot(const LogParams& p, ChangeFn on_change);

  core::RobotState step(const AppliedCommand& cmd, std::int64_t now_ns) noexcept override;
  [[nodiscard]] const char* name() const noexcept override { return "log"; }

 private:
  LogParams p_;
  ChangeFn on_change_;
  AppliedCommand last_{};
  bool have_last_{false};
  std::uint64_t seq_{0};
};

}  // namespace cellguard::robot
