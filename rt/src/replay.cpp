#include "cellguard/rt/replay.hpp"

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <array>
#include <cinttypes>
#include <cstddef>
#include <cstring>
#include <memory>

#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/crc32.hpp"
#include "cellguard/rt/names.hpp"

namespace cellguard::rt::replay {

namespace {

using record::EntryKind;

// ---- every byte of TickOutputs, field by field (SR-11: bit for bit) ----------------------------
enum class FieldType : std::uint8_t { kI64, kU64, kF64, kU32, kU8, kBytes };
struct FieldDesc {
  const char* name;
  std::size_t offset;
  std::size_t size;
  FieldType type;
};

#define CG_FIELD(path, type) \
  FieldDesc { #path, offsetof(core::TickOutputs, path), sizeof(static_cast<core::TickOutputs*>(nullptr)->path), type }

constexpr std::array kFields{
    CG_FIELD(state.stamp_ns, FieldType::kI64),
    CG_FIELD(state.seq, FieldType::kU64),
    CG_FIELD(state.mode, FieldType::kU8),
    CG_FIELD(state.dominant_class, FieldType::kU8),
    CG_FIELD(state.replanning, FieldType::kU8),
    CG_FIELD(state.reserved, FieldType::kU8),
    CG_FIELD(state.person_count, FieldType::kU32),
    CG_FIELD(state.reasons, FieldType::kU64),
    CG_FIELD(state.danger_index_mps, FieldType::kF64),
    CG_FIELD(state.intended_danger_index_mps, FieldType::kF64),
    CG_FIELD(state.min_separation_m, FieldType::kF64),
    CG_FIELD(state.min_obstacle_distance_m, FieldType::kF64),
    CG_FIELD(state.ssm_cap_mps, FieldType::kF64),
    CG_FIELD(state.obstacle_count, FieldType::kU32),
    CG_FIELD(state.gated_total, FieldType::kU32),
    CG_FIELD(state.via_point_m.x, FieldType::kF64),
    CG_FIELD(state.via_point_m.y, FieldType::kF64),
    CG_FIELD(state.via_point_m.z, FieldType::kF64),
    CG_FIELD(state.newest_input_stamp_ns, FieldType::kI64),
    CG_FIELD(command.stamp_ns, FieldType::kI64),
    CG_FIELD(command.seq, FieldType::kU64),
    CG_FIELD(command.tcp_vel_mps.x, FieldType::kF64),
    CG_FIELD(command.tcp_vel_mps.y, FieldType::kF64),
    CG_FIELD(command.tcp_vel_mps.z, FieldType::kF64),
    CG_FIELD(command.speed_scale, FieldType::kF64),
    CG_FIELD(command.command, FieldType::kU8),
    CG_FIELD(command.mode, FieldType::kU8),
    CG_FIELD(command.reserved, FieldType::kBytes),
    CG_FIELD(command.source_stamp_ns, FieldType::kI64),
};
#undef CG_FIELD

constexpr std::size_t covered_bytes() noexcept {
  std::size_t n = 0;
  for (const FieldDesc& f : kFields) {
    n += f.size;
  }
  return n;
}
// If core's output records gain a field (or padding), this fails: extend kFields.
static_assert(covered_bytes() == sizeof(core::TickOutputs), "replay must compare every byte of TickOutputs");

std::string format_field(const FieldDesc& f, const std::byte* p) {
  char buf[96];
  switch (f.type) {
    case FieldType::kI64: {
      std::int64_t v = 0;
      std::memcpy(&v, p, 8);
      std::snprintf(buf, sizeof buf, "%" PRId64, v);
      break;
    }
    case FieldType::kU64: {
      std::uint64_t v = 0;
      std::memcpy(&v, p, 8);
      std::snprintf(buf, sizeof buf, "%" PRIu64 " (0x%" PRIx64 ")", v, v);
      break;
    }
    case FieldType::kF64: {
      double v = 0;
      std::uint64_t bits = 0;
      std::memcpy(&v, p, 8);
      std::memcpy(&bits, p, 8);
      std::snprintf(buf, sizeof buf, "%.17g (bits 0x%016" PRIx64 ")", v, bits);
      break;
    }
    case FieldType::kU32: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      std::snprintf(buf, sizeof buf, "%" PRIu32, v);
      break;
    }
    case FieldType::kU8:
      std::snprintf(buf, sizeof buf, "%u", static_cast<unsigned>(static_cast<unsigned char>(p[0])));
      break;
    case FieldType::kBytes: {
      std::size_t w = 0;
      for (std::size_t i = 0; i < f.size && w + 3 < sizeof buf; ++i) {
        w += static_cast<std::size_t>(
            std::snprintf(buf + w, sizeof buf - w, "%02x", static_cast<unsigned>(static_cast<unsigned char>(p[i]))));
      }
      break;
    }
  }
  return buf;
}

/// First differing field, or nullptr when identical.
const FieldDesc* first_difference(const core::TickOutputs& a, const core::TickOutputs& b) noexcept {
  const auto* pa = reinterpret_cast<const std::byte*>(&a);
  const auto* pb = reinterpret_cast<const std::byte*>(&b);
  for (const FieldDesc& f : kFields) {
    if (std::memcmp(pa + f.offset, pb + f.offset, f.size) != 0) {
      return &f;
    }
  }
  return nullptr;
}

// ---- reading ------------------------------------------------------------------------------------
struct FileCloser {
  void operator()(std::FILE* f) const noexcept {
    if (f != nullptr) {
      std::fclose(f);
    }
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

class Reader {
 public:
  explicit Reader(std::FILE* f) noexcept : f_(f) {}
  /// Reads exactly n bytes; returns how many were read (short = end of data).
  std::size_t read(void* dst, std::size_t n) noexcept {
    const std::size_t got = std::fread(dst, 1, n, f_);
    offset_ += got;
    return got;
  }
  [[nodiscard]] bool io_error() const noexcept { return std::ferror(f_) != 0; }
  [[nodiscard]] std::uint64_t offset() const noexcept { return offset_; }

 private:
  std::FILE* f_;
  std::uint64_t offset_{0};
};

Report fail(Report r, Outcome o, std::uint64_t offset, const char* fmt, ...) __attribute__((format(printf, 4, 5)));
Report fail(Report r, Outcome o, std::uint64_t offset, const char* fmt, ...) {
  char buf[320];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  r.outcome = o;
  r.byte_offset = offset;
  r.message = buf;
  return r;
}

struct PendingTick {
  bool have_camera{false};
  core::ObstacleFrame camera{};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> kinect{};
  std::size_t n_kinect{0};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> external{};
  std::size_t n_external{0};
  bool have_robot{false};
  core::RobotState robot{};
  [[nodiscard]] bool empty() const noexcept {
    return !have_camera && n_kinect == 0 && n_external == 0 && !have_robot;
  }
};

Report run(std::FILE* f, const Options& opt) {
  Report rep;
  Reader rd(f);

  // ---- preamble and header ----
  std::array<char, 8> magic{};
  std::uint32_t version = 0;
  std::uint32_t header_size = 0;
  if (rd.read(magic.data(), magic.size()) != magic.size()) {
    return fail(rep, Outcome::kTruncated, 0, "file too short to be a record log (%" PRIu64 " bytes)", rd.offset());
  }
  if (magic != record::kMagic) {
    return fail(rep, Outcome::kCorrupt, 0, "not a cellguard record log: bad magic at byte 0");
  }
  if (rd.read(&version, 4) != 4 || rd.read(&header_size, 4) != 4) {
    return fail(rep, Outcome::kTruncated, rd.offset(), "file ends inside the preamble at byte %" PRIu64, rd.offset());
  }
  if (version != record::kVersion) {
    return fail(rep, Outcome::kIncompatible, 8, "unsupported record log version %" PRIu32 " at byte 8 (this build reads %" PRIu32 ")",
                version, record::kVersion);
  }
  if (header_size != sizeof(record::Header)) {
    return fail(rep, Outcome::kIncompatible, 12,
                "header size %" PRIu32 " at byte 12 differs from this build's %zu (other layout)", header_size,
                sizeof(record::Header));
  }
  auto raw = std::make_unique<std::array<std::byte, sizeof(record::Header)>>();
  std::uint32_t header_crc = 0;
  if (rd.read(raw->data(), raw->size()) != raw->size() || rd.read(&header_crc, 4) != 4) {
    return fail(rep, Outcome::kTruncated, record::kFilePreambleBytes,
                "file ends inside the header (header at byte %zu, file ends at byte %" PRIu64 ")",
                record::kFilePreambleBytes, rd.offset());
  }
  if (crc32(raw->data(), raw->size()) != header_crc) {
    return fail(rep, Outcome::kCorrupt, record::kFilePreambleBytes, "header CRC mismatch at byte %zu",
                record::kFilePreambleBytes);
  }
  auto header = std::make_unique<record::Header>();
  if (const char* why = record::parse_header(raw->data(), *header); why != nullptr) {
    return fail(rep, Outcome::kIncompatible, record::kFilePreambleBytes, "header at byte %zu: %s",
                record::kFilePreambleBytes, why);
  }
  rep.params = header->params;

  auto sup = std::make_unique<core::Supervisor>();
  if (const core::Status s = sup->init(header->params); !s.ok()) {
    return fail(rep, Outcome::kIncompatible, record::kFilePreambleBytes, "header parameters rejected: %s: %s",
                s.field, s.reason);
  }

  // ---- entries ----
  auto pending = std::make_unique<PendingTick>();
  auto payload = std::make_unique<std::array<std::byte, record::kMaxPayloadBytes>>();
  std::uint64_t expected_tick = 1;
  for (;;) {
    const std::uint64_t at = rd.offset();
    std::array<std::byte, record::kEntryHeaderBytes> hdr{};
    const std::size_t got = rd.read(hdr.data(), hdr.size());
    if (got == 0) {
      if (rd.io_error()) {
        return fail(rep, Outcome::kIoError, at, "read error at byte %" PRIu64, at);
      }
      return fail(rep, Outcome::kTruncated, at,
                  "log ends at byte %" PRIu64 " without an end entry (file truncated or controller stopped uncleanly); "
                  "%" PRIu64 " ticks verified",
                  at, rep.ticks_verified);
    }
    if (got != hdr.size()) {
      return fail(rep, Outcome::kTruncated, at, "entry header at byte %" PRIu64 " cut short; %" PRIu64 " ticks verified",
                  at, rep.ticks_verified);
    }
    std::uint16_t kind_raw = 0;
    std::uint16_t flags = 0;
    std::uint32_t size = 0;
    std::memcpy(&kind_raw, hdr.data(), 2);
    std::memcpy(&flags, hdr.data() + 2, 2);
    std::memcpy(&size, hdr.data() + 4, 4);
    if (kind_raw < static_cast<std::uint16_t>(EntryKind::kCamera) || kind_raw > static_cast<std::uint16_t>(EntryKind::kEnd) ||
        flags != 0) {
      return fail(rep, Outcome::kCorrupt, at, "unknown entry kind %u (flags %u) at byte %" PRIu64, kind_raw, flags, at);
    }
    const auto kind = static_cast<EntryKind>(kind_raw);
    if (size > record::kMaxPayloadBytes) {
      return fail(rep, Outcome::kCorrupt, at, "%s entry at byte %" PRIu64 " claims %" PRIu32 " bytes (max %zu)",
                  record::to_string(kind), at, size, record::kMaxPayloadBytes);
    }
    std::uint32_t crc = 0;
    if (rd.read(payload->data(), size) != size || rd.read(&crc, 4) != 4) {
      return fail(rep, Outcome::kTruncated, at, "%s entry at byte %" PRIu64 " cut short; %" PRIu64 " ticks verified",
                  record::to_string(kind), at, rep.ticks_verified);
    }
    std::uint32_t want = crc32(hdr.data(), hdr.size());
    want = crc32(payload->data(), size, want);
    if (want != crc) {
      return fail(rep, Outcome::kCorrupt, at, "CRC mismatch in %s entry at byte %" PRIu64, record::to_string(kind), at);
    }

    PendingTick& p = *pending;
    switch (kind) {
      case EntryKind::kCamera:
        if (p.have_camera || !record::decode(payload->data(), size, p.camera)) {
          return fail(rep, Outcome::kCorrupt, at, "malformed or second camera entry in one tick at byte %" PRIu64, at);
        }
        p.have_camera = true;
        break;
      case EntryKind::kKinect:
        if (p.n_kinect >= p.kinect.size() || !record::decode(payload->data(), size, p.kinect[p.n_kinect])) {
          return fail(rep, Outcome::kCorrupt, at, "malformed or excess kinect entry at byte %" PRIu64, at);
        }
        ++p.n_kinect;
        break;
      case EntryKind::kExternal:
        if (p.n_external >= p.external.size() || !record::decode(payload->data(), size, p.external[p.n_external])) {
          return fail(rep, Outcome::kCorrupt, at, "malformed or excess external skeleton entry at byte %" PRIu64, at);
        }
        ++p.n_external;
        break;
      case EntryKind::kRobot:
        if (p.have_robot || !record::decode(payload->data(), size, p.robot)) {
          return fail(rep, Outcome::kCorrupt, at, "malformed or second robot entry in one tick at byte %" PRIu64, at);
        }
        p.have_robot = true;
        break;
      case EntryKind::kGap: {
        record::GapEntry g;
        if (!record::decode_plain(payload->data(), size, g) || !p.empty()) {
          return fail(rep, Outcome::kCorrupt, at, "malformed gap entry at byte %" PRIu64, at);
        }
        rep.tick = g.first_tick;
        return fail(rep, Outcome::kGap, at,
                    "the log has a gap at byte %" PRIu64 ": ticks %" PRIu64 "..%" PRIu64
                    " were not recorded (record ring overflow); %" PRIu64
                    " ticks verified identical before it, the rest cannot be verified",
                    at, g.first_tick, g.first_tick + g.ticks_lost - 1, rep.ticks_verified);
      }
      case EntryKind::kEnd: {
        record::EndEntry e;
        if (!record::decode_plain(payload->data(), size, e) || !p.empty()) {
          return fail(rep, Outcome::kCorrupt, at, "malformed end entry (or records without a tick) at byte %" PRIu64, at);
        }
        rep.end_seen = true;
        rep.end = e;
        std::byte extra{};
        if (rd.read(&extra, 1) != 0) {
          return fail(rep, Outcome::kCorrupt, at + record::kEntryHeaderBytes + size + record::kEntryCrcBytes,
                      "data after the end entry at byte %" PRIu64,
                      at + record::kEntryHeaderBytes + size + record::kEntryCrcBytes);
        }
        if (e.ticks_recorded != rep.ticks_verified) {
          return fail(rep, Outcome::kCorrupt, at,
                      "end entry at byte %" PRIu64 " counts %" PRIu64 " ticks, the log holds %" PRIu64, at,
                      e.ticks_recorded, rep.ticks_verified);
        }
        if (e.unrecorded_tail_ticks > 0) {
          rep.tick = e.last_tick - e.unrecorded_tail_ticks + 1;
          return fail(rep, Outcome::kGap, at,
                      "the last %" PRIu64 " ticks (from %" PRIu64 ") were not recorded (record ring overflow at "
                      "shutdown); %" PRIu64 " ticks verified identical",
                      e.unrecorded_tail_ticks, rep.tick, rep.ticks_verified);
        }
        rep.outcome = Outcome::kIdentical;
        rep.byte_offset = at;
        char buf[160];
        std::snprintf(buf, sizeof buf, "%" PRIu64 " ticks, %" PRIu64 " input records: every output reproduced bit for bit",
                      rep.ticks_verified, rep.records);
        rep.message = buf;
        return rep;
      }
      case EntryKind::kTick: {
        record::TickEntry t;
        if (!record::decode_plain(payload->data(), size, t)) {
          return fail(rep, Outcome::kCorrupt, at, "malformed tick entry at byte %" PRIu64, at);
        }
        if (t.n_camera != (p.have_camera ? 1 : 0) || t.n_kinect != p.n_kinect || t.n_external != p.n_external ||
            t.n_robot != (p.have_robot ? 1 : 0)) {
          return fail(rep, Outcome::kCorrupt, at, "tick %" PRIu64 " at byte %" PRIu64 " does not match the records before it",
                      t.tick, at);
        }
        if (t.tick != expected_tick) {
          if (expected_tick == 1) {
            return fail(rep, Outcome::kIncompatible, at,
                        "log starts at tick %" PRIu64 " (byte %" PRIu64 "): replay needs the run from its first tick",
                        t.tick, at);
          }
          return fail(rep, Outcome::kCorrupt, at, "tick %" PRIu64 " at byte %" PRIu64 " follows tick %" PRIu64 " without a gap entry",
                      t.tick, at, expected_tick - 1);
        }
        core::TickInputs in;
        in.camera = p.have_camera ? &p.camera : nullptr;
        in.kinect = p.n_kinect > 0 ? p.kinect.data() : nullptr;
        in.kinect_count = p.n_kinect;
        in.external = p.n_external > 0 ? p.external.data() : nullptr;
        in.external_count = p.n_external;
        in.robot = p.have_robot ? &p.robot : nullptr;
        in.health = t.health;
        const core::TickOutputs out = sup->step(in, t.now_ns);
        rep.records += p.n_kinect + p.n_external + (p.have_camera ? 1U : 0U) + (p.have_robot ? 1U : 0U);
        if (const FieldDesc* d = first_difference(t.outputs, out); d != nullptr) {
          rep.tick = t.tick;
          rep.field = d->name;
          rep.recorded = format_field(*d, reinterpret_cast<const std::byte*>(&t.outputs) + d->offset);
          rep.replayed = format_field(*d, reinterpret_cast<const std::byte*>(&out) + d->offset);
          return fail(rep, Outcome::kMismatch, at,
                      "tick %" PRIu64 " (tick entry at byte %" PRIu64 "): %s recorded %s, replayed %s; %" PRIu64
                      " ticks identical before it",
                      t.tick, at, rep.field.c_str(), rep.recorded.c_str(), rep.replayed.c_str(), rep.ticks_verified);
        }
        ++rep.ticks_verified;
        ++expected_tick;
        *pending = PendingTick{};
        if (opt.max_ticks != 0 && rep.ticks_verified >= opt.max_ticks) {
          rep.outcome = Outcome::kIdentical;
          rep.byte_offset = rd.offset();
          char buf[128];
          std::snprintf(buf, sizeof buf, "stopped after %" PRIu64 " ticks (--max-ticks): all identical", rep.ticks_verified);
          rep.message = buf;
          return rep;
        }
        break;
      }
    }
  }
}

}  // namespace

const char* to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::kIdentical:
      return "identical";
    case Outcome::kMismatch:
      return "mismatch";
    case Outcome::kGap:
      return "gap";
    case Outcome::kTruncated:
      return "truncated";
    case Outcome::kCorrupt:
      return "corrupt";
    case Outcome::kIncompatible:
      return "incompatible";
    case Outcome::kIoError:
      return "io_error";
  }
  return "unknown";
}

Report replay_file(const std::string& path, const Options& options) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) {
    char ebuf[96];
    Report r;
    r.outcome = Outcome::kIoError;
    r.message = path + ": cannot open: " + errno_text(errno, ebuf, sizeof ebuf);
    return r;
  }
  std::setvbuf(f.get(), nullptr, _IOFBF, 1U << 20);
  return run(f.get(), options);
}

Report replay_bytes(const void* data, std::size_t size, const Options& options) {
  if (size == 0) {
    Report r;
    r.outcome = Outcome::kTruncated;
    r.message = "file too short to be a record log (0 bytes)";
    return r;
  }
  FilePtr f(fmemopen(const_cast<void*>(data), size, "rb"));
  if (!f) {
    Report r;
    r.outcome = Outcome::kIoError;
    r.message = "fmemopen failed";
    return r;
  }
  return run(f.get(), options);
}

}  // namespace cellguard::rt::replay
