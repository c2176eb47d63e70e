#pragma once
// Shared-memory frame transport: one process (the HIL rig's renderer, a frame-grabber bridge)
// writes image or depth frames, another (the controller's camera or Kinect driver) reads the
// newest one, as from a frame grabber.
//
// Segment (POSIX shm, name "/<name>"):
//   SegmentHeader (64 B, validated on open: magic, version, slot count, sizes)
//   slot_count x { SlotHeader (64 B) | payload (max_frame_bytes, rounded up to 64 B) }
// Frame seq s (1, 2, ...) goes to slot (s - 1) % slot_count. Each slot is a seqlock: the writer
// makes its lock word odd, writes header and payload, makes it even again, then publishes s as
// latest_seq. A reader takes latest_seq, copies that slot and accepts the copy only if the lock
// word was even and unchanged across the copy; otherwise it retries a bounded number of times.
// Header and payload are accessed through relaxed atomics (std::atomic_ref), so a torn read is
// detected rather than being a data race. Neither side ever waits for the other: a writer that
// dies leaves latest_seq still (the reader sees no new frame, the driver reports kStalled); a
// reader that dies costs the writer nothing.
#include <cstddef>
#include <cstdint>

namespace cellguard::driver_common {

/// Pixel formats carried by the transport.
enum class PixelFormat : std::uint32_t {
  kGray8 = 1,    ///< 8-bit grey
  kBgr8 = 2,     ///< 8-bit B, G, R interleaved (OpenCV's order)
  kDepth11 = 3,  ///< uint16 raw Kinect v1 11-bit disparity (2047 = no reading)
  kDepthMm = 4,  ///< uint16 depth in millimetres (0 = no reading)
};

/// Bytes per pixel of a format; 0 for an unknown value.
constexpr std::uint32_t bytes_per_pixel(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::kGray8: return 1;
    case PixelFormat::kBgr8: return 3;
    case PixelFormat::kDepth11:
    case PixelFormat::kDepthMm:
      return 2;
  }
  return 0;
}

inline constexpr std::uint32_t kShmMaxSlots = 16;        ///< slots per segment
inline constexpr std::uint32_t kShmMaxDimension = 8192;  ///< max width and height, pixels
inline constexpr std::uint64_t kShmMaxFrameBytes = 64ULL * 1024 * 1024;
inline constexpr int kShmReadRetries = 4;                ///< torn-read retries per read

/// Byte layout of a segment, for tools and for the tests that corrupt segments on purpose.
namespace shm_layout {
inline constexpr std::uint64_t kSegmentHeaderBytes = 128;  ///< segment header, then slots
inline constexpr std::uint64_t kSlotHeaderBytes = 64;      ///< slot header, then payload
inline constexpr std::uint64_t kMagicOffset = 0;           ///< uint64 in the segment header
inline constexpr std::uint64_t kSlotWidthOffset = 24;      ///< uint64 in a slot header
inline constexpr std::uint64_t kSlotPayloadBytesOffset = 48;  ///< uint64 in a slot header
}  // namespace shm_layout

/// Metadata of one frame (rows are tightly packed: stride = width * bytes_per_pixel).
struct FrameInfo {
  std::uint32_t width{0};
  std::uint32_t height{0};
  PixelFormat format{PixelFormat::kGray8};
  std::int64_t stamp_ns{0};  ///< capture time, CLOCK_MONOTONIC ns (writer's clock = same host)
  std::uint64_t seq{0};      ///< writer's frame counter, 1 for the first frame
};

/// Payload size of a frame, 0 when the format is unknown.
constexpr std::uint64_t frame_bytes(std::uint32_t width, std::uint32_t height, PixelFormat f) noexcept {
  return static_cast<std::uint64_t>(width) * height * bytes_per_pixel(f);
}

