// `cellguard detect --camera SRC [--config FILE] [--masks-out DIR]` and the dispatch to the
// Kinect path (`--kinect-dump DIR`, cmd_detect_kinect.cpp).
//
// The camera path runs the real driver code (CameraDriver::step on this thread, the same code
// the driver thread runs), one JSON line per input frame, in input order, also for frames
// with nothing found and for frames of the background-learning phase, whose "threshold" is 0
// (no difference image exists yet) and whose "obstacles" list is empty.
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/camera/frame_source.hpp"
#include "cellguard/command.hpp"
#include "cellguard/detect.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#if __has_include("cellguard/config/config.hpp")
#include "cellguard/config/config.hpp"
#define CELLGUARD_DETECT_HAS_CONFIG 1
#endif

namespace cellguard::app {

namespace {

// detect reads the driver's last record after each step: the sink only has to accept.
struct AcceptSink final : driver_common::RecordSink<core::ObstacleFrame> {
  bool try_push(const core::ObstacleFrame&) noexcept override { return true; }
};

void print_line(const core::ObstacleFrame& r) {
  std::printf("{\"seq\":%llu,\"stamp_ns\":%lld,\"threshold\":%.6g,\"obstacles\":[",
              static_cast<unsigned long long>(r.seq), static_cast<long long>(r.stamp_ns), r.threshold);
  for (std::uint32_t i = 0; i < r.count; ++i) {
    const auto& o = r.obstacles[i];
    std::printf("%s{\"px\":{\"x\":%d,\"y\":%d,\"w\":%d,\"h\":%d},\"world\":{\"x\":%.6f,\"y\":%.6f,\"L\":%.6f,\"W\":%.6f},"
                "\"area_px\":%d}",
                i == 0 ? "" : ",", o.px.x, o.px.y, o.px.w, o.px.h, o.center_m.x, o.center_m.y, o.length_m,
                o.width_m, o.area_px);
  }
  std::printf("]}\n");
}

int fail(const std::string& msg, int code = kExitFailure) {
  std::fflush(stdout);
  std::fprintf(stderr, "cellguard detect: %s\n", msg.c_str());
  return code;
}

// Calibration for frames of width x height: the configured one (rescaled when only the
// resolution differs, same aspect ratio), else the documented default scaled to the size.
bool calibration_for(const camera::Calibration* configured, int width, int height, core::CameraModel& out,
                     std::string& error) {
  camera::Calibration c = camera::default_calibration(width, height);
  if (configured != nullptr) {
    c = *configured;
    const auto& in = c.intrinsics;
    if (in.width != width || in.height != height) {
      if (static_cast<long long>(in.width) * height != static_cast<long long>(in.height) * width) {
        error = "calibration is for " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                " but the frames are " + std::to_string(width) + "x" + std::to_string(height) +
                " (different aspect ratio)";
        return false;
      }
      std::fprintf(stderr, "cellguard detect: note: calibration %dx%d rescaled to the frames' %dx%d\n", in.width,
                   in.height, width, height);
      c.intrinsics = camera::scale_intrinsics(in, width, height);
    }
  }
  const auto st = out.init(c.intrinsics, c.camera_from_world);
  if (!st.ok()) {
    error = std::string("calibration: ") + st.field + ": " + st.reason;
    return false;
  }
  return true;
}

std::function<int()> setup(CLI::App& sub) {
  auto opt = std::make_shared<DetectOptions>();
  auto* cam = sub.add_option("--camera", opt->camera,
                             "overhead camera source: video file, device (0, /dev/video0), image pattern "
                             "(in%06d.jpg), gst:PIPELINE or shm:NAME");
  auto* kin = sub.add_option("--kinect-dump", opt->kinect_dump, "fakenect dump folder (Kinect skeletons)");
  cam->excludes(kin);
  sub.add_option("--config", opt->config, "cell configuration YAML (default: built-in parameters)");
  sub.add_option("--masks-out", opt->masks_out, "camera: write DIR/mask%06d.png (0/255, input size) per frame")
      ->needs(cam);
  return [opt]() -> int {
    if (opt->camera.empty() == opt->kinect_dump.empty()) {
      return fail("give exactly one of --camera SRC or --kinect-dump DIR", kExitInvalid);
    }
    return opt->camera.empty() ? run_detect_kinect(*opt) : run_detect_camera(*opt);
  };
}

const Registrar kReg{{"detect", "run the camera or Kinect pipeline offline; one JSON line per frame", &setup}};

}  // namespace

int run_detect_camera(const DetectOptions& opt) {
  camera::CameraParams params;
  camera::Calibration configured{};
  bool have_calibration = false;
  if (!opt.config.empty()) {
#ifdef CELLGUARD_DETECT_HAS_CONFIG
    const auto loaded = config::load_file(opt.config);
    if (!loaded.ok()) {
      for (const auto& e : loaded.errors) {
        std::fprintf(stderr, "%s\n", e.format().c_str());
      }
      return fail("invalid configuration '" + opt.config + "'", kExitInvalid);
    }
    params = loaded.config->camera;
    configured = loaded.config->camera_calibration;
    have_calibration = true;
#else
    return fail("--config needs the config module, which is not part of this build", kExitInvalid);
#endif
  }
  const auto pst = params.validate();
  if (!pst.ok()) {
    return fail(std::string(pst.field) + ": " + pst.reason, kExitInvalid);
  }

  camera::SourceOptions sopt;
  sopt.capture_latency_ns = static_cast<std::int64_t>(params.capture_latency_ms * 1e6);
  std::string err;
  // Probe the frame size with a separate instance, so the driver's source starts at frame 1.
  auto probe = camera::make_frame_source(opt.camera, sopt, err);
  if (!probe) {
    return fail(opt.camera + ": " + err, kExitInvalid);
  }
  if (!probe->open()) {
    return fail(probe->describe() + ": " + std::string(probe->error()));
  }
  camera::Frame first;
  camera::GrabStatus g = camera::GrabStatus::kNoFrame;
  for (int tries = 0; tries < 100 && g == camera::GrabStatus::kNoFrame; ++tries) {
    g = probe->grab(first);
  }
  probe->close();
  if (g != camera::GrabStatus::kFrame || first.image.empty()) {
    return fail(probe->describe() + ": no readable first frame" + (probe->error()[0] == '\0' ? std::string() : ": " + std::string(probe->error())));
  }
  core::CameraModel model;
  if (!calibration_for(have_calibration ? &configured : nullptr, first.image.cols, first.image.rows, model, err)) {
    return fail(err, kExitInvalid);
  }

  auto source = camera::make_frame_source(opt.camera, sopt, err);
  camera::FrameSource* src = source.get();
  AcceptSink sink;
  driver_common::DriverStatus status;
  camera::CameraDriver driver;
  const auto dst = driver.init(params, model, std::move(source), sink, status);
  if (!dst.ok()) {
    return fail(std::string(dst.field) + ": " + dst.reason, kExitInvalid);
  }
  if (!opt.masks_out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.masks_out, ec);
    if (ec) {
      return fail("--masks-out " + opt.masks_out + ": " + ec.message());
    }
  }

