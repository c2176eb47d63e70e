#include "cellguard/rt/record_reader.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdarg>
#include <cstring>

#include "cellguard/rt/crc32.hpp"
#include "cellguard/rt/names.hpp"

namespace cellguard::rt::record {

namespace {

// ---- every byte of TickOutputs, field by field (SR-11: bit for bit) ----------------------------
using FT = OutputField::Type;
#define CG_FIELD(path, type) \
  OutputField { #path, offsetof(core::TickOutputs, path), sizeof(static_cast<core::TickOutputs*>(nullptr)->path), type }

constexpr std::array kFields{
    CG_FIELD(state.stamp_ns, FT::kI64),
    CG_FIELD(state.seq, FT::kU64),
    CG_FIELD(state.mode, FT::kU8),
    CG_FIELD(state.dominant_class, FT::kU8),
    CG_FIELD(state.replanning, FT::kU8),
    CG_FIELD(state.invalid_reason, FT::kU8),
    CG_FIELD(state.person_count, FT::kU32),
    CG_FIELD(state.reasons, FT::kU64),
    CG_FIELD(state.danger_index_mps, FT::kF64),
    CG_FIELD(state.intended_danger_index_mps, FT::kF64),
    CG_FIELD(state.min_separation_m, FT::kF64),
    CG_FIELD(state.min_obstacle_distance_m, FT::kF64),
    CG_FIELD(state.ssm_cap_mps, FT::kF64),
    CG_FIELD(state.obstacle_count, FT::kU32),
    CG_FIELD(state.gated_total, FT::kU32),
    CG_FIELD(state.via_point_m.x, FT::kF64),
    CG_FIELD(state.via_point_m.y, FT::kF64),
    CG_FIELD(state.via_point_m.z, FT::kF64),
    CG_FIELD(state.newest_input_stamp_ns, FT::kI64),
    CG_FIELD(command.stamp_ns, FT::kI64),
    CG_FIELD(command.seq, FT::kU64),
    CG_FIELD(command.tcp_vel_mps.x, FT::kF64),
    CG_FIELD(command.tcp_vel_mps.y, FT::kF64),
    CG_FIELD(command.tcp_vel_mps.z, FT::kF64),
    CG_FIELD(command.speed_scale, FT::kF64),
    CG_FIELD(command.command, FT::kU8),
    CG_FIELD(command.mode, FT::kU8),
    CG_FIELD(command.reserved, FT::kBytes),
    CG_FIELD(command.source_stamp_ns, FT::kI64),
};
#undef CG_FIELD

constexpr std::size_t covered_bytes() noexcept {
  std::size_t n = 0;
  for (const OutputField& f : kFields) {
    n += f.size;
  }
  return n;
}
// If core's output records gain a field (or padding), this fails: extend kFields.
static_assert(covered_bytes() == sizeof(core::TickOutputs), "the replay must compare every byte of TickOutputs");

}  // namespace

const char* to_string(ReadStatus s) noexcept {
  switch (s) {
    case ReadStatus::kOk: return "ok";
    case ReadStatus::kTick: return "tick";
    case ReadStatus::kGap: return "gap";
    case ReadStatus::kEnd: return "end";
    case ReadStatus::kTruncated: return "truncated";
    case ReadStatus::kCorrupt: return "corrupt";
    case ReadStatus::kIncompatible: return "incompatible";
    case ReadStatus::kIoError: return "io_error";
  }
  return "unknown";
}

core::TickInputs TickRecords::inputs() const noexcept {
  core::TickInputs in;
  in.camera = have_camera ? &camera : nullptr;
  in.kinect = n_kinect > 0 ? kinect.data() : nullptr;
  in.kinect_count = n_kinect;
  in.external = n_external > 0 ? external.data() : nullptr;
  in.external_count = n_external;
  in.robot = have_robot ? &robot : nullptr;
  in.health = tick.health;
  return in;
}

std::size_t TickRecords::records() const noexcept {
  return n_kinect + n_external + (have_camera ? 1U : 0U) + (have_robot ? 1U : 0U);
}

const OutputField* first_difference(const core::TickOutputs& a, const core::TickOutputs& b) noexcept {
  const auto* pa = reinterpret_cast<const std::byte*>(&a);
  const auto* pb = reinterpret_cast<const std::byte*>(&b);
  for (const OutputField& f : kFields) {
    if (std::memcmp(pa + f.offset, pb + f.offset, f.size) != 0) {
      return &f;
    }
  }
  return nullptr;
}

std::string format_field(const OutputField& f, const core::TickOutputs& o) {
  const std::byte* p = reinterpret_cast<const std::byte*>(&o) + f.offset;
  char buf[96];
  switch (f.type) {
    case FT::kI64: {
      std::int64_t v = 0;
      std::memcpy(&v, p, 8);
      std::snprintf(buf, sizeof buf, "%" PRId64, v);
      break;
    }
    case FT::kU64: {
      std::uint64_t v = 0;
      std::memcpy(&v, p, 8);
      std::snprintf(buf, sizeof buf, "%" PRIu64 " (0x%" PRIx64 ")", v, v);
      break;
    }
    case FT::kF64: {
      double v = 0;
      std::uint64_t bits = 0;
      std::memcpy(&v, p, 8);
      std::memcpy(&bits, p, 8);
      std::snprintf(buf, sizeof buf, "%.17g (bits 0x%016" PRIx64 ")", v, bits);
      break;
    }
    case FT::kU32: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      std::snprintf(buf, sizeof buf, "%" PRIu32, v);
      break;
    }
    case FT::kU8:
      std::snprintf(buf, sizeof buf, "%u", static_cast<unsigned>(static_cast<unsigned char>(p[0])));
      break;
    case FT::kBytes: {
      std::size_t w = 0;
      buf[0] = '\0';
      for (std::size_t i = 0; i < f.size && w + 3 < sizeof buf; ++i) {
        w += static_cast<std::size_t>(
            std::snprintf(buf + w, sizeof buf - w, "%02x", static_cast<unsigned>(static_cast<unsigned char>(p[i]))));
      }
      break;
    }
  }
  return buf;
}

// ---- Reader -------------------------------------------------------------------------------------

void Reader::FileCloser::operator()(std::FILE* f) const noexcept {
  if (f != nullptr) {
    std::fclose(f);
  }
}

Reader::Reader()
    : header_(std::make_unique<Header>()),
      tick_(std::make_unique<TickRecords>()),
      payload_(std::make_unique<std::array<std::byte, kMaxPayloadBytes>>()) {}

Reader::~Reader() = default;

std::size_t Reader::read(void* dst, std::size_t n) noexcept {
  const std::size_t got = std::fread(dst, 1, n, file_.get());
  pos_ += got;
  return got;
}

ReadStatus Reader::fail(ReadStatus s, std::uint64_t offset, const char* fmt, ...) {
  char buf[320];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  at_ = offset;
  message_ = buf;
  done_ = true;
  last_ = s;
  return s;
}

ReadStatus Reader::open(const std::string& path) {
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) {
    char ebuf[96];
    message_ = path + ": cannot open: " + errno_text(errno, ebuf, sizeof ebuf);
    at_ = 0;
    done_ = true;
    last_ = ReadStatus::kIoError;
    return last_;
  }
  std::setvbuf(file_.get(), nullptr, _IOFBF, 1U << 20);
  return read_header();
}

