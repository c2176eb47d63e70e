#pragma once
// Replay of a record log (SR-11): re-runs core's Supervisor on the recorded inputs, tick by
// tick with the recorded tick times and input health, and compares every output bit for bit
// with what the controller produced. Reads any file without crashing: a truncated, corrupted
// or foreign file gives a clear error with its byte offset. Not RT (offline tool).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "cellguard/core/params.hpp"
#include "cellguard/rt/record_format.hpp"

namespace cellguard::rt::replay {

enum class Outcome : std::uint8_t {
  kIdentical = 0,     ///< every recorded tick reproduced bit for bit, clean end
  kMismatch = 1,      ///< a tick's outputs differ (first one reported)
  kGap = 2,           ///< the log marks ticks it could not record; verified up to the gap
  kTruncated = 3,     ///< the file ends early (no End entry / cut entry); verified up to there
  kCorrupt = 4,       ///< bad magic, CRC, size, kind or structure
  kIncompatible = 5,  ///< other version / layout / parameters this build cannot replay
  kIoError = 6,       ///< cannot open or read the file
};
[[nodiscard]] const char* to_string(Outcome o) noexcept;

struct Options {
  std::uint64_t max_ticks{0};  ///< stop after this many ticks (0 = all)
};

struct Report {
  Outcome outcome{Outcome::kIoError};
  std::uint32_t version{0};          ///< format version of the log (record_format.hpp)
  std::uint64_t ticks_verified{0};   ///< ticks whose outputs were reproduced exactly
  std::uint64_t records{0};          ///< input records fed to core
  std::uint64_t byte_offset{0};      ///< where the problem is (start of the offending entry)
  std::uint64_t tick{0};             ///< tick of a mismatch or the first tick of a gap
  std::string field;                 ///< mismatching output field (e.g. "command.tcp_vel_mps.x")
  std::string recorded;              ///< its recorded value
  std::string replayed;              ///< the value core produced now
  std::string message;               ///< one line for humans
  bool end_seen{false};
  record::EndEntry end{};
  core::SupervisorParams params{};   ///< from the header (valid once the header was read)
};

/// Replays the log at path.
[[nodiscard]] Report replay_file(const std::string& path, const Options& options = {});
/// Replays a log held in memory (tests, fuzzing).
[[nodiscard]] Report replay_bytes(const void* data, std::size_t size, const Options& options = {});

}  // namespace cellguard::rt::replay
