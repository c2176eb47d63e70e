#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "embedded.hpp"
#include "yaml_reader.hpp"

namespace cellguard::config {

std::string ConfigError::format() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + key + ": " + reason;
}

namespace {

using detail::Context;
using detail::Position;
using detail::Section;

constexpr const char* kEmbeddedPrefix = "<embedded>/";

/// Opens a FileStorage for a path relative to the YAML file (or absolute), from disk or from
/// the embedded set. Returns false with a reason.
struct Resolver {
  std::string base_dir;
  bool embedded{false};

  bool open(const std::string& rel, cv::FileStorage& fs, std::string& shown, std::string& error) const {
    if (embedded && !std::filesystem::path(rel).is_absolute()) {
      for (std::size_t i = 0; i < embedded::kFileCount; ++i) {
        if (rel == embedded::kFiles[i].path) {
          shown = std::string(kEmbeddedPrefix) + rel;
          try {
            fs.open(std::string(embedded::kFiles[i].data, embedded::kFiles[i].size),
                    cv::FileStorage::READ | cv::FileStorage::MEMORY);
          } catch (const cv::Exception& e) {
            error = "not a readable OpenCV FileStorage file: " + e.msg;
            return false;
          }
          return fs.isOpened() || (error = "not a readable OpenCV FileStorage file", false);
        }
      }
      error = "no such embedded file";
      return false;
    }
    const std::filesystem::path p = std::filesystem::path(rel).is_absolute() ? std::filesystem::path(rel)
                                                                            : std::filesystem::path(base_dir) / rel;
    shown = p.string();
    if (!std::filesystem::is_regular_file(p)) {
      error = "file not found: " + shown;
      return false;
    }
    try {
      fs.open(shown, cv::FileStorage::READ);
    } catch (const cv::Exception& e) {
      error = shown + ": not a readable OpenCV FileStorage file: " + e.msg;
      return false;
    }
    if (!fs.isOpened()) {
      error = shown + ": not a readable OpenCV FileStorage file";
      return false;
    }
    return true;
  }
};

bool read_matrix(const cv::FileStorage& fs, const char* name, int rows, int cols, cv::Mat& out, std::string& error) {
  const cv::FileNode n = fs[name];
  if (n.empty()) {
    error = std::string(name) + ": missing";
    return false;
  }
  try {
    n >> out;
  } catch (const cv::Exception&) {
    error = std::string(name) + ": not an opencv-matrix";
    return false;
  }
  if (out.empty() || (rows > 0 && out.rows != rows) || (cols > 0 && out.cols != cols)) {
    error = std::string(name) + ": must be a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
    return false;
  }
  out.convertTo(out, CV_64F);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      if (!std::isfinite(out.at<double>(r, c))) {
        error = std::string(name) + ": non-finite entry";
        return false;
      }
    }
  }
  return true;
}

bool read_int(const cv::FileStorage& fs, const char* name, int& out, std::string& error) {
  const cv::FileNode n = fs[name];
  if (n.empty() || !n.isInt()) {
    error = std::string(name) + ": missing or not an integer";
    return false;
  }
  out = static_cast<int>(n);
  return true;
}

