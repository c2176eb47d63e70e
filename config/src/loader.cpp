#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>

#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "embedded.hpp"
#include "filestorage_reader.hpp"
#include "cellguard/config/yaml_reader.hpp"
#include "security_section.hpp"

namespace cellguard::config {

std::string ConfigError::format() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + key + ": " + reason;
}

namespace {

using yaml::Context;
using yaml::Position;
using yaml::Section;

constexpr const char* kEmbeddedPrefix = "<embedded>/";

/// Reads a calibration file (OpenCV FileStorage, by cellguard's own reader: filestorage_reader.hpp)
/// for a path relative to the YAML file (or absolute), from disk or from the embedded set.
/// Returns false with a reason; the caller names the file (`shown`) in front of it.
struct Resolver {
  std::string base_dir;
  bool embedded{false};

  bool open(const std::string& rel, filestorage::Document& doc, std::string& shown, std::string& error) const {
    if (embedded && !std::filesystem::path(rel).is_absolute()) {
      for (std::size_t i = 0; i < embedded::kFileCount; ++i) {
        if (rel == embedded::kFiles[i].path) {
          shown = std::string(kEmbeddedPrefix) + rel;
          return filestorage::Document::parse(std::string_view(embedded::kFiles[i].data, embedded::kFiles[i].size), doc,
                                              error);
        }
      }
      error = "no such embedded file";
      return false;
    }
    const std::filesystem::path p = std::filesystem::path(rel).is_absolute() ? std::filesystem::path(rel)
                                                                            : std::filesystem::path(base_dir) / rel;
    shown = p.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      error = "file not found";
      return false;
    }
    const auto size = std::filesystem::file_size(p, ec);
    if (ec || size > filestorage::kMaxFileBytes) {
      error = ec ? "cannot be read"
                 : "larger than " + std::to_string(filestorage::kMaxFileBytes / 1024) + " KiB (a calibration file is a few KiB)";
      return false;
    }
    std::ifstream in(p, std::ios::binary);
    std::string bytes(static_cast<std::size_t>(size), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!in || in.gcount() != static_cast<std::streamsize>(bytes.size())) {
      error = "cannot be read";
      return false;
    }
    return filestorage::Document::parse(bytes, doc, error);
  }
};

/// Camera calibration (SPEC §3.1): camera_matrix, distortion_coefficients (4, 5 or 8),
/// image_width, image_height, camera_from_world (4x4, metres); validated by core::CameraModel.
bool load_camera_calibration(const filestorage::Document& fs, camera::Calibration& cal, std::string& error) {
  filestorage::Matrix k;
  filestorage::Matrix d;
  filestorage::Matrix t;
  if (!fs.matrix("camera_matrix", 3, 3, k, error)) return false;
  if (!fs.matrix("distortion_coefficients", 0, 0, d, error)) return false;
  const int nd = d.rows * d.cols;
  if (!(d.rows == 1 || d.cols == 1) || !(nd == 4 || nd == 5 || nd == 8)) {
    error = "distortion_coefficients: must hold 4, 5 or 8 values";
    return false;
  }
  if (!fs.matrix("camera_from_world", 4, 4, t, error)) return false;
  int w = 0;
  int h = 0;
  if (!fs.integer("image_width", w, error) || !fs.integer("image_height", h, error)) return false;
  if (k.at(0, 1) != 0.0 || k.at(1, 0) != 0.0 || k.at(2, 0) != 0.0 || k.at(2, 1) != 0.0 || k.at(2, 2) != 1.0) {
    error = "camera_matrix: must be [fx 0 cx; 0 fy cy; 0 0 1]";
    return false;
  }
  camera::Calibration c;
  c.intrinsics.fx = k.at(0, 0);
  c.intrinsics.fy = k.at(1, 1);
  c.intrinsics.cx = k.at(0, 2);
  c.intrinsics.cy = k.at(1, 2);
  for (int i = 0; i < nd; ++i) c.intrinsics.dist[static_cast<std::size_t>(i)] = d.data[static_cast<std::size_t>(i)];
  c.intrinsics.width = w;
  c.intrinsics.height = h;
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) c.camera_from_world(r, col) = t.at(r, col);
  }
  if (c.intrinsics.cx < 0.0 || c.intrinsics.cx > w || c.intrinsics.cy < 0.0 || c.intrinsics.cy > h) {
    error = "camera_matrix: principal point outside the image";
    return false;
  }
  core::CameraModel model;
  if (const core::Status s = model.init(c.intrinsics, c.camera_from_world); !s.ok()) {
    error = std::string(s.field) + ": " + s.reason;
    return false;
  }
  cal = c;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Reading every key of the cell table (core/param_table.hpp)
