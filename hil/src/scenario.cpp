// Strict scenario parser on the tree's one strict YAML reader (config/yaml_reader.hpp): every
// key known, every value typed and range-checked, every error with the YAML position
// (file:line:column: key: reason, 1-based).
#include "cellguard/hil/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cellguard/config/yaml_reader.hpp"
#include "cellguard/core/names.hpp"

namespace cellguard::hil {

namespace {

using config::yaml::Context;
using config::yaml::Position;
using config::yaml::position;
using config::yaml::Section;

// Scene coordinates beyond this are certainly a typo (the cell is a few metres wide).
constexpr double kMaxCoordM = 20.0;
constexpr double kMaxDurationS = 600.0;

std::string index_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

class Parser {
 public:
  explicit Parser(Context& ctx) : ctx_(ctx) {}

  void parse(const YAML::Node& root, Scenario& s);

 private:
  Section child(Section& parent, const char* key) = delete;

  void error(const YAML::Node& n, const std::string& key, const std::string& reason) {
    ctx_.error(position(n), key, reason);
  }

  /// [x, y, z] with every coordinate in [lo, hi].
  void vec3(Section& sec, const char* key, Eigen::Vector3d& out, double lo = -kMaxCoordM, double hi = kMaxCoordM) {
    core::Vec3 v{out.x(), out.y(), out.z()};
    const std::size_t before = ctx_.errors.size();
    sec.vec3(key, v);
    if (ctx_.errors.size() != before || !sec.present(key)) return;
    for (const double c : {v.x, v.y, v.z}) {
      if (c < lo || c > hi) {
        char b[96];
        std::snprintf(b, sizeof b, "every coordinate must be in [%g, %g]", lo, hi);
        sec.error(key, b);
        return;
      }
    }
    out = {v.x, v.y, v.z};
  }

  /// A name from a fixed set (an enum's name table); reason names the set.
  template <class E>
  bool name(Section& sec, const char* key, const core::EnumNames& names, E& out, const char* what) {
    std::string v;
    const std::size_t before = ctx_.errors.size();
    sec.text(key, v);
    if (ctx_.errors.size() != before || !sec.present(key)) return false;
    if (core::parse_enum(names, v.c_str(), out)) return true;
    std::string list;
    for (std::size_t i = 0; i < names.count; ++i) list += (i == 0 ? "" : " | ") + std::string(names.entries[i].name);
    sec.error(key, "unknown " + std::string(what) + " '" + v + "' (" + list + ")");
    return false;
  }

  std::optional<sim::Colour> colour(Section& sec) {
    if (sec.present("grey") && sec.present("colour_bgr")) {
      sec.take("grey");
      sec.take("colour_bgr");
      sec.error("colour_bgr", "give either grey or colour_bgr, not both");
      return std::nullopt;
    }
    if (sec.present("grey")) {
      std::int64_t g = 0;
      const std::size_t before = ctx_.errors.size();
      sec.integer("grey", g, 0, 255);
      if (ctx_.errors.size() != before) return std::nullopt;
      return sim::grey(static_cast<std::uint8_t>(g));
    }
    if (sec.present("colour_bgr")) {
      std::array<std::uint32_t, 3> bgr{};
      std::uint32_t n = 0;
      const std::size_t before = ctx_.errors.size();
      sec.uintegers("colour_bgr", bgr.data(), 3, &n);
      if (ctx_.errors.size() != before) return std::nullopt;
      if (n != 3 || bgr[0] > 255 || bgr[1] > 255 || bgr[2] > 255) {
        sec.error("colour_bgr", "must be a list of 3 integers [b, g, r] in 0..255");
        return std::nullopt;
      }
      return sim::Colour{static_cast<std::uint8_t>(bgr[0]), static_cast<std::uint8_t>(bgr[1]),
                         static_cast<std::uint8_t>(bgr[2])};
    }
    return std::nullopt;
  }

