#pragma once
// The shape every sensor source has (camera frame sources, Kinect depth sources): open() ->
// bool, a read that returns a SourceStatus, and the text of the last failure in a fixed buffer
// (no heap after open()). A factory per driver library builds a source from its configuration
// (camera::make_frame_source, kinect::make_depth_source); the simulator library adds the
// synthetic kinds (sim: make_cell_frame_source, make_cell_depth_source). Driver threads only.
#include <cstdint>

namespace cellguard::driver_common {

/// What a source's read gave.
enum class SourceStatus : std::uint8_t {
  kFrame = 0,    ///< a new frame is in the caller's buffer
  kNoFrame = 1,  ///< nothing new within the source's wait; the source is still open
  kEnd = 2,      ///< a recording has ended (not an error; do not reopen)
  kError = 3,    ///< the source failed (device lost, helper died, bad data): close and reopen
};

/// The last failure of a source as text: readable until the next call, "" when none.
class SourceError {
 public:
  [[nodiscard]] const char* error() const noexcept { return error_; }

 protected:
  SourceError() = default;
  ~SourceError() = default;
  /// printf-style; truncated to the buffer.
  void set_error(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
  void clear_error() noexcept { error_[0] = '\0'; }
  /// An open() failure: names the configuration key at fault in front of the error text
  /// ("kinect.source.shm_name: ..."). Returns false (for `return fail_open(key);`).
  bool fail_open(const char* key) noexcept;

 private:
  char error_[1024]{};
};

}  // namespace cellguard::driver_common
