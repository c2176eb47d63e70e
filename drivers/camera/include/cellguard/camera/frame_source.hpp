#pragma once
// One interface for every source of overhead-camera frames (STYLE 5), in the shape of every
// sensor source (driver_common/source.hpp: open() -> bool, a SourceStatus, error() text):
// OpenCV VideoCapture (V4L2 device, GStreamer pipeline, video file), image sequences and the
// shared-memory frame transport (HIL rig, frame-grabber bridges), built by make_frame_source();
// the synthetic renderer lives with the simulator (synthetic_source.hpp, cellguard::camera_sim).
// The driver thread and the offline tools (`cellguard detect`) use them through this interface
// only. Not real-time code: sources may block on I/O for up to about one frame period.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "cellguard/driver_common/source.hpp"

namespace cellguard::camera {

/// One grabbed frame.
struct Frame {
  cv::Mat image;              ///< CV_8UC1 grey or CV_8UC3 BGR; empty = the source gave nothing usable
  std::int64_t stamp_ns{0};   ///< capture time, CLOCK_MONOTONIC ns (recordings: see each source)
  std::uint64_t index{0};     ///< input numbering: file number of an image sequence, 1-based
                              ///< frame number of a video/device, writer seq of shared memory
};

/// kFrame: out holds a frame (its image may still be empty or bad: the pipeline checks);
/// kNoFrame: nothing new within the source's poll time; kEnd: a recording ended (final);
/// kError: read failed on an open source (device lost, decoder error): reopen.
using GrabStatus = driver_common::SourceStatus;

class FrameSource : public driver_common::SourceError {
 public:
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  virtual ~FrameSource() = default;

  /// Opens (or reopens) the source. false: error() says why. May block (device open).
  virtual bool open() = 0;
  virtual void close() = 0;
  /// Grabs the next frame into out (reusing out.image's buffer where the source can).
  virtual GrabStatus grab(Frame& out) = 0;
  /// True for sources whose failures are transient (devices, shared memory, live synthetic):
  /// the driver reopens them. False for recordings, whose end is final.
  [[nodiscard]] virtual bool live() const = 0;
  /// What the source reads, for messages (e.g. "images:/data/in%06d.jpg").
  [[nodiscard]] virtual const std::string& describe() const = 0;
};

/// fps when it is a usable frame rate (finite, in (0, 10000)), else 30.
[[nodiscard]] inline double valid_fps(double fps) noexcept {
  return std::isfinite(fps) && fps > 0.0 && fps < 10000.0 ? fps : 30.0;
}
/// One frame period at fps, ns.
[[nodiscard]] inline std::int64_t frame_period_ns(double fps) noexcept {
  return static_cast<std::int64_t>(std::llround(1e9 / valid_fps(fps)));
}
/// Stamp of frame k (0-based) of a recording: k / fps, rounded once (no accumulated rounding).
[[nodiscard]] inline std::int64_t recording_stamp_ns(std::uint64_t k, double fps) noexcept {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / valid_fps(fps)));
}

/// Options that apply to recordings and live sources.
struct SourceOptions {
  double recording_fps{30.0};         ///< stamps of image sequences (and videos without FPS)
  std::int64_t capture_latency_ns{0}; ///< subtracted from the read time of live devices
  std::int64_t poll_timeout_ns{50'000'000};  ///< shared memory: wait this long for a new frame
  std::uint64_t first_index_search{1000};    ///< image sequences: first file number searched 0..this
};

/// Builds a source from a string:
///   "shm:NAME"                        shared-memory frames (driver_common/shm_frames.hpp)
///   "0", "1", ... or "/dev/videoN"    V4L2 device (also "v4l2:<index or path>")
///   "gst:<pipeline>" or any string containing " ! "   GStreamer pipeline ending in appsink
///   a path containing '%' (e.g. "in%06d.jpg")          image sequence, printf-style number
///   any other path                    video file (also "file:<path>")
/// Returns nullptr with a reason in error for an unusable string (e.g. a bad pattern).
/// Does not open the source.
std::unique_ptr<FrameSource> make_frame_source(const std::string& spec, const SourceOptions& options,
                                               std::string& error);

/// Image sequence read with cv::imread (so the numbering is known exactly). The pattern has
/// exactly one integer conversion (%d, %06d, ...) and no other '%' except "%%". Stamps are
/// (number - first number) / recording_fps. A missing next number ends the sequence; an
/// unreadable file gives a frame with an empty image (the pipeline flags it bad).
std::unique_ptr<FrameSource> make_image_sequence_source(const std::string& pattern,
                                                        const SourceOptions& options, std::string& error);

}  // namespace cellguard::camera