  /// A track: [x, y, z] (fixed) or a non-empty list of {t_s, at_m} in non-decreasing time.
  Track track(Section& sec, const char* key, double duration_s) {
    const YAML::Node n = sec.child(key);
    const std::string path = sec.path_of(key);
    std::vector<Waypoint> pts;
    if (n.IsSequence() && n.size() == 3 && n[0].IsScalar()) {
      std::array<double, 3> a{};
      bool ok = true;
      for (std::size_t i = 0; i < 3; ++i) {
        double c = 0.0;
        if (!n[i].IsScalar() || n[i].Tag() == "!" || !YAML::convert<double>::decode(n[i], c) || !std::isfinite(c)) {
          error(n[i], index_path(path, i), "must be a finite number");
          ok = false;
        } else if (c < -kMaxCoordM || c > kMaxCoordM) {
          error(n[i], index_path(path, i), "must be in [-20, 20]");
          ok = false;
        }
        a[i] = c;
      }
      if (ok) pts.push_back({0.0, Eigen::Vector3d(a[0], a[1], a[2])});
      return Track(std::move(pts));
    }
    if (!n.IsSequence() || n.size() == 0) {
      sec.error(key, "must be [x, y, z] or a non-empty list of {t_s, at_m} waypoints");
      return Track();
    }
    double last_t = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n.size(); ++i) {
      Section w(ctx_, n[i], index_path(path, i), position(n[i]));
      if (!n[i].IsMap()) continue;
      if (!w.present("t_s") || !w.present("at_m")) {
        ctx_.error(w.where(), w.path(), "a waypoint needs t_s and at_m");
        w.take("t_s");
        w.take("at_m");
        continue;
      }
      double t = -1.0;
      Eigen::Vector3d at = Eigen::Vector3d::Zero();
      const std::size_t before = ctx_.errors.size();
      w.number("t_s", t, 0.0, duration_s);
      vec3(w, "at_m", at);
      if (ctx_.errors.size() != before) continue;
      if (t < last_t) {
        w.error("t_s", "waypoints must be in non-decreasing time");
        continue;
      }
      last_t = t;
      pts.push_back({t, at});
    }
    return Track(std::move(pts));
  }

  void visibility(Section& sec, double duration_s, double& from_s, double& until_s) {
    if (!sec.present("present")) return;
    Section v(ctx_, sec.child("present"), sec.path_of("present"), sec.child_position("present"));
    v.number("from_s", from_s, 0.0, duration_s);
    v.number("until_s", until_s, 0.0, duration_s);
    if (from_s >= until_s) ctx_.error(v.where(), v.path(), "from_s must be before until_s");
  }

  void parse_robot(Section& root, Scenario& s);
  void parse_obstacles(Section& root, Scenario& s);
  void parse_people(Section& root, Scenario& s);
  void parse_lighting(Section& root, Scenario& s);
  void parse_faults(Section& root, Scenario& s);
  void parse_expect(Section& root, Scenario& s);
  void parse_contact_at_rest(Section& n, Expectations& e);
  void parse_reaction(Section& n, Expectations& e);
  void parse_ssm_expect(Section& n, Expectations& e);
  void parse_camera_expect(Section& n, Expectations& e);
  void parse_tracking(Section& n, Expectations& e);
  void parse_timing(Section& sec, const char* key, TimingExpect& out, bool allow_auto);
  void parse_modes(Section& sec, const char* key, std::vector<core::SafetyMode>& out);
  void parse_requirements(Section& root, Scenario& s);
  void check_names(const YAML::Node& root, const Scenario& s);