// ---------------------------------------------------------------------------------------------

/// The sections of one document, created on first use for each key path prefix. Sections are
/// closed children first (reverse order of creation), which reports the keys nobody asked for.
class Document {
 public:
  Document(Context& ctx, const YAML::Node& root) : ctx_(ctx) {
    sections_.push_back({"", std::make_unique<Section>(ctx, root, "", Position{1, 1})});
  }
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;
  ~Document() {
    while (!sections_.empty()) sections_.pop_back();
  }

  /// The section of a dotted path ("camera.threshold"); "" is the root.
  Section& section(const std::string& path) {
    for (auto& s : sections_) {
      if (s.path == path) return *s.section;
    }
    const auto dot = path.rfind('.');
    Section& parent = section(dot == std::string::npos ? std::string() : path.substr(0, dot));
    const std::string leaf = dot == std::string::npos ? path : path.substr(dot + 1);
    sections_.push_back(
        {path, std::make_unique<Section>(ctx_, parent.child(leaf.c_str()), path, parent.child_position(leaf.c_str()))});
    return *sections_.back().section;
  }
  /// The section holding a key and the key's last part.
  Section& section_of(const std::string& key, std::string& leaf) {
    const auto dot = key.rfind('.');
    leaf = dot == std::string::npos ? key : key.substr(dot + 1);
    return section(dot == std::string::npos ? std::string() : key.substr(0, dot));
  }

 private:
  struct Entry {
    std::string path;
    std::unique_ptr<Section> section;
  };
  Context& ctx_;
  std::vector<Entry> sections_;
};

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

/// "must be in [lo, hi] unit" (or its one-sided and 0-is-off forms), from the row.
std::string range_reason(const core::Param& r) {
  const std::string unit = r.unit[0] != '\0' ? std::string(" ") + r.unit : std::string();
  std::string range;
  if (r.lo == r.hi) {
    range = "must be " + format_number(r.lo) + unit;
  } else if (std::isinf(r.hi)) {
    range = "must be at least " + format_number(r.lo) + unit;
  } else {
    range = "must be in [" + format_number(r.lo) + ", " + format_number(r.hi) + "]" + unit;
  }
  if ((r.flags & core::kParamZeroIsOff) != 0U) range = "must be 0 (off) or " + range.substr(std::string("must be ").size());
  return range;
}

bool in_range(const core::Param& r, double v) {
  if ((r.flags & core::kParamZeroIsOff) != 0U && v == 0.0) return true;
  return v >= r.lo && v <= r.hi;
}

template <class T>
void read_integer(Section& s, const char* leaf, T& out, const core::Param& r) {
  std::int64_t v = static_cast<std::int64_t>(out);
  const std::int64_t lo = std::is_signed_v<T> ? static_cast<std::int64_t>(std::numeric_limits<T>::min()) : 0;
  const std::int64_t hi = static_cast<std::uint64_t>(std::numeric_limits<T>::max()) >
                                  static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                              ? std::numeric_limits<std::int64_t>::max()
                              : static_cast<std::int64_t>(std::numeric_limits<T>::max());
  Context& ctx = s.context();
  const std::size_t before = ctx.errors.size();
  s.integer(leaf, v, lo, hi);
  if (ctx.errors.size() != before || !s.present(leaf)) return;
  if (!in_range(r, static_cast<double>(v))) {
    ctx.error(ctx.position_of(r.key), r.key, range_reason(r) + ", got " + std::to_string(v));
    return;
  }
  out = static_cast<T>(v);
}