  cv::Mat mask;
  for (;;) {
    const camera::StepResult r = driver.step();
    if (r == camera::StepResult::kIdle) {
      driver.wait_idle();
      continue;
    }
    if (r == camera::StepResult::kEnded) {
      const auto reason = status.reason();
      if (reason == driver_common::DriverReason::kEndOfStream) {
        std::fflush(stdout);
        return kExitOk;
      }
      return fail(src->describe() + ": " + driver_common::to_string(reason) +
                  (src->error()[0] == '\0' ? std::string() : ": " + std::string(src->error())));
    }
    const core::ObstacleFrame& rec = driver.last_record();
    const camera::Frame& frame = driver.last_frame();
    if ((rec.flags & core::kObstacleFrameBad) != 0U) {
      return fail(src->describe() + ": frame " + std::to_string(frame.index) + ": " +
                  (frame.image.empty() ? (src->error()[0] == '\0' ? std::string("empty frame") : std::string(src->error()))
                                       : "bad frame (size or type differs from the first frame, or a blob "
                                         "could not be mapped to the working plane)"));
    }
    print_line(rec);
    if (!opt.masks_out.empty()) {
      driver.pipeline().final_mask(mask);
      char name[32];
      std::snprintf(name, sizeof(name), "/mask%06llu.png", static_cast<unsigned long long>(frame.index));
      if (!cv::imwrite(opt.masks_out + name, mask)) {
        return fail("cannot write " + opt.masks_out + name);
      }
    }
  }
}

}  // namespace cellguard::app