  Context& ctx_;
};

void Parser::parse_robot(Section& root, Scenario& s) {
  if (!root.present("robot")) {
    ctx_.error(root.where(), "robot", "missing: the robot's programme (start_m, target_m, speed_mps, accel_mps2)");
    return;
  }
  Section n(ctx_, root.child("robot"), "robot", root.child_position("robot"));
  RobotSpec& r = s.robot;
  vec3(n, "start_m", r.start_m);
  vec3(n, "target_m", r.target_m);
  n.number("speed_mps", r.speed_mps, 0.01, 2.0);
  n.number("accel_mps2", r.accel_mps2, 0.05, 20.0);
  n.boolean("repeat", r.repeat);
  n.number("dwell_s", r.dwell_s, 0.0, 60.0);
  n.number("tool_radius_m", r.tool_radius_m, 0.0, 0.5);
  n.number("reach_tolerance_m", r.reach_tolerance_m, 0.001, 0.5);
  if ((r.target_m - r.start_m).norm() < 0.01) {
    n.error("target_m", "target must be at least 1 cm from start");
  }
}

void Parser::parse_obstacles(Section& root, Scenario& s) {
  if (!root.present("obstacles")) return;
  const YAML::Node list = root.child("obstacles");
  if (!list.IsSequence()) {
    root.error("obstacles", "must be a list");
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section o(ctx_, list[i], index_path("obstacles", i), position(list[i]));
    if (!list[i].IsMap()) continue;
    ObstacleSpec ob;
    ob.name = "obstacle" + std::to_string(i);
    o.text("name", ob.name);
    if (!o.present("shape")) {
      ctx_.error(o.where(), o.path_of("shape"), "missing (sphere | capsule | box | cylinder)");
      continue;
    }
    if (!name(o, "shape", kShapeKindNames, ob.shape, "shape")) continue;
    const char* shape = enum_name(kShapeKindNames, ob.shape);
    // Keys that belong to other shapes are errors: a typo in a safety scenario is not a default.
    auto forbid = [&](const char* k, bool allowed) {
      if (!allowed && o.present(k)) {
        o.take(k);
        o.error(k, std::string("not used by shape ") + shape);
      }
    };
    forbid("radius_m", ob.shape != ShapeKind::kBox);
    forbid("height_m", ob.shape == ShapeKind::kCylinder);
    forbid("size_m", ob.shape == ShapeKind::kBox);
    forbid("axis_m", ob.shape == ShapeKind::kCapsule);
    if (ob.shape != ShapeKind::kBox) o.number("radius_m", ob.radius_m, 0.005, 2.0);
    if (ob.shape == ShapeKind::kCylinder) o.number("height_m", ob.height_m, 0.005, 3.0);
    if (ob.shape == ShapeKind::kBox) vec3(o, "size_m", ob.size_m, 0.005, 5.0);
    if (ob.shape == ShapeKind::kCapsule) vec3(o, "axis_m", ob.axis_m);
    if (const auto c = colour(o)) ob.colour = *c;
    if (!o.present("path")) {
      ctx_.error(o.where(), o.path_of("path"), "missing: [x, y, z] or a list of {t_s, at_m}");
      continue;
    }
    ob.path = track(o, "path", s.duration_s);
    visibility(o, s.duration_s, ob.from_s, ob.until_s);
    s.obstacles.push_back(std::move(ob));
  }
}

void Parser::parse_people(Section& root, Scenario& s) {
  if (!root.present("people")) return;
  const YAML::Node list = root.child("people");
  if (!list.IsSequence()) {
    root.error("people", "must be a list");
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section o(ctx_, list[i], index_path("people", i), position(list[i]));
    if (!list[i].IsMap()) continue;
    PersonSpec ps;
    ps.name = "person" + std::to_string(i);
    o.text("name", ps.name);
    std::int64_t id = ps.id;
    o.integer("id", id, 0, 1'000'000);
    ps.id = static_cast<std::uint32_t>(id);
    if (const auto c = colour(o)) ps.colour = *c;
    if (o.present("facing_deg")) {
      double f = 0.0;
      const std::size_t before = ctx_.errors.size();
      o.number("facing_deg", f, -360.0, 360.0);
      if (ctx_.errors.size() == before) ps.facing_deg = f;
    }
    if (!o.present("torso")) {
      ctx_.error(o.where(), o.path_of("torso"), "missing: every person needs a torso track");
      continue;
    }
    ps.torso = track(o, "torso", s.duration_s);
    for (auto [k, t] : {std::pair{"head", &ps.head}, std::pair{"hand_left", &ps.hand_left},
                        std::pair{"hand_right", &ps.hand_right}, std::pair{"elbow_left", &ps.elbow_left},
                        std::pair{"elbow_right", &ps.elbow_right}}) {
      if (o.present(k)) *t = track(o, k, s.duration_s);
    }
    visibility(o, s.duration_s, ps.from_s, ps.until_s);
    if (o.present("kinect_hidden")) {
      Section h(ctx_, o.child("kinect_hidden"), o.path_of("kinect_hidden"), o.child_position("kinect_hidden"));
      ps.hidden_from_s = 0.0;
      ps.hidden_until_s = s.duration_s + 1.0;
      h.number("from_s", ps.hidden_from_s, 0.0, s.duration_s);
      h.number("until_s", ps.hidden_until_s, 0.0, s.duration_s + 1.0);
      if (ps.hidden_from_s >= ps.hidden_until_s) ctx_.error(h.where(), h.path(), "from_s must be before until_s");
      if (s.kinect == KinectMode::kDepth) {
        ctx_.error(h.where(), h.path(), "only the skeleton path can hide a person from the Kinect (kinect: skeleton)");
      }
    }
    s.people.push_back(std::move(ps));
  }
  if (s.people.size() > kMaxScenarioPeople) {
    root.error("people", "at most " + std::to_string(kMaxScenarioPeople) + " people");
  }
}

void Parser::parse_lighting(Section& root, Scenario& s) {
  if (!root.present("lighting")) return;
  const YAML::Node list = root.child("lighting");
  if (!list.IsSequence()) {
    root.error("lighting", "must be a list of {t_s, gain[, ramp_s]}");
    return;
  }
  double last = -1.0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section k(ctx_, list[i], index_path("lighting", i), position(list[i]));
    if (!list[i].IsMap()) continue;
    if (!k.present("t_s") || !k.present("gain")) {
      ctx_.error(k.where(), k.path(), "needs t_s and gain");
      k.take("t_s");
      k.take("gain");
      k.take("ramp_s");
      continue;
    }
    LightKey key;
    k.number("t_s", key.t_s, 0.0, s.duration_s);
    k.number("gain", key.gain, 0.05, 4.0);
    k.number("ramp_s", key.ramp_s, 0.0, 60.0);
    if (key.t_s < last) k.error("t_s", "lighting keys must be in non-decreasing time");
    last = key.t_s;
    s.lighting.push_back(key);
  }
}

