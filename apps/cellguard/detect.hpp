#pragma once
// `cellguard detect`: runs a detection pipeline offline and prints one JSON object per input
// frame (issue 4). cmd_detect.cpp parses the options and dispatches:
//   --camera SRC       -> run_detect_camera (cmd_detect.cpp, global vision)
//   --kinect-dump DIR  -> run_detect_kinect (cmd_detect_kinect.cpp, the Kinect half)
#include <string>

namespace cellguard::app {

struct DetectOptions {
  std::string camera;       ///< --camera SRC: video file, device, image pattern, gst:..., shm:NAME
  std::string kinect_dump;  ///< --kinect-dump DIR: fakenect dump folder
  std::string config;       ///< --config FILE: cell YAML (config/ loader); empty = built-in defaults
  std::string masks_out;    ///< --masks-out DIR (camera only): DIR/mask%06d.png per frame
};

/// Global vision: one line per frame
/// {"seq","stamp_ns","threshold","obstacles":[{"px":{"x","y","w","h"},"world":{"x","y","L","W"},"area_px"}]}
/// Returns an exit code (command.hpp); errors go to stderr.
int run_detect_camera(const DetectOptions& opt);

/// Kinect: one line per frame
/// {"seq","stamp_ns","persons":[{"joints":{"head":{"px":[u,v],"world":[x,y,z],"conf"},...}}]}
int run_detect_kinect(const DetectOptions& opt);

}  // namespace cellguard::app
