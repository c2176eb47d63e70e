#pragma once
// One depth-frame source interface (STYLE 5) with implementations for a real Kinect and a
// fakenect dump (FreenectSource, libfreenect in a helper process), shared memory written by
// the HIL rig (ShmDepthSource) and synthetic scenes (SyntheticDepthSource). The Kinect driver
// thread owns one source and pulls frames from it; nothing here runs on the control loop.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "cellguard/core/status.hpp"
#include "cellguard/driver_common/source.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

/// Pixel encoding of a depth frame.
enum class DepthFormat : std::uint8_t {
  kRaw11 = 0,  ///< libfreenect FREENECT_DEPTH_11BIT codes, 2047 = no depth
  kMm = 1,     ///< millimetres, 0 = no depth (FREENECT_DEPTH_MM, skeltrack-depth files)
};

/// A depth frame with a buffer allocated once (capacity 640x480). A source that delivers a
/// frame of another size reports its size in width/height and sets oversize when the pixels
/// did not fit (then data holds nothing useful); the pipeline flags such frames as bad.
class DepthFrame {
 public:
  DepthFrame() : data_(std::make_unique<std::uint16_t[]>(kDepthPixels)) {}

  [[nodiscard]] std::uint16_t* data() noexcept { return data_.get(); }
  [[nodiscard]] const std::uint16_t* data() const noexcept { return data_.get(); }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return kDepthPixels; }

  std::uint32_t width{0};
  std::uint32_t height{0};
  bool oversize{false};             ///< delivered frame larger than capacity (pixels dropped)
  DepthFormat format{DepthFormat::kRaw11};
  std::int64_t stamp_ns{0};         ///< capture time, CLOCK_MONOTONIC of this host
  std::int64_t source_time_ns{0};   ///< the recording's own time of the frame (0: none)
  std::uint64_t seq{0};             ///< source's frame counter (1, 2, ...)
  std::uint32_t device_timestamp{0};  ///< libfreenect's timestamp (0: none)

 private:
  std::unique_ptr<std::uint16_t[]> data_;
};

/// Result of DepthSource::read(): every sensor source's status (driver_common/source.hpp).
using ReadStatus = driver_common::SourceStatus;

/// Frame source. One thread uses it at a time (the driver thread). Errors are values; the
/// last error's text stays readable in error() until the next call (the shape of every sensor
/// source, driver_common/source.hpp).
class DepthSource : public driver_common::SourceError {
 public:
  DepthSource() = default;
  DepthSource(const DepthSource&) = delete;
  DepthSource& operator=(const DepthSource&) = delete;
  virtual ~DepthSource() = default;

  /// Opens the device / recording / segment. May block up to the source's start timeout.
  /// Not real-time (spawns processes, maps memory). false: error() says why.
  [[nodiscard]] virtual bool open() = 0;
  /// Waits up to timeout_ns for the next frame and copies it into out. Blocking, bounded by
  /// the timeout; no heap after open().
  [[nodiscard]] virtual ReadStatus read(DepthFrame& out, std::int64_t timeout_ns) = 0;
  /// Releases everything (kills a helper process). Safe to call when not open.
  virtual void close() = 0;
  /// True for live devices (reopen after errors), false for finite recordings.
  [[nodiscard]] virtual bool live() const noexcept = 0;
  /// Short name for logs ("freenect", "fakenect", "shm", "synthetic").
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

/// The depth source the configuration names (kinect.source.kind): freenect or fakenect
/// (FreenectSource, the helper process) or shm (ShmDepthSource). Synthetic sources belong to
/// the simulator (synthetic_source.hpp: make_cell_depth_source). nullptr with a reason for a
/// kind this library does not build. Does not open the source.
std::unique_ptr<DepthSource> make_depth_source(const KinectParams& p, std::string& error);

}  // namespace cellguard::kinect
