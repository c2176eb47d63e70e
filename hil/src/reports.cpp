#include "cellguard/hil/reports.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cellguard/core/names.hpp"
#include "cellguard/hil/world.hpp"

namespace cellguard::hil {

namespace {

using nlohmann::json;

void write_timeline_csv(const std::string& path, const Timeline& tl) {
  std::ofstream f(path);
  f << "t_s,x_m,y_m,z_m,speed_mps,planned_speed_mps,robot_stop,applied_mode,controller_mode\n";
  std::size_t k = 0;
  std::int64_t next = 0;
  for (const RobotSample& r : tl.robot) {
    if (r.t_ns < next) continue;
    next = r.t_ns + 10'000'000;  // 100 Hz is plenty for plots
    while (k + 1 < tl.ticks.size() && tl.ticks[k + 1].now_ns <= r.t_ns) ++k;
    const auto it = std::lower_bound(tl.ticks.begin(), tl.ticks.end(), r.override_seq,
                                     [](const TickSample& t, std::uint64_t s) { return t.override_seq < s; });
    const char* applied = r.protective_stop ? "robot_stop"
                          : (it != tl.ticks.end() && it->override_seq == r.override_seq) ? mode_name(it->mode)
                                                                                          : "unknown";
    const char* ctrl = tl.ticks.empty() ? "unknown" : mode_name(tl.ticks[k].mode);
    char line[320];
    std::snprintf(line, sizeof line, "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%s,%s\n", tl.scenario_s(r.t_ns), r.pos_m.x(),
                  r.pos_m.y(), r.pos_m.z(), r.vel_mps.norm(), r.planned_mps.norm(), r.stopping() ? 1 : 0, applied, ctrl);
    f << line;
  }
}

void write_tracking_csv(const std::string& path, const Timeline& tl) {
  std::ofstream f(path);
  f << "t_s,joint,truth_x,truth_y,truth_z,raw_x,raw_y,raw_z,kalman_x,kalman_y,kalman_z,kalman_valid\n";
  for (const TrackingSample& t : tl.tracking) {
    char line[320];
    std::snprintf(line, sizeof line, "%.4f,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d\n",
                  tl.scenario_s(t.capture_ns), joint_name(t.joint), t.truth_m.x(), t.truth_m.y(), t.truth_m.z(),
                  t.measured_m.x(), t.measured_m.y(), t.measured_m.z(), t.filtered_m.x(), t.filtered_m.y(),
                  t.filtered_m.z(), t.filtered_valid ? 1 : 0);
    f << line;
  }
}

void write_latency_csv(const std::string& path, const JudgeResult& jr) {
  std::ofstream f(path);
  f << "t_s,stream,e2e_ms,ingest_ms,link_ms\n";
  static const char* const kNames[] = {"camera", "kinect", "robot", "external_skeleton"};
  for (const LatencySample& s : jr.latency_samples) {
    char line[160];
    std::snprintf(line, sizeof line, "%.4f,%s,%.4f,%.4f,%.4f\n", s.t_s, kNames[static_cast<int>(s.stream)], s.e2e_ms,
                  s.ingest_ms, s.link_ms);
    f << line;
  }
}

/// Ground truth for the plots: the scenario's primitives every 50 ms.
void write_world_json(const std::string& path, const Scenario& s, double rho_m) {
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["reference"] = s.reference;
  j["rho_m"] = rho_m;
  j["robot"] = {{"start_m", {s.robot.start_m.x(), s.robot.start_m.y(), s.robot.start_m.z()}},
                {"target_m", {s.robot.target_m.x(), s.robot.target_m.y(), s.robot.target_m.z()}},
                {"tool_radius_m", s.robot.tool_radius_m}};
  json frames = json::array();
  for (double t = 0.0; t <= s.duration_s + 1e-9; t += 0.05) {
    const WorldFrame w = world_at(s, t);
    json fr;
    fr["t_s"] = t;
    json prims = json::array();
    auto tagj = [&](const PrimitiveTag& tag) {
      const bool person = tag.owner == PrimitiveTag::Owner::kPerson;
      return json{{"owner", person ? "person" : "obstacle"},
                  {"index", tag.index},
                  {"part", core::enum_name(core::kBodyPartNames, tag.part)}};
    };
    for (std::uint32_t i = 0; i < w.scene.sphere_count; ++i) {
      const auto& p = w.scene.spheres[i];
      prims.push_back({{"type", "sphere"}, {"c", {p.center_m.x, p.center_m.y, p.center_m.z}}, {"r", p.radius_m},
                       {"tag", tagj(w.sphere_tag[i])}});
    }
    for (std::uint32_t i = 0; i < w.scene.capsule_count; ++i) {
      const auto& p = w.scene.capsules[i];
      prims.push_back({{"type", "capsule"}, {"a", {p.a_m.x, p.a_m.y, p.a_m.z}}, {"b", {p.b_m.x, p.b_m.y, p.b_m.z}},
                       {"r", p.radius_m}, {"tag", tagj(w.capsule_tag[i])}});
    }
    for (std::uint32_t i = 0; i < w.scene.box_count; ++i) {
      const auto& p = w.scene.boxes[i];
      prims.push_back({{"type", "box"}, {"min", {p.min_m.x, p.min_m.y, p.min_m.z}}, {"max", {p.max_m.x, p.max_m.y, p.max_m.z}},
                       {"tag", tagj(w.box_tag[i])}});
    }
    for (std::uint32_t i = 0; i < w.scene.cylinder_count; ++i) {
      const auto& p = w.scene.cylinders[i];
      prims.push_back({{"type", "cylinder"}, {"base", {p.base_m.x, p.base_m.y, p.base_m.z}}, {"r", p.radius_m},
                       {"h", p.height_m}, {"tag", tagj(w.cylinder_tag[i])}});
    }
    fr["primitives"] = prims;
    json people = json::array();
    for (const PersonSpec& p : s.people) {
      if (!present(p, t)) {
        people.push_back(nullptr);
        continue;
      }
      const BodyPose pose = pose_at(p, t);
      json joints;
      for (std::size_t k = 0; k < kJointCount; ++k) {
        joints[joint_name(static_cast<core::JointId>(k))] = {pose.joint[k].x(), pose.joint[k].y(), pose.joint[k].z()};
      }
      people.push_back(joints);
    }
    fr["people"] = people;
    frames.push_back(fr);
  }
  j["frames"] = frames;
  json names = json::array();
  for (const ObstacleSpec& o : s.obstacles) names.push_back(o.name);
  j["obstacle_names"] = names;
  json pnames = json::array();
  for (const PersonSpec& p : s.people) pnames.push_back(p.name);
  j["person_names"] = pnames;
  std::ofstream(path) << j.dump(1);
}

std::string num(const json& v, int decimals = 1) {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v.get<double>());
  return b;
}

}  // namespace

