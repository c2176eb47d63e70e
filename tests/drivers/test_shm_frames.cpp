// Shared-memory frame transport (drivers/common): round trip, bad segments and headers,
// a writer that dies (here: a real child process killed with SIGKILL), torn-read detection
// under a concurrent writer, and writer restarts. Supports SR-01: a dead or corrupt frame
// source must become "no new frame" or an error, never a crash or a silently wrong frame.
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "cellguard/driver_common/shm_frames.hpp"

using namespace cellguard::driver_common;

namespace {

std::string seg_name(const char* stem) { return std::string("cgtest_shm_") + stem + "_" + std::to_string(::getpid()); }

std::vector<unsigned char> pattern(std::size_t n, unsigned char seed) {
  std::vector<unsigned char> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = static_cast<unsigned char>(seed + i * 7);
  }
  return v;
}

// Maps the segment read-write, for tests that corrupt it on purpose.
struct RawSegment {
  unsigned char* p{nullptr};
  std::size_t size{0};
  explicit RawSegment(const std::string& name) {
    const int fd = shm_open(("/" + name).c_str(), O_RDWR, 0);
    if (fd < 0) {
      return;
    }
    struct stat st {};
    fstat(fd, &st);
    size = static_cast<std::size_t>(st.st_size);
    void* m = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    ::close(fd);
    p = m == MAP_FAILED ? nullptr : static_cast<unsigned char*>(m);
  }
  ~RawSegment() {
    if (p != nullptr) {
      munmap(p, size);
    }
  }
  void put_u64(std::uint64_t off, std::uint64_t v) const { std::memcpy(p + off, &v, 8); }
};

}  // namespace

TEST(ShmFrames, RoundTripGreyAndDepth) {
  const auto name = seg_name("rt");
  ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 3, 64 * 48 * 2), ShmError::kOk);
  ShmFrameReader r;
  ASSERT_EQ(r.open(name.c_str()), ShmError::kOk);
  std::vector<unsigned char> dst(64 * 48 * 2);
  FrameInfo got{};
  EXPECT_EQ(r.read_latest(0, dst.data(), dst.size(), got), ShmError::kNoNewFrame);  // nothing yet

  const auto grey = pattern(64 * 48, 3);
  FrameInfo info{64, 48, PixelFormat::kGray8, 123456789, 0};
  ASSERT_EQ(w.write(info, grey.data(), grey.size()), ShmError::kOk);
  ASSERT_EQ(r.read_latest(0, dst.data(), dst.size(), got), ShmError::kOk);
  EXPECT_EQ(got.seq, 1U);
  EXPECT_EQ(got.width, 64U);
  EXPECT_EQ(got.height, 48U);
  EXPECT_EQ(got.format, PixelFormat::kGray8);
  EXPECT_EQ(got.stamp_ns, 123456789);
  EXPECT_EQ(std::memcmp(dst.data(), grey.data(), grey.size()), 0);
  EXPECT_EQ(r.read_latest(got.seq, dst.data(), dst.size(), got), ShmError::kNoNewFrame);

  // Odd-sized payload (tail bytes) in a 16-bit format.
  const auto depth = pattern(63 * 47 * 2, 9);
  FrameInfo dinfo{63, 47, PixelFormat::kDepthMm, 5, 0};
  ASSERT_EQ(w.write(dinfo, depth.data(), depth.size()), ShmError::kOk);
  ASSERT_EQ(r.read_latest(1, dst.data(), dst.size(), got), ShmError::kOk);
  EXPECT_EQ(got.seq, 2U);
  EXPECT_EQ(got.format, PixelFormat::kDepthMm);
  EXPECT_EQ(std::memcmp(dst.data(), depth.data(), depth.size()), 0);
  EXPECT_EQ(r.latest_seq(), 2U);
  EXPECT_GT(r.writer_heartbeat_ns(), 0);
}

TEST(ShmFrames, ReaderRejectsMissingAndMalformedNames) {
  ShmFrameReader r;
  EXPECT_EQ(r.open(seg_name("does_not_exist").c_str()), ShmError::kOpenFailed);
  EXPECT_EQ(r.open(""), ShmError::kInvalidArgument);
  EXPECT_EQ(r.open("a/b"), ShmError::kInvalidArgument);
  EXPECT_EQ(r.open(nullptr), ShmError::kInvalidArgument);
  std::vector<unsigned char> dst(16);
  FrameInfo info{};
  EXPECT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kNotOpen);
}