/// Lengths read for lists that share a length member (they must agree).
struct ListLengths {
  struct Entry {
    std::uint32_t* count;
    std::string key;
    std::uint32_t length;
  };
  std::vector<Entry> entries;
};

void read_param(Document& doc, const core::Param& r, void* owner, ListLengths& lists) {
  using core::ParamType;
  std::string leaf_s;
  Section& s = doc.section_of(r.key, leaf_s);
  const char* leaf = leaf_s.c_str();
  Context& ctx = s.context();
  const std::size_t before = ctx.errors.size();
  auto check = [&](double v) {
    if (ctx.errors.size() == before && s.present(leaf) && !in_range(r, v)) {
      ctx.error(ctx.position_of(r.key), r.key, range_reason(r) + ", got " + format_number(v));
      return false;
    }
    return ctx.errors.size() == before;
  };
  switch (r.type) {
    case ParamType::kDouble: {
      double v = core::param_value<double>(r, owner);
      s.number(leaf, v);
      if (check(v)) core::param_value<double>(r, owner) = v;
      break;
    }
    case ParamType::kFloat: {
      float v = core::param_value<float>(r, owner);
      s.number(leaf, v);
      if (check(static_cast<double>(v))) core::param_value<float>(r, owner) = v;
      break;
    }
    case ParamType::kInt32: read_integer(s, leaf, core::param_value<std::int32_t>(r, owner), r); break;
    case ParamType::kUint32: read_integer(s, leaf, core::param_value<std::uint32_t>(r, owner), r); break;
    case ParamType::kUint64: read_integer(s, leaf, core::param_value<std::uint64_t>(r, owner), r); break;
    case ParamType::kInt64: read_integer(s, leaf, core::param_value<std::int64_t>(r, owner), r); break;
    case ParamType::kDurationMs: {
      std::int64_t ns = core::param_value<std::int64_t>(r, owner);
      s.millis(leaf, ns);
      if (check(static_cast<double>(ns) / 1e6)) core::param_value<std::int64_t>(r, owner) = ns;
      break;
    }
    case ParamType::kBool: s.boolean(leaf, core::param_value<bool>(r, owner)); break;
    case ParamType::kEnum: {
      std::vector<std::string> names;
      for (std::size_t i = 0; i < r.names->count; ++i) names.emplace_back(r.names->entries[i].name);
      std::size_t index = 0;
      if (s.choice(leaf, names, index)) {
        core::param_value<std::uint8_t>(r, owner) = static_cast<std::uint8_t>(r.names->entries[index].value);
      }
      break;
    }
    case ParamType::kVec3: {
      core::Vec3 v = core::param_value<core::Vec3>(r, owner);
      s.vec3(leaf, v);
      if (check(v.x) && check(v.y) && check(v.z)) core::param_value<core::Vec3>(r, owner) = v;
      break;
    }
    case ParamType::kDoubles:
    case ParamType::kDoubleList: {
      auto* values = static_cast<double*>(r.ref(owner));
      std::vector<double> v(values, values + r.size);
      std::uint32_t n = r.count != nullptr ? *r.count(owner) : r.size;
      s.numbers_into(leaf, v.data(), r.size, r.count != nullptr ? &n : nullptr);
      bool ok = true;
      for (std::uint32_t i = 0; i < n && ok; ++i) ok = check(v[i]);
      if (!ok) break;
      std::copy(v.begin(), v.end(), values);
      if (r.count != nullptr) lists.entries.push_back({r.count(owner), r.key, n});
      break;
    }
    case ParamType::kUint32List: {
      auto* values = static_cast<std::uint32_t*>(r.ref(owner));
      std::vector<std::uint32_t> v(values, values + r.size);
      std::uint32_t n = *r.count(owner);
      s.uintegers(leaf, v.data(), r.size, &n);
      bool ok = true;
      for (std::uint32_t i = 0; i < n && ok; ++i) ok = check(static_cast<double>(v[i]));
      if (!ok) break;
      std::copy(v.begin(), v.end(), values);
      lists.entries.push_back({r.count(owner), r.key, n});
      break;
    }
    case ParamType::kText: s.text(leaf, core::param_value<std::string>(r, owner)); break;
    case ParamType::kSection: break;  // entered by for_each_param
  }
}