std::string summary_table(const std::vector<ScenarioOutcome>& outs) {
  std::ostringstream t;
  char line[512];
  std::snprintf(line, sizeof line, "%-26s %-7s %5s %8s %13s %9s %22s %10s %6s  %s\n", "scenario", "verdict", "coll",
                "minsep_m", "ssm c/m ms", "react_ms", "e2e p50/p99/max ms", "stop_ms", "target", "failed checks / notes");
  t << line;
  t << std::string(144, '-') << "\n";
  for (const ScenarioOutcome& o : outs) {
    const json& r = o.report;
    std::string e2e = "-";
    std::string fails;
    if (!r.is_null()) {
      const json& e = r["e2e_latency_ms"];
      if (e.is_object() && e["n"].get<std::size_t>() > 0) {
        e2e = num(e["p50"]) + "/" + num(e["p99"]) + "/" + num(e["max"]);
      }
      for (const json& c : r["checks"]) {
        if (c["judged"].get<bool>() && !c["pass"].get<bool>()) {
          fails += (fails.empty() ? "" : ", ") + c["name"].get<std::string>();
        }
      }
    }
    if (!o.error.empty()) fails += (fails.empty() ? "" : "; ") + o.error.substr(0, o.error.find('\n'));
    const std::string verdict = o.interrupted ? "ABORT" : (o.pass ? "pass" : "FAIL");
    // SSM violation time against the truth, constant / measured human speed (SR-03).
    std::string ssm = "-";
    if (!r.is_null() && r.contains("ssm") && r["ssm"]["people"].get<bool>()) {
      ssm = num(r["ssm"]["constant"]["violation_ms"], 0) + "/" + num(r["ssm"]["measured"]["violation_ms"], 0);
    }
    std::snprintf(line, sizeof line, "%-26s %-7s %5s %8s %13s %9s %22s %10s %6s  %s\n", o.name.c_str(), verdict.c_str(),
                  r.is_null() ? "-" : std::to_string(r["collisions"].get<int>()).c_str(),
                  r.is_null() ? "-" : num(r["min_separation_m"], 3).c_str(), ssm.c_str(),
                  r.is_null() ? "-" : num(r["reaction_ms"]).c_str(), e2e.c_str(),
                  r.is_null() ? "-" : num(r["stop_after_fault_ms"]).c_str(),
                  r.is_null() ? "-" : (r["reached_target"].get<bool>() ? "yes" : "no"), fails.c_str());
    t << line;
  }
  return t.str();
}

