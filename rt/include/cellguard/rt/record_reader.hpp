#pragma once
// The one reader of the record log (record_format.hpp). `cellguard replay` and the HIL judge
// read logs through it (a fuzz target can use open_bytes()); what a log may contain is checked
// here once: the preamble and header against this build, every entry's kind, size and CRC, the
// records of a tick against its tick entry, tick numbers against gaps, the End entry's totals
// and that nothing follows it. Any file is read without crashing: a problem is a status, a
// message and the byte offset of the offending entry. Offline code (service threads, tools): not RT.
//
//   record::Reader r;
//   if (r.open(path) != record::ReadStatus::kOk) { report(r.message()); }
//   for (;;) {
//     switch (r.next()) {
//       case kTick: use(r.tick()); break;          // r.tick().inputs() is core's TickInputs
//       case kGap:  r.gap(); break;                // reading may go on after a gap
//       case kEnd:  r.end(); return;               // clean end
//       default:    report(r.message(), r.offset()); return;
//     }
//   }
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/record_format.hpp"

namespace cellguard::rt::record {

/// What Reader::open() and Reader::next() found.
enum class ReadStatus : std::uint8_t {
  kOk = 0,            ///< open(): the preamble and header were read and accepted
  kTick = 1,          ///< next(): one complete tick, in tick()
  kGap = 2,           ///< next(): a gap entry, in gap(); reading may go on after it
  kEnd = 3,           ///< next(): the End entry, in end(); nothing follows it
  kTruncated = 4,     ///< the file ends early (inside the header or an entry, or without End)
  kCorrupt = 5,       ///< bad magic, CRC, size, kind, order or totals
  kIncompatible = 6,  ///< another version, layout or parameters this build cannot read
  kIoError = 7,       ///< cannot open or read the file
};
[[nodiscard]] const char* to_string(ReadStatus s) noexcept;

/// The records core consumed in one tick, in the order the loop handed them over, and the
/// tick entry that closed them.
struct TickRecords {
  TickEntry tick{};
  bool have_camera{false};
  core::ObstacleFrame camera{};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> kinect{};
  std::size_t n_kinect{0};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> external{};
  std::size_t n_external{0};
  bool have_robot{false};
  core::RobotState robot{};

  /// core's inputs of that tick (pointers into this object) with the recorded health.
  [[nodiscard]] core::TickInputs inputs() const noexcept;
  /// Input records in this tick.
  [[nodiscard]] std::size_t records() const noexcept;
  [[nodiscard]] bool empty() const noexcept { return records() == 0; }
};

/// One field of core::TickOutputs; together the fields cover every byte (a static_assert in
/// record_reader.cpp fails when core adds a field the table does not name).
struct OutputField {
  enum class Type : std::uint8_t { kI64, kU64, kF64, kU32, kU8, kBytes };
  const char* name;  ///< e.g. "command.tcp_vel_mps.x"
  std::size_t offset;
  std::size_t size;
  Type type;
};

/// The first field in which a and b differ, byte for byte (SR-11), or nullptr when identical.
[[nodiscard]] const OutputField* first_difference(const core::TickOutputs& a, const core::TickOutputs& b) noexcept;
/// The field's value in o as text (floats with their bits).
[[nodiscard]] std::string format_field(const OutputField& f, const core::TickOutputs& o);

class Reader {
 public:
  Reader();
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Opens the log at path and reads its preamble and header: kOk, or why not.
  ReadStatus open(const std::string& path);
  /// The same for a log held in memory (tests, fuzzing); data must outlive the reader.
  ReadStatus open_bytes(const void* data, std::size_t size);

  /// Reads up to and including the next tick, gap or End entry. After anything but kTick and
  /// kGap, next() keeps returning that status.
  ReadStatus next();

  [[nodiscard]] const Header& header() const noexcept { return *header_; }
  /// Format version of the open log (kOldestReadableVersion .. kVersion; 0 before a header).
  [[nodiscard]] std::uint32_t version() const noexcept { return version_; }
  [[nodiscard]] const TickRecords& tick() const noexcept { return *tick_; }
  [[nodiscard]] const GapEntry& gap() const noexcept { return gap_; }
  [[nodiscard]] const EndEntry& end() const noexcept { return end_; }
  /// Ticks returned by next() so far.
  [[nodiscard]] std::uint64_t ticks() const noexcept { return ticks_; }
  /// Bytes read from the file so far.
  [[nodiscard]] std::uint64_t bytes_read() const noexcept { return pos_; }
  /// Byte offset of the entry next() returned last, or of the problem found.
  [[nodiscard]] std::uint64_t offset() const noexcept { return at_; }
  /// One line for humans about the last problem (empty while there is none).
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const noexcept;
  };
  std::size_t read(void* dst, std::size_t n) noexcept;
  ReadStatus read_header();
  ReadStatus read_entry(std::uint64_t at, EntryKind& kind, std::uint32_t& size);
  ReadStatus add_input(EntryKind kind, std::uint32_t size, std::uint64_t at);
  ReadStatus end_entry(std::uint32_t size, std::uint64_t at);
  ReadStatus tick_entry(std::uint32_t size, std::uint64_t at);
  ReadStatus fail(ReadStatus s, std::uint64_t offset, const char* fmt, ...) __attribute__((format(printf, 4, 5)));

  std::unique_ptr<std::FILE, FileCloser> file_;
  std::uint64_t pos_{0};  // bytes read so far
  std::uint64_t at_{0};
  std::unique_ptr<Header> header_;
  std::unique_ptr<TickRecords> tick_;
  std::unique_ptr<std::array<std::byte, kMaxPayloadBytes>> payload_;
  GapEntry gap_{};
  EndEntry end_{};
  std::uint32_t version_{0};
  std::uint64_t ticks_{0};
  std::uint64_t expected_tick_{1};
  bool done_{false};
  ReadStatus last_{ReadStatus::kIoError};
  std::string message_;
};

}  // namespace cellguard::rt::record