/// Lists sharing a length member must have the same length; it becomes the member's value.
void settle_lists(Context& ctx, const ListLengths& lists) {
  for (std::size_t i = 0; i < lists.entries.size(); ++i) {
    const auto& first = lists.entries[i];
    bool seen_before = false;
    for (std::size_t k = 0; k < i; ++k) seen_before = seen_before || lists.entries[k].count == first.count;
    if (seen_before) continue;
    std::vector<const ListLengths::Entry*> group;
    for (const auto& e : lists.entries) {
      if (e.count == first.count) group.push_back(&e);
    }
    const bool same = std::all_of(group.begin(), group.end(), [&](const auto* e) { return e->length == first.length; });
    if (same) {
      *first.count = first.length;
      continue;
    }
    const std::string section = first.key.substr(0, first.key.rfind('.'));
    std::string names;
    for (std::size_t k = 0; k < group.size(); ++k) {
      const std::string leaf = group[k]->key.substr(group[k]->key.rfind('.') + 1);
      names += (k == 0 ? "" : (k + 1 == group.size() ? " and " : ", ")) + leaf;
    }
    ctx.error(ctx.position_of(section), section, names + " must have the same length");
  }
}

void read_cell_table(Document& doc, CellConfig& c) {
  ListLengths lists;
  core::for_each_param(kCellTable, &c, [&](const core::Param& r, void* owner) { read_param(doc, r, owner, lists); });
  settle_lists(doc.section("").context(), lists);
}

// ---------------------------------------------------------------------------------------------
// Keys that name files (relative to the YAML file)
// ---------------------------------------------------------------------------------------------

std::string relative_to(const Resolver& res, const std::string& path) {
  if (path.empty() || !std::filesystem::path(path).is_relative() || res.embedded) return path;
  return (std::filesystem::path(res.base_dir) / path).string();
}

void read_files(Document& doc, CellConfig& c, const Resolver& res) {
  Context& ctx = doc.section("").context();
  // Camera calibration: the file or, when none is named, the documented default.
  camera::CameraParams& p = c.camera;
  if (!p.calibration_file.empty()) {
    filestorage::Document fs;
    std::string shown;
    std::string error;
    camera::Calibration cal;
    if (!res.open(p.calibration_file, fs, shown, error) || !load_camera_calibration(fs, cal, error)) {
      ctx.error(ctx.position_of("camera.calibration_file"), "camera.calibration_file",
                (shown.empty() ? p.calibration_file : shown) + ": " + error);
    } else {
      c.camera_calibration = cal;
    }
  } else {
    c.camera_calibration = camera::default_calibration(camera::kDefaultCalibrationWidth, camera::kDefaultCalibrationHeight);
  }
  // Kinect extrinsics: inline or from a file, not both.
  kinect::KinectParams& k = c.kinect;
  const std::string& extrinsics_file = c.kinect_extrinsics_file;
  if (!extrinsics_file.empty()) {
    if (doc.section("kinect").present("extrinsics")) {
      ctx.error(ctx.position_of("kinect.extrinsics_file"), "kinect.extrinsics_file",
                "give either kinect.extrinsics or kinect.extrinsics_file, not both");
    } else {
      filestorage::Document fs;
      std::string shown;
      std::string error;
      filestorage::Matrix t;
      if (!res.open(extrinsics_file, fs, shown, error) || !fs.matrix("world_from_kinect", 4, 4, t, error)) {
        ctx.error(ctx.position_of("kinect.extrinsics_file"), "kinect.extrinsics_file",
                  (shown.empty() ? extrinsics_file : shown) + ": " + error);
      } else {
        for (int r = 0; r < 4; ++r) {
          for (int col = 0; col < 4; ++col) {
            k.extrinsics.world_from_kinect[static_cast<std::size_t>(r * 4 + col)] = t.at(r, col);
          }
        }
      }
    }
  }
  k.source.fakenect_dump = relative_to(res, k.source.fakenect_dump);
  c.robot.trajectory_file = relative_to(res, c.robot.trajectory_file);
  // The DDS Security files: against the YAML file's folder, or for the embedded default the
  // folder it stands for (the PKI is made per cell, never embedded).
  detail::resolve_security_paths(c.link.security, res.embedded ? std::string(default_config_dir()) : res.base_dir);
}