enum class ShmError : std::uint8_t {
  kOk = 0,
  kNoNewFrame,      ///< latest frame already read (or none written yet)
  kOpenFailed,      ///< shm_open/mmap failed (segment missing, permissions)
  kBadSegment,      ///< segment header invalid (magic, version, sizes, file size)
  kBadHeader,       ///< a frame header is inconsistent (size, format, dimensions)
  kBufferTooSmall,  ///< caller's buffer smaller than the frame
  kTorn,            ///< the writer kept overwriting the slot during every retry
  kNotOpen,
  kInvalidArgument,
};

/// Human-readable name of an error (static storage).
const char* to_string(ShmError e) noexcept;

/// Creates a segment and writes frames into it. One writer per segment. Not copyable.
class ShmFrameWriter {
 public:
  ShmFrameWriter() = default;
  ShmFrameWriter(const ShmFrameWriter&) = delete;
  ShmFrameWriter& operator=(const ShmFrameWriter&) = delete;
  ~ShmFrameWriter();

  /// Creates (replacing any old segment of that name) a segment of slot_count slots of up to
  /// max_frame_bytes each. name: with or without the leading '/'. Not real-time (syscalls).
  [[nodiscard]] ShmError create(const char* name, std::uint32_t slot_count,
                                std::uint64_t max_frame_bytes) noexcept;
  /// Writes one frame; info.seq is ignored (the writer numbers frames 1, 2, ...). bytes must
  /// equal frame_bytes(info). Never blocks, never allocates. Returns kBadHeader for
  /// inconsistent info, kBufferTooSmall when the frame exceeds max_frame_bytes.
  [[nodiscard]] ShmError write(const FrameInfo& info, const void* data, std::uint64_t bytes) noexcept;
  /// Unmaps; when unlink is true also removes the name (readers keep their mapping and see
  /// no new frames).
  void close(bool unlink = true) noexcept;

  [[nodiscard]] bool is_open() const noexcept { return base_ != nullptr; }
  [[nodiscard]] std::uint64_t last_seq() const noexcept { return seq_; }

 private:
  unsigned char* base_{nullptr};
  std::uint64_t size_{0};
  std::uint64_t seq_{0};
  char name_[256]{};
};

/// Opens an existing segment read-only and copies the newest frame out. Not copyable.
class ShmFrameReader {
 public:
  ShmFrameReader() = default;
  ShmFrameReader(const ShmFrameReader&) = delete;
  ShmFrameReader& operator=(const ShmFrameReader&) = delete;
  ~ShmFrameReader();

  /// Maps the segment and validates its header. Not real-time (syscalls).
  [[nodiscard]] ShmError open(const char* name) noexcept;
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return base_ != nullptr; }

  /// Copies the newest frame if its seq differs from after_seq (pass the seq of the last
  /// frame you read, 0 at first). On kOk, info describes the copied frame and dst holds
  /// frame_bytes(info) bytes. Never blocks (bounded retries), never allocates.
  [[nodiscard]] ShmError read_latest(std::uint64_t after_seq, void* dst, std::uint64_t dst_capacity,
                                     FrameInfo& info) noexcept;

  /// seq of the newest complete frame in the segment (0: none yet).
  [[nodiscard]] std::uint64_t latest_seq() const noexcept;
  /// CLOCK_MONOTONIC time of the writer's latest write (0: none yet).
  [[nodiscard]] std::int64_t writer_heartbeat_ns() const noexcept;
  /// Identifies one creation of the segment (a writer that re-creates it gets a new value).
  [[nodiscard]] std::uint64_t generation() const noexcept { return generation_; }
  [[nodiscard]] std::uint64_t max_frame_bytes() const noexcept { return max_frame_bytes_; }

 private:
  const unsigned char* base_{nullptr};
  std::uint64_t size_{0};
  std::uint32_t slot_count_{0};
  std::uint64_t slot_stride_{0};
  std::uint64_t max_frame_bytes_{0};
  std::uint64_t generation_{0};
};

}  // namespace cellguard::driver_common