TEST(ShmFrames, WriterRejectsInconsistentFrames) {
  const auto name = seg_name("wbad");
  ShmFrameWriter w;
  EXPECT_EQ(w.create(name.c_str(), 0, 100), ShmError::kInvalidArgument);
  EXPECT_EQ(w.create(name.c_str(), kShmMaxSlots + 1, 100), ShmError::kInvalidArgument);
  ASSERT_EQ(w.create(name.c_str(), 2, 100), ShmError::kOk);
  std::vector<unsigned char> buf(200);
  EXPECT_EQ(w.write({10, 10, PixelFormat::kGray8, 0, 0}, buf.data(), 99), ShmError::kBadHeader);  // size mismatch
  EXPECT_EQ(w.write({10, 10, static_cast<PixelFormat>(77), 0, 0}, buf.data(), 100), ShmError::kBadHeader);
  EXPECT_EQ(w.write({10, 10, PixelFormat::kDepth11, 0, 0}, buf.data(), 200), ShmError::kBufferTooSmall);
  EXPECT_EQ(w.write({10, 10, PixelFormat::kGray8, 0, 0}, nullptr, 100), ShmError::kBadHeader);
  EXPECT_EQ(w.last_seq(), 0U);  // nothing was published
}

TEST(ShmFrames, CorruptSegmentHeaderIsRejectedOnOpen) {
  const auto name = seg_name("magic");
  ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 2, 100), ShmError::kOk);
  {
    RawSegment raw(name);
    ASSERT_NE(raw.p, nullptr);
    raw.put_u64(shm_layout::kMagicOffset, 0xDEADBEEF);
  }
  ShmFrameReader r;
  EXPECT_EQ(r.open(name.c_str()), ShmError::kBadSegment);
  EXPECT_FALSE(r.is_open());
}

TEST(ShmFrames, TruncatedSegmentIsRejectedOnOpen) {
  const auto name = seg_name("trunc");
  ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 2, 4096), ShmError::kOk);
  const int fd = shm_open(("/" + name).c_str(), O_RDWR, 0);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(ftruncate(fd, 1000), 0);  // shorter than the header claims
  ::close(fd);
  ShmFrameReader r;
  EXPECT_EQ(r.open(name.c_str()), ShmError::kBadSegment);
  ASSERT_EQ(w.create(name.c_str(), 2, 4096), ShmError::kOk);
  const int fd2 = shm_open(("/" + name).c_str(), O_RDWR, 0);
  ASSERT_EQ(ftruncate(fd2, 10), 0);  // shorter than any header
  ::close(fd2);
  EXPECT_EQ(r.open(name.c_str()), ShmError::kBadSegment);
}

TEST(ShmFrames, CorruptFrameHeaderIsAnErrorNotACrash) {
  const auto name = seg_name("hdr");
  ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 1, 100), ShmError::kOk);
  std::vector<unsigned char> buf(100, 1);
  ASSERT_EQ(w.write({10, 10, PixelFormat::kGray8, 0, 0}, buf.data(), 100), ShmError::kOk);
  ShmFrameReader r;
  ASSERT_EQ(r.open(name.c_str()), ShmError::kOk);
  RawSegment raw(name);
  ASSERT_NE(raw.p, nullptr);
  const std::uint64_t slot0 = shm_layout::kSegmentHeaderBytes;
  std::vector<unsigned char> dst(1 << 20);
  FrameInfo info{};
  // width that makes w*h*bpp exceed the slot: must not copy past the slot.
  raw.put_u64(slot0 + shm_layout::kSlotWidthOffset, 5000);
  EXPECT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kBadHeader);
  // payload size inconsistent with width x height.
  raw.put_u64(slot0 + shm_layout::kSlotWidthOffset, 10);
  raw.put_u64(slot0 + shm_layout::kSlotPayloadBytesOffset, 99);
  EXPECT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kBadHeader);
  raw.put_u64(slot0 + shm_layout::kSlotPayloadBytesOffset, 100);
  EXPECT_EQ(r.read_latest(0, dst.data(), 50, info), ShmError::kBufferTooSmall);  // caller's buffer
  EXPECT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kOk);      // repaired
}

// The writer is a separate process killed with SIGKILL mid-stream: the reader keeps working,
// sees the sequence stop (no new frame), and the heartbeat age grows.
TEST(ShmFrames, WriterProcessKilledLeavesReaderWithNoNewFrames_SR01) {
  const auto name = seg_name("kill");
  shm_unlink(("/" + name).c_str());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ShmFrameWriter w;
    if (w.create(name.c_str(), 4, 320 * 240) != ShmError::kOk) {
      _exit(3);
    }
    std::vector<unsigned char> f(320 * 240);
    for (std::uint64_t i = 0;; ++i) {
      std::memset(f.data(), static_cast<int>(i & 0xFF), f.size());
      (void)w.write({320, 240, PixelFormat::kGray8, static_cast<std::int64_t>(i), 0}, f.data(), f.size());
      usleep(2000);
    }
  }
  ShmFrameReader r;
  std::vector<unsigned char> dst(320 * 240);
  FrameInfo info{};
  std::uint64_t last = 0;
  int frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (frames < 10 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
    if (!r.is_open() && r.open(name.c_str()) != ShmError::kOk) {
      usleep(1000);
      continue;
    }
    if (r.read_latest(last, dst.data(), dst.size(), info) == ShmError::kOk) {
      ASSERT_GT(info.seq, last);
      last = info.seq;
      ++frames;
    }
    usleep(1000);
  }
  ASSERT_EQ(frames, 10);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  // Drain whatever it published before dying, then: no new frame, ever.
  while (r.read_latest(last, dst.data(), dst.size(), info) == ShmError::kOk) {
    last = info.seq;
  }
  const std::int64_t hb = r.writer_heartbeat_ns();
  usleep(50'000);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(r.read_latest(last, dst.data(), dst.size(), info), ShmError::kNoNewFrame);
  }
  EXPECT_EQ(r.latest_seq(), last);
  EXPECT_EQ(r.writer_heartbeat_ns(), hb);
  shm_unlink(("/" + name).c_str());
}

