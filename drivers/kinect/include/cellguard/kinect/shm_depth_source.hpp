#pragma once
// Depth frames from shared memory (driver_common's ShmFrameWriter/Reader): the HIL rig renders
// synthetic depth in its own process and writes DEPTH11 (raw 11-bit) or DEPTH_MM frames; the
// driver reads the newest one as from a frame grabber. A frame of another size or pixel format
// is handed on flagged (width/height 0 or as sent) so the pipeline marks it bad (SR-01).
#include <cstdint>

#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

class ShmDepthSource final : public DepthSource {
 public:
  explicit ShmDepthSource(const SourceParams& p) : p_(p) {}

  /// Maps the segment kinect.source.shm_name. Errors: missing segment, bad header. Reopening
  /// the same segment (same generation) does not hand out the last frame again.
  [[nodiscard]] bool open() override;
  /// Polls (1 ms steps) for a frame newer than the last one, up to timeout_ns. A segment that
  /// turns bad gives kError (the driver reopens: a restarted writer makes a new segment).
  [[nodiscard]] ReadStatus read(DepthFrame& out, std::int64_t timeout_ns) override;
  void close() override;
  [[nodiscard]] bool live() const noexcept override { return true; }
  [[nodiscard]] const char* name() const noexcept override { return "shm"; }

 private:
  SourceParams p_;
  driver_common::ShmFrameReader reader_{};
  std::uint64_t last_seq_{0};
  std::uint64_t last_bad_seq_{0};
  std::uint64_t generation_{0};  // of the segment last_seq_ belongs to
};

}  // namespace cellguard::kinect
