#include "cellguard/camera/vision_pipeline.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace cellguard::camera {

namespace {
using core::Status;
using core::StatusCode;

constexpr std::size_t kContourReserve = 256;  // outer vector capacity kept across frames
// Gain estimate (README "Background upkeep and lighting"): every kGainStep-th pixel of every
// kGainStep-th row; background values outside [kGainMinGrey, kGainMaxGrey] say little about a gain
// (dark: noise dominates the ratio; bright: clipping).
constexpr int kGainStep = 8;
constexpr float kGainMinGrey = 16.0F;
constexpr float kGainMaxGrey = 245.0F;
constexpr std::size_t kGainMinSamples = 64;  // fewer usable samples: no gain measured (1)
constexpr double kGainDeadband = 0.01;       // |gain - 1| below this: not applied (noise)
// The selective update (guard dilation + running average, ~1.4 M instructions at 640x480) runs on
// every kUpdateEvery-th trusted frame with the weight of kUpdateEvery frames: the same time
// constant at a quarter of the cost (README "Background upkeep and lighting", cost).
constexpr std::uint32_t kUpdateEvery = 4;

int cv_shape(KernelShape s) {
  switch (s) {
    case KernelShape::kEllipse: return cv::MORPH_ELLIPSE;
    case KernelShape::kCross: return cv::MORPH_CROSS;
    case KernelShape::kRect: break;
  }
  return cv::MORPH_RECT;
}

std::int32_t sat_i32(double v) {
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::clamp(v, 0.0, kMax));
}
}  // namespace

Status VisionPipeline::init(const CameraParams& params, const core::CameraModel& camera) {
  const Status st = params.validate();
  if (!st.ok()) {
    return st;
  }
  if (!camera.ready()) {
    return Status::error(StatusCode::kNotReady, "camera.calibration", "camera model not initialised");
  }
  params_ = params;
  camera_ = camera;
  in_w_ = camera.intrinsics().width;
  in_h_ = camera.intrinsics().height;
  work_w_ = in_w_;
  work_h_ = in_h_;
  scale_ = 1;
  for (int l = 0; l < params.pyramid_levels; ++l) {
    if (work_w_ < 16 || work_h_ < 16) {
      return Status::error(StatusCode::kOutOfRange, "camera.pyramid_levels", "too many levels for the image size");
    }
    work_w_ = (work_w_ + 1) / 2;  // cv::pyrDown's default size
    work_h_ = (work_h_ + 1) / 2;
    scale_ *= 2;
  }
  grey_.create(in_h_, in_w_, CV_8UC1);
  {
    int w = in_w_;
    int h = in_h_;
    for (int l = 0; l + 1 < params.pyramid_levels; ++l) {
      w = (w + 1) / 2;
      h = (h + 1) / 2;
      pyr_[static_cast<std::size_t>(l)].create(h, w, CV_8UC1);
    }
  }
  for (auto& w : work_) {
    w.create(work_h_, work_w_, CV_8UC1);
  }
  acc_.create(work_h_, work_w_, CV_32FC1);
  background_.create(work_h_, work_w_, CV_8UC1);
  bgf_.create(work_h_, work_w_, CV_32FC1);
  guard_.create(work_h_, work_w_, CV_8UC1);
  learn_.create(work_h_, work_w_, CV_8UC1);
  guard_kernel_ = cv::getStructuringElement(cv::MORPH_RECT,
                                            cv::Size(2 * params.background_guard_px + 1, 2 * params.background_guard_px + 1));
  samples_.clear();
  samples_.reserve(static_cast<std::size_t>((work_w_ + kGainStep - 1) / kGainStep) *
                   static_cast<std::size_t>((work_h_ + kGainStep - 1) / kGainStep));
  gain_corrections_ = 0;
  lighting_unknown_frames_ = 0;
  update_weight_ = 1.0 - std::pow(1.0 - params.background_update_rate, static_cast<double>(kUpdateEvery));
  upkeep_phase_ = 0;
  diff_.create(work_h_, work_w_, CV_8UC1);
  mask_.create(work_h_, work_w_, CV_8UC1);
  morph_tmp_.create(work_h_, work_w_, CV_8UC1);
  final_tmp_.create(work_h_, work_w_, CV_8UC1);
  kernel_ = cv::getStructuringElement(cv_shape(params.morph_shape),
                                      cv::Size(params.morph_kernel_px, params.morph_kernel_px));
  contours_.clear();
  contours_.reserve(kContourReserve);
  seq_ = 0;
  relearn();
  return Status::success();
}

