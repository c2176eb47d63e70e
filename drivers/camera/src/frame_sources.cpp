#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <sys/stat.h>

#include <cctype>
#include <cmath>
#include <utility>
#include <vector>

#include "cellguard/camera/frame_source.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/driver_common/shm_frames.hpp"

namespace cellguard::camera {

namespace {

using rt::monotonic_now_ns;

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }
bool all_digits(const std::string& s) {
  if (s.empty() || s.size() > 4) {
    return false;
  }
  for (char c : s) {
    if (std::isdigit(static_cast<unsigned char>(c)) == 0) {
      return false;
    }
  }
  return true;
}
bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// ------------------------------------------------------------------------- VideoCapture

class VideoCaptureSource final : public FrameSource {
 public:
  enum class Kind : std::uint8_t { kDevice, kGStreamer, kFile };
  VideoCaptureSource(Kind kind, std::string target, const SourceOptions& opt)
      : kind_(kind), target_(std::move(target)), opt_(opt) {
    const char* prefix = kind == Kind::kDevice ? "v4l2:" : kind == Kind::kGStreamer ? "gst:" : "file:";
    describe_ = prefix + target_;
  }

  bool open() override {
    close();
    clear_error();
    bool ok = false;
    try {
      switch (kind_) {
        case Kind::kDevice:
          ok = all_digits(target_) ? cap_.open(std::stoi(target_), cv::CAP_V4L2) : cap_.open(target_, cv::CAP_V4L2);
          break;
        case Kind::kGStreamer:
          ok = cap_.open(target_, cv::CAP_GSTREAMER);
          break;
        case Kind::kFile:
          if (!file_exists(target_)) {
            set_error("no such file");
            return false;
          }
          ok = cap_.open(target_, cv::CAP_FFMPEG);  // no probing of camera backends for a file
          break;
      }
    } catch (const cv::Exception& e) {
      set_error("OpenCV: %s", e.what());
      return false;
    }
    if (!ok || !cap_.isOpened()) {
      set_error("%s", kind_ == Kind::kFile ? "cannot open or decode the video file" : "cannot open the device");
      return false;
    }
    read_count_ = 0;
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    fps_ = std::isfinite(fps) && fps > 0.0 ? fps : opt_.recording_fps;
    return true;
  }

  void close() override {
    if (cap_.isOpened()) {
      cap_.release();
    }
  }

  GrabStatus grab(Frame& out) override {
    if (!cap_.isOpened()) {
      set_error("not open");
      return GrabStatus::kError;
    }
    bool ok = false;
    try {
      ok = cap_.read(out.image);
    } catch (const cv::Exception& e) {
      set_error("OpenCV: %s", e.what());
      ok = false;
    }
    if (!ok) {
      if (kind_ == Kind::kFile && read_count_ > 0) {
        return GrabStatus::kEnd;
      }
      if (error()[0] == '\0') {
        set_error("%s", kind_ == Kind::kFile ? "no decodable frame in the video file" : "read failed (device lost?)");
      }
      return GrabStatus::kError;
    }
    ++read_count_;
    out.index = read_count_;
    if (kind_ == Kind::kFile) {
      out.stamp_ns = recording_stamp_ns(read_count_ - 1, fps_);
    } else {
      out.stamp_ns = monotonic_now_ns() - opt_.capture_latency_ns;
    }
    return GrabStatus::kFrame;
  }

  [[nodiscard]] bool live() const override { return kind_ != Kind::kFile; }
  [[nodiscard]] const std::string& describe() const override { return describe_; }

 private:
  Kind kind_;
  std::string target_;
  SourceOptions opt_;
  std::string describe_;
  cv::VideoCapture cap_;
  std::uint64_t read_count_{0};
  double fps_{30.0};
};

// ------------------------------------------------------------------------- image sequence

// A printf-like pattern split into its parts; built by hand so a user's pattern is never a
// format string.
struct Pattern {
  std::string prefix;
  std::string suffix;
  int width{0};
  bool zero_pad{false};