// A module's validate() result, reported at the YAML position of its field; a range problem
// in the words of its table row. A key already reported (while it was read) is not repeated.
void report(Context& ctx, const core::Status& s) {
  if (s.ok()) return;
  for (const ConfigError& e : ctx.errors) {
    if (e.key == s.field) return;
  }
  std::string reason = s.reason;
  if (std::string(s.reason) == core::kReasonOutOfRange) {
    if (const core::Param* r = core::find_param(kCellTable, s.field)) reason = range_reason(*r);
  }
  ctx.error(ctx.position_of(s.field), s.field, reason);
}

void cross_check(Context& ctx, const CellConfig& c) {
  const auto& streams = c.supervisor.streams;
  const auto& cam = streams[static_cast<std::size_t>(core::StreamId::kCamera)];
  const auto& kin = streams[static_cast<std::size_t>(core::StreamId::kKinect)];
  const auto& rob = streams[static_cast<std::size_t>(core::StreamId::kRobot)];
  const auto& ext = streams[static_cast<std::size_t>(core::StreamId::kExternalSkeleton)];
  const link::LinkParams& l = c.link;
  auto err = [&ctx](const char* key, const std::string& why) { ctx.error(ctx.position_of(key), key, why); };

  const bool camera_stream = c.camera_enabled || l.subscribe_obstacles;
  const bool kinect_stream = c.kinect.enabled || l.subscribe_skeletons;
  if (c.camera_enabled && l.subscribe_obstacles) {
    err("link.subscribe_obstacles", "the camera stream comes either from camera.enabled or from DDS, not both");
  }
  if (c.kinect.enabled && l.subscribe_skeletons) {
    err("link.subscribe_skeletons", "the Kinect stream comes either from kinect.enabled or from DDS, not both");
  }
  if (cam.required && !camera_stream) {
    err("watchdog.camera.required", "is true but no camera stream is configured (camera.enabled, link.subscribe_obstacles)");
  }
  if (kin.required && !kinect_stream) {
    err("watchdog.kinect.required", "is true but no Kinect stream is configured (kinect.enabled, link.subscribe_skeletons)");
  }
  if (ext.required && !l.subscribe_external_skeletons) {
    err("watchdog.external_skeleton.required", "is true but link.subscribe_external_skeletons is false");
  }
  if (c.camera_enabled && c.camera.source.empty()) err("camera.source", "must name a source when camera.enabled is true");
  if (l.publish_obstacles && !c.camera_enabled) err("link.publish_obstacles", "needs camera.enabled");
  if (l.publish_skeletons && !c.kinect.enabled) err("link.publish_skeletons", "needs kinect.enabled");
  // The link deadline is part of the robot's reaction time: while the controller is dead or
  // hung the robot keeps its last override for up to the deadline (SR-02).
  if (l.override_deadline_ns < 2 * c.supervisor.period_ns) {
    err("link.override_deadline_ms", "must be at least two loop periods (loop.period_ms)");
  }
  if (static_cast<double>(l.override_deadline_ns) > c.supervisor.ssm.t_r_s * 1e9) {
    err("link.override_deadline_ms", "must not exceed the SSM reaction time ssm.t_r_s, which must cover it");
  }
  if (c.robot.max_tcp_speed_mps < c.supervisor.limits.max_tcp_speed_mps) {
    err("robot_interface.max_tcp_speed_mps", "must be at least limits.max_tcp_speed_mps, or valid overrides are refused");
  }
  if (c.robot.adapter == robot::AdapterKind::kSim && c.robot.sim.stop_decel_mps2 < c.supervisor.ssm.a_stop_mps2) {
    err("robot_interface.sim.stop_decel_mps2", "must be at least ssm.a_stop_mps2 (the braking the SSM assumes)");
  }
  if (rob.max_age_ns < 2 * c.robot.period_ns) {
    err("watchdog.robot.max_age_ms", "must be at least two robot_interface.period_ms");
  }
}