// Writer thread laps a 2-slot ring as fast as it can; every frame the reader accepts must be
// intact (uniform bytes equal to its seq), i.e. torn copies are detected, never delivered.
TEST(ShmFrames, ConcurrentReaderNeverAcceptsATornFrame) {
  const auto name = seg_name("torn");
  constexpr std::uint32_t kW = 320;
  constexpr std::uint32_t kH = 240;
  ShmFrameWriter w;
  ASSERT_EQ(w.create(name.c_str(), 2, kW * kH), ShmError::kOk);
  ShmFrameReader r;
  ASSERT_EQ(r.open(name.c_str()), ShmError::kOk);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    std::vector<unsigned char> f(kW * kH);
    for (std::uint64_t s = 1; !stop.load(std::memory_order_relaxed); ++s) {
      std::memset(f.data(), static_cast<int>(s & 0xFF), f.size());
      (void)w.write({kW, kH, PixelFormat::kGray8, static_cast<std::int64_t>(s), 0}, f.data(), f.size());
    }
  });
  std::vector<unsigned char> dst(kW * kH);
  FrameInfo info{};
  std::uint64_t last = 0;
  int ok = 0;
  int torn = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(400)) {
    const auto e = r.read_latest(last, dst.data(), dst.size(), info);
    if (e == ShmError::kOk) {
      const auto expect = static_cast<unsigned char>(info.seq & 0xFF);
      for (std::size_t i = 0; i < dst.size(); i += 97) {
        ASSERT_EQ(dst[i], expect) << "seq " << info.seq << " byte " << i;
      }
      ASSERT_EQ(dst.back(), expect);
      ASSERT_GT(info.seq, last);
      last = info.seq;
      ++ok;
    } else {
      ASSERT_TRUE(e == ShmError::kNoNewFrame || e == ShmError::kTorn) << to_string(e);
      torn += e == ShmError::kTorn ? 1 : 0;
    }
  }
  stop = true;
  writer.join();
  EXPECT_GT(ok, 10);
  RecordProperty("accepted", ok);
  RecordProperty("torn", torn);
}

// A restarted writer makes a new segment; the old reader sees nothing new, a reopen finds it.
TEST(ShmFrames, RestartedWriterIsFoundByReopen) {
  const auto name = seg_name("restart");
  std::vector<unsigned char> f(100, 5);
  ShmFrameWriter w1;
  ASSERT_EQ(w1.create(name.c_str(), 2, 100), ShmError::kOk);
  ASSERT_EQ(w1.write({10, 10, PixelFormat::kGray8, 1, 0}, f.data(), f.size()), ShmError::kOk);
  ShmFrameReader r;
  ASSERT_EQ(r.open(name.c_str()), ShmError::kOk);
  const auto gen1 = r.generation();
  FrameInfo info{};
  std::vector<unsigned char> dst(100);
  ASSERT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kOk);
  w1.close(false);  // "dies" without cleaning up
  ShmFrameWriter w2;
  ASSERT_EQ(w2.create(name.c_str(), 2, 100), ShmError::kOk);
  ASSERT_EQ(w2.write({10, 10, PixelFormat::kGray8, 2, 0}, f.data(), f.size()), ShmError::kOk);
  ASSERT_EQ(w2.write({10, 10, PixelFormat::kGray8, 3, 0}, f.data(), f.size()), ShmError::kOk);
  EXPECT_EQ(r.read_latest(info.seq, dst.data(), dst.size(), info), ShmError::kNoNewFrame);  // old mapping
  ASSERT_EQ(r.open(name.c_str()), ShmError::kOk);
  EXPECT_NE(r.generation(), gen1);
  ASSERT_EQ(r.read_latest(0, dst.data(), dst.size(), info), ShmError::kOk);
  EXPECT_EQ(info.seq, 2U);
  EXPECT_EQ(info.stamp_ns, 3);
}
