// Fuzz target: calibration files (OpenCV FileStorage: YAML, XML or JSON) as the loader reads
// them, the camera's (camera_matrix, distortion, image size, camera_from_world, validated by
// core::CameraModel) and the Kinect's extrinsics (world_from_kinect). The input is the file;
// its format is chosen from its first character as OpenCV's own readers expect it. Property:
// accepted or rejected at camera.calibration_file / kinect.extrinsics_file, never a crash, and
// an accepted camera calibration initialises a CameraModel.
#include "cellguard/config/config.hpp"
#include "cellguard/core/camera_model.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cellguard;
  std::size_t i = 0;
  while (i < size && (data[i] == ' ' || data[i] == '\n' || data[i] == '\r' || data[i] == '\t')) ++i;
  const char* ext = i < size && data[i] == '<' ? "xml" : i < size && data[i] == '{' ? "json" : "yaml";
  const std::string file = fuzz::write_file(std::string("calibration.") + ext, data, size);
  const std::string yaml =
      "cell: {name: fuzz}\n"
      "camera: {enabled: true, source: synthetic, calibration_file: '" + file + "'}\n"
      "kinect: {enabled: true, source: {kind: synthetic}, extrinsics_file: '" + file + "'}\n"
      "link: {security: {enabled: false}}\n";
  const config::LoadResult r = config::load_string(yaml, "fuzz.yaml", fuzz::scratch().string());
  CELLGUARD_FUZZ_CHECK(r.ok() == r.errors.empty());
  for (const auto& e : r.errors) {
    CELLGUARD_FUZZ_CHECK(e.key == "camera.calibration_file" || e.key == "kinect.extrinsics_file" ||
                         e.key.rfind("kinect.", 0) == 0 || e.key.rfind("camera.", 0) == 0);
  }
  if (r.ok()) {
    core::CameraModel m;
    CELLGUARD_FUZZ_CHECK(m.init(r.config->camera_calibration.intrinsics, r.config->camera_calibration.camera_from_world).ok());
  }
  return 0;
}