/// Camera calibration (SPEC §3.1): camera_matrix, distortion_coefficients (4, 5 or 8),
/// image_width, image_height, camera_from_world (4x4, metres); validated by core::CameraModel.
bool load_camera_calibration(cv::FileStorage& fs, camera::Calibration& cal, std::string& error) {
  cv::Mat k;
  cv::Mat d;
  cv::Mat t;
  if (!read_matrix(fs, "camera_matrix", 3, 3, k, error)) return false;
  if (!read_matrix(fs, "distortion_coefficients", 0, 0, d, error)) return false;
  const int nd = static_cast<int>(d.total());
  if (!(d.rows == 1 || d.cols == 1) || !(nd == 4 || nd == 5 || nd == 8)) {
    error = "distortion_coefficients: must hold 4, 5 or 8 values";
    return false;
  }
  if (!read_matrix(fs, "camera_from_world", 4, 4, t, error)) return false;
  int w = 0;
  int h = 0;
  if (!read_int(fs, "image_width", w, error) || !read_int(fs, "image_height", h, error)) return false;
  if (k.at<double>(0, 1) != 0.0 || k.at<double>(1, 0) != 0.0 || k.at<double>(2, 0) != 0.0 ||
      k.at<double>(2, 1) != 0.0 || k.at<double>(2, 2) != 1.0) {
    error = "camera_matrix: must be [fx 0 cx; 0 fy cy; 0 0 1]";
    return false;
  }
  camera::Calibration c;
  c.intrinsics.fx = k.at<double>(0, 0);
  c.intrinsics.fy = k.at<double>(1, 1);
  c.intrinsics.cx = k.at<double>(0, 2);
  c.intrinsics.cy = k.at<double>(1, 2);
  for (int i = 0; i < nd; ++i) c.intrinsics.dist[static_cast<std::size_t>(i)] = d.at<double>(i);
  c.intrinsics.width = w;
  c.intrinsics.height = h;
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) c.camera_from_world(r, col) = t.at<double>(r, col);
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
// Sections
// ---------------------------------------------------------------------------------------------

void read_stream(Section& wd, const char* name, core::StreamParams& sp) {
  Section s(wd.context(), wd.child(name), wd.path_of(name), wd.child_position(name));
  s.millis("max_age_ms", sp.max_age_ns);
  s.boolean("required", sp.required);
}

void read_supervisor(Section& root, CellConfig& c) {
  core::SupervisorParams& p = c.supervisor;
  {
    Section s(root.context(), root.child("watchdog"), "watchdog", root.child_position("watchdog"));
    read_stream(s, "camera", p.streams[static_cast<std::size_t>(core::StreamId::kCamera)]);
    read_stream(s, "kinect", p.streams[static_cast<std::size_t>(core::StreamId::kKinect)]);
    read_stream(s, "robot", p.streams[static_cast<std::size_t>(core::StreamId::kRobot)]);
    read_stream(s, "external_skeleton", p.streams[static_cast<std::size_t>(core::StreamId::kExternalSkeleton)]);
    s.millis("future_tolerance_ms", p.future_tolerance_ns);
    s.millis("recovery_holdoff_ms", p.recovery_holdoff_ns);
  }
  {
    Section s(root.context(), root.child("tracker"), "tracker", root.child_position("tracker"));
    core::TrackerParams& t = p.tracker;
    s.number("sigma0_m", t.sigma0_m);
    s.number("init_interval_s", t.init_interval_s);
    std::size_t model = t.noise_model == core::ProcessNoiseModel::kConstant ? 0 : 1;
    if (s.choice("noise_model", {"constant", "white_acceleration"}, model)) {
      t.noise_model = model == 0 ? core::ProcessNoiseModel::kConstant : core::ProcessNoiseModel::kWhiteAcceleration;
    }
    s.number("q_pos_m2", t.q_pos_m2);
    s.number("q_vel_m2ps2", t.q_vel_m2ps2);
    s.number("sigma_accel_mps2", t.sigma_accel_mps2);
    s.number("meas_sigma_m", t.meas_sigma_m);
    s.number("gate_chi2", t.gate_chi2);
    s.integer("reinit_after_rejects", t.reinit_after_rejects);
    s.millis("joint_timeout_ms", t.joint_timeout_ns);
    s.millis("track_timeout_ms", t.track_timeout_ns);
    s.number("max_update_dt_s", t.max_update_dt_s);
    s.number("association_gate_m", t.association_gate_m);
    s.number("min_confidence", t.min_confidence);
    s.millis("max_prediction_ms", t.max_prediction_ns);
  }
  {
    Section s(root.context(), root.child("danger"), "danger", root.child_position("danger"));
    core::DangerParams& d = p.danger;
    s.number("rho_m", d.rho_m);
    s.number("f_head_mps", d.f_head_mps);
    s.number("f_arm_mps", d.f_arm_mps);
    s.number("classify_margin_m", d.classify_margin_m);
    s.number("di_exit_ratio", d.di_exit_ratio);
  }
  {
    Section s(root.context(), root.child("strategy"), "strategy", root.child_position("strategy"));
    core::StrategyParams& st = p.strategy;
    s.number("escape_distance_m", st.escape_distance_m);
    s.number("escape_speed_ratio", st.escape_speed_ratio);
    s.number("escape_min_speed_mps", st.escape_min_speed_mps);
    s.number("escape_hysteresis_m", st.escape_hysteresis_m);
    s.number("head_k_shape", st.head_k_shape);
    s.number("head_v0_mps", st.head_v0_mps);
    s.millis("head_retreat_min_ms", st.head_retreat_min_ns);
    s.millis("arm_deflect_min_ms", st.arm_deflect_min_ns);
    s.millis("hold_off_ms", st.hold_off_ns);
    s.number("movement_area_margin_m", st.movement_area_margin_m);
    s.number("arm_c", st.arm_c);
    s.number("replan_margin_m", st.replan_margin_m);
    s.number("replan_reach_m", st.replan_reach_m);
    s.millis("replan_timeout_ms", st.replan_timeout_ns);
  }
  {
    Section s(root.context(), root.child("ssm"), "ssm", root.child_position("ssm"));
    core::SsmParams& m = p.ssm;
    s.number("t_r_s", m.t_r_s);
    s.number("t_s_s", m.t_s_s);
    s.number("a_stop_mps2", m.a_stop_mps2);
    s.number("c_m", m.c_m);
    s.number("z_d_m", m.z_d_m);
    s.number("z_r_m", m.z_r_m);
    s.number("v_h_min_mps", m.v_h_min_mps);
  }
  {
    Section s(root.context(), root.child("limits"), "limits", root.child_position("limits"));
    s.number("max_tcp_speed_mps", p.limits.max_tcp_speed_mps);
    s.number("max_position_m", p.limits.max_position_m);
    s.number("max_input_speed_mps", p.limits.max_input_speed_mps);
  }
}

