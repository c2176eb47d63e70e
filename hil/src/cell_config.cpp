#include "cellguard/hil/cell_config.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

namespace cellguard::hil {

namespace {

namespace fs = std::filesystem;

/// Deep merge: maps merge key by key, anything else replaces.
void merge(YAML::Node dst, const YAML::Node& src) {
  for (const auto& kv : src) {
    const std::string k = kv.first.Scalar();
    if (kv.second.IsMap() && dst[k].IsMap()) {
      merge(dst[k], kv.second);
    } else {
      dst[k] = YAML::Clone(kv.second);
    }
  }
}

YAML::Node seq3(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  n.SetStyle(YAML::EmitterStyle::Flow);
  n.push_back(v.x());
  n.push_back(v.y());
  n.push_back(v.z());
  return n;
}

void absolutise(YAML::Node parent, const char* key, const fs::path& base_dir) {
  if (!parent.IsMap() || !parent[key].IsDefined() || !parent[key].IsScalar()) return;
  const std::string v = parent[key].Scalar();
  if (v.empty()) return;
  const fs::path p(v);
  if (p.is_relative()) parent[key] = (base_dir / p).lexically_normal().string();
}

std::string emit(const YAML::Node& n, const std::string& header) {
  YAML::Emitter em;
  em.SetDoublePrecision(9);
  em << n;
  return header + em.c_str() + "\n";
}

}  // namespace

DerivedConfig derive_cell_config(const std::string& base_path, const Scenario& s, const DeriveOptions& opt) {
  DerivedConfig out;
  YAML::Node root;
  try {
    root = YAML::LoadFile(base_path);
  } catch (const YAML::Exception& e) {
    out.error = base_path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg;
    return out;
  }
  if (!root.IsMap()) {
    out.error = base_path + ": the cell file must be a mapping";
    return out;
  }
  const fs::path base_dir = fs::absolute(fs::path(base_path)).parent_path();
  const fs::path out_dir(opt.out_dir);
  try {
    absolutise(root["camera"], "calibration_file", base_dir);
    absolutise(root["kinect"], "extrinsics_file", base_dir);
    absolutise(root["kinect"], "calibration_file", base_dir);

    root["camera"]["enabled"] = true;
    root["camera"]["source"] = "shm:" + opt.camera_shm;
    if (s.kinect == KinectMode::kDepth) {
      root["kinect"]["enabled"] = true;
      root["kinect"]["source"]["kind"] = "shm";
      root["kinect"]["source"]["shm_name"] = opt.kinect_shm;
      // The rig shows the empty cell while the controller starts: the depth background is
      // learnt from it, so the table and the walls are not person candidates.
      root["kinect"]["background"]["mode"] = "learn";
      root["watchdog"]["kinect"]["required"] = true;
      root["watchdog"]["external_skeleton"]["required"] = false;
      root["link"]["subscribe_external_skeletons"] = false;
    } else {
      // Skeletons from the rig's "external tracker": the built-in Kinect path is off.
      root["kinect"]["enabled"] = false;
      root["watchdog"]["kinect"]["required"] = false;
      root["watchdog"]["external_skeleton"]["required"] = true;
      root["link"]["subscribe_external_skeletons"] = true;
    }
    root["link"]["partition"] = opt.partition;
    root["link"]["dds_config"] = "";  // CYCLONEDDS_URI (loopback) from the rig's environment
    // Rig, controller and robot share this host's monotonic clock: keep the capture stamps of
    // DDS records, so a delayed skeleton stream is caught by the watchdog like a delayed camera.
    root["link"]["shared_clock"] = true;
    root["record"]["path"] = (out_dir / "controller.rec").string();
    root["evidence"]["path"] = (out_dir / "evidence.json").string();

    YAML::Node ri = root["robot_interface"];
    ri["adapter"] = "sim";
    ri["state_period_ms"] = 0;
    ri["trajectory_file"] = (out_dir / "robot_trajectory.csv").string();
    YAML::Node sim = ri["sim"];
    sim["start_m"] = seq3(s.robot.start_m);
    sim["target_m"] = seq3(s.robot.target_m);
    sim["nominal_speed_mps"] = s.robot.speed_mps;
    sim["accel_mps2"] = s.robot.accel_mps2;
    sim["repeat"] = s.robot.repeat;
    sim["dwell_ms"] = s.robot.dwell_s * 1000.0;

    if (!s.controller_config_yaml.empty()) {
      const YAML::Node over = YAML::Load(s.controller_config_yaml);
      if (over.IsMap()) merge(root, over);
    }
  } catch (const YAML::Exception& e) {
    out.error = "deriving the scenario's cell configuration: " + e.msg;
    return out;
  }
  const std::string header = "# Derived by cellguard-hil for scenario '" + s.name + "' from " +
                             fs::absolute(base_path).string() + " (do not edit; re-run the rig)\n";
  out.controller_yaml = emit(root, header);
  if (!opt.robot_partition.empty() && opt.robot_partition != opt.partition) {
    YAML::Node robot = YAML::Clone(root);
    robot["link"]["partition"] = opt.robot_partition;
    out.robot_yaml = emit(robot, header + "# Robot side of the link relay (robot_state_loss fault).\n");
  } else {
    out.robot_yaml = out.controller_yaml;
  }
  return out;
}

}  // namespace cellguard::hil
