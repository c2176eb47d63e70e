#include "cellguard/rt/record_format.hpp"

#include <array>
#include <cstddef>
#include <cstring>

namespace cellguard::rt::record {

namespace {

// A record = prefix (up to its fixed array) | the array's first n elements | suffix (after it).
template <class T, class E>
struct CompactLayout {
  std::size_t array_offset;
  std::size_t capacity;
  [[nodiscard]] std::size_t suffix_offset() const noexcept { return array_offset + capacity * sizeof(E); }
  [[nodiscard]] std::size_t suffix_bytes() const noexcept { return sizeof(T) - suffix_offset(); }
};

template <class T, class E>
std::uint32_t encode_compact(const T& rec, const CompactLayout<T, E>& l, std::uint32_t count, std::byte* out) noexcept {
  const auto* src = reinterpret_cast<const std::byte*>(&rec);
  const std::size_t n = count < l.capacity ? count : l.capacity;
  std::memcpy(out, src, l.array_offset);
  std::memcpy(out + l.array_offset, src + l.array_offset, n * sizeof(E));
  std::memcpy(out + l.array_offset + n * sizeof(E), src + l.suffix_offset(), l.suffix_bytes());
  return static_cast<std::uint32_t>(l.array_offset + n * sizeof(E) + l.suffix_bytes());
}

// count_of reads the element count from the already-copied prefix of out.
template <class T, class E, class CountOf>
bool decode_compact(const std::byte* in, std::uint32_t size, const CompactLayout<T, E>& l, T& out,
                    CountOf count_of) noexcept {
  const std::size_t fixed = l.array_offset + l.suffix_bytes();
  if (size < fixed || (size - fixed) % sizeof(E) != 0) {
    return false;
  }
  const std::size_t n = (size - fixed) / sizeof(E);
  if (n > l.capacity) {
    return false;
  }
  out = T{};
  auto* dst = reinterpret_cast<std::byte*>(&out);
  std::memcpy(dst, in, l.array_offset);
  const std::uint32_t count = count_of(out);
  const std::size_t expect = count < l.capacity ? count : l.capacity;
  if (expect != n) {
    return false;
  }
  std::memcpy(dst + l.array_offset, in + l.array_offset, n * sizeof(E));
  std::memcpy(dst + l.suffix_offset(), in + l.array_offset + n * sizeof(E), l.suffix_bytes());
  return true;
}

constexpr CompactLayout<core::ObstacleFrame, core::Obstacle> kObstacleLayout{offsetof(core::ObstacleFrame, obstacles),
                                                                           core::kMaxObstacles};
constexpr CompactLayout<core::SkeletonFrame, core::Person> kSkeletonLayout{offsetof(core::SkeletonFrame, persons),
                                                                         core::kMaxPersons};
constexpr CompactLayout<core::RobotState, core::Capsule> kRobotLayout{offsetof(core::RobotState, capsules),
                                                                    core::kMaxCapsules};

}  // namespace

const char* to_string(EntryKind k) noexcept {
  switch (k) {
    case EntryKind::kCamera:
      return "camera";
    case EntryKind::kKinect:
      return "kinect";
    case EntryKind::kExternal:
      return "external_skeleton";
    case EntryKind::kRobot:
      return "robot";
    case EntryKind::kTick:
      return "tick";
    case EntryKind::kGap:
      return "gap";
    case EntryKind::kEnd:
      return "end";
  }
  return "unknown";
}

std::uint32_t encode(const core::ObstacleFrame& rec, std::byte* out) noexcept {
  return encode_compact(rec, kObstacleLayout, rec.count, out);
}
std::uint32_t encode(const core::SkeletonFrame& rec, std::byte* out) noexcept {
  return encode_compact(rec, kSkeletonLayout, rec.count, out);
}
std::uint32_t encode(const core::RobotState& rec, std::byte* out) noexcept {
  return encode_compact(rec, kRobotLayout, rec.capsule_count, out);
}

bool decode(const std::byte* in, std::uint32_t size, core::ObstacleFrame& out) noexcept {
  return decode_compact(in, size, kObstacleLayout, out, [](const core::ObstacleFrame& f) { return f.count; });
}
bool decode(const std::byte* in, std::uint32_t size, core::SkeletonFrame& out) noexcept {
  return decode_compact(in, size, kSkeletonLayout, out, [](const core::SkeletonFrame& f) { return f.count; });
}
bool decode(const std::byte* in, std::uint32_t size, core::RobotState& out) noexcept {
  return decode_compact(in, size, kRobotLayout, out, [](const core::RobotState& r) { return r.capsule_count; });
}

const char* parse_header(const std::byte* raw, Header& out) noexcept {
  // The integer fields in front of params, read without touching params.
  std::array<std::uint32_t, 8> words{};
  std::memcpy(words.data(), raw, sizeof words);
  static_assert(offsetof(Header, period_ns) == sizeof(words));
  if (words[0] != kEndianMark) {
    return "recorded on a machine of the other byte order";
  }
  if (words[1] != sizeof(core::ObstacleFrame) || words[2] != sizeof(core::SkeletonFrame) ||
      words[3] != sizeof(core::RobotState) || words[4] != sizeof(core::InputHealth) ||
      words[5] != sizeof(core::TickOutputs) || words[6] != sizeof(core::SupervisorParams)) {
    return "record layout differs from this build (recorded by another cellguard version or ABI)";
  }
  // bool members must hold 0 or 1 before the bytes may be read as a bool-bearing struct.
  const std::size_t base = offsetof(Header, params) + offsetof(core::SupervisorParams, streams);
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    const auto b =
        static_cast<unsigned char>(raw[base + i * sizeof(core::StreamParams) + offsetof(core::StreamParams, required)]);
    if (b > 1U) {
      return "supervisor parameters hold an invalid boolean";
    }
  }
  std::memcpy(static_cast<void*>(&out), raw, sizeof(Header));
  if (!core::validate(out.params).ok()) {
    return "supervisor parameters in the header do not validate";
  }
  if (out.period_ns != out.params.period_ns) {
    return "loop period in the header differs from the supervisor's";
  }
  return nullptr;
}

void fill_slot(RecordSlot& slot, EntryKind kind, const core::ObstacleFrame& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, EntryKind kind, const core::SkeletonFrame& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, EntryKind kind, const core::RobotState& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const TickEntry& e) noexcept {
  slot.kind = EntryKind::kTick;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const GapEntry& e) noexcept {
  slot.kind = EntryKind::kGap;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const EndEntry& e) noexcept {
  slot.kind = EntryKind::kEnd;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}

}  // namespace cellguard::rt::record
