#include "cellguard/hil/cell_config.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "cellguard/link/security_params.hpp"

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

// The derived file lives in the output folder: the cell's PKI is named by absolute paths, the
// defaults (pki/... beside the base file) written out when the base relies on them.
void absolutise_security(YAML::Node root, const fs::path& base_dir) {
  YAML::Node sec = root["link"]["security"];
  if (sec.IsMap() && sec["enabled"].IsScalar() && sec["enabled"].Scalar() == "false") return;
  const link::SecurityParams d{};
  const std::pair<const char*, const std::string*> files[] = {
      {"identity_ca", &d.identity_ca},          {"permissions_ca", &d.permissions_ca},
      {"governance", &d.governance},            {"identity_certificate", &d.identity_certificate},
      {"private_key", &d.private_key},          {"permissions", &d.permissions}};
  for (const auto& [key, def] : files) {
    if (!sec[key].IsDefined()) sec[key] = *def;
    absolutise(sec, key, base_dir);
  }
}

std::string emit(const YAML::Node& n, const std::string& header) {
  YAML::Emitter em;
  em.SetDoublePrecision(9);
  em << n;
  return header + em.c_str() + "\n";
}

YAML::Node load_base(const std::string& base_path, std::string& error) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(base_path);
  } catch (const YAML::Exception& e) {
    error = base_path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg;
    return {};
  }
  if (!root.IsMap()) {
    error = base_path + ": the cell file must be a mapping";
    return {};
  }
  const fs::path base_dir = fs::absolute(fs::path(base_path)).parent_path();
  absolutise(root["camera"], "calibration_file", base_dir);
  absolutise(root["kinect"], "extrinsics_file", base_dir);
  absolutise(root["kinect"], "calibration_file", base_dir);
  absolutise_security(root, base_dir);
  return root;
}

}  // namespace

DerivedConfig merge_cell_config(const std::string& base_path, const std::string& overrides, const std::string& header) {
  DerivedConfig out;
  YAML::Node root = load_base(base_path, out.error);
  if (!out.ok()) return out;
  try {
    const YAML::Node over = YAML::Load(overrides);
    if (!over.IsMap()) {
      out.error = "the overrides must be a YAML mapping";
      return out;
    }
    merge(root, over);
  } catch (const YAML::Exception& e) {
    out.error = "merging over " + base_path + ": " + e.msg;
    return out;
  }
  out.controller_yaml = emit(root, header);
  out.robot_yaml = out.controller_yaml;
  return out;
}

DerivedConfig derive_cell_config(const std::string& base_path, const Scenario& s, const DeriveOptions& opt) {
  DerivedConfig out;
  YAML::Node root = load_base(base_path, out.error);
  if (!out.ok()) return out;
  const fs::path out_dir(opt.out_dir);
  try {
    root["camera"]["enabled"] = !opt.sensor_node;
    root["camera"]["source"] = "shm:" + opt.camera_shm;
    root["link"]["subscribe_obstacles"] = opt.sensor_node;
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
    sim["tool_radius_m"] = s.robot.tool_radius_m;  // the robot reports the TCP ball the judge uses

    if (!opt.cell_override_yaml.empty()) {
      const YAML::Node over = YAML::Load(opt.cell_override_yaml);
      if (!over.IsMap()) {
        out.error = "the cell override must be a YAML mapping";
        return out;
      }
      merge(root, over);
    }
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
    // The relay between them is one process with one domain per side (relay.hpp): the robot
    // side on the next domain id.
    const YAML::Node dom = root["link"]["domain_id"];
    const int d = dom.IsScalar() ? dom.as<int>() : 0;
    robot["link"]["domain_id"] = d < 230 ? d + 1 : d - 1;
    out.robot_yaml = emit(robot, header + "# Robot side of the link relay (robot_state_loss fault).\n");
  } else {
    out.robot_yaml = out.controller_yaml;
  }
  return out;
}

}  // namespace cellguard::hil
