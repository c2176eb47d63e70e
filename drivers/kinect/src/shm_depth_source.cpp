#include "cellguard/kinect/shm_depth_source.hpp"

#include <algorithm>

#include "cellguard/rt/clock.hpp"

namespace cellguard::kinect {

namespace dc = driver_common;

bool ShmDepthSource::open() {
  close();
  clear_error();
  const dc::ShmError e = reader_.open(p_.shm_name.c_str());
  if (e != dc::ShmError::kOk) {
    set_error("shared memory /%s: %s", p_.shm_name.c_str(), dc::to_string(e));
    return fail_open("kinect.source.shm_name");
  }
  if (reader_.generation() != generation_) {
    generation_ = reader_.generation();
    last_seq_ = 0;
    last_bad_seq_ = 0;
  }
  return true;
}

ReadStatus ShmDepthSource::read(DepthFrame& out, std::int64_t timeout_ns) {
  if (!reader_.is_open()) {
    set_error("shm source not open");
    return ReadStatus::kError;
  }
  const std::int64_t deadline = rt::monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    dc::FrameInfo info{};
    const dc::ShmError e = reader_.read_latest(last_seq_, out.data(), kDepthFrameBytes, info);
    if (e == dc::ShmError::kOk) {
      last_seq_ = info.seq;
      out.seq = info.seq;
      out.stamp_ns = info.stamp_ns;
      out.source_time_ns = 0;
      out.device_timestamp = 0;
      out.oversize = false;
      out.width = info.width;
      out.height = info.height;
      if (info.format == dc::PixelFormat::kDepth11) {
        out.format = DepthFormat::kRaw11;
      } else if (info.format == dc::PixelFormat::kDepthMm) {
        out.format = DepthFormat::kMm;
      } else {
        out.width = 0;  // not depth: the pipeline reports a bad frame
        out.height = 0;
      }
      return ReadStatus::kFrame;
    }
    if (e == dc::ShmError::kBufferTooSmall) {
      // Larger than 640x480: hand on one flagged frame per offending sequence number.
      const std::uint64_t s = reader_.latest_seq();
      if (s != last_bad_seq_) {
        last_bad_seq_ = s;
        last_seq_ = s;
        out.seq = s;
        out.width = 0;
        out.height = 0;
        out.source_time_ns = 0;
        out.device_timestamp = 0;
        out.stamp_ns = rt::monotonic_now_ns();
        out.oversize = true;
        return ReadStatus::kFrame;
      }
    } else if (e == dc::ShmError::kBadHeader || e == dc::ShmError::kBadSegment || e == dc::ShmError::kNotOpen ||
               e == dc::ShmError::kInvalidArgument) {
      set_error("shared memory /%s: %s", p_.shm_name.c_str(), dc::to_string(e));
      return ReadStatus::kError;
    }
    // kNoNewFrame, kTorn, or an oversize frame already reported: wait a little.
    const std::int64_t now = rt::monotonic_now_ns();
    if (now >= deadline) {
      return ReadStatus::kNoFrame;
    }
    rt::sleep_until_ns(std::min(deadline, now + 1'000'000));
  }
}

void ShmDepthSource::close() { reader_.close(); }

}  // namespace cellguard::kinect
