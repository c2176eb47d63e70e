#pragma once
// One cell on the network lab (tests/net): the real controller (`cellguard run`) on host
// "controller", the real robot interface with its simulated robot (`cellguard-robot`) on host
// "robot", and optionally a sensor node (`cellguard node`) on host "sensor", each in its own
// network namespace, all with the shipped Cyclone configuration config/dds/cell-network.xml and
// a cell YAML derived from config/cell.yaml. Reads back what the judge needs: the robot's
// trajectory log and the controller's record log. Not real-time code; start from the main
// thread (child processes).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cellguard/config/config.hpp"
#include "cellguard/hil/link_judge.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/hil/record_log.hpp"
#include "netlab.hpp"

namespace cellguard::net {

struct CellLabOptions {
  std::string name;     ///< folder under out_dir, and part of the DDS partition
  std::string out_dir;  ///< parent folder of the run's files
  /// The camera stream comes from a sensor node on host "sensor" (synthetic camera), the
  /// controller subscribes to it; otherwise the controller runs without sensors.
  bool sensor_node{false};
  std::string overrides;  ///< YAML mapping merged over the derived cell file, last
};

struct CellLogs {
  std::vector<hil::RobotSample> robot;
  hil::RecordLogData record;
  std::string error;  ///< non-empty when a log could not be read
};

class CellLab {
 public:
  /// Builds the lab, writes the cell file, starts robot, (node,) controller. nullptr with a
  /// reason when anything fails.
  static std::unique_ptr<CellLab> start(const CellLabOptions& options, std::string& error);
  CellLab(const CellLab&) = delete;
  CellLab& operator=(const CellLab&) = delete;
  ~CellLab();

  [[nodiscard]] NetLab& lab() noexcept { return *lab_; }
  [[nodiscard]] const config::CellConfig& config() const noexcept { return *config_; }
  [[nodiscard]] const std::string& dir() const noexcept { return dir_; }
  /// Waits until the robot interface runs (its first resume), at most timeout_s.
  bool wait_running(double timeout_s);
  /// All processes still alive (a process that died is a failed run).
  [[nodiscard]] std::string dead_process();
  /// Controller first (SIGTERM: final stop, record log closed), then robot, then node.
  void stop();
  [[nodiscard]] CellLogs read() const;
  [[nodiscard]] hil::LinkJudgeConfig judge_config() const;

 private:
  CellLab() = default;
  std::unique_ptr<NetLab> lab_;
  std::optional<config::CellConfig> config_;
  std::string dir_;
  hil::ChildProcess controller_;
  hil::ChildProcess robot_;
  hil::ChildProcess node_;
  bool has_node_{false};
};

}  // namespace cellguard::net
