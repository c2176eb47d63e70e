#pragma once
// The record log (SR-11): a compact, versioned binary file of everything the loop consumed,
// tick by tick, so `cellguard replay` can feed it to core and reproduce every output bit for bit.
//
// File  = magic "CGRECLOG" | u32 version | u32 header_size | Header | u32 crc32(Header)
//         then entries until an End entry.
// Entry = u16 kind | u16 flags (0) | u32 size | payload[size] | u32 crc32(kind..payload)
// A tick is written as the records it consumed (camera, kinect, external, robot entries, in the
// order the loop handed them to core), then a Tick entry with the tick time, the watchdogs'
// InputHealth and the outputs core produced. When the record ring overflowed, a Gap entry says
// which ticks are missing; the End entry closes the file with totals.
// Records are stored as their in-memory bytes with the unused tail of their fixed arrays left
// out (compact). The layout is that of this build's ABI (little-endian, GCC/Clang x86-64 or
// aarch64); the header carries every record's size and the reader refuses a mismatch.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cellguard/core/params.hpp"
#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"

namespace cellguard::rt::record {

inline constexpr std::array<char, 8> kMagic{'C', 'G', 'R', 'E', 'C', 'L', 'O', 'G'};
/// Version 2 (issue 9): RobotState capsules carry end velocities and velocity maps, RobotState
/// the robot's stop deceleration, SupervisorParams the SSM model terms. Version 1 logs (3c607be)
/// stay readable: parse_header()/decode() convert them (record_v1.hpp).
/// Version 3 (issue 15): SupervisorParams gained the head trigger's noise gate and slow filter and
/// the re-planner's reach limits; version 2 logs stay readable (record_v2.hpp: the header only).
inline constexpr std::uint32_t kVersion = 3;
inline constexpr std::uint32_t kOldestReadableVersion = 1;
inline constexpr std::uint32_t kEndianMark = 0x01020304U;

enum class EntryKind : std::uint16_t {
  kCamera = 1,    ///< core::ObstacleFrame handed to core this tick
  kKinect = 2,    ///< core::SkeletonFrame (built-in Kinect)
  kExternal = 3,  ///< core::SkeletonFrame (external tracker)
  kRobot = 4,     ///< core::RobotState
  kTick = 5,      ///< TickEntry: closes one tick
  kGap = 6,       ///< GapEntry: ticks that could not be recorded
  kEnd = 7,       ///< EndEntry: clean end of the log
};

/// Name of an entry kind ("camera", "tick", ...). Static strings.
[[nodiscard]] const char* to_string(EntryKind k) noexcept;

struct Header {
  std::uint32_t endian{kEndianMark};
  std::uint32_t sizeof_obstacle_frame{sizeof(core::ObstacleFrame)};
  std::uint32_t sizeof_skeleton_frame{sizeof(core::SkeletonFrame)};
  std::uint32_t sizeof_robot_state{sizeof(core::RobotState)};
  std::uint32_t sizeof_input_health{sizeof(core::InputHealth)};
  std::uint32_t sizeof_tick_outputs{sizeof(core::TickOutputs)};
  std::uint32_t sizeof_supervisor_params{sizeof(core::SupervisorParams)};
  std::uint32_t reserved{0};
  std::int64_t period_ns{0};           ///< loop period of the recorded run
  std::int64_t start_monotonic_ns{0};  ///< CLOCK_MONOTONIC when the log was opened
  std::int64_t start_realtime_ns{0};   ///< CLOCK_REALTIME then (for humans)
  core::SupervisorParams params{};     ///< the parameters core ran with
};

struct TickEntry {
  std::uint64_t tick{0};     ///< the loop's tick index (1-based)
  std::int64_t now_ns{0};    ///< the time handed to core::Supervisor::step
  core::InputHealth health{};
  std::uint8_t n_camera{0};  ///< records of each kind consumed this tick (written before)
  std::uint8_t n_kinect{0};
  std::uint8_t n_external{0};
  std::uint8_t n_robot{0};
  std::uint32_t reserved{0};
  core::TickOutputs outputs{};
};

struct GapEntry {
  std::uint64_t first_tick{0};   ///< first tick not recorded
  std::uint64_t ticks_lost{0};   ///< consecutive ticks not recorded from first_tick
  std::uint64_t entries_lost{0}; ///< entries those ticks would have written
};

struct EndEntry {
  std::uint64_t ticks_recorded{0};
  std::uint64_t last_tick{0};
  std::uint64_t gaps{0};
  std::uint64_t ticks_lost{0};          ///< in all gaps
  std::uint64_t unrecorded_tail_ticks{0};  ///< lost at the very end (no tick after them)
};

inline constexpr std::size_t kMaxPayloadBytes =
    std::max({sizeof(core::ObstacleFrame), sizeof(core::SkeletonFrame), sizeof(core::RobotState), sizeof(TickEntry),
              sizeof(GapEntry), sizeof(EndEntry)});

/// One entry on its way from the loop to the writer thread (the record ring's element).
struct RecordSlot {
  EntryKind kind{EntryKind::kEnd};
  std::uint16_t flags{0};
  std::uint32_t size{0};
  alignas(8) std::array<std::byte, kMaxPayloadBytes> payload{};
};

inline constexpr std::size_t kEntryHeaderBytes = 8;  ///< kind, flags, size
inline constexpr std::size_t kEntryCrcBytes = 4;
inline constexpr std::size_t kFilePreambleBytes = 16;  ///< magic, version, header_size

// ---- compact encoding (RT-safe: memcpy only) ---------------------------------------------------
/// Writes rec into out (kMaxPayloadBytes available), leaving out the unused array tail.
/// Returns the payload size.
[[nodiscard]] std::uint32_t encode(const core::ObstacleFrame& rec, std::byte* out) noexcept;
[[nodiscard]] std::uint32_t encode(const core::SkeletonFrame& rec, std::byte* out) noexcept;
[[nodiscard]] std::uint32_t encode(const core::RobotState& rec, std::byte* out) noexcept;
/// Fixed-size entries: their bytes as they are.
template <class T>
[[nodiscard]] std::uint32_t encode_plain(const T& rec, std::byte* out) noexcept {
  static_assert(sizeof(T) <= kMaxPayloadBytes);
  std::memcpy(out, &rec, sizeof(T));
  return static_cast<std::uint32_t>(sizeof(T));
}

// ---- decoding (reader) -------------------------------------------------------------------------
/// Rebuilds a record from a payload. False when the payload cannot be one (bad size, count
/// inconsistent with the data present); out is then unspecified.
[[nodiscard]] bool decode(const std::byte* in, std::uint32_t size, core::ObstacleFrame& out) noexcept;
[[nodiscard]] bool decode(const std::byte* in, std::uint32_t size, core::SkeletonFrame& out) noexcept;
[[nodiscard]] bool decode(const std::byte* in, std::uint32_t size, core::RobotState& out) noexcept;
template <class T>
[[nodiscard]] bool decode_plain(const std::byte* in, std::uint32_t size, T& out) noexcept {
  if (size != sizeof(T)) {
    return false;
  }
  std::memcpy(&out, in, sizeof(T));
  return true;
}

/// Rebuilds a header from its sizeof(Header) raw bytes, checking it against this build first:
/// endianness, layout sizes, the bool fields' bytes (before they are read as bool), then
/// core::validate of the parameters. Returns a static reason, or nullptr with out filled.
[[nodiscard]] const char* parse_header(const std::byte* raw, Header& out) noexcept;

// ---- older versions (convention 4: nothing that was recorded is lost) --------------------------
/// Largest header of any readable version (the readers' buffer size).
inline constexpr std::size_t kMaxHeaderBytes = sizeof(Header) > 496 ? sizeof(Header) : 496;
/// Header bytes a log of `version` declares; 0 for a version this build cannot read.
[[nodiscard]] std::size_t header_size_of(std::uint32_t version) noexcept;
/// parse_header() for a log of `version`: a version-1 header is checked against version 1's
/// layout and its parameters mapped onto this build's (SSM: the measured human speed without
/// k sigma, joints as points, t_s_s at least max speed / a_stop; README "Record log").
[[nodiscard]] const char* parse_header(std::uint32_t version, const std::byte* raw, Header& out) noexcept;
/// decode() of a robot state written by `version` (version 1: capsules without velocities or
/// maps, i.e. flags 0, which core reads as "moves as the TCP does"; stop deceleration unknown).
[[nodiscard]] bool decode(std::uint32_t version, const std::byte* in, std::uint32_t size, core::RobotState& out) noexcept;

/// Fills slot with an entry (RT-safe).
void fill_slot(RecordSlot& slot, EntryKind kind, const core::ObstacleFrame& rec) noexcept;
void fill_slot(RecordSlot& slot, EntryKind kind, const core::SkeletonFrame& rec) noexcept;
void fill_slot(RecordSlot& slot, EntryKind kind, const core::RobotState& rec) noexcept;
void fill_slot(RecordSlot& slot, const TickEntry& e) noexcept;
void fill_slot(RecordSlot& slot, const GapEntry& e) noexcept;
void fill_slot(RecordSlot& slot, const EndEntry& e) noexcept;

}  // namespace cellguard::rt::record
