#include "cellguard/driver_common/shm_frames.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>

#include "cellguard/rt/clock.hpp"

namespace cellguard::driver_common {

namespace {

constexpr std::uint64_t kMagic = 0x4D52465343474C43ULL;  // "CLGCSFRM"
constexpr std::uint64_t kVersion = 1;
using shm_layout::kSegmentHeaderBytes;
using shm_layout::kSlotHeaderBytes;

// Every field is a 64-bit word accessed through std::atomic_ref, so the two processes never
// race on plain memory.
struct SegmentHeader {
  std::uint64_t magic;
  std::uint64_t version;
  std::uint64_t slot_count;
  std::uint64_t max_frame_bytes;
  std::uint64_t slot_stride;
  std::uint64_t total_bytes;
  std::uint64_t generation;
  std::uint64_t latest_seq;
  std::uint64_t writer_heartbeat_ns;
};
static_assert(sizeof(SegmentHeader) <= kSegmentHeaderBytes);

struct SlotHeader {
  std::uint64_t lock;  // seqlock word: odd while the writer is in the slot
  std::uint64_t seq;
  std::uint64_t stamp_ns;
  std::uint64_t width;
  std::uint64_t height;
  std::uint64_t format;
  std::uint64_t payload_bytes;
};
static_assert(sizeof(SlotHeader) <= kSlotHeaderBytes);
static_assert(offsetof(SlotHeader, width) == shm_layout::kSlotWidthOffset);
static_assert(offsetof(SlotHeader, payload_bytes) == shm_layout::kSlotPayloadBytesOffset);
static_assert(offsetof(SegmentHeader, magic) == shm_layout::kMagicOffset);

constexpr std::uint64_t round_up(std::uint64_t v, std::uint64_t a) noexcept { return (v + a - 1) / a * a; }
constexpr std::uint64_t slot_stride_for(std::uint64_t max_frame_bytes) noexcept {
  return kSlotHeaderBytes + round_up(max_frame_bytes, 64);
}

// Loads/stores on shared words. The reader maps the segment read-only and only loads.
inline std::uint64_t load(const std::uint64_t& w, std::memory_order mo) noexcept {
  return std::atomic_ref<std::uint64_t>(const_cast<std::uint64_t&>(w)).load(mo);
}
inline void store(std::uint64_t& w, std::uint64_t v, std::memory_order mo) noexcept {
  std::atomic_ref<std::uint64_t>(w).store(v, mo);
}

void copy_in(std::uint64_t* dst_words, const unsigned char* src, std::uint64_t bytes) noexcept {
  const std::uint64_t full = bytes / 8;
  for (std::uint64_t i = 0; i < full; ++i) {
    std::uint64_t w;
    std::memcpy(&w, src + i * 8, 8);
    store(dst_words[i], w, std::memory_order_release);
  }
  const std::uint64_t tail = bytes % 8;
  if (tail != 0) {
    std::uint64_t w = 0;
    std::memcpy(&w, src + full * 8, tail);
    store(dst_words[full], w, std::memory_order_release);
  }
}

void copy_out(unsigned char* dst, const std::uint64_t* src_words, std::uint64_t bytes) noexcept {
  const std::uint64_t full = bytes / 8;
  for (std::uint64_t i = 0; i < full; ++i) {
    const std::uint64_t w = load(src_words[i], std::memory_order_acquire);
    std::memcpy(dst + i * 8, &w, 8);
  }
  const std::uint64_t tail = bytes % 8;
  if (tail != 0) {
    const std::uint64_t w = load(src_words[full], std::memory_order_acquire);
    std::memcpy(dst + full * 8, &w, tail);
  }
}

bool known_format(std::uint64_t f) noexcept {
  return f >= static_cast<std::uint64_t>(PixelFormat::kGray8) &&
         f <= static_cast<std::uint64_t>(PixelFormat::kDepthMm);
}

// "/name" into out (capacity n). False when the name is empty, too long or has another '/'.
bool make_name(const char* name, char* out, std::size_t n) noexcept {
  if (name == nullptr) {
    return false;
  }
  const char* p = name[0] == '/' ? name + 1 : name;
  const std::size_t len = std::strlen(p);
  if (len == 0 || len + 2 > n || std::strchr(p, '/') != nullptr) {
    return false;
  }
  out[0] = '/';
  std::memcpy(out + 1, p, len + 1);
  return true;
}

}  // namespace

const char* to_string(ShmError e) noexcept {
  switch (e) {
    case ShmError::kOk: return "ok";
    case ShmError::kNoNewFrame: return "no new frame";
    case ShmError::kOpenFailed: return "shared-memory segment could not be opened";
    case ShmError::kBadSegment: return "shared-memory segment header invalid";
    case ShmError::kBadHeader: return "frame header inconsistent";
    case ShmError::kBufferTooSmall: return "frame larger than the buffer";
    case ShmError::kTorn: return "frame overwritten during every read attempt";
    case ShmError::kNotOpen: return "not open";
    case ShmError::kInvalidArgument: return "invalid argument";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------ writer

ShmFrameWriter::~ShmFrameWriter() { close(true); }

ShmError ShmFrameWriter::create(const char* name, std::uint32_t slot_count,
                                std::uint64_t max_frame_bytes) noexcept {
  close(true);
  if (!make_name(name, name_, sizeof(name_)) || slot_count == 0 || slot_count > kShmMaxSlots ||
      max_frame_bytes == 0 || max_frame_bytes > kShmMaxFrameBytes) {
    name_[0] = '\0';
    return ShmError::kInvalidArgument;
  }
  // A fresh segment each time: readers of an old one keep their mapping, see it stop, and
  // reopen the name (driver recovery), which then finds this one.
  (void)shm_unlink(name_);
  const int fd = shm_open(name_, O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0) {
    return ShmError::kOpenFailed;
  }
  const std::uint64_t stride = slot_stride_for(max_frame_bytes);
  const std::uint64_t total = kSegmentHeaderBytes + stride * slot_count;
  if (ftruncate(fd, static_cast<off_t>(total)) != 0) {
    ::close(fd);
    (void)shm_unlink(name_);
    return ShmError::kOpenFailed;
  }
  void* p = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    (void)shm_unlink(name_);
    return ShmError::kOpenFailed;
  }
  base_ = static_cast<unsigned char*>(p);
  size_ = total;
  seq_ = 0;
  auto* h = reinterpret_cast<SegmentHeader*>(base_);
  store(h->version, kVersion, std::memory_order_relaxed);
  store(h->slot_count, slot_count, std::memory_order_relaxed);
  store(h->max_frame_bytes, max_frame_bytes, std::memory_order_relaxed);
  store(h->slot_stride, stride, std::memory_order_relaxed);
  store(h->total_bytes, total, std::memory_order_relaxed);
  store(h->generation, static_cast<std::uint64_t>(rt::monotonic_now_ns()), std::memory_order_relaxed);
  store(h->latest_seq, 0, std::memory_order_relaxed);
  store(h->writer_heartbeat_ns, 0, std::memory_order_relaxed);
  // Magic last: a reader that opens mid-initialisation sees a bad segment and retries.
  store(h->magic, kMagic, std::memory_order_release);
  return ShmError::kOk;
}

ShmError ShmFrameWriter::write(const FrameInfo& info, const void* data, std::uint64_t bytes) noexcept {
  if (base_ == nullptr) {
    return ShmError::kNotOpen;
  }
  const std::uint64_t expected = frame_bytes(info.width, info.height, info.format);
  if (data == nullptr || expected == 0 || expected != bytes || info.width > kShmMaxDimension ||
      info.height > kShmMaxDimension) {
    return ShmError::kBadHeader;
  }
  auto* h = reinterpret_cast<SegmentHeader*>(base_);
  const std::uint64_t max_bytes = load(h->max_frame_bytes, std::memory_order_relaxed);
  if (bytes > max_bytes) {
    return ShmError::kBufferTooSmall;
  }
  const std::uint64_t slots = load(h->slot_count, std::memory_order_relaxed);
  const std::uint64_t stride = load(h->slot_stride, std::memory_order_relaxed);
  const std::uint64_t s = seq_ + 1;
  unsigned char* slot = base_ + kSegmentHeaderBytes + ((s - 1) % slots) * stride;
  auto* sh = reinterpret_cast<SlotHeader*>(slot);
  auto* payload = reinterpret_cast<std::uint64_t*>(slot + kSlotHeaderBytes);

  // Seqlock without fences (ThreadSanitizer cannot check fences): every word of the slot is
  // written with a release store after the odd lock, and read with an acquire load before the
  // reader's second look at the lock. A reader that sees any new word therefore also sees the
  // odd (or a later) lock value and retries. On x86-64 these are plain moves; on AArch64
  // STLR/LDAR per word.
  const std::uint64_t lock = load(sh->lock, std::memory_order_relaxed);
  store(sh->lock, lock + 1, std::memory_order_relaxed);
  store(sh->seq, s, std::memory_order_release);
  store(sh->stamp_ns, static_cast<std::uint64_t>(info.stamp_ns), std::memory_order_release);
  store(sh->width, info.width, std::memory_order_release);
  store(sh->height, info.height, std::memory_order_release);
  store(sh->format, static_cast<std::uint64_t>(info.format), std::memory_order_release);
  store(sh->payload_bytes, bytes, std::memory_order_release);
  copy_in(payload, static_cast<const unsigned char*>(data), bytes);
  store(sh->lock, lock + 2, std::memory_order_release);
  store(h->latest_seq, s, std::memory_order_release);
  store(h->writer_heartbeat_ns, static_cast<std::uint64_t>(rt::monotonic_now_ns()), std::memory_order_relaxed);
  seq_ = s;
  return ShmError::kOk;
}

void ShmFrameWriter::close(bool unlink) noexcept {
  if (base_ != nullptr) {
    munmap(base_, size_);
    base_ = nullptr;
    size_ = 0;
    if (unlink && name_[0] != '\0') {
      (void)shm_unlink(name_);
    }
  }
  name_[0] = '\0';
}

// ------------------------------------------------------------------------------------ reader

ShmFrameReader::~ShmFrameReader() { close(); }

ShmError ShmFrameReader::open(const char* name) noexcept {
  close();
  char full[256];
  if (!make_name(name, full, sizeof(full))) {
    return ShmError::kInvalidArgument;
  }
  const int fd = shm_open(full, O_RDONLY, 0);
  if (fd < 0) {
    return ShmError::kOpenFailed;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    ::close(fd);
    return ShmError::kOpenFailed;
  }
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  if (file_size < kSegmentHeaderBytes) {
    ::close(fd);
    return ShmError::kBadSegment;
  }
  void* p = mmap(nullptr, file_size, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    return ShmError::kOpenFailed;
  }
  const auto* h = static_cast<const SegmentHeader*>(p);
  const std::uint64_t magic = load(h->magic, std::memory_order_acquire);
  const std::uint64_t version = load(h->version, std::memory_order_relaxed);
  const std::uint64_t slots = load(h->slot_count, std::memory_order_relaxed);
  const std::uint64_t max_bytes = load(h->max_frame_bytes, std::memory_order_relaxed);
  const std::uint64_t stride = load(h->slot_stride, std::memory_order_relaxed);
  const std::uint64_t total = load(h->total_bytes, std::memory_order_relaxed);
  const bool ok = magic == kMagic && version == kVersion && slots >= 1 && slots <= kShmMaxSlots &&
                  max_bytes >= 1 && max_bytes <= kShmMaxFrameBytes &&
                  stride == slot_stride_for(max_bytes) &&
                  total == kSegmentHeaderBytes + stride * slots && total == file_size;
  if (!ok) {
    munmap(p, file_size);
    return ShmError::kBadSegment;
  }
  base_ = static_cast<const unsigned char*>(p);
  size_ = file_size;
  slot_count_ = static_cast<std::uint32_t>(slots);
  slot_stride_ = stride;
  max_frame_bytes_ = max_bytes;
  generation_ = load(h->generation, std::memory_order_relaxed);
  return ShmError::kOk;
}

void ShmFrameReader::close() noexcept {
  if (base_ != nullptr) {
    munmap(const_cast<unsigned char*>(base_), size_);
  }
  base_ = nullptr;
  size_ = 0;
  slot_count_ = 0;
  slot_stride_ = 0;
  max_frame_bytes_ = 0;
  generation_ = 0;
}

std::uint64_t ShmFrameReader::latest_seq() const noexcept {
  if (base_ == nullptr) {
    return 0;
  }
  return load(reinterpret_cast<const SegmentHeader*>(base_)->latest_seq, std::memory_order_acquire);
}

std::int64_t ShmFrameReader::writer_heartbeat_ns() const noexcept {
  if (base_ == nullptr) {
    return 0;
  }
  return static_cast<std::int64_t>(
      load(reinterpret_cast<const SegmentHeader*>(base_)->writer_heartbeat_ns, std::memory_order_relaxed));
}

ShmError ShmFrameReader::read_latest(std::uint64_t after_seq, void* dst, std::uint64_t dst_capacity,
                                     FrameInfo& info) noexcept {
  if (base_ == nullptr) {
    return ShmError::kNotOpen;
  }
  if (dst == nullptr) {
    return ShmError::kInvalidArgument;
  }
  for (int attempt = 0; attempt < kShmReadRetries; ++attempt) {
    const std::uint64_t s = latest_seq();
    if (s == 0 || s == after_seq) {
      return ShmError::kNoNewFrame;
    }
    const unsigned char* slot = base_ + kSegmentHeaderBytes + ((s - 1) % slot_count_) * slot_stride_;
    const auto* sh = reinterpret_cast<const SlotHeader*>(slot);
    const auto* payload = reinterpret_cast<const std::uint64_t*>(slot + kSlotHeaderBytes);
    const std::uint64_t l1 = load(sh->lock, std::memory_order_acquire);
    if ((l1 & 1U) != 0) {
      continue;  // writer inside this slot: the ring has lapped us; take the newer latest
    }
    // Acquire loads (see write()): the lock's second load below cannot move before them.
    const std::uint64_t seq = load(sh->seq, std::memory_order_acquire);
    const std::uint64_t stamp = load(sh->stamp_ns, std::memory_order_acquire);
    const std::uint64_t w = load(sh->width, std::memory_order_acquire);
    const std::uint64_t hgt = load(sh->height, std::memory_order_acquire);
    const std::uint64_t fmt = load(sh->format, std::memory_order_acquire);
    const std::uint64_t bytes = load(sh->payload_bytes, std::memory_order_acquire);
    if (seq != s) {
      continue;  // lapped: the slot already holds a newer frame; take the newer latest
    }
    const bool header_ok = known_format(fmt) && w >= 1 && hgt >= 1 &&
                           w <= kShmMaxDimension && hgt <= kShmMaxDimension &&
                           bytes == frame_bytes(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(hgt),
                                                static_cast<PixelFormat>(fmt)) &&
                           bytes <= max_frame_bytes_;
    const bool fits = header_ok && bytes <= dst_capacity;
    if (fits) {
      copy_out(static_cast<unsigned char*>(dst), payload, bytes);
    }
    const std::uint64_t l2 = load(sh->lock, std::memory_order_relaxed);
    if (l1 != l2) {
      continue;  // torn: overwritten while we copied
    }
    if (!header_ok) {
      return ShmError::kBadHeader;
    }
    if (!fits) {
      return ShmError::kBufferTooSmall;
    }
    info.width = static_cast<std::uint32_t>(w);
    info.height = static_cast<std::uint32_t>(hgt);
    info.format = static_cast<PixelFormat>(fmt);
    info.stamp_ns = static_cast<std::int64_t>(stamp);
    info.seq = seq;
    return ShmError::kOk;
  }
  return ShmError::kTorn;
}

}  // namespace cellguard::driver_common