void VisionPipeline::relearn() noexcept {
  learned_ = 0;
  good_seen_ = 0;
  acc_.setTo(0.0);
  guard_.setTo(0);
  have_prev_ = false;
  identical_run_ = 0;
  last_valid_ = false;
}

double VisionPipeline::choose_threshold_and_apply() {
  double t = params_.fixed_threshold;
  switch (params_.threshold_policy) {
    case ThresholdPolicy::kFixed:
      break;
    case ThresholdPolicy::kTable: {
      const double brightness = cv::mean(work_[static_cast<std::size_t>(cur_)])[0];
      const auto& tab = params_.table;
      std::uint32_t level = tab.count - 1;
      for (std::uint32_t i = 0; i < tab.count; ++i) {
        if (brightness < tab.brightness_max[i]) {
          level = i;
          break;
        }
      }
      t = tab.threshold[level];
      break;
    }
    case ThresholdPolicy::kOtsu: {
      t = cv::threshold(diff_, mask_, 0.0, 255.0, cv::THRESH_BINARY | cv::THRESH_OTSU);
      if (t >= params_.otsu_floor && t <= params_.otsu_ceiling) {
        return t;  // mask_ already holds the Otsu result
      }
      // Below the floor: noise only, Otsu splits the noise. Above the ceiling: Otsu split the
      // objects themselves (a weak one fell below the split and would vanish); the ceiling keeps
      // every object of at least that contrast.
      t = std::clamp(t, params_.otsu_floor, params_.otsu_ceiling);
      break;
    }
  }
  cv::threshold(diff_, mask_, t, 255.0, cv::THRESH_BINARY);
  return t;
}

namespace {
// Calls fn(frame value, background value) for every usable sample of the gain grid.
template <class F>
void for_each_gain_sample(const cv::Mat& work, const cv::Mat& bg, const cv::Mat& guard, F&& fn) {
  for (int y = kGainStep / 2; y < work.rows; y += kGainStep) {
    const auto* f = work.ptr<std::uint8_t>(y);
    const auto* b = bg.ptr<std::uint8_t>(y);
    const auto* g = guard.ptr<std::uint8_t>(y);
    for (int x = kGainStep / 2; x < work.cols; x += kGainStep) {
      const float bv = b[x];
      if (g[x] == 0 && bv >= kGainMinGrey && bv <= kGainMaxGrey && f[x] != 255) {
        fn(static_cast<float>(f[x]), bv);
      }
    }
  }
}
}  // namespace

double VisionPipeline::estimate_gain(const cv::Mat& work, double& agreement) {
  samples_.clear();
  for_each_gain_sample(work, background_, guard_, [this](float f, float b) { samples_.push_back(f / b); });
  agreement = 1.0;
  if (samples_.size() < kGainMinSamples) {
    return 1.0;  // nearly everything guarded or dark: the detection mask decides (global_fraction)
  }
  const std::size_t n = samples_.size();
  const auto mid = samples_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(samples_.begin(), mid, samples_.end());
  const double gain = *mid;
  // Explained: after the gain, the sample would not be foreground (below the noise floor).
  const double floor = params_.threshold_policy == ThresholdPolicy::kFixed ? params_.fixed_threshold : params_.otsu_floor;
  std::size_t explained = 0;
  for_each_gain_sample(work, background_, guard_, [&](float f, float b) {
    explained += std::abs(static_cast<double>(f) - gain * static_cast<double>(b)) < floor ? 1U : 0U;
  });
  agreement = static_cast<double>(explained) / static_cast<double>(n);
  return gain;
}

void VisionPipeline::update_background(const cv::Mat& work) {
  // Selective update: only where nothing was detected (guard_ = detections grown by guard_px).
  cv::bitwise_not(guard_, learn_);
  cv::accumulateWeighted(work, bgf_, update_weight_, learn_);
  bgf_.convertTo(background_, CV_8U);
}

