#pragma once
// Helpers shared by the global-vision tests: a calibrated overhead camera and scenes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "cellguard/camera/calibration.hpp"
#include "cellguard/core/camera_model.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::test {

/// The documented default calibration at width x height (the paper's eq. 3 pose, z-up).
inline core::CameraModel default_camera(int width, int height) {
  const camera::Calibration c = camera::default_calibration(width, height);
  core::CameraModel m;
  const auto st = m.init(c.intrinsics, c.camera_from_world);
  EXPECT_TRUE(st.ok()) << st.field << ": " << st.reason;
  return m;
}

/// Point straight below the default camera, on the floor (world metres).
inline core::Vec3 below_camera(const core::CameraModel& m) {
  const auto c = m.center_world();
  return {c.x(), c.y(), 0.0};
}

/// A floor-only scene with the given floor grey level and light gain.
inline sim::Scene empty_scene(std::uint8_t floor_grey = 90, double gain = 1.0) {
  sim::Scene s;
  s.floor_colour = sim::grey(floor_grey);
  s.light_gain = gain;
  return s;
}

/// Unique name for shared-memory segments and temp files of one test process.
inline std::string unique_name(const char* stem) {
  return std::string("cgtest_") + stem + "_" + std::to_string(::getpid());
}

/// Scratch directory under the build tree's temp dir, created fresh.
inline std::string scratch_dir(const char* stem) {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = std::string(tmp != nullptr ? tmp : "/tmp") + "/" + unique_name(stem);
  const std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

}  // namespace cellguard::test
