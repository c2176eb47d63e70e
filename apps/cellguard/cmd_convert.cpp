// `cellguard convert mm-to-fakenect SRC --out DIR`: raw millimetre depth frames (640x480
// little-endian uint16, 0 = no depth: the format of skeltrack-depth; SRC one file or a folder
// taken in file-name order) -> a fakenect dump, written with the inverse of the Kinect
// driver's depth model (kinect.depth_model.*, from --config or the built-in defaults), so
// recorded millimetres replay through the real libfreenect API path (drivers/kinect README).
#include <cstdio>
#include <memory>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/kinect/fakenect_dump.hpp"
#include "cellguard/kinect/params.hpp"
#if __has_include("cellguard/config/config.hpp")
#include "cellguard/config/config.hpp"
#define CELLGUARD_CONVERT_HAS_CONFIG 1
#endif

namespace cellguard::app {

namespace {

struct ConvertOptions {
  std::string src;
  std::string out;
  std::string config;
  double start_time_s{1.0};
  double fps{30.0};
  bool overwrite{false};
};

int fail(const std::string& msg, int code) {
  std::fprintf(stderr, "cellguard convert: %s\n", msg.c_str());
  return code;
}

int run_mm_to_fakenect(const ConvertOptions& o) {
  kinect::MmToFakenectOptions opt;
  if (!o.config.empty()) {
#ifdef CELLGUARD_CONVERT_HAS_CONFIG
    const auto loaded = config::load_file(o.config);
    if (!loaded.ok()) {
      for (const auto& e : loaded.errors) {
        std::fprintf(stderr, "%s\n", e.format().c_str());
      }
      return fail("invalid configuration '" + o.config + "'", kExitInvalid);
    }
    opt.depth_model = loaded.config->kinect.depth_model;
#else
    return fail("--config needs the config module, which is not part of this build", kExitInvalid);
#endif
  }
  opt.start_time_s = o.start_time_s;
  opt.fps = o.fps;
  opt.overwrite = o.overwrite;
  kinect::MmToFakenectReport rep;
  std::string error;
  if (!kinect::convert_mm_to_fakenect(o.src, o.out, opt, rep, error)) {
    return fail(error, kExitFailure);
  }
  std::printf("wrote %zu depth frame(s) to %s: %zu pixels with depth", rep.frames, o.out.c_str(), rep.valid_pixels);
  if (rep.unrepresentable > 0) {
    std::printf(", %zu outside what the 11-bit code can express (written as no depth)", rep.unrepresentable);
  }
  std::printf("\n");
  return kExitOk;
}

std::function<int()> setup(CLI::App& sub) {
  auto o = std::make_shared<ConvertOptions>();
  sub.require_subcommand(1);
  CLI::App* mm = sub.add_subcommand("mm-to-fakenect", "raw millimetre depth frames -> fakenect dump");
  mm->add_option("SRC", o->src, "a frame file, or a folder of frame files (taken in file-name order)")->required();
  mm->add_option("--out", o->out, "output dump folder (created; must not hold a dump unless --overwrite)")->required();
  mm->add_option("--config", o->config, "cell YAML whose kinect.depth_model is used (default: built-in)");
  mm->add_option("--start-time", o->start_time_s, "recording time of the first frame, s (default 1.0)")
      ->check(CLI::NonNegativeNumber);
  mm->add_option("--fps", o->fps, "frame rate of the time stamps (default 30)")->check(CLI::Range(0.001, 1000.0));
  mm->add_flag("--overwrite", o->overwrite, "replace an existing dump in --out");
  return [o, mm]() -> int {
    if (mm->parsed()) {
      return run_mm_to_fakenect(*o);
    }
    return fail("unknown conversion", kExitInvalid);
  };
}

const Registrar kReg{{"convert", "convert recordings (mm-to-fakenect: raw mm depth -> fakenect dump)", &setup}};

}  // namespace

}  // namespace cellguard::app