/// The targets over the whole run (raw figures, then the judged bounds with allowances).
json targets(const std::vector<ScenarioOutcome>& outs, std::string& text) {
  int collisions = 0;
  int contacts_at_rest = 0;
  std::string at_rest_in;
  double reaction_max = -1e9;
  double reaction_bound = 0.0;
  std::string reaction_at;
  double p99_max = -1.0;
  std::string p99_at;
  double stale_margin = 1e9;
  std::string stale_at;
  double stale_value = 0.0;
  double stale_bound = 0.0;
  double loss_margin = 1e9;
  std::string loss_at;
  double loss_value = 0.0;
  double loss_bound = 0.0;
  for (const ScenarioOutcome& o : outs) {
    const json& r = o.report;
    if (r.is_null()) continue;
    collisions += r["collisions"].get<int>();
    const int at_rest = r.value("contacts_at_rest", 0);  // absent in reports older than the split
    if (at_rest > 0) {
      contacts_at_rest += at_rest;
      at_rest_in += (at_rest_in.empty() ? "" : ", ") + o.name;
    }
    if (r["reaction_ms"].is_number()) {
      for (const json& c : r["checks"]) {
        if (c["name"] == "reaction_ms" && c["judged"].get<bool>() && r["reaction_ms"].get<double>() > reaction_max) {
          reaction_max = r["reaction_ms"].get<double>();
          reaction_bound = c["bound"].get<double>();
          reaction_at = o.name;
        }
      }
    }
    if (r["e2e_latency_ms"]["n"].get<std::size_t>() > 0 && r["e2e_latency_ms"]["p99"].get<double>() > p99_max) {
      p99_max = r["e2e_latency_ms"]["p99"].get<double>();
      p99_at = o.name;
    }
    for (const json& f : r["faults"]) {
      if (!f["judged"].get<bool>()) continue;
      const std::string k = f["kind"].get<std::string>();
      const bool controller_loss = k == "kill_controller" || k == "hang_controller";
      const json& v = controller_loss ? f["robot_stop_ms"] : f["controller_stop_ms"];
      if (!v.is_number()) continue;
      const double margin = f["bound_ms"].get<double>() - v.get<double>();
      const std::string where = o.name + "/" + k + (f.contains("stream") ? ":" + f["stream"].get<std::string>() : "");
      if (controller_loss && margin < loss_margin) {
        loss_margin = margin;
        loss_value = v.get<double>();
        loss_bound = f["bound_ms"].get<double>();
        loss_at = where;
      } else if (!controller_loss && margin < stale_margin) {
        stale_margin = margin;
        stale_value = v.get<double>();
        stale_bound = f["bound_ms"].get<double>();
        stale_at = where;
      }
    }
  }
  json t;
  t["collisions"] = collisions;
  char b[1024];
  std::snprintf(b, sizeof b,
                "Targets (raw figures, no allowance):\n"
                "  collisions                 %d (target 0) %s\n",
                collisions, collisions == 0 ? "met" : "MISSED");
  text = b;
  t["contacts_at_rest"] = contacts_at_rest;
  std::snprintf(b, sizeof b, "  contacts with the robot at rest %d%s%s%s (judged per scenario: contact_at_rest)\n", contacts_at_rest,
                at_rest_in.empty() ? "" : " [", at_rest_in.c_str(), at_rest_in.empty() ? "" : "]");
  text += b;
  if (!reaction_at.empty()) {
    t["reaction_ms_max"] = {{"value", reaction_max}, {"bound", reaction_bound}, {"scenario", reaction_at}};
    std::snprintf(b, sizeof b, "  reaction, worst            %.1f ms (target <= %.1f ms) %s [%s]\n", reaction_max,
                  reaction_bound, reaction_max <= reaction_bound ? "met" : "missed", reaction_at.c_str());
    text += b;
  }
  if (!p99_at.empty()) {
    t["e2e_latency_p99_ms_max"] = {{"value", p99_max}, {"bound", 5.0}, {"scenario", p99_at}};
    std::snprintf(b, sizeof b, "  e2e latency p99, worst     %.2f ms (target <= 5 ms) %s [%s]\n", p99_max,
                  p99_max <= 5.0 ? "met" : "missed", p99_at.c_str());
    text += b;
  }
  if (!stale_at.empty()) {
    t["stale_input_stop_ms_worst"] = {{"value", stale_value}, {"bound", stale_bound}, {"fault", stale_at}};
    std::snprintf(b, sizeof b, "  stale-input stop, worst    %.1f ms (target <= %.1f ms: max_age + 2 loop periods) %s [%s]\n",
                  stale_value, stale_bound, stale_margin >= 0.0 ? "met" : "missed", stale_at.c_str());
    text += b;
  }
  if (!loss_at.empty()) {
    t["controller_loss_stop_ms_worst"] = {{"value", loss_value}, {"bound", loss_bound}, {"fault", loss_at}};
    std::snprintf(b, sizeof b, "  controller lost, robot stop %.1f ms (target <= %.1f ms: override deadline + 1 robot period) %s [%s]\n",
                  loss_value, loss_bound, loss_margin >= 0.0 ? "met" : "missed", loss_at.c_str());
    text += b;
  }
  text += "  (verdicts apply the allowances written in the scenario files; see hil/README.md)\n";
  return t;
}

