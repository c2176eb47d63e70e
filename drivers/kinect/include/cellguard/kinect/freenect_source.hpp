#pragma once
// Depth frames from libfreenect's API: a real Kinect (kind freenect) or a fakenect dump played
// by fakenect's build of libfreenect (kind fakenect), through the same code path.
//
// The API runs in the helper process `cellguard-kinect-host` (host_protocol.hpp), which
// dlopen()s the library named by kinect.source.freenect_library / fakenect_library and
// streams frames over a pipe. This source spawns the helper (posix_spawn, FAKENECT_PATH set
// for fakenect), waits for its hello, checks that the library it loaded is the one asked for,
// and then reads frames with poll() timeouts, so no libfreenect or fakenect misbehaviour
// (exit, hang, stray output, crash) can take the driver with it. A fakenect dump is checked
// with validate_dump() first; its frames carry the recording's time as source_time_ns.
#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <string>

#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/fakenect_dump.hpp"
#include "cellguard/kinect/host_protocol.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

/// Where the helper executable is looked for when kinect.source.host_executable is empty:
/// $CELLGUARD_KINECT_HOST, then `cellguard-kinect-host` beside the running executable, then
/// the build tree's copy. Returns "" when none is executable.
[[nodiscard]] std::string find_host_executable(const std::string& configured);

class FreenectSource final : public DepthSource {
 public:
  /// p.kind must be kFreenect or kFakenect (anything else: open() fails).
  explicit FreenectSource(const SourceParams& p);
  ~FreenectSource() override;

  /// Validates the dump (fakenect), spawns the helper and waits up to start_timeout_ms for
  /// its hello. Errors (Status field = the offending kinect.source.* key, text in
  /// error()): dump invalid, helper or library missing, library that is not the one
  /// asked for, helper failing to start (no device, mode refused) or silent past the timeout.
  [[nodiscard]] bool open() override;
  /// Next frame within timeout_ns. kEnd when a fakenect dump has played out; kError when the
  /// helper died, broke the protocol or the device's event loop failed. No heap.
  [[nodiscard]] ReadStatus read(DepthFrame& out, std::int64_t timeout_ns) override;
  /// Stops the helper (SIGTERM, then SIGKILL after 300 ms) and reaps it.
  void close() override;
  [[nodiscard]] bool live() const noexcept override { return !fakenect_; }
  [[nodiscard]] const char* name() const noexcept override { return fakenect_ ? "fakenect" : "freenect"; }

  /// Depth frames the dump holds (fakenect; 0 before open()).
  [[nodiscard]] std::size_t dump_frames() const noexcept { return index_.depth.size(); }
  /// Library the helper reported as loaded (realpath), "" before the hello.
  [[nodiscard]] const std::string& loaded_library() const noexcept { return loaded_; }
  /// Helper's pid while running, else 0.
  [[nodiscard]] pid_t helper_pid() const noexcept { return pid_; }
  /// Last lines the helper wrote to stdout/stderr (libfreenect / fakenect messages).
  [[nodiscard]] const char* helper_output() const noexcept { return log_tail_; }

 private:
  enum class Got : std::uint8_t { kNothing, kMessage, kClosed, kBroken };
  Got pump(std::int64_t deadline_ns);  // reads until a whole message or the deadline
  void drain_log() noexcept;
  void append_log(const char* data, std::size_t n) noexcept;
  void reap(bool force) noexcept;
  void describe_exit(const char* what) noexcept;

  SourceParams p_;
  bool fakenect_{false};
  FakenectIndex index_{};
  std::string library_;
  std::string loaded_;
  pid_t pid_{0};
  int exit_status_{-1};
  int msg_fd_{-1};
  int log_fd_{-1};
  // Message assembly (survives timeouts mid-message).
  host::MessageHeader hdr_{};
  std::size_t hdr_got_{0};
  std::size_t payload_got_{0};
  std::unique_ptr<unsigned char[]> payload_;  // kMaxPayloadBytes, allocated at construction
  std::size_t frames_{0};
  char log_tail_[2048]{};
  std::size_t log_len_{0};
};

}  // namespace cellguard::kinect