bool VisionPipeline::to_world(const core::PixelRect& r, core::Obstacle& o) const noexcept {
  // Outer corners of the rectangle's pixels (pixel centres are at integer coordinates).
  const double x0 = r.x - 0.5;
  const double y0 = r.y - 0.5;
  const double x1 = r.x + r.w - 0.5;
  const double y1 = r.y + r.h - 0.5;
  const std::array<Eigen::Vector2d, 4> corners{Eigen::Vector2d{x0, y0}, Eigen::Vector2d{x1, y0},
                                               Eigen::Vector2d{x0, y1}, Eigen::Vector2d{x1, y1}};
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = min_x;
  double max_x = -min_x;
  double max_y = -min_x;
  int hits = 0;
  for (const auto& c : corners) {
    const auto hit = camera_.pixel_to_plane(c, params_.plane_z_m);
    if (!hit || !core::is_finite(hit->point_m)) {
      continue;
    }
    ++hits;
    min_x = std::min(min_x, hit->point_m.x);
    max_x = std::max(max_x, hit->point_m.x);
    min_y = std::min(min_y, hit->point_m.y);
    max_y = std::max(max_y, hit->point_m.y);
  }
  if (hits < 2) {
    return false;
  }
  o.center_m = {(min_x + max_x) / 2.0, (min_y + max_y) / 2.0, params_.plane_z_m};
  o.length_m = max_x - min_x;
  o.width_m = max_y - min_y;
  return hits == 4;
}

