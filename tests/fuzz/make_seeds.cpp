// cellguard-fuzz-make-seeds OUT_DIR: writes the binary seeds of the fuzz targets whose inputs
// are produced by cellguard's own writers (so the seeds are exactly what the real code writes):
//   shm_frames/: segments written by ShmFrameWriter (grey and 16-bit depth frames);
//   wire/: every wire type as to_wire() fills it from typical records, one per kind byte.
// Run once when a format changes; the output is committed under tests/fuzz/corpus/.
#include <sys/mman.h>

#include <cstdio>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <vector>

#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/link/mapping.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cellguard;

void save(const fs::path& p, const void* data, std::size_t n) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

template <class W>
void save_wire(const fs::path& p, std::uint8_t kind, const W& w) {
  std::vector<char> b(1 + sizeof w);
  b[0] = static_cast<char>(kind);
  std::memcpy(b.data() + 1, &w, sizeof w);
  save(p, b.data(), b.size());
}

bool save_segment(const fs::path& p, const char* name, std::uint32_t slots, std::uint32_t w, std::uint32_t h,
                  driver_common::PixelFormat fmt, int frames) {
  driver_common::ShmFrameWriter wr;
  const std::uint64_t bytes = driver_common::frame_bytes(w, h, fmt);
  if (wr.create(name, slots, bytes) != driver_common::ShmError::kOk) return false;
  std::vector<std::uint8_t> px(bytes);
  for (int k = 0; k < frames; ++k) {
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i * 7 + static_cast<std::size_t>(k));
    driver_common::FrameInfo info;
    info.width = w;
    info.height = h;
    info.format = fmt;
    info.stamp_ns = 1'000'000'000 + k * 33'000'000;
    if (wr.write(info, px.data(), bytes) != driver_common::ShmError::kOk) return false;
  }
  const fs::path shm = fs::path("/dev/shm") / (name + 1);
  std::ifstream in(shm, std::ios::binary);
  const std::vector<char> seg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  save(p, seg.data(), seg.size());
  wr.close(true);
  return !seg.empty();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cellguard-fuzz-make-seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  bool ok = true;
  ok = ok && save_segment(out / "shm_frames/gray8_2slots", "/cellguard_seed_a", 2, 8, 4, driver_common::PixelFormat::kGray8, 3);
  ok = ok && save_segment(out / "shm_frames/depth11_1slot", "/cellguard_seed_b", 1, 4, 4, driver_common::PixelFormat::kDepth11, 1);
  ok = ok && save_segment(out / "shm_frames/empty", "/cellguard_seed_c", 2, 4, 2, driver_common::PixelFormat::kGray8, 0);

  core::VelocityOverride v;
  v.stamp_ns = 1'000'000;
  v.seq = 1;
  v.command = core::OverrideCommand::kFollowPath;
  v.speed_scale = 0.5;
  v.tcp_vel_mps = {0.1, 0.0, 0.0};
  link::wire::VelocityOverride wv{};
  link::to_wire(v, wv);
  save_wire(out / "wire/velocity_override", 0, wv);
  core::RobotState r;
  r.stamp_ns = 1'000'000;
  r.seq = 1;
  r.tcp_pos_m = {0.4, 0.1, 0.4};
  r.capsule_count = 1;
  r.capsules[0].b_m = {0.4, 0.1, 0.4};
  r.capsules[0].radius_m = 0.05;
  link::wire::RobotState wr{};
  link::to_wire(r, wr);
  save_wire(out / "wire/robot_state", 1, wr);
  core::ObstacleFrame o;
  o.stamp_ns = 1'000'000;
  o.seq = 1;
  o.count = 2;
  o.obstacles[0].center_m = {0.5, 0.2, 0.4};
  o.obstacles[0].length_m = 0.2;
  o.obstacles[1].center_m = {-0.5, 0.2, 0.4};
  link::wire::ObstacleFrame wo{};
  link::to_wire(o, wo);
  save_wire(out / "wire/obstacle_frame", 2, wo);
  core::SkeletonFrame s;
  s.stamp_ns = 1'000'000;
  s.seq = 1;
  s.count = 1;
  s.persons[0].joints[0].valid = 1;
  s.persons[0].joints[0].confidence = 0.9F;
  s.persons[0].joints[0].pos_m = {1.0, 0.0, 1.6};
  link::wire::SkeletonFrame ws{};
  link::to_wire(s, ws);
  save_wire(out / "wire/skeleton_frame", 3, ws);
  core::SafetyState st;
  link::wire::SafetyState wst{};
  link::to_wire(st, wst);
  save_wire(out / "wire/safety_state", 4, wst);
  // A stream of overrides for the monitor (kind 5): valid, valid, a jump back, valid.
  std::vector<char> stream(1, 5);
  for (std::uint64_t seq : {1U, 2U, 1U, 3U, 4U}) {
    v.seq = seq;
    link::to_wire(v, wv);
    const char* p = reinterpret_cast<const char*>(&wv);
    stream.insert(stream.end(), p, p + sizeof wv);
  }
  save(out / "wire/override_stream", stream.data(), stream.size());
  std::printf("%s\n", ok ? "seeds written" : "FAILED");
  return ok ? 0 : 1;
}