  [[nodiscard]] std::string name(std::uint64_t n) const {
    std::string digits = std::to_string(n);
    if (static_cast<int>(digits.size()) < width) {
      digits.insert(0, static_cast<std::size_t>(width) - digits.size(), zero_pad ? '0' : ' ');
    }
    return prefix + digits + suffix;
  }
};

bool parse_pattern(const std::string& p, Pattern& out, std::string& error) {
  int conversions = 0;
  std::string* part = &out.prefix;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') {
      part->push_back(p[i]);
      continue;
    }
    if (i + 1 < p.size() && p[i + 1] == '%') {
      part->push_back('%');
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    bool zero = false;
    if (j < p.size() && p[j] == '0') {
      zero = true;
      ++j;
    }
    int width = 0;
    std::size_t digits = 0;
    while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j])) != 0 && digits < 2) {
      width = width * 10 + (p[j] - '0');
      ++j;
      ++digits;
    }
    if (j >= p.size() || (p[j] != 'd' && p[j] != 'u')) {
      error = "image pattern: only %d, %0Nd or %Nd (N <= 99) and %% are allowed";
      return false;
    }
    ++conversions;
    out.width = width;
    out.zero_pad = zero;
    part = &out.suffix;
    i = j;
  }
  if (conversions != 1) {
    error = "image pattern must contain exactly one number conversion such as %06d";
    return false;
  }
  return true;
}

class ImageSequenceSource final : public FrameSource {
 public:
  ImageSequenceSource(std::string pattern, Pattern parsed, const SourceOptions& opt)
      : pattern_(std::move(pattern)), parsed_(std::move(parsed)), opt_(opt), describe_("images:" + pattern_) {}

  bool open() override {
    clear_error();
    for (std::uint64_t n = 0; n <= opt_.first_index_search; ++n) {
      if (file_exists(parsed_.name(n))) {
        first_ = n;
        next_ = n;
        return true;
      }
    }
    set_error("image pattern matches no file (numbers 0..%llu tried)", static_cast<unsigned long long>(opt_.first_index_search));
    return false;
  }
  void close() override {}

  GrabStatus grab(Frame& out) override {
    const std::string name = parsed_.name(next_);
    if (!file_exists(name)) {
      return GrabStatus::kEnd;
    }
    try {
      out.image = cv::imread(name, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      out.image.release();
    }
    if (!out.image.empty() && out.image.channels() == 4) {
      out.image.release();  // alpha images are not camera frames; flag bad
    }
    if (out.image.empty()) {
      set_error("unreadable image '%s'", name.c_str());
    }
    out.index = next_;
    out.stamp_ns = recording_stamp_ns(next_ - first_, opt_.recording_fps);
    ++next_;
    return GrabStatus::kFrame;
  }

  [[nodiscard]] bool live() const override { return false; }
  [[nodiscard]] const std::string& describe() const override { return describe_; }

 private:
  std::string pattern_;
  Pattern parsed_;
  SourceOptions opt_;
  std::string describe_;
  std::uint64_t first_{0};
  std::uint64_t next_{0};
};

// ------------------------------------------------------------------------- shared memory

class ShmSource final : public FrameSource {
 public:
  ShmSource(std::string name, const SourceOptions& opt) : name_(std::move(name)), opt_(opt), describe_("shm:" + name_) {}

  bool open() override {
    clear_error();
    const auto e = reader_.open(name_.c_str());
    if (e != driver_common::ShmError::kOk) {
      set_error("%s", driver_common::to_string(e));
      return false;
    }
    buffer_.assign(reader_.max_frame_bytes(), 0);  // at (re)open only
    last_seq_ = 0;
    return true;
  }
  void close() override { reader_.close(); }