json scenario_report(const Scenario& s, const JudgeResult& jr, const JudgeConfig& jcfg, const RunReport& run) {
  json rep = jr.to_json();
  rep["scenario"] = s.name;
  rep["file"] = std::filesystem::absolute(s.file).string();
  rep["description"] = s.description;
  rep["reference"] = s.reference;
  rep["requirements"] = s.requirements;
  rep["kinect_path"] = s.kinect == KinectMode::kDepth ? "depth" : "skeleton";
  rep["duration_s"] = s.duration_s;
  rep["allowance_note"] = s.allowance_note;
  rep["bounds"] = {{"rho_m", jcfg.rho_m},
                   {"loop_period_ms", jcfg.loop_period_ms},
                   {"camera_frame_ms", jcfg.camera_frame_ms},
                   {"robot_period_ms", jcfg.robot_period_ms},
                   {"override_deadline_ms", jcfg.override_deadline_ms},
                   {"max_age_ms", {{"camera", jcfg.max_age_ms[0]},
                                   {"kinect", jcfg.max_age_ms[1]},
                                   {"robot", jcfg.max_age_ms[2]},
                                   {"external_skeleton", jcfg.max_age_ms[3]}}}};
  rep["run"] = {{"t0_ns", run.t0_ns},
                {"end_ns", run.end_ns},
                {"cell_override", run.cell_override},
                {"controller_exit_status", run.controller_status},
                {"robot_exit_status", run.robot_status},
                {"record_log_complete", run.record_log_complete},
                {"record_log_note", run.record_log_note},
                {"record_log_ticks", run.record_log_ticks},
                {"replay_consistent", run.replay_consistent},
                {"robot_samples", run.robot_samples},
                {"robot_rows_skipped", run.robot_rows_skipped},
                {"camera_frames", run.camera_frames},
                {"camera_frames_late", run.camera_frames_late},
                {"camera_max_render_ms", static_cast<double>(run.camera_max_render_ns) * 1e-6},
                {"kinect_frames", run.kinect_frames},
                {"kinect_frames_late", run.kinect_frames_late},
                {"dds_overrides_seen", jr.dds_overrides_seen},
                {"dds_overrides_matched", jr.dds_overrides_matched},
                {"link_relay", run.link_relay},
                {"sensor_priority", run.sensor_priority},
                {"robot_priority", run.robot_priority},
                {"controller_nice", run.controller_nice},
                {"partition", run.partition},
                {"error", run.error}};
  return rep;
}

void write_plot_data(const std::string& dir, const Scenario& s, const Timeline& tl, const JudgeResult& jr,
                     double rho_m) {
  const std::filesystem::path d(dir);
  write_timeline_csv((d / "timeline.csv").string(), tl);
  write_latency_csv((d / "latency.csv").string(), jr);
  if (!tl.tracking.empty()) write_tracking_csv((d / "tracking.csv").string(), tl);
  write_world_json((d / "world.json").string(), s, rho_m);
}

}  // namespace cellguard::hil
