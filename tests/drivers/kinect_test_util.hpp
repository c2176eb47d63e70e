#pragma once
// Helpers shared by the Kinect tests (tests/drivers/kinect_*.cpp): a synthetic person in a
// cell, scratch folders, fakenect dumps written byte by byte, the shared real data.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "cellguard/core/records.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::test::kinect_util {

/// Kinect 1.3 m above the floor at the world origin, looking horizontally along +x.
inline cellguard::kinect::KinectParams cell_params() {
  cellguard::kinect::KinectParams p;
  p.extrinsics.world_from_kinect[11] = 1.3;
  return p;
}

/// Where the synthetic person's parts are (world metres), for checking the joints.
struct PersonTruth {
  core::Vec3 head{};
  core::Vec3 hand_left{};   ///< the person's own left (world -y when facing the Kinect)
  core::Vec3 hand_right{};
  core::Vec3 elbow_left{};
  core::Vec3 elbow_right{};
};

/// Adds a standing person facing the Kinect (i.e. facing -x) at distance x_m, lateral offset
/// y_m, arms out and bent up. Spheres and capsules with human-like sizes.
inline PersonTruth add_person(sim::Scene& s, double x_m, double y_m, bool arms_up = true) {
  PersonTruth t;
  s.add(sim::Capsule{{x_m, y_m, 0.95}, {x_m, y_m, 1.30}, 0.16, {}});   // torso
  s.add(sim::Capsule{{x_m, y_m, 1.38}, {x_m, y_m, 1.50}, 0.06, {}});   // neck
  t.head = {x_m, y_m, 1.62};
  s.add(sim::Sphere{t.head, 0.11, {}});
  for (const int side : {-1, 1}) {  // -1: the person's left (world -y)
    const double sy = side * 1.0;
    s.add(sim::Capsule{{x_m, y_m + sy * 0.10, 0.90}, {x_m, y_m + sy * 0.10, 0.05}, 0.07, {}});  // leg
    const core::Vec3 shoulder{x_m, y_m + sy * 0.20, 1.38};
    const core::Vec3 elbow{x_m, y_m + sy * 0.45, 1.25};
    const core::Vec3 wrist = arms_up ? core::Vec3{x_m, y_m + sy * 0.60, 1.45} : core::Vec3{x_m, y_m + sy * 0.50, 1.00};
    const core::Vec3 hand = arms_up ? core::Vec3{x_m, y_m + sy * 0.66, 1.50} : core::Vec3{x_m, y_m + sy * 0.52, 0.93};
    s.add(sim::Capsule{shoulder, elbow, 0.05, {}});
    s.add(sim::Capsule{elbow, wrist, 0.04, {}});
    s.add(sim::Sphere{hand, 0.05, {}});
    (side < 0 ? t.hand_left : t.hand_right) = hand;
    (side < 0 ? t.elbow_left : t.elbow_right) = elbow;
  }
  return t;
}

inline double dist(const core::Vec3& a, const core::Vec3& b) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  const double dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Fresh scratch folder for one test (removed and re-created).
inline std::string scratch_dir(const std::string& stem) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = std::string(tmp != nullptr ? tmp : "/tmp") + "/cgkin_" + stem + "_" +
                          std::to_string(::getpid());
  const std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

/// The whole file (empty when missing).
inline std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) {
    return {};
  }
  const std::streamoff n = f.tellg();
  std::string b(static_cast<std::size_t>(n > 0 ? n : 0), '\0');
  f.seekg(0);
  f.read(b.data(), static_cast<std::streamsize>(b.size()));
  return b;
}

/// A fakenect depth file as fakenect's recorder writes it: header then host-order uint16.
inline std::string pgm_bytes(const std::vector<std::uint16_t>& raw, const std::string& header = "P5 640 480 65535\n") {
  std::string b = header;
  b.append(reinterpret_cast<const char*>(raw.data()), raw.size() * sizeof(std::uint16_t));
  return b;
}

/// The shared real data folder, or "" (the test then skips with a message).
inline std::string shared_data(const char* sub) {
  const char* env = std::getenv("CELLGUARD_SHARED_DATA");
  const std::string root = env != nullptr ? env : "../shared/data";
  const std::string dir = root + "/" + sub;
  struct stat st {};
  return ::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode) ? dir : std::string{};
}

/// Source folder of the project (for test data under tests/).
inline std::string source_dir() {
  const char* env = std::getenv("CELLGUARD_SOURCE_DIR");
  return env != nullptr ? env : ".";
}

}  // namespace cellguard::test::kinect_util