  GrabStatus grab(Frame& out) override {
    if (!reader_.is_open()) {
      set_error("not open");
      return GrabStatus::kError;
    }
    const std::int64_t deadline = monotonic_now_ns() + opt_.poll_timeout_ns;
    for (;;) {
      driver_common::FrameInfo info{};
      const auto e = reader_.read_latest(last_seq_, buffer_.data(), buffer_.size(), info);
      if (e == driver_common::ShmError::kOk) {
        last_seq_ = info.seq;
        out.index = info.seq;
        out.stamp_ns = info.stamp_ns;
        const int w = static_cast<int>(info.width);
        const int h = static_cast<int>(info.height);
        if (info.format == driver_common::PixelFormat::kGray8) {
          out.image = cv::Mat(h, w, CV_8UC1, buffer_.data());
        } else if (info.format == driver_common::PixelFormat::kBgr8) {
          out.image = cv::Mat(h, w, CV_8UC3, buffer_.data());
        } else {
          set_error("depth frame on a camera segment");
          out.image.release();
        }
        return GrabStatus::kFrame;
      }
      if (e == driver_common::ShmError::kBadHeader || e == driver_common::ShmError::kBufferTooSmall) {
        set_error("%s", driver_common::to_string(e));
        last_seq_ = reader_.latest_seq();  // do not re-read the same bad frame
        out.index = last_seq_;
        out.stamp_ns = monotonic_now_ns();
        out.image.release();
        return GrabStatus::kFrame;  // a bad frame: the pipeline flags it, the driver counts it
      }
      if (monotonic_now_ns() >= deadline) {
        return GrabStatus::kNoFrame;
      }
      rt::sleep_until_ns(monotonic_now_ns() + 1'000'000);
    }
  }

  [[nodiscard]] bool live() const override { return true; }
  [[nodiscard]] const std::string& describe() const override { return describe_; }

 private:
  std::string name_;
  SourceOptions opt_;
  std::string describe_;
  driver_common::ShmFrameReader reader_;
  std::vector<unsigned char> buffer_;
  std::uint64_t last_seq_{0};
};

}  // namespace

std::unique_ptr<FrameSource> make_image_sequence_source(const std::string& pattern, const SourceOptions& options,
                                                        std::string& error) {
  Pattern parsed;
  if (!parse_pattern(pattern, parsed, error)) {
    return nullptr;
  }
  return std::make_unique<ImageSequenceSource>(pattern, std::move(parsed), options);
}

std::unique_ptr<FrameSource> make_frame_source(const std::string& spec, const SourceOptions& options,
                                               std::string& error) {
  using Kind = VideoCaptureSource::Kind;
  if (spec.empty()) {
    error = "empty source";
    return nullptr;
  }
  if (starts_with(spec, "shm:")) {
    const std::string name = spec.substr(4);
    if (name.empty() || name.size() > 200) {
      error = "shm: needs a segment name of 1..200 characters";
      return nullptr;
    }
    return std::make_unique<ShmSource>(name, options);
  }
  if (starts_with(spec, "v4l2:")) {
    return std::make_unique<VideoCaptureSource>(Kind::kDevice, spec.substr(5), options);
  }
  if (all_digits(spec) || starts_with(spec, "/dev/video")) {
    return std::make_unique<VideoCaptureSource>(Kind::kDevice, spec, options);
  }
  if (starts_with(spec, "gst:")) {
    return std::make_unique<VideoCaptureSource>(Kind::kGStreamer, spec.substr(4), options);
  }
  if (spec.find(" ! ") != std::string::npos) {
    return std::make_unique<VideoCaptureSource>(Kind::kGStreamer, spec, options);
  }
  if (starts_with(spec, "file:")) {
    return std::make_unique<VideoCaptureSource>(Kind::kFile, spec.substr(5), options);
  }
  if (spec.find('%') != std::string::npos) {
    return make_image_sequence_source(spec, options, error);
  }
  return std::make_unique<VideoCaptureSource>(Kind::kFile, spec, options);
}


}  // namespace cellguard::camera
