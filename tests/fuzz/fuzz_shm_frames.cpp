// Fuzz target: shared-memory frame segments as the camera and Kinect shm sources read them
// (driver_common::ShmFrameReader: segment header, slot headers, payload sizes, seqlock). The
// input is the whole segment, placed in a POSIX shared-memory object. Property: open() and
// read_latest() return an error code or a frame that fits the caller's buffer and its own
// dimensions, never more.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <vector>

#include "cellguard/driver_common/shm_frames.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cellguard::driver_common;
  static const std::string name = "/cellguard_fuzz_" + std::to_string(getpid());
  const int fd = shm_open(name.c_str(), O_CREAT | O_RDWR | O_TRUNC, 0600);
  if (fd < 0) return 0;
  if (ftruncate(fd, static_cast<off_t>(size)) != 0 ||
      (size > 0 && write(fd, data, size) != static_cast<ssize_t>(size))) {
    close(fd);
    shm_unlink(name.c_str());
    return 0;
  }
  close(fd);
  static std::vector<std::uint8_t> buf(1U << 20);
  ShmFrameReader r;
  if (r.open(name.c_str()) == ShmError::kOk) {
    std::uint64_t after = 0;
    for (int i = 0; i < 3; ++i) {
      FrameInfo info;
      const std::uint64_t cap = i == 2 ? 16 : buf.size();  // also a too-small buffer
      const ShmError e = r.read_latest(after, buf.data(), cap, info);
      CELLGUARD_FUZZ_CHECK(to_string(e) != nullptr);
      if (e == ShmError::kOk) {
        CELLGUARD_FUZZ_CHECK(frame_bytes(info.width, info.height, info.format) <= cap);
        CELLGUARD_FUZZ_CHECK(frame_bytes(info.width, info.height, info.format) <= r.max_frame_bytes());
        after = info.seq;
      }
    }
    (void)r.latest_seq();
    (void)r.writer_heartbeat_ns();
    r.close();
  }
  shm_unlink(name.c_str());
  return 0;
}
