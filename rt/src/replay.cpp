#include "cellguard/rt/replay.hpp"

#include <cinttypes>
#include <cstdarg>
#include <cstdio>
#include <memory>

#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/record_reader.hpp"

namespace cellguard::rt::replay {

namespace {

using record::ReadStatus;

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

Outcome outcome_of(ReadStatus s) noexcept {
  switch (s) {
    case ReadStatus::kTruncated: return Outcome::kTruncated;
    case ReadStatus::kCorrupt: return Outcome::kCorrupt;
    case ReadStatus::kIncompatible: return Outcome::kIncompatible;
    default: return Outcome::kIoError;
  }
}

/// The reader's problem as the report's outcome; a log cut inside its entries also says how far
/// the verification got.
Report read_failure(Report r, const record::Reader& rd, ReadStatus s, bool header_read) {
  if (s == ReadStatus::kTruncated && header_read) {
    return fail(r, Outcome::kTruncated, rd.offset(), "%s; %" PRIu64 " ticks verified", rd.message().c_str(),
                r.ticks_verified);
  }
  r.outcome = outcome_of(s);
  r.byte_offset = rd.offset();
  r.message = rd.message();
  return r;
}

Report run(record::Reader& rd, ReadStatus opened, const Options& opt) {
  Report rep;
  if (opened != ReadStatus::kOk) {
    return read_failure(rep, rd, opened, false);
  }
  rep.version = rd.version();
  rep.params = rd.header().params;
  auto sup = std::make_unique<core::Supervisor>();
  if (const core::Status s = sup->init(rd.header().params); !s.ok()) {
    return fail(rep, Outcome::kIncompatible, record::kFilePreambleBytes, "header parameters rejected: %s: %s",
                s.field, s.reason);
  }
  for (;;) {
    const ReadStatus st = rd.next();
    switch (st) {
      case ReadStatus::kTick: {
        const record::TickRecords& t = rd.tick();
        const core::TickOutputs out = sup->step(t.inputs(), t.tick.now_ns);
        rep.records += t.records();
        if (const record::OutputField* d = record::first_difference(t.tick.outputs, out); d != nullptr) {
          rep.tick = t.tick.tick;
          rep.field = d->name;
          rep.recorded = record::format_field(*d, t.tick.outputs);
          rep.replayed = record::format_field(*d, out);
          return fail(rep, Outcome::kMismatch, rd.offset(),
                      "tick %" PRIu64 " (tick entry at byte %" PRIu64 "): %s recorded %s, replayed %s; %" PRIu64
                      " ticks identical before it%s%s%s",
                      t.tick.tick, rd.offset(), rep.field.c_str(), rep.recorded.c_str(), rep.replayed.c_str(),
                      rep.ticks_verified,
                      rd.version() < record::kVersion ? " (recorded by an older core, format version " : "",
                      rd.version() < record::kVersion ? (rd.version() == 1 ? "1" : "2") : "",
                      rd.version() < record::kVersion
                          ? ": its decisions differ from this core's by design; the format was read in full up to here)"
                          : "");
        }
        ++rep.ticks_verified;
        if (opt.max_ticks != 0 && rep.ticks_verified >= opt.max_ticks) {
          rep.outcome = Outcome::kIdentical;
          rep.byte_offset = rd.bytes_read();
          char buf[128];
          std::snprintf(buf, sizeof buf, "stopped after %" PRIu64 " ticks (--max-ticks): all identical",
                        rep.ticks_verified);
          rep.message = buf;
          return rep;
        }
        break;
      }
      case ReadStatus::kGap: {
        const record::GapEntry& g = rd.gap();
        rep.tick = g.first_tick;
        return fail(rep, Outcome::kGap, rd.offset(),
                    "the log has a gap at byte %" PRIu64 ": ticks %" PRIu64 "..%" PRIu64
                    " were not recorded (record ring overflow); %" PRIu64
                    " ticks verified identical before it, the rest cannot be verified",
                    rd.offset(), g.first_tick, g.first_tick + g.ticks_lost - 1, rep.ticks_verified);
      }
      case ReadStatus::kEnd: {
        const record::EndEntry& e = rd.end();
        rep.end_seen = true;
        rep.end = e;
        if (e.unrecorded_tail_ticks > 0) {
          rep.tick = e.last_tick - e.unrecorded_tail_ticks + 1;
          return fail(rep, Outcome::kGap, rd.offset(),
                      "the last %" PRIu64 " ticks (from %" PRIu64 ") were not recorded (record ring overflow at "
                      "shutdown); %" PRIu64 " ticks verified identical",
                      e.unrecorded_tail_ticks, rep.tick, rep.ticks_verified);
        }
        rep.outcome = Outcome::kIdentical;
        rep.byte_offset = rd.offset();
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "%" PRIu64 " ticks, %" PRIu64 " input records: every output reproduced bit for bit",
                      rep.ticks_verified, rep.records);
        rep.message = buf;
        return rep;
      }
      default:
        return read_failure(rep, rd, st, true);
    }
  }
}

}  // namespace

const char* to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::kIdentical: return "identical";
    case Outcome::kMismatch: return "mismatch";
    case Outcome::kGap: return "gap";
    case Outcome::kTruncated: return "truncated";
    case Outcome::kCorrupt: return "corrupt";
    case Outcome::kIncompatible: return "incompatible";
    case Outcome::kIoError: return "io_error";
  }
  return "unknown";
}

Report replay_file(const std::string& path, const Options& options) {
  record::Reader rd;
  const ReadStatus opened = rd.open(path);
  return run(rd, opened, options);
}

Report replay_bytes(const void* data, std::size_t size, const Options& options) {
  record::Reader rd;
  const ReadStatus opened = rd.open_bytes(data, size);
  return run(rd, opened, options);
}

}  // namespace cellguard::rt::replay