void read_runtime(Section& root, CellConfig& c) {
  rt::LoopParams& l = c.loop;
  {
    Section s(root.context(), root.child("loop"), "loop", root.child_position("loop"));
    s.millis("period_ms", l.period_ns);
    s.integer("priority", l.priority, 1, 99);
    s.integer("cpu", l.cpu, -1, 1023);
    std::size_t mode = l.realtime_mode == rt::RealtimeMode::kEnforce ? 0 : 1;
    if (s.choice("realtime_mode", {"enforce", "permissive"}, mode)) {
      l.realtime_mode = mode == 0 ? rt::RealtimeMode::kEnforce : rt::RealtimeMode::kPermissive;
    }
    s.integer("max_consecutive_overruns", l.max_consecutive_overruns);
    s.integer("overrun_clear_ticks", l.overrun_clear_ticks);
    s.millis("heartbeat_timeout_ms", l.heartbeat_timeout_ns);
    s.integer("stack_bytes", l.stack_bytes);
    s.integer("stack_prefault_bytes", l.stack_prefault_bytes);
    s.integer("heap_prefault_bytes", l.heap_prefault_bytes);
    s.boolean("allocation_guard_strict", l.allocation_strict);
  }
  c.supervisor.period_ns = l.period_ns;  // one key, two consumers
  {
    Section s(root.context(), root.child("evidence"), "evidence", root.child_position("evidence"));
    s.text("path", l.evidence_path);
    s.millis("write_period_ms", l.evidence_period_ns);
  }
  {
    Section s(root.context(), root.child("record"), "record", root.child_position("record"));
    s.text("path", l.record_path);
  }
}