ReadStatus Reader::open_bytes(const void* data, std::size_t size) {
  if (size == 0) {
    return fail(ReadStatus::kTruncated, 0, "file too short to be a record log (0 bytes)");
  }
  file_.reset(fmemopen(const_cast<void*>(data), size, "rb"));
  if (!file_) {
    return fail(ReadStatus::kIoError, 0, "fmemopen failed");
  }
  return read_header();
}

ReadStatus Reader::read_header() {
  pos_ = 0;
  ticks_ = 0;
  expected_tick_ = 1;
  done_ = false;
  message_.clear();
  std::array<char, 8> magic{};
  std::uint32_t version = 0;
  std::uint32_t header_size = 0;
  version_ = 0;
  if (read(magic.data(), magic.size()) != magic.size()) {
    return fail(ReadStatus::kTruncated, 0, "file too short to be a record log (%" PRIu64 " bytes)", pos_);
  }
  if (magic != kMagic) {
    return fail(ReadStatus::kCorrupt, 0, "not a cellguard record log: bad magic at byte 0");
  }
  if (read(&version, 4) != 4 || read(&header_size, 4) != 4) {
    return fail(ReadStatus::kTruncated, pos_, "file ends inside the preamble at byte %" PRIu64, pos_);
  }
  const std::size_t want_header = header_size_of(version);
  if (want_header == 0) {
    return fail(ReadStatus::kIncompatible, 8,
                "unsupported record log version %" PRIu32 " at byte 8 (this build reads %" PRIu32 " to %" PRIu32 ")",
                version, kOldestReadableVersion, kVersion);
  }
  version_ = version;
  if (header_size != want_header) {
    return fail(ReadStatus::kIncompatible, 12,
                "header size %" PRIu32 " at byte 12 differs from version %" PRIu32 "'s %zu (other layout)", header_size,
                version, want_header);
  }
  auto raw = std::make_unique<std::array<std::byte, kMaxHeaderBytes>>();
  std::uint32_t header_crc = 0;
  if (read(raw->data(), want_header) != want_header || read(&header_crc, 4) != 4) {
    return fail(ReadStatus::kTruncated, kFilePreambleBytes,
                "file ends inside the header (header at byte %zu, file ends at byte %" PRIu64 ")", kFilePreambleBytes,
                pos_);
  }
  if (crc32(raw->data(), want_header) != header_crc) {
    return fail(ReadStatus::kCorrupt, kFilePreambleBytes, "header CRC mismatch at byte %zu", kFilePreambleBytes);
  }
  if (const char* why = parse_header(version, raw->data(), *header_); why != nullptr) {
    return fail(ReadStatus::kIncompatible, kFilePreambleBytes, "header at byte %zu: %s", kFilePreambleBytes, why);
  }
  at_ = kFilePreambleBytes;
  last_ = ReadStatus::kOk;
  return last_;
}

