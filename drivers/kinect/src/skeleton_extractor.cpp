#include "cellguard/kinect/skeleton_extractor.hpp"

#include <algorithm>
#include <cstring>

namespace cellguard::kinect {

core::Status SkeletonExtractor::init(const KinectParams& p) {
  ready_ = false;
  if (const core::Status s = camera_.init(p); !s.ok()) {
    return s;
  }
  p_ = p;
  axes_ = BodyAxes::from(camera_.world_from_kinect);
  grid_.init(p.segmentation.stride_px, camera_.pinhole);
  const std::uint32_t n = grid_.nodes();
  background_.init(p.background, n);
  segmentation_.init(p.segmentation, n);
  geodesic_.init(n);
  body_.init(p.skeleton, camera_, axes_, n);
  prev_.assign(kDepthPixels, 0);
  reset();
  ready_ = true;
  return core::Status::success();
}

void SkeletonExtractor::reset() noexcept {
  background_.reset();
  have_prev_ = false;
  repeats_ = 0;
}

std::int32_t SkeletonExtractor::person_of_node(std::uint32_t gx, std::uint32_t gy) const noexcept {
  if (!ready_ || gx >= grid_.width() || gy >= grid_.height()) {
    return -1;
  }
  return segmentation_.person_of()[gy * grid_.width() + gx];
}

std::uint32_t SkeletonExtractor::count_repeats(const DepthFrame& frame) noexcept {
  const bool same = have_prev_ && std::memcmp(prev_.data(), frame.data(), kDepthFrameBytes) == 0;
  repeats_ = same ? repeats_ + 1 : 0;
  std::memcpy(prev_.data(), frame.data(), kDepthFrameBytes);
  have_prev_ = true;
  return repeats_;
}

FrameVerdict SkeletonExtractor::process(const DepthFrame& frame, core::SkeletonFrame& out) noexcept {
  info_ = FrameInfo{};
  out = core::SkeletonFrame{};
  out.stamp_ns = frame.stamp_ns;
  out.seq = frame.seq;
  auto verdict = [&](FrameVerdict v, std::uint32_t flag) noexcept {
    out.flags |= flag;
    info_.verdict = v;
    return v;
  };
  if (!ready_) {
    return verdict(FrameVerdict::kBadSize, core::kSkeletonFrameBad);
  }
  segmentation_.clear_persons();
  if (frame.oversize || frame.width != kDepthWidth || frame.height != kDepthHeight) {
    return verdict(FrameVerdict::kBadSize, core::kSkeletonFrameBad);
  }
  info_.repeats = count_repeats(frame);

  const std::uint32_t valid = grid_.convert(frame, camera_.model);
  info_.valid_nodes = valid;
  if (static_cast<double>(valid) < p_.health.min_valid_fraction * static_cast<double>(grid_.nodes()) || valid == 0) {
    return verdict(FrameVerdict::kInvalid, core::kSkeletonFrameBad);
  }
  if (repeats_ >= p_.health.frozen_frames) {
    return verdict(FrameVerdict::kFrozen, core::kSkeletonFrozen);
  }
  if (!background_.apply(grid_)) {
    return verdict(FrameVerdict::kLearning, core::kSkeletonLearning);  // alive but blind: a stop
  }
  info_.foreground_nodes = grid_.crop(p_.segmentation, camera_.world_from_kinect);
  grid_.link(static_cast<float>(p_.segmentation.edge_max_m));
  info_.components = segmentation_.label(grid_, axes_);
  segmentation_.join(grid_);
  const std::uint32_t persons = segmentation_.pick_persons(info_);
  if (info_.candidates > persons) {
    out.flags |= core::kSkeletonTruncated;
  }
  if (persons > 0) {
    grid_.smooth(segmentation_.person_of());
    grid_.distance_transform(segmentation_.piece_of(), segmentation_.person_of());
    geodesic_.set_bridges(segmentation_);
  }
  for (std::uint32_t s = 0; s < persons; ++s) {
    body_.fit(grid_, segmentation_, geodesic_, s, out.persons[s], info_.person[s]);
  }
  out.count = persons;
  info_.persons = persons;
  info_.verdict = FrameVerdict::kOk;
  return info_.verdict;
}

}  // namespace cellguard::kinect