ProcessResult VisionPipeline::process(const cv::Mat& image, std::int64_t stamp_ns, core::ObstacleFrame& out) {
  ProcessResult res;
  out = core::ObstacleFrame{};
  out.seq = ++seq_;
  out.stamp_ns = stamp_ns;
  last_valid_ = false;

  const bool type_ok = image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3);
  if (image.empty() || !type_ok || image.cols != in_w_ || image.rows != in_h_ || in_w_ == 0) {
    res.empty = image.empty();
    out.flags = core::kObstacleFrameBad | (learning() ? core::kObstacleLearning : 0U);
    res.flags = out.flags;
    res.identical_run = identical_run_;
    return res;
  }

  // Grey, then the pyramid; the last level lands in the current working buffer.
  const int prev = cur_;
  cur_ ^= 1;
  cv::Mat& work = work_[static_cast<std::size_t>(cur_)];
  const cv::Mat* src = &image;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey_, cv::COLOR_BGR2GRAY);
    src = &grey_;
  }
  if (params_.pyramid_levels == 0) {
    src->copyTo(work);
  } else {
    for (int l = 0; l < params_.pyramid_levels; ++l) {
      cv::Mat& dst = l + 1 == params_.pyramid_levels ? work : pyr_[static_cast<std::size_t>(l)];
      cv::pyrDown(*src, dst, dst.size());
      src = &dst;
    }
  }

  // Frozen: a live camera's noise makes consecutive frames differ; identical content means a
  // stuck grabber or a replayed buffer (SPEC §8).
  const std::size_t bytes = work.total() * work.elemSize();
  const bool identical = have_prev_ && std::memcmp(work.data, work_[static_cast<std::size_t>(prev)].data, bytes) == 0;
  identical_run_ = identical ? identical_run_ + 1 : 0;
  have_prev_ = true;
  res.identical_run = identical_run_;
  if (identical) {
    out.flags |= core::kObstacleFrozen;
  }

  if (learning()) {
    // Eq. 4 over the first N good, distinct frames after `skip`, taking every stride-th.
    if (!identical) {
      const std::uint64_t k = good_seen_++;
      if (k >= params_.background_skip && (k - params_.background_skip) % params_.background_stride == 0) {
        cv::accumulate(work, acc_);
        ++learned_;
        if (!learning()) {
          acc_.convertTo(bgf_, CV_32F, 1.0 / params_.background_frames);
          bgf_.convertTo(background_, CV_8U);
        }
      }
    }
    out.flags |= core::kObstacleLearning;
    res.flags = out.flags;
    return res;
  }

  // Global lighting (README "Background upkeep and lighting"): a change of the whole scene's
  // brightness is measured as one gain against the background and applied to all of it, pixels
  // under objects included, so objects in view stay detected; a change no gain explains makes
  // the frame blind (kObstacleLearning: the supervisor stops), never "no obstacles".
  bool unknown = false;
  if (!identical && params_.lighting_compensate) {
    double agreement = 1.0;
    const double g = estimate_gain(work, agreement);
    if (agreement < params_.lighting_agreement) {
      unknown = true;
    } else if (std::abs(g - 1.0) > kGainDeadband) {
      bgf_.convertTo(bgf_, CV_32F, g);
      bgf_.convertTo(background_, CV_8U);
      ++gain_corrections_;
      res.gain = g;
    }
  }
  cv::absdiff(work, background_, diff_);
  out.threshold = choose_threshold_and_apply();
  const double share = static_cast<double>(cv::countNonZero(mask_)) / static_cast<double>(mask_.total());
  unknown = unknown || share > params_.lighting_global_fraction;
  // An untrusted frame leaves the guard as it was (the last trusted detections).
  const bool keep_up = !identical && !unknown && (params_.background_update_rate > 0.0 || params_.lighting_compensate) &&
                       ++upkeep_phase_ % kUpdateEvery == 0;
  if (keep_up) {
    cv::dilate(mask_, guard_, guard_kernel_);  // raw detections, grown: never learned, no gain samples
  }
  if (params_.morph_iterations > 0) {
    cv::erode(mask_, morph_tmp_, kernel_, cv::Point(-1, -1), params_.morph_iterations);
    cv::dilate(morph_tmp_, mask_, kernel_, cv::Point(-1, -1), params_.morph_iterations);
  }
  cv::findContours(mask_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  last_valid_ = true;

  // Keep the kMaxObstacles largest blobs above the minimum area (insertion into a sorted
  // fixed array); count the rest as dropped.
  const double area_scale = static_cast<double>(scale_) * scale_;
  std::uint32_t kept = 0;
  for (const auto& c : contours_) {
    const double area = cv::contourArea(c) * area_scale;
    if (area < params_.min_area_px) {
      continue;  // interference (SPEC §3.6)
    }
    const cv::Rect br = cv::boundingRect(c);
    core::Obstacle o{};
    o.area_px = sat_i32(area);
    const int x = br.x * scale_;
    const int y = br.y * scale_;
    o.px = {x, y, std::min(br.width * scale_, in_w_ - x), std::min(br.height * scale_, in_h_ - y)};
    if (kept == core::kMaxObstacles && o.area_px <= out.obstacles[kept - 1].area_px) {
      ++out.dropped;
      continue;
    }
    if (!to_world(o.px, o)) {
      res.world_failed = true;
    }
    std::uint32_t pos = kept < core::kMaxObstacles ? kept : kept - 1;
    if (kept == core::kMaxObstacles) {
      ++out.dropped;  // the smallest kept one falls out
    } else {
      ++kept;
    }
    while (pos > 0 && out.obstacles[pos - 1].area_px < o.area_px) {
      out.obstacles[pos] = out.obstacles[pos - 1];
      --pos;
    }
    out.obstacles[pos] = o;
  }
  out.count = kept;
  if (unknown) {
    out.flags |= core::kObstacleLearning;  // blind: the blobs are reported, the frame is not trusted
    res.lighting_unknown = true;
    ++lighting_unknown_frames_;
  } else if (keep_up && params_.background_update_rate > 0.0) {
    update_background(work);
  }
  if (out.dropped > 0) {
    out.flags |= core::kObstacleTruncated;
  }
  if (res.world_failed) {
    out.flags |= core::kObstacleFrameBad;  // a blob we cannot place must not vanish silently
  }
  res.flags = out.flags;
  return res;
}

void VisionPipeline::final_mask(cv::Mat& out) {
  out.create(in_h_, in_w_, CV_8UC1);
  if (!last_valid_) {
    out.setTo(0);
    return;
  }
  mask_.copyTo(final_tmp_);
  const double area_scale = static_cast<double>(scale_) * scale_;
  for (std::size_t i = 0; i < contours_.size(); ++i) {
    if (cv::contourArea(contours_[i]) * area_scale < params_.min_area_px) {
      cv::drawContours(final_tmp_, contours_, static_cast<int>(i), cv::Scalar(0), cv::FILLED);
    }
  }
  if (scale_ == 1) {
    final_tmp_.copyTo(out);
    return;
  }
  cv::resize(final_tmp_, out, out.size(), 0.0, 0.0, cv::INTER_LINEAR);
  cv::threshold(out, out, 127.0, 255.0, cv::THRESH_BINARY);
}

}  // namespace cellguard::camera