// One entry: header, payload (into payload_) and CRC. kOk, or why the log cannot go on.
ReadStatus Reader::read_entry(std::uint64_t at, EntryKind& kind, std::uint32_t& size) {
  std::array<std::byte, kEntryHeaderBytes> hdr{};
  const std::size_t got = read(hdr.data(), hdr.size());
  if (got == 0) {
    if (std::ferror(file_.get()) != 0) {
      return fail(ReadStatus::kIoError, at, "read error at byte %" PRIu64, at);
    }
    return fail(ReadStatus::kTruncated, at,
                "log ends at byte %" PRIu64 " without an end entry (file truncated or controller stopped uncleanly)",
                at);
  }
  if (got != hdr.size()) {
    return fail(ReadStatus::kTruncated, at, "entry header at byte %" PRIu64 " cut short", at);
  }
  std::uint16_t kind_raw = 0;
  std::uint16_t flags = 0;
  std::memcpy(&kind_raw, hdr.data(), 2);
  std::memcpy(&flags, hdr.data() + 2, 2);
  std::memcpy(&size, hdr.data() + 4, 4);
  if (kind_raw < static_cast<std::uint16_t>(EntryKind::kCamera) ||
      kind_raw > static_cast<std::uint16_t>(EntryKind::kEnd) || flags != 0) {
    return fail(ReadStatus::kCorrupt, at, "unknown entry kind %u (flags %u) at byte %" PRIu64, kind_raw, flags, at);
  }
  kind = static_cast<EntryKind>(kind_raw);
  if (size > kMaxPayloadBytes) {
    return fail(ReadStatus::kCorrupt, at, "%s entry at byte %" PRIu64 " claims %" PRIu32 " bytes (max %zu)",
                to_string(kind), at, size, kMaxPayloadBytes);
  }
  std::uint32_t crc = 0;
  if (read(payload_->data(), size) != size || read(&crc, 4) != 4) {
    return fail(ReadStatus::kTruncated, at, "%s entry at byte %" PRIu64 " cut short", to_string(kind), at);
  }
  if (crc32(payload_->data(), size, crc32(hdr.data(), hdr.size())) != crc) {
    return fail(ReadStatus::kCorrupt, at, "CRC mismatch in %s entry at byte %" PRIu64, to_string(kind), at);
  }
  return ReadStatus::kOk;
}

