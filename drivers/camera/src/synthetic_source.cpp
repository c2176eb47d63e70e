#include "cellguard/camera/synthetic_source.hpp"

#include <utility>

#include "cellguard/rt/clock.hpp"

namespace cellguard::camera {

namespace {

class SyntheticSource final : public FrameSource {
 public:
  SyntheticSource(const core::CameraModel& camera, SceneFn fn, const SyntheticOptions& opt)
      : camera_(camera), fn_(std::move(fn)), opt_(opt), describe_("synthetic") {}

  bool open() override {
    clear_error();
    const auto st = renderer_.init(camera_, opt_.render);
    if (!st.ok()) {
      set_error("renderer: %s: %s", st.field, st.reason);
      return false;
    }
    if (!fn_) {
      set_error("no scene function");
      return false;
    }
    index_ = 0;
    next_ns_ = rt::monotonic_now_ns();
    return true;
  }
  void close() override {}

  GrabStatus grab(Frame& out) override {
    ++index_;
    std::int64_t stamp = 0;
    if (opt_.real_time) {
      rt::sleep_until_ns(next_ns_);
      stamp = rt::monotonic_now_ns();
      next_ns_ += frame_period_ns(opt_.fps);
    } else {
      stamp = opt_.start_stamp_ns + recording_stamp_ns(index_ - 1, opt_.fps);
    }
    scene_.clear_primitives();
    scene_.stamp_ns = stamp;
    if (!fn_(stamp, index_, scene_)) {
      return GrabStatus::kEnd;
    }
    renderer_.render(scene_, out.image);
    out.stamp_ns = stamp;
    out.index = index_;
    return GrabStatus::kFrame;
  }

  [[nodiscard]] bool live() const override { return opt_.real_time; }
  [[nodiscard]] const std::string& describe() const override { return describe_; }

 private:
  core::CameraModel camera_;
  SceneFn fn_;
  SyntheticOptions opt_;
  std::string describe_;
  sim::CameraRenderer renderer_;
  sim::Scene scene_{};
  std::uint64_t index_{0};
  std::int64_t next_ns_{0};
};

}  // namespace

std::unique_ptr<FrameSource> make_synthetic_source(const core::CameraModel& camera, SceneFn scene_fn,
                                                   const SyntheticOptions& options) {
  return std::make_unique<SyntheticSource>(camera, std::move(scene_fn), options);
}

std::unique_ptr<FrameSource> make_cell_frame_source(const CameraParams& camera, const core::CameraModel& model,
                                                    const SyntheticOptions& synthetic, SceneFn scene_fn,
                                                    std::string& error) {
  if (camera.source == "synthetic") {
    if (!scene_fn) scene_fn = [](std::int64_t, std::uint64_t, sim::Scene&) { return true; };
    return make_synthetic_source(model, std::move(scene_fn), synthetic);
  }
  SourceOptions so;
  so.capture_latency_ns = static_cast<std::int64_t>(camera.capture_latency_ms * 1e6);
  return make_frame_source(camera.source, so, error);
}

}  // namespace cellguard::camera
