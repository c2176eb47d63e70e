#pragma once
// fakenect dumps (libfreenect's fakenect/record.c and fakenect.c, 0.5.x): a folder with
//   INDEX.txt       one file name per line, in playback order
//   d-<t>-<ts>.pgm  depth: "P5 640 480 65535\n" then 640x480 uint16 raw 11-bit values in host
//                   byte order (little-endian here; fakenect memcpy()s them, unlike Netpbm's
//                   big-endian rule for 16-bit PGM)
//   r-<t>-<ts>.ppm  colour: "P6 640 480 255\n" then RGB bytes (not needed for depth-only)
//   a-<t>-<ts>.dump accelerometer state (optional)
// <t> is the recording time in seconds ("%f"), <ts> the device's 32-bit frame timestamp
// ("%u"). fakenect parses each line with "%c-%lf-%u-", sleeps by the difference of successive
// <t>, and ends playback at the first empty line or the end of the file.
//
// fakenect trusts all of this: a missing file makes it exit(1), a short PGM makes it read past
// its buffer, and a large time step makes it sleep. validate_dump() checks a dump against
// those rules before the driver plays it, so a bad dump is a clear error instead.
// Not real-time code (file I/O, heap): start-up and tools only.
#include <cstdint>
#include <string>
#include <vector>

#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

struct FakenectEntry {
  char type{'d'};               ///< 'd' depth, 'r' colour, 'a' accelerometer
  double time_s{0.0};           ///< recording time from the file name
  std::uint32_t timestamp{0};   ///< device timestamp from the file name
  std::string file;             ///< file name inside the dump folder
};

struct FakenectIndex {
  std::vector<FakenectEntry> entries;  ///< in playback order (up to an empty line)
  std::vector<std::size_t> depth;      ///< indices into entries of the 'd' lines
};

/// Limits for validate_dump().
struct DumpCheckOptions {
  std::int64_t max_gap_ns{5'000'000'000};  ///< largest step between successive entry times
  std::size_t max_entries{1'000'000};
};

/// Reads and checks a dump: INDEX.txt present; every line a plain file name matching
/// fakenect's pattern (no path separators, no control characters, type d/r/a, finite
/// non-negative time not decreasing, steps <= max_gap_ns); every named file present and
/// regular; every depth file a one-line "P5 640 480 <maxval>" header (maxval 2047..65535)
/// followed by exactly 614,400 bytes; at least one depth frame; no entries after an empty line
/// (fakenect would silently drop them). On failure returns false and writes a message that
/// names the line and file into `error`.
[[nodiscard]] bool validate_dump(const std::string& dir, const DumpCheckOptions& options,
                                 FakenectIndex& index, std::string& error);

/// Writes fakenect dumps (`cellguard convert mm-to-fakenect`). Create with open(), then one
/// add_depth() per frame, then finish() (which writes INDEX.txt last, so a dump that was not
/// finished has no index and is rejected by validate_dump()).
class FakenectWriter {
 public:
  /// Creates dir (and parents) if needed. Refuses a folder that already holds an INDEX.txt,
  /// as fakenect's recorder does, unless overwrite is true.
  [[nodiscard]] bool open(const std::string& dir, bool overwrite, std::string& error);
  /// Writes d-<time_s>-<timestamp>.pgm holding the 640x480 raw 11-bit values raw[].
  [[nodiscard]] bool add_depth(double time_s, std::uint32_t timestamp, const std::uint16_t* raw,
                               std::string& error);
  /// Writes INDEX.txt listing every frame added, in order.
  [[nodiscard]] bool finish(std::string& error);

  [[nodiscard]] std::size_t frames() const noexcept { return names_.size(); }

 private:
  std::string dir_;
  std::vector<std::string> names_;
  bool open_{false};
};

/// The name fakenect's recorder gives a depth frame: "d-%f-%u.pgm".
[[nodiscard]] std::string depth_file_name(double time_s, std::uint32_t timestamp);

/// `cellguard convert mm-to-fakenect` options.
struct MmToFakenectOptions {
  DepthModelParams depth_model{};  ///< the driver's model; its inverse writes the raw codes
  double start_time_s{1.0};        ///< recording time of the first frame
  double fps{30.0};                ///< frame rate written into the time stamps
  bool overwrite{false};           ///< replace an existing dump in the output folder
};

struct MmToFakenectReport {
  std::size_t frames{0};
  std::size_t valid_pixels{0};         ///< non-zero mm values written as depth
  std::size_t unrepresentable{0};      ///< non-zero mm values the 11-bit model cannot express
  std::vector<std::string> sources;    ///< input files, in the order written
};

/// Converts raw millimetre frames (640x480 little-endian uint16, 0 = no depth: the format of
/// skeltrack-depth) into a fakenect dump in out_dir. src is one file or a folder whose
/// regular, non-hidden files are taken in byte-wise file-name order. Each pixel becomes
/// raw = round(b - a / z) with the driver's depth model; 0 and depths the 11-bit code cannot
/// express become 2047. Frame k (0-based) gets time start_time_s + k / fps and device
/// timestamp k + 1. Errors (false + message): src missing or empty, a file not exactly
/// 614,400 bytes, depth model invalid, output not writable. Not real-time.
[[nodiscard]] bool convert_mm_to_fakenect(const std::string& src, const std::string& out_dir,
                                          const MmToFakenectOptions& options, MmToFakenectReport& report,
                                          std::string& error);

/// Reads one raw millimetre frame (exactly 614,400 bytes) into mm[kDepthPixels].
[[nodiscard]] bool read_mm_frame(const std::string& path, std::uint16_t* mm, std::string& error);

}  // namespace cellguard::kinect
