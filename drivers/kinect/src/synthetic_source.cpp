#include "cellguard/kinect/synthetic_source.hpp"

#include <algorithm>

#include "cellguard/rt/clock.hpp"

namespace cellguard::kinect {

bool SyntheticDepthSource::open() {
  clear_error();
  const core::Status s = renderer_.init(p_);
  if (!s.ok()) {
    set_error("synthetic depth: %s", s.reason);
    return fail_open(s.field);
  }
  next_ns_ = realtime_ ? rt::monotonic_now_ns() : start_ns_;
  open_ = true;
  return true;
}

ReadStatus SyntheticDepthSource::read(DepthFrame& out, std::int64_t timeout_ns) {
  if (!open_) {
    set_error("synthetic source not open");
    return ReadStatus::kError;
  }
  if (realtime_) {
    const std::int64_t now = rt::monotonic_now_ns();
    if (next_ns_ > now + timeout_ns) {
      rt::sleep_until_ns(now + std::max<std::int64_t>(timeout_ns, 0));
      return ReadStatus::kNoFrame;
    }
    rt::sleep_until_ns(next_ns_);
  }
  const std::int64_t stamp = next_ns_;
  if (!provider_.scene_at(stamp, scene_)) {
    return ReadStatus::kEnd;
  }
  renderer_.render(scene_, seq_, out.data());
  ++seq_;
  out.width = kDepthWidth;
  out.height = kDepthHeight;
  out.oversize = false;
  out.format = DepthFormat::kRaw11;
  out.stamp_ns = stamp;
  out.source_time_ns = stamp;
  out.seq = seq_;
  out.device_timestamp = static_cast<std::uint32_t>(seq_);
  next_ns_ += p_.synthetic.period_ns;
  if (realtime_) {
    // Fell behind by more than a frame (a stalled thread): skip, never catch up in a burst.
    const std::int64_t now = rt::monotonic_now_ns();
    if (next_ns_ < now) {
      next_ns_ = now;
    }
  }
  return ReadStatus::kFrame;
}

std::unique_ptr<DepthSource> make_cell_depth_source(const KinectParams& p, SceneProvider& provider,
                                                    std::string& error) {
  if (p.source.kind == SourceKind::kSynthetic) return std::make_unique<SyntheticDepthSource>(p, provider);
  return make_depth_source(p, error);
}

}  // namespace cellguard::kinect