void read_camera(Section& root, CellConfig& c, const Resolver& res) {
  Context& ctx = root.context();
  Section s(ctx, root.child("camera"), "camera", root.child_position("camera"));
  camera::CameraParams& p = c.camera;
  s.boolean("enabled", c.camera_enabled);
  s.text("source", p.source);
  s.text("calibration_file", p.calibration_file);
  s.number("capture_latency_ms", p.capture_latency_ms);
  s.integer("pyramid_levels", p.pyramid_levels, 0, camera::kMaxPyramidLevels);
  {
    Section b(ctx, s.child("background"), "camera.background", s.child_position("background"));
    b.integer("frames", p.background_frames);
    b.integer("skip", p.background_skip);
    b.integer("stride", p.background_stride);
  }
  {
    Section t(ctx, s.child("threshold"), "camera.threshold", s.child_position("threshold"));
    std::size_t pol = static_cast<std::size_t>(p.threshold_policy);
    if (t.choice("policy", {"fixed", "table", "otsu"}, pol)) {
      p.threshold_policy = static_cast<camera::ThresholdPolicy>(pol);
    }
    t.number("fixed", p.fixed_threshold);
    t.number("otsu_floor", p.otsu_floor);
    Section tb(ctx, t.child("table"), "camera.threshold.table", t.child_position("table"));
    std::uint32_t n_b = p.table.count;
    std::uint32_t n_t = p.table.count;
    std::uint32_t n_l = p.table.count;
    tb.numbers("brightness_max", p.table.brightness_max, &n_b);
    tb.numbers("threshold", p.table.threshold, &n_t);
    tb.uintegers("light_count", p.table.light_count.data(), camera::kMaxLightLevels, &n_l);
    if (n_b != n_t || n_b != n_l) {
      ctx.error(ctx.position_of("camera.threshold.table"), "camera.threshold.table",
                "brightness_max, threshold and light_count must have the same length");
    } else {
      p.table.count = n_b;
    }
  }
  {
    Section m(ctx, s.child("morphology"), "camera.morphology", s.child_position("morphology"));
    m.integer("kernel_px", p.morph_kernel_px, 1, 99);
    std::size_t shape = static_cast<std::size_t>(p.morph_shape);
    if (m.choice("shape", {"rect", "ellipse", "cross"}, shape)) p.morph_shape = static_cast<camera::KernelShape>(shape);
    m.integer("iterations", p.morph_iterations, 0, 100);
  }
  s.integer("min_area_px", p.min_area_px, 0, 100'000'000);
  {
    Section y(ctx, s.child("synthetic"), "camera.synthetic", s.child_position("synthetic"));
    y.number("fps", c.camera_synthetic.fps);
    y.number("noise_sigma", c.camera_synthetic.noise_sigma);
    y.integer("seed", c.camera_synthetic.seed);
    if (!(c.camera_synthetic.fps >= 1.0 && c.camera_synthetic.fps <= 240.0)) {
      ctx.error(ctx.position_of("camera.synthetic.fps"), "camera.synthetic.fps", "must be in [1, 240]");
    }
    if (!(c.camera_synthetic.noise_sigma >= 0.0 && c.camera_synthetic.noise_sigma <= 50.0)) {
      ctx.error(ctx.position_of("camera.synthetic.noise_sigma"), "camera.synthetic.noise_sigma", "must be in [0, 50]");
    }
  }
  s.number("plane_z_m", p.plane_z_m);
  {
    Section h(ctx, s.child("health"), "camera.health", s.child_position("health"));
    h.integer("frozen_frames", p.frozen_frames_limit);
    h.integer("empty_frames", p.empty_frames_limit);
    h.millis("stall_timeout_ms", p.stall_timeout_ns);
    h.millis("reopen_backoff_min_ms", p.reopen_backoff_min_ns);
    h.millis("reopen_backoff_max_ms", p.reopen_backoff_max_ns);
  }
  // Calibration: the file (relative to the YAML) or, when none is named, the documented default.
  if (!p.calibration_file.empty()) {
    cv::FileStorage fs;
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
}

void read_kinect(Section& root, CellConfig& c, const Resolver& res) {
  Context& ctx = root.context();
  Section s(ctx, root.child("kinect"), "kinect", root.child_position("kinect"));
  kinect::KinectParams& k = c.kinect;
  s.boolean("enabled", k.enabled);
  {
    Section src(ctx, s.child("source"), "kinect.source", s.child_position("source"));
    std::size_t kind = static_cast<std::size_t>(k.source.kind);
    if (src.choice("kind", {"freenect", "fakenect", "shm", "synthetic"}, kind)) {
      k.source.kind = static_cast<kinect::SourceKind>(kind);
    }
    src.integer("device_index", k.source.device_index, 0, 15);
    src.text("freenect_library", k.source.freenect_library);
    src.text("fakenect_library", k.source.fakenect_library);
    src.text("fakenect_dump", k.source.fakenect_dump);
    if (!k.source.fakenect_dump.empty() && std::filesystem::path(k.source.fakenect_dump).is_relative() && !res.embedded) {
      k.source.fakenect_dump = (std::filesystem::path(res.base_dir) / k.source.fakenect_dump).string();
    }
    src.text("host_executable", k.source.host_executable);
    src.text("shm_name", k.source.shm_name);
    src.millis("start_timeout_ms", k.source.start_timeout_ns);
    src.millis("stall_timeout_ms", k.source.stall_timeout_ns);
    src.millis("restart_timeout_ms", k.source.restart_timeout_ns);
    src.millis("reopen_backoff_ms", k.source.reopen_backoff_ns);
    src.millis("max_index_gap_ms", k.source.max_index_gap_ns);
  }
  {
    Section d(ctx, s.child("depth_model"), "kinect.depth_model", s.child_position("depth_model"));
    d.number("a_m", k.depth_model.a_m);
    d.number("b_raw", k.depth_model.b_raw);
    d.number("min_depth_m", k.depth_model.min_depth_m);
    d.number("max_depth_m", k.depth_model.max_depth_m);
  }
  {
    Section i(ctx, s.child("intrinsics"), "kinect.intrinsics", s.child_position("intrinsics"));
    i.integer("width_px", k.intrinsics.width_px);
    i.integer("height_px", k.intrinsics.height_px);
    i.number("fx_px", k.intrinsics.fx_px);
    i.number("fy_px", k.intrinsics.fy_px);
    i.number("cx_px", k.intrinsics.cx_px);
    i.number("cy_px", k.intrinsics.cy_px);
  }
  const bool inline_extrinsics = s.present("extrinsics");
  {
    Section e(ctx, s.child("extrinsics"), "kinect.extrinsics", s.child_position("extrinsics"));
    e.numbers("world_from_kinect", k.extrinsics.world_from_kinect);
  }
  std::string extrinsics_file;
  s.text("extrinsics_file", extrinsics_file);
  if (!extrinsics_file.empty()) {
    if (inline_extrinsics) {
      ctx.error(ctx.position_of("kinect.extrinsics_file"), "kinect.extrinsics_file",
                "give either kinect.extrinsics or kinect.extrinsics_file, not both");
    } else {
      cv::FileStorage fs;
      std::string shown;
      std::string error;
      cv::Mat t;
      if (!res.open(extrinsics_file, fs, shown, error) || !read_matrix(fs, "world_from_kinect", 4, 4, t, error)) {
        ctx.error(ctx.position_of("kinect.extrinsics_file"), "kinect.extrinsics_file",
                  (shown.empty() ? extrinsics_file : shown) + ": " + error);
      } else {
        for (int r = 0; r < 4; ++r) {
          for (int col = 0; col < 4; ++col) {
            k.extrinsics.world_from_kinect[static_cast<std::size_t>(r * 4 + col)] = t.at<double>(r, col);
          }
        }
      }
    }
  }
  {
    Section b(ctx, s.child("background"), "kinect.background", s.child_position("background"));
    std::size_t mode = static_cast<std::size_t>(k.background.mode);
    if (b.choice("mode", {"none", "learn"}, mode)) k.background.mode = static_cast<kinect::BackgroundMode>(mode);
    b.integer("learn_frames", k.background.learn_frames);
    b.number("margin_m", k.background.margin_m);
    b.number("margin_sigmas", k.background.margin_sigmas);
    b.number("min_valid_fraction", k.background.min_valid_fraction);
  }
  {
    Section g(ctx, s.child("segmentation"), "kinect.segmentation", s.child_position("segmentation"));
    kinect::SegmentationParams& sg = k.segmentation;
    g.integer("stride_px", sg.stride_px);
    g.number("edge_max_m", sg.edge_max_m);
    g.integer("min_fragment_nodes", sg.min_fragment_nodes);
    g.number("link_gap_m", sg.link_gap_m);
    g.number("min_person_area_m2", sg.min_person_area_m2);
    g.number("min_person_height_m", sg.min_person_height_m);
    g.number("max_person_height_m", sg.max_person_height_m);
    g.number("max_person_width_m", sg.max_person_width_m);
    g.number("occlusion_depth_m", sg.occlusion_depth_m);
    g.number("occluder_max_area_m2", sg.occluder_max_area_m2);
    g.boolean("crop_enabled", sg.crop_enabled);
    g.vec3("crop_min_m", sg.crop_min_m);
    g.vec3("crop_max_m", sg.crop_max_m);
  }
  {
    Section k2(ctx, s.child("skeleton"), "kinect.skeleton", s.child_position("skeleton"));
    kinect::SkeletonParams& sk = k.skeleton;
    k2.integer("max_extrema", sk.max_extrema);
    k2.number("min_extremum_geodesic_m", sk.min_extremum_geodesic_m);
    k2.number("core_half_width_m", sk.core_half_width_m);
    k2.number("head_radius_m", sk.head_radius_m);
    k2.number("hand_radius_m", sk.hand_radius_m);
    k2.number("min_head_rise_m", sk.min_head_rise_m);
    k2.number("max_hand_half_width_m", sk.max_hand_half_width_m);
    k2.number("min_hand_geodesic_m", sk.min_hand_geodesic_m);
    k2.number("crown_to_neck_m", sk.crown_to_neck_m);
    k2.number("shoulder_half_width_m", sk.shoulder_half_width_m);
    k2.number("shoulder_drop_m", sk.shoulder_drop_m);
    k2.number("shoulder_snap_m", sk.shoulder_snap_m);
    k2.number("wrist_from_tip_m", sk.wrist_from_tip_m);
    k2.number("torso_below_neck_m", sk.torso_below_neck_m);
    k2.number("joint_depth_offset_m", sk.joint_depth_offset_m);
  }
  {
    Section h(ctx, s.child("health"), "kinect.health", s.child_position("health"));
    h.number("min_valid_fraction", k.health.min_valid_fraction);
    h.integer("frozen_frames", k.health.frozen_frames);
  }
  {
    Section y(ctx, s.child("synthetic"), "kinect.synthetic", s.child_position("synthetic"));
    kinect::SyntheticParams& sy = k.synthetic;
    y.number("axial_sigma_a_m", sy.axial_sigma_a_m);
    y.number("axial_sigma_b_per_m", sy.axial_sigma_b_per_m);
    y.number("axial_sigma_z0_m", sy.axial_sigma_z0_m);
    y.number("lateral_sigma_px", sy.lateral_sigma_px);
    y.number("dropout_fraction", sy.dropout_fraction);
    y.number("edge_dropout_fraction", sy.edge_dropout_fraction);
    y.number("edge_jump_m", sy.edge_jump_m);
    y.boolean("projector_shadow", sy.projector_shadow);
    y.number("projector_offset_m", sy.projector_offset_m);
    y.boolean("render_floor", sy.render_floor);
    y.millis("period_ms", sy.period_ns);
    y.integer("seed", sy.seed);
  }
}

void read_link(Section& root, CellConfig& c) {
  Section s(root.context(), root.child("link"), "link", root.child_position("link"));
  link::LinkParams& l = c.link;
  std::int64_t domain = l.domain_id;
  s.integer("domain_id", domain, 0, 232);
  l.domain_id = static_cast<std::uint32_t>(domain);
  s.text("partition", l.partition);
  std::size_t naming = static_cast<std::size_t>(l.naming);
  if (s.choice("naming", {"cellguard", "ros2"}, naming)) l.naming = static_cast<link::Naming>(naming);
  s.text("dds_config", l.dds_config);
  s.millis("override_deadline_ms", l.override_deadline_ns);
  s.millis("override_lease_ms", l.override_lease_ns);
  s.millis("robot_state_deadline_ms", l.robot_state_deadline_ns);
  s.millis("diagnostics_period_ms", l.diagnostics_period_ns);
  s.boolean("publish_safety_state", l.publish_safety_state);
  s.boolean("publish_obstacles", l.publish_obstacles);
  s.boolean("publish_skeletons", l.publish_skeletons);
  s.boolean("subscribe_obstacles", l.subscribe_obstacles);
  s.boolean("subscribe_skeletons", l.subscribe_skeletons);
  s.boolean("subscribe_external_skeletons", l.subscribe_external_skeletons);
  s.boolean("shared_clock", l.shared_clock);
}

void read_robot(Section& root, CellConfig& c, const Resolver& res) {
  Context& ctx = root.context();
  Section s(ctx, root.child("robot_interface"), "robot_interface", root.child_position("robot_interface"));
  robot::RobotInterfaceParams& r = c.robot;
  std::size_t kind = static_cast<std::size_t>(r.adapter);
  if (s.choice("adapter", {"sim", "log"}, kind)) r.adapter = static_cast<robot::AdapterKind>(kind);
  s.millis("period_ms", r.period_ns);
  s.millis("resume_holdoff_ms", r.resume_holdoff_ns);
  s.number("max_tcp_speed_mps", r.max_tcp_speed_mps);
  s.millis("state_period_ms", r.state_period_ns);
  s.text("trajectory_file", r.trajectory_file);
  if (!r.trajectory_file.empty() && std::filesystem::path(r.trajectory_file).is_relative() && !res.embedded) {
    r.trajectory_file = (std::filesystem::path(res.base_dir) / r.trajectory_file).string();
  }
  {
    Section m(ctx, s.child("sim"), "robot_interface.sim", s.child_position("sim"));
    robot::SimParams& p = r.sim;
    m.vec3("start_m", p.start_m);
    m.vec3("target_m", p.target_m);
    m.number("nominal_speed_mps", p.nominal_speed_mps);
    m.number("accel_mps2", p.accel_mps2);
    m.number("stop_decel_mps2", p.stop_decel_mps2);
    m.boolean("repeat", p.repeat);
    m.millis("dwell_ms", p.dwell_ns);
    m.boolean("velocity_capable", p.velocity_capable);
    m.vec3("base_m", p.base_m);
    m.number("link_radius_m", p.link_radius_m);
    m.number("tool_radius_m", p.tool_radius_m);
  }
  {
    Section g(ctx, s.child("log"), "robot_interface.log", s.child_position("log"));
    g.vec3("tcp_pos_m", r.log.tcp_pos_m);
    g.boolean("velocity_capable", r.log.velocity_capable);
  }
}

// A module's validate() result, reported at the YAML position of its field.
void report(Context& ctx, const core::Status& s) {
  if (s.ok()) return;
  ctx.error(ctx.position_of(s.field), s.field, s.reason);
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

LoadResult load(const std::string& text, const std::string& name, const Resolver& res) {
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
    Section root(ctx, doc, "", {1, 1});
    {
      Section cell(ctx, root.child("cell"), "cell", root.child_position("cell"));
      cell.text("name", c.name);
    }
    read_runtime(root, c);
    read_supervisor(root, c);
    read_camera(root, c, res);
    read_kinect(root, c, res);
    read_link(root, c);
    read_robot(root, c, res);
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
  }
  out.errors = std::move(ctx.errors);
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
  return load(text, name, Resolver{base_dir, false});
}

LoadResult load_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    LoadResult r;
    r.errors.push_back(ConfigError{path, 0, 0, "(file)", "cannot be read"});
    return r;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::filesystem::path p(path);
  return load(ss.str(), path, Resolver{p.has_parent_path() ? p.parent_path().string() : std::string("."), false});
}

const std::string& default_yaml() {
  static const std::string text = [] {
    const embedded::File* f = embedded_file("cell.yaml");
    return f == nullptr ? std::string() : std::string(f->data, f->size);
  }();
  return text;
}

LoadResult load_default() {
  return load(default_yaml(), std::string(kEmbeddedPrefix) + "cell.yaml", Resolver{"", true});
}

}  // namespace cellguard::config