LoadResult load(const std::string& text, const std::string& name, const Resolver& res, const LoadOptions& opt) {
  LoadResult out;
  Context ctx;
  ctx.file = name;
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    out.errors.push_back(ConfigError{name, e.mark.is_null() ? 0 : e.mark.line + 1,
                                     e.mark.is_null() ? 0 : e.mark.column + 1, "(document)",
                                     "YAML syntax error: " + e.msg});
    return out;
  }
  if (!doc.IsDefined() || doc.IsNull() || !doc.IsMap()) {
    out.errors.push_back(ConfigError{name, 1, 1, "(document)", "must be a YAML mapping of sections"});
    return out;
  }
  CellConfig c;
  c.source_file = name;
  {
    Document sections(ctx, doc);
    read_cell_table(sections, c);
    read_files(sections, c, res);
  }  // unknown keys are reported as the sections close
  {
    // Ranges per module (each reports its first problem), then the combinations. A value that
    // failed to parse kept its default, so these still say something true about the file.
    report(ctx, core::validate(c.supervisor));
    report(ctx, rt::validate(c.loop));
    if (c.camera_enabled) report(ctx, c.camera.validate());
    if (c.kinect.enabled) report(ctx, kinect::validate(c.kinect));
    report(ctx, link::validate(c.link));
    report(ctx, robot::validate(c.robot));
    if (c.name.empty()) ctx.error(ctx.position_of("cell.name"), "cell.name", "must not be empty");
    cross_check(ctx, c);
    if (ctx.errors.empty()) detail::check_link_security(ctx, c, opt);
  }
  // A key two tables read (loop.period_ms) reports its problem once.
  for (const ConfigError& e : ctx.errors) {
    const bool dup = std::any_of(out.errors.begin(), out.errors.end(), [&](const ConfigError& o) {
      return o.line == e.line && o.column == e.column && o.key == e.key && o.reason == e.reason;
    });
    if (!dup) out.errors.push_back(e);
  }
  if (out.errors.empty()) out.config = std::move(c);
  return out;
}

const embedded::File* embedded_file(const char* path) {
  for (std::size_t i = 0; i < embedded::kFileCount; ++i) {
    if (std::string(embedded::kFiles[i].path) == path) return &embedded::kFiles[i];
  }
  return nullptr;
}

}  // namespace

LoadResult load_string(const std::string& text, const std::string& name, const std::string& base_dir) {
  return load_string(text, name, base_dir, LoadOptions{});
}

LoadResult load_string(const std::string& text, const std::string& name, const std::string& base_dir,
                       const LoadOptions& options) {
  return load(text, name, Resolver{base_dir, false}, options);
}

LoadResult load_file(const std::string& path) { return load_file(path, LoadOptions{}); }

LoadResult load_file(const std::string& path, const LoadOptions& options) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    LoadResult r;
    r.errors.push_back(ConfigError{path, 0, 0, "(file)", "cannot be read"});
    return r;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::filesystem::path p(path);
  return load(ss.str(), path, Resolver{p.has_parent_path() ? p.parent_path().string() : std::string("."), false},
              options);
}

const std::string& default_yaml() {
  static const std::string text = [] {
    const embedded::File* f = embedded_file("cell.yaml");
    return f == nullptr ? std::string() : std::string(f->data, f->size);
  }();
  return text;
}

LoadResult load_default() { return load_default(LoadOptions{}); }

LoadResult load_default(const LoadOptions& options) {
  return load(default_yaml(), std::string(kEmbeddedPrefix) + "cell.yaml", Resolver{"", true}, options);
}

const char* default_config_dir() noexcept {
  // The build's config/ folder, or the package's /etc/cellguard where the build tree is absent.
  std::error_code ec;
  static const bool built = std::filesystem::is_directory(CELLGUARD_DEFAULT_CONFIG_DIR, ec) ||
                            !std::filesystem::is_directory("/etc/cellguard", ec);
  return built ? CELLGUARD_DEFAULT_CONFIG_DIR : "/etc/cellguard";
}

}  // namespace cellguard::config