void Parser::parse_faults(Section& root, Scenario& s) {
  if (!root.present("faults")) return;
  const YAML::Node list = root.child("faults");
  if (!list.IsSequence()) {
    root.error("faults", "must be a list");
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section f(ctx_, list[i], index_path("faults", i), position(list[i]));
    if (!list[i].IsMap()) continue;
    FaultSpec fs;
    fs.line = f.where().line;
    if (!f.present("t_s") || !f.present("kind")) {
      ctx_.error(f.where(), f.path(), "a fault needs t_s and kind");
      for (const char* k : {"t_s", "kind", "stream", "duration_s", "delay_ms", "gain"}) f.take(k);
      continue;
    }
    f.number("t_s", fs.t_s, 0.0, s.duration_s);
    if (!name(f, "kind", kFaultKindNames, fs.kind, "fault")) {
      for (const char* k : {"stream", "duration_s", "delay_ms", "gain"}) f.take(k);
      continue;
    }
    const char* kind = fault_name(fs.kind);
    auto not_used = [&](const char* k) {
      f.take(k);
      f.error(k, std::string("not used by fault ") + kind);
    };
    const bool sensor = fs.kind == FaultKind::kDrop || fs.kind == FaultKind::kFreeze || fs.kind == FaultKind::kDelay ||
                        fs.kind == FaultKind::kCorrupt;
    if (sensor) {
      if (!f.present("stream")) {
        ctx_.error(f.where(), f.path_of("stream"), "sensor faults need stream: camera | kinect");
        for (const char* k : {"duration_s", "delay_ms", "gain"}) f.take(k);
        continue;
      }
      if (!name(f, "stream", kSensorStreamNames, fs.stream, "stream")) {
        for (const char* k : {"duration_s", "delay_ms", "gain"}) f.take(k);
        continue;
      }
    } else if (f.present("stream")) {
      not_used("stream");
    }
    if (fs.kind == FaultKind::kDelay) {
      if (!f.present("delay_ms")) ctx_.error(f.where(), f.path_of("delay_ms"), "a delay fault needs delay_ms");
      f.number("delay_ms", fs.delay_ms, 1.0, 10'000.0);
    } else if (f.present("delay_ms")) {
      not_used("delay_ms");
    }
    if (fs.kind == FaultKind::kLighting) {
      if (!f.present("gain")) ctx_.error(f.where(), f.path_of("gain"), "a lighting fault needs gain");
      f.number("gain", fs.gain, 0.05, 4.0);
    } else if (f.present("gain")) {
      not_used("gain");
    }
    if (fs.kind == FaultKind::kKillController && f.present("duration_s")) {
      f.take("duration_s");
      f.error("duration_s", "kill_controller is final (no duration)");
    } else {
      f.number("duration_s", fs.duration_s, 0.0, s.duration_s);
    }
    s.faults.push_back(fs);
  }
  std::stable_sort(s.faults.begin(), s.faults.end(), [](const FaultSpec& a, const FaultSpec& b) { return a.t_s < b.t_s; });
  int kills = 0;
  for (const FaultSpec& f : s.faults) kills += f.kind == FaultKind::kKillController ? 1 : 0;
  if (kills > 1) root.error("faults", "at most one kill_controller fault");
}

void Parser::parse_timing(Section& sec, const char* key, TimingExpect& out, bool allow_auto) {
  if (!sec.present(key)) return;
  const YAML::Node n = sec.child(key);
  if (n.IsScalar() && n.Scalar() == "off") {
    out.set = false;
    return;
  }
  Section t(ctx_, n, sec.path_of(key), sec.child_position(key));
  if (!n.IsMap()) return;
  out.set = true;
  const YAML::Node m = t.child("max_ms");
  if (m.IsDefined()) {
    if (m.IsScalar() && m.Scalar() == "auto") {
      if (!allow_auto) t.error("max_ms", "no automatic bound for this figure; give a number");
      out.max_ms = -1.0;
    } else {
      t.number("max_ms", out.max_ms, 0.0, 60'000.0);
    }
  }
  t.number("allowance_ms", out.allowance_ms, 0.0, 10'000.0);
}

void Parser::parse_modes(Section& sec, const char* key, std::vector<core::SafetyMode>& out) {
  if (!sec.present(key)) return;
  const YAML::Node n = sec.child(key);
  const std::string path = sec.path_of(key);
  if (!n.IsSequence()) {
    sec.error(key, "must be a list of modes");
    return;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    core::SafetyMode m{};
    if (!n[i].IsScalar()) {
      error(n[i], index_path(path, i), "must be a mode name");
    } else if (!parse_mode(n[i].Scalar(), m)) {
      std::string list;
      for (std::size_t k = 0; k < core::kSafetyModeNames.count; ++k) {
        list += (k == 0 ? "" : " | ") + std::string(core::kSafetyModeNames.entries[k].name);
      }
      error(n[i], index_path(path, i), "unknown mode '" + n[i].Scalar() + "' (" + list + ")");
    } else {
      out.push_back(m);
    }
  }
}

// `requirements: [SR-04, SR-03]`: the SPEC §10 requirements the scenario verifies.
void Parser::parse_requirements(Section& root, Scenario& s) {
  if (!root.present("requirements")) return;
  const YAML::Node n = root.child("requirements");
  if (!n.IsSequence() || n.size() == 0) {
    root.error("requirements", "must be a non-empty list of requirement IDs, e.g. [SR-04, SR-03]");
    return;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string key = index_path("requirements", i);
    if (!n[i].IsScalar()) {
      error(n[i], key, "must be a string");
      continue;
    }
    const std::string v = n[i].Scalar();
    const auto digit = [&](std::size_t k) { return std::isdigit(static_cast<unsigned char>(v[k])) != 0; };
    const bool well_formed = v.size() == 5 && v.compare(0, 3, "SR-") == 0 && digit(3) && digit(4);
    if (!well_formed) {
      error(n[i], key, "'" + v + "' is not a requirement ID (SR- and two digits, SPEC §10)");
    } else if (std::find(s.requirements.begin(), s.requirements.end(), v) != s.requirements.end()) {
      error(n[i], key, "'" + v + "' is listed twice");
    } else {
      s.requirements.push_back(v);
    }
  }
}

void Parser::parse_expect(Section& root, Scenario& s) {
  if (!root.present("expect")) return;
  Section n(ctx_, root.child("expect"), "expect", root.child_position("expect"));
  Expectations& e = s.expect;
  std::int64_t collisions = e.max_collisions;
  n.integer("collisions", collisions, 0, 1000);
  e.max_collisions = static_cast<int>(collisions);
  parse_contact_at_rest(n, e);
  if (n.present("min_separation_m")) {
    double v = 0.0;
    const std::size_t before = ctx_.errors.size();
    n.number("min_separation_m", v, 0.0, 5.0);
    if (ctx_.errors.size() == before) e.min_separation_m = v;
  }
  if (n.present("reached_target")) {
    bool v = false;
    const std::size_t before = ctx_.errors.size();
    n.boolean("reached_target", v);
    if (ctx_.errors.size() == before) e.reached_target = v;
  }
  parse_modes(n, "modes_seen", e.modes_seen);
  parse_modes(n, "modes_not_seen", e.modes_not_seen);
  parse_modes(n, "modes_any", e.modes_any);
  if (n.present("hazard")) {
    std::string v;
    n.text("hazard", v);
    if (v == "within_rho") {
      e.hazard_expected = true;
    } else if (v == "none") {
      e.hazard_expected = false;
    } else {
      n.error("hazard", "must be within_rho or none");
    }
  }
  parse_reaction(n, e);
  parse_ssm_expect(n, e);
  parse_timing(n, "e2e_latency_p99", e.e2e_p99, false);
  parse_timing(n, "stop_after_fault", e.stop_after_fault, true);
  parse_camera_expect(n, e);
  parse_tracking(n, e);
}

// `contact_at_rest: {allowed: true, reason: "..."}`: a contact with the robot at standstill is
// acceptable in this scenario, and why (the judge fails it otherwise).
void Parser::parse_contact_at_rest(Section& n, Expectations& e) {
  if (n.present("contact_at_rest")) {
    const YAML::Node m = n.child("contact_at_rest");
    Section cr(ctx_, m, "expect.contact_at_rest", n.child_position("contact_at_rest"));
    if (!m.IsMap()) {
      ctx_.error(cr.where(), cr.path(), "must be {allowed: true|false, reason: \"why\"}");
    } else {
      if (!cr.present("allowed") || !cr.present("reason")) {
        ctx_.error(cr.where(), cr.path(), "needs allowed and reason (why a contact with the robot at rest is acceptable here)");
      }
      cr.boolean("allowed", e.contact_at_rest_allowed);
      cr.text("reason", e.contact_at_rest_reason);
      if (cr.present("reason") && e.contact_at_rest_reason.find_first_not_of(" \t") == std::string::npos) {
        cr.error("reason", "must say why (a non-empty string)");
      }
    }
  }
}

// `reaction: off | auto | N` or `{max_ms, allowance_ms, modes, hazard_of, onset, part}`.
void Parser::parse_reaction(Section& n, Expectations& e) {
  if (n.present("reaction")) {
    const YAML::Node r = n.child("reaction");
    if (r.IsScalar()) {
      parse_timing(n, "reaction", e.reaction, true);
    } else {
      Section rs(ctx_, r, "expect.reaction", n.child_position("reaction"));
      if (r.IsMap()) {
        e.reaction.set = true;
        const YAML::Node m = rs.child("max_ms");
        if (m.IsDefined()) {
          if (m.IsScalar() && m.Scalar() == "auto") {
            e.reaction.max_ms = -1.0;
          } else {
            rs.number("max_ms", e.reaction.max_ms, 0.0, 60'000.0);
          }
        }
        rs.number("allowance_ms", e.reaction.allowance_ms, 0.0, 10'000.0);
        parse_modes(rs, "modes", e.reaction_modes);
        rs.text("hazard_of", e.hazard_of);
        name(rs, "onset", kOnsetNames, e.onset, "onset");
        if (rs.present("part")) {
          core::BodyPart part{};
          if (name(rs, "part", core::kBodyPartNames, part, "part")) e.hazard_part = part;
        }
      }
    }
  }
}

// `ssm: off | {max_violation_ms: N}`.
void Parser::parse_ssm_expect(Section& n, Expectations& e) {
  if (n.present("ssm")) {
    const YAML::Node m = n.child("ssm");
    if (m.IsScalar() && m.Scalar() == "off") {
      e.ssm.set = false;
    } else {
      Section ss(ctx_, m, "expect.ssm", n.child_position("ssm"));
      e.ssm.set = true;
      if (!m.IsMap()) {
        ctx_.error(ss.where(), ss.path(), "must be off or {max_violation_ms: N}");
      } else {
        ss.number("max_violation_ms", e.ssm.max_violation_ms, 0.0, 600'000.0);
      }
    }
  }
}

// `camera_obstacles: {min, max, fraction}` and `camera_phantom: {max_area_ratio, margin_px, fraction}`.
void Parser::parse_camera_expect(Section& n, Expectations& e) {
  if (n.present("camera_obstacles")) {
    Section c(ctx_, n.child("camera_obstacles"), "expect.camera_obstacles", n.child_position("camera_obstacles"));
    if (n.child("camera_obstacles").IsMap()) {
      e.camera_obstacles.set = true;
      const auto cap = static_cast<std::int64_t>(core::kMaxObstacles);
      std::int64_t lo = e.camera_obstacles.min;
      std::int64_t hi = e.camera_obstacles.max;
      c.integer("min", lo, 0, cap);
      c.integer("max", hi, 0, cap);
      e.camera_obstacles.min = static_cast<std::uint32_t>(lo);
      e.camera_obstacles.max = static_cast<std::uint32_t>(hi);
      c.number("fraction", e.camera_obstacles.fraction, 0.0, 1.0);
      if (e.camera_obstacles.min > e.camera_obstacles.max) {
        ctx_.error(c.where(), c.path(), "min must not exceed max");
      }
    }
  }
  if (n.present("camera_phantom")) {
    Section c(ctx_, n.child("camera_phantom"), "expect.camera_phantom", n.child_position("camera_phantom"));
    if (n.child("camera_phantom").IsMap()) {
      e.camera_phantom.set = true;
      c.number("max_area_ratio", e.camera_phantom.max_area_ratio, 1.0, 100.0);
      c.number("margin_px", e.camera_phantom.margin_px, 0.0, 1e7);
      c.number("fraction", e.camera_phantom.fraction, 0.0, 1.0);
    }
  }
}

// `tracking: {max_rmse_m, joints, axis, person}`.
void Parser::parse_tracking(Section& n, Expectations& e) {
  if (n.present("tracking")) {
    Section t(ctx_, n.child("tracking"), "expect.tracking", n.child_position("tracking"));
    if (n.child("tracking").IsMap()) {
      e.tracking.set = true;
      t.number("max_rmse_m", e.tracking.max_rmse_m, 0.001, 1.0);
      if (t.present("joints")) {
        const YAML::Node j = t.child("joints");
        e.tracking.joints.clear();
        if (!j.IsSequence() || j.size() == 0) {
          t.error("joints", "must be a non-empty list of joint names");
        } else {
          for (std::size_t i = 0; i < j.size(); ++i) {
            core::JointId id{};
            if (j[i].IsScalar() && parse_joint(j[i].Scalar(), id)) {
              e.tracking.joints.push_back(id);
            } else {
              error(j[i], index_path("expect.tracking.joints", i),
                    "unknown joint '" + (j[i].IsScalar() ? j[i].Scalar() : std::string("?")) + "'");
            }
          }
        }
      }
      if (t.present("axis")) {
        std::string v;
        t.text("axis", v);
        if (v == "x" || v == "y" || v == "z") {
          e.tracking.axis = v[0] - 'x';
        } else {
          t.error("axis", "must be x, y or z");
        }
      }
      t.text("person", e.tracking.person);
    }
  }
}

void Parser::check_names(const YAML::Node& root, const Scenario& s) {
  if (s.expect.tracking.set) {
    const Position at = position(root["expect"]["tracking"]);
    if (s.people.empty()) {
      ctx_.error(at, "expect.tracking", "needs a person in the scene");
    } else if (!s.expect.tracking.person.empty()) {
      const bool found = std::any_of(s.people.begin(), s.people.end(),
                                     [&](const PersonSpec& p) { return p.name == s.expect.tracking.person; });
      if (!found) {
        ctx_.error(position(root["expect"]["tracking"]["person"]), "expect.tracking.person", "no person of that name");
      }
    }
  }
  if (!s.expect.hazard_of.empty()) {
    const bool found =
        std::any_of(s.obstacles.begin(), s.obstacles.end(), [&](const ObstacleSpec& o) { return o.name == s.expect.hazard_of; }) ||
        std::any_of(s.people.begin(), s.people.end(), [&](const PersonSpec& p) { return p.name == s.expect.hazard_of; });
    if (!found) {
      ctx_.error(position(root["expect"]["reaction"]["hazard_of"]), "expect.reaction.hazard_of",
                 "no obstacle or person of that name");
    }
  }
}

void Parser::parse(const YAML::Node& doc, Scenario& s) {
  {
    Section root(ctx_, doc, "", {1, 1});
    if (!doc.IsMap()) return;
    if (root.present("name")) {
      std::string v;
      root.text("name", v);
      const bool ok = !v.empty() && v.size() <= 64 && std::all_of(v.begin(), v.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
      });
      if (ok) {
        s.name = v;
      } else {
        root.error("name", "must be 1..64 characters of a-z, 0-9, _ and - (it names the output folder)");
      }
    }
    root.text("description", s.description);
    root.text("reference", s.reference);
    root.text("allowance_note", s.allowance_note);
    parse_requirements(root, s);
    if (!root.present("duration_s")) {
      ctx_.error(root.where(), "duration_s", "missing: how long the scenario runs, seconds");
    } else {
      root.number("duration_s", s.duration_s, 0.5, kMaxDurationS);
    }
    root.integer("seed", s.seed);
    name(root, "kinect", kKinectModeNames, s.kinect, "kinect mode");
    if (root.present("skeleton_noise")) {
      Section n(ctx_, root.child("skeleton_noise"), "skeleton_noise", root.child_position("skeleton_noise"));
      n.number("sigma_m", s.skeleton_noise.sigma_m, 0.0, 0.5);
      n.number("dropout", s.skeleton_noise.dropout, 0.0, 0.9);
      n.number("confidence", s.skeleton_noise.confidence, 0.0, 1.0);
    }
    parse_robot(root, s);
    parse_lighting(root, s);
    parse_obstacles(root, s);
    parse_people(root, s);
    parse_faults(root, s);
    parse_expect(root, s);
    if (root.present("controller_config")) {
      const YAML::Node c = root.child("controller_config");
      if (!c.IsMap()) {
        root.error("controller_config", "must be a mapping merged over the derived cell configuration");
      } else {
        YAML::Emitter em;
        em << c;
        s.controller_config_yaml = em.c_str();
      }
    }
  }  // unknown keys are reported as the sections close
  check_names(doc, s);
}

}  // namespace

double Scenario::light_gain(double t_s) const noexcept {
  // Keys from the lighting list and kLighting faults, in time order; a key steps (or ramps)
  // from the gain in force before it.
  double gain = 1.0;
  struct Key {
    double t;
    double g;
    double ramp;
  };
  std::array<Key, 64> keys{};
  std::size_t n = 0;
  for (const LightKey& k : lighting) {
    if (n < keys.size()) keys[n++] = {k.t_s, k.gain, k.ramp_s};
  }
  for (const FaultSpec& f : faults) {
    if (f.kind == FaultKind::kLighting && n < keys.size()) keys[n++] = {f.t_s, f.gain, 0.0};
  }
  std::stable_sort(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(n),
                   [](const Key& a, const Key& b) { return a.t < b.t; });
  for (std::size_t i = 0; i < n; ++i) {
    const Key& k = keys[i];
    if (t_s < k.t) break;
    if (k.ramp > 0.0 && t_s < k.t + k.ramp) {
      gain = gain + (k.g - gain) * (t_s - k.t) / k.ramp;
      break;
    }
    gain = k.g;
  }
  return gain;
}

bool Scenario::has_fault(FaultKind k) const noexcept {
  return std::any_of(faults.begin(), faults.end(), [k](const FaultSpec& f) { return f.kind == k; });
}

ScenarioResult parse_scenario_string(const std::string& text, const std::string& file) {
  Context ctx;
  ctx.file = file;
  ScenarioResult r;
  Scenario s;
  s.file = file;
  s.name = std::filesystem::path(file).stem().string();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ctx.error({e.mark.is_null() ? 0 : e.mark.line + 1, e.mark.is_null() ? 0 : e.mark.column + 1}, "<syntax>", e.msg);
    r.errors = ctx.errors;
    return r;
  }
  try {
    Parser(ctx).parse(root, s);
  } catch (const YAML::Exception& e) {
    ctx.error({e.mark.is_null() ? 0 : e.mark.line + 1, e.mark.is_null() ? 0 : e.mark.column + 1}, "<structure>", e.msg);
  }
  if (!root.IsMap() && ctx.errors.empty()) ctx.error({1, 1}, "<document>", "must be a mapping");
  r.errors = ctx.errors;
  if (r.errors.empty()) r.scenario = std::move(s);
  return r;
}

ScenarioResult parse_scenario_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    ScenarioResult r;
    r.errors.push_back({path, 0, 0, "<file>", "cannot open the file"});
    return r;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario_string(ss.str(), path);
}

const char* mode_name(core::SafetyMode m) noexcept { return core::enum_name(core::kSafetyModeNames, m); }

bool parse_mode(const std::string& s, core::SafetyMode& out) noexcept {
  return core::parse_enum(core::kSafetyModeNames, s.c_str(), out);
}

const char* joint_name(core::JointId j) noexcept { return core::enum_name(core::kJointIdNames, j); }

bool parse_joint(const std::string& s, core::JointId& out) noexcept {
  return core::parse_enum(core::kJointIdNames, s.c_str(), out);
}

const char* fault_name(FaultKind k) noexcept { return core::enum_name(kFaultKindNames, k); }

const char* stream_name(StreamSel s) noexcept { return core::enum_name(kStreamSelNames, s); }

}  // namespace cellguard::hil