// An input record (camera, kinect, external skeleton, robot) joins the tick being gathered.
ReadStatus Reader::add_input(EntryKind kind, std::uint32_t size, std::uint64_t at) {
  TickRecords& p = *tick_;
  const std::byte* payload = payload_->data();
  switch (kind) {
    case EntryKind::kCamera:
      if (p.have_camera || !decode(payload, size, p.camera)) {
        return fail(ReadStatus::kCorrupt, at, "malformed or second camera entry in one tick at byte %" PRIu64, at);
      }
      p.have_camera = true;
      break;
    case EntryKind::kKinect:
      if (p.n_kinect >= p.kinect.size() || !decode(payload, size, p.kinect[p.n_kinect])) {
        return fail(ReadStatus::kCorrupt, at, "malformed or excess kinect entry at byte %" PRIu64, at);
      }
      ++p.n_kinect;
      break;
    case EntryKind::kExternal:
      if (p.n_external >= p.external.size() || !decode(payload, size, p.external[p.n_external])) {
        return fail(ReadStatus::kCorrupt, at, "malformed or excess external skeleton entry at byte %" PRIu64, at);
      }
      ++p.n_external;
      break;
    case EntryKind::kRobot:
      if (p.have_robot || !decode(version_, payload, size, p.robot)) {
        return fail(ReadStatus::kCorrupt, at, "malformed or second robot entry in one tick at byte %" PRIu64, at);
      }
      p.have_robot = true;
      break;
    default:
      break;
  }
  return ReadStatus::kOk;
}

// The end entry: nothing may follow it, and it counts the ticks the log holds.
ReadStatus Reader::end_entry(std::uint32_t size, std::uint64_t at) {
  if (!decode_plain(payload_->data(), size, end_) || !tick_->empty()) {
    return fail(ReadStatus::kCorrupt, at, "malformed end entry (or records without a tick) at byte %" PRIu64, at);
  }
  std::byte extra{};
  if (read(&extra, 1) != 0) {
    const std::uint64_t after = at + kEntryHeaderBytes + size + kEntryCrcBytes;
    return fail(ReadStatus::kCorrupt, after, "data after the end entry at byte %" PRIu64, after);
  }
  if (end_.ticks_recorded != ticks_) {
    return fail(ReadStatus::kCorrupt, at, "end entry at byte %" PRIu64 " counts %" PRIu64 " ticks, the log holds %" PRIu64,
                at, end_.ticks_recorded, ticks_);
  }
  done_ = true;
  last_ = ReadStatus::kEnd;
  at_ = at;
  return last_;
}

// The tick entry closes a tick: it must count the records before it and follow the last tick.
ReadStatus Reader::tick_entry(std::uint32_t size, std::uint64_t at) {
  TickRecords& p = *tick_;
  TickEntry& t = p.tick;
  if (!decode_plain(payload_->data(), size, t)) {
    return fail(ReadStatus::kCorrupt, at, "malformed tick entry at byte %" PRIu64, at);
  }
  if (t.n_camera != (p.have_camera ? 1 : 0) || t.n_kinect != p.n_kinect || t.n_external != p.n_external ||
      t.n_robot != (p.have_robot ? 1 : 0)) {
    return fail(ReadStatus::kCorrupt, at, "tick %" PRIu64 " at byte %" PRIu64 " does not match the records before it",
                t.tick, at);
  }
  if (t.tick != expected_tick_) {
    if (expected_tick_ == 1) {
      return fail(ReadStatus::kIncompatible, at,
                  "log starts at tick %" PRIu64 " (byte %" PRIu64 "): replay needs the run from its first tick", t.tick,
                  at);
    }
    return fail(ReadStatus::kCorrupt, at, "tick %" PRIu64 " at byte %" PRIu64 " follows tick %" PRIu64 " without a gap entry",
                t.tick, at, expected_tick_ - 1);
  }
  ++ticks_;
  ++expected_tick_;
  return ReadStatus::kTick;
}

ReadStatus Reader::next() {
  if (done_ || !file_) {
    return last_;
  }
  *tick_ = TickRecords{};
  for (;;) {
    const std::uint64_t at = pos_;
    at_ = at;
    EntryKind kind{};
    std::uint32_t size = 0;
    ReadStatus st = read_entry(at, kind, size);
    if (st != ReadStatus::kOk) return st;
    switch (kind) {
      case EntryKind::kGap:
        if (!decode_plain(payload_->data(), size, gap_) || !tick_->empty()) {
          return fail(ReadStatus::kCorrupt, at, "malformed gap entry at byte %" PRIu64, at);
        }
        expected_tick_ = gap_.first_tick + gap_.ticks_lost;
        return ReadStatus::kGap;
      case EntryKind::kEnd:
        return end_entry(size, at);
      case EntryKind::kTick:
        return tick_entry(size, at);
      default:
        st = add_input(kind, size, at);
        if (st != ReadStatus::kOk) return st;
        break;
    }
  }
}

}  // namespace cellguard::rt::record
