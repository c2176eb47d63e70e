#pragma once
// Writes record logs from a simulated cell scenario (a person walking towards the robot's
// path with the camera seeing them), and walks/edits log files entry by entry for tamper tests.
#include <gtest/gtest.h>

#include <cellguard/rt/crc32.hpp>
#include <cellguard/rt/record_format.hpp>
#include <cellguard/rt/record_writer.hpp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "rt_fixtures.hpp"

namespace rttest {

/// A unique temporary path for this test.
inline std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string dir = std::filesystem::temp_directory_path() / "cellguard-rt-tests";
  std::filesystem::create_directories(dir);
  return dir + "/" + std::string(info->test_suite_name()) + "." + info->name() + "." + name;
}

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::vector<std::uint8_t> out;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return out;
  std::uint8_t buf[65536];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  std::fclose(f);
  return out;
}
inline std::string read_text(const std::string& path) {
  const std::vector<std::uint8_t> b = read_bytes(path);
  return {b.begin(), b.end()};
}
inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// The scenario: a person walks from the side towards the robot's path; the camera sees a
/// blob where the person is. Exercises tracking, SSM and hold decisions.
inline void person_scenario(Rig& rig) {
  const std::int64_t t0 = rig.clock.now_ns();
  auto where = [t0](std::int64_t t) {
    const double s = static_cast<double>(t - t0) / 1e9;
    const double y = std::max(0.35, 1.6 - 0.5 * s);  // walks in at 0.5 m/s, stops 0.35 m off the path
    return Eigen::Vector2d(0.9, y);
  };
  rig.kinect_scene = [where](core::SkeletonFrame& f, std::int64_t capture) {
    const Eigen::Vector2d p = where(capture);
    f.count = 1;
    f.persons[0] = person_at(p.x(), p.y());
  };
  rig.camera_scene = [where](core::ObstacleFrame& f, std::int64_t capture) {
    const Eigen::Vector2d p = where(capture);
    f.count = 1;
    core::Obstacle& o = f.obstacles[0];
    o.center_m = {p.x(), p.y(), 0.0};
    o.length_m = 0.5;
    o.width_m = 0.4;
    o.area_px = 900;
    o.px = {100, 100, 30, 30};
  };
}

struct ScenarioLog {
  std::uint64_t ticks{0};
  std::set<SafetyMode> modes;
  std::uint64_t bytes{0};
};

/// Runs the scenario for duration_ns with a record writer drained after every tick (or not at
/// all while `stall_writer` says so), then closes the log. Returns what happened.
inline ScenarioLog write_scenario_log(const std::string& path, std::int64_t duration_ns,
                                      const std::function<bool(std::uint64_t)>& stall_writer = {}) {
  ScenarioLog r;
  Rig rig;
  EXPECT_TRUE(rig.init(/*with_record=*/true).ok());
  rt::RecordWriter w;
  EXPECT_TRUE(w.open(path, rig.sp).ok()) << w.last_error();
  person_scenario(rig);
  const std::int64_t end = rig.clock.now_ns() + duration_ns;
  while (rig.clock.now_ns() < end) {
    const core::TickOutputs& o = rig.step();
    r.modes.insert(o.state.mode);
    ++r.ticks;
    if (!stall_writer || !stall_writer(r.ticks)) w.drain(*rig.record);
  }
  EXPECT_TRUE(w.finish(*rig.record, rig.loop->record_totals())) << w.last_error();
  r.bytes = w.stats().bytes;
  return r;
}

/// One entry of a log file as found on disk.
struct EntryPos {
  rt::record::EntryKind kind;
  std::size_t offset;  ///< start of the entry header
  std::uint32_t size;  ///< payload bytes
};

inline std::vector<EntryPos> list_entries(const std::vector<std::uint8_t>& b) {
  std::vector<EntryPos> out;
  std::size_t off = rt::record::kFilePreambleBytes + sizeof(rt::record::Header) + 4;
  while (off + rt::record::kEntryHeaderBytes <= b.size()) {
    std::uint16_t kind = 0;
    std::uint32_t size = 0;
    std::memcpy(&kind, &b[off], 2);
    std::memcpy(&size, &b[off + 4], 4);
    out.push_back({static_cast<rt::record::EntryKind>(kind), off, size});
    off += rt::record::kEntryHeaderBytes + size + rt::record::kEntryCrcBytes;
  }
  return out;
}

/// Recomputes the CRC of an entry after a test edited its payload (so only the content is wrong).
inline void fix_crc(std::vector<std::uint8_t>& b, const EntryPos& e) {
  const std::uint32_t crc = rt::crc32(&b[e.offset], rt::record::kEntryHeaderBytes + e.size);
  std::memcpy(&b[e.offset + rt::record::kEntryHeaderBytes + e.size], &crc, 4);
}

}  // namespace rttest
