// cellguard-bench-vision: the global-vision pipeline (drivers/camera) on a 1280x960 frame, side
// by side with the bare chain of OpenCV calls it is built on (pyrDown, absdiff, threshold with
// Otsu, erode, dilate, findContours), in the same binary and on the same frames; the whole
// driver step (grab from memory + pipeline + sink + status); heap allocations per frame
// counted with a global operator new; and the synthetic renderer (drivers/sim) at 1280x960.
// OpenCV runs single-threaded (cv::setNumThreads(1)), as the camera driver thread does on the
// 2-core controller. Targets (issue 4): pipeline <= 1.3x the bare chain and <= 1 ms median.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cellguard/camera/calibration.hpp"
#include "cellguard/camera/camera_driver.hpp"
#include "cellguard/camera/vision_pipeline.hpp"
#include "cellguard/driver_common/shm_frames.hpp"
#include "cellguard/sim/camera_renderer.hpp"
#include "bench/callgrind_mode.hpp"

// ------------------------------------------------------------------ allocation counter
// Heap operations are counted by rt's allocation guard (rt/alloc_guard.hpp): it replaces the
// global operator new family *and* interposes malloc & co., which matters here because OpenCV
// allocates through cv::fastMalloc (malloc), which a bare operator-new counter would not see.
// Counts are per thread; OpenCV runs single-threaded here, so the benchmark thread sees all.
#include "cellguard/rt/alloc_guard.hpp"

namespace {
std::uint64_t allocs_now() { return cellguard::rt::alloc::this_thread().allocations; }
}  // namespace

using namespace cellguard;

namespace {

constexpr int kW = 1280;
constexpr int kH = 960;
constexpr int kFrames = 4;  // distinct noisy frames cycled through (none identical: no frozen flag)

core::CameraModel bench_camera() {
  const auto c = camera::default_calibration(kW, kH);
  core::CameraModel m;
  if (!m.init(c.intrinsics, c.camera_from_world).ok()) {
    std::abort();
  }
  return m;
}

// A person (head, shoulders, arms as capsules), a crate and an umbrella-like cylinder.
sim::Scene cell_scene(const core::CameraModel& cam, double t) {
  sim::Scene s;
  s.floor_colour = sim::grey(90);
  const auto c = cam.center_world();
  const double px = c.x() + 0.2 + 0.1 * t;
  const double py = c.y() - 0.1;
  s.add(sim::Sphere{{px, py, 1.55}, 0.11, sim::grey(60)});
  s.add(sim::Capsule{{px, py - 0.2, 1.35}, {px, py + 0.2, 1.35}, 0.09, sim::grey(170)});
  s.add(sim::Capsule{{px, py + 0.2, 1.35}, {px - 0.3, py + 0.35, 1.1}, 0.05, sim::grey(170)});
  s.add(sim::Capsule{{px - 0.3, py + 0.35, 1.1}, {px - 0.55, py + 0.3, 1.0}, 0.045, sim::grey(180)});
  s.add(sim::Sphere{{px - 0.6, py + 0.3, 1.0}, 0.05, sim::grey(200)});
  s.add(sim::Box{{c.x() - 0.6, c.y() + 0.2, 0.0}, {c.x() - 0.3, c.y() + 0.5, 0.4}, sim::grey(140)});
  s.add(sim::Cylinder{{c.x() + 0.5, c.y() + 0.4, 0.0}, 0.12, 0.9, sim::grey(230)});
  return s;
}

struct Fixture {
  core::CameraModel cam{bench_camera()};
  camera::CameraParams params{};
  std::vector<cv::Mat> frames;
  cv::Mat background_half;
  Fixture() {
    cv::setNumThreads(1);
    // CELLGUARD_BENCH_CAMERA_LEARNED_ONCE=1: the pipeline as before issue 15 (no gain, no
    // selective update, no Otsu ceiling), for the upkeep's cost side by side with the same binary.
    if (std::getenv("CELLGUARD_BENCH_CAMERA_LEARNED_ONCE") != nullptr) {
      params.background_update_rate = 0.0;
      params.lighting_compensate = false;
      params.lighting_global_fraction = 1.0;
      params.otsu_ceiling = 254.0;
    }
    sim::CameraRenderer r;
    sim::CameraRenderOptions ro;
    ro.noise_sigma = 2.0;
    if (!r.init(cam, ro).ok()) {
      std::abort();
    }
    sim::Scene empty;
    empty.floor_colour = sim::grey(90);
    cv::Mat img;
    cv::Mat acc(kH / 2, kW / 2, CV_32F, cv::Scalar(0));
    cv::Mat half;
    for (std::uint32_t i = 0; i < params.background_frames; ++i) {
      r.render(empty, img);
      cv::pyrDown(img, half);
      cv::accumulate(half, acc);
      bg_frames.push_back(img.clone());
    }
    acc.convertTo(background_half, CV_8U, 1.0 / params.background_frames);
    for (int i = 0; i < kFrames; ++i) {
      r.render(cell_scene(cam, i * 0.1), img);
      frames.push_back(img.clone());
    }
  }
  std::vector<cv::Mat> bg_frames;
};

Fixture& fx() {
  static Fixture f;
  return f;
}

// The bare chain, with its buffers reused across calls (as a careful hand-written loop would).
struct BareChain {
  cv::Mat half;
  cv::Mat diff;
  cv::Mat mask;
  cv::Mat tmp;
  cv::Mat kernel{cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3))};
  std::vector<std::vector<cv::Point>> contours;
  std::size_t run(const cv::Mat& frame, const cv::Mat& bg) {
    cv::pyrDown(frame, half);
    cv::absdiff(half, bg, diff);
    cv::threshold(diff, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::erode(mask, tmp, kernel);
    cv::dilate(tmp, mask, kernel);
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    return contours.size();
  }
};

void learn(camera::VisionPipeline& pipe) {
  core::ObstacleFrame out{};
  for (const auto& f : fx().bg_frames) {
    pipe.process(f, 0, out);
  }
}

void BM_BareOpenCvChain(benchmark::State& state) {
  auto& f = fx();
  BareChain chain;
  std::size_t i = 0;
  chain.run(f.frames[0], f.background_half);  // warm buffers
  const std::uint64_t a0 = allocs_now();
  for (auto _ : state) {
    benchmark::DoNotOptimize(chain.run(f.frames[i++ % kFrames], f.background_half));
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs_now() - a0) / static_cast<double>(state.iterations());
}

void BM_VisionPipeline(benchmark::State& state) {
  auto& f = fx();
  camera::VisionPipeline pipe;
  if (!pipe.init(f.params, f.cam).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  learn(pipe);
  core::ObstacleFrame out{};
  std::size_t i = 0;
  pipe.process(f.frames[i++ % kFrames], 1, out);
  const std::uint64_t a0 = allocs_now();
  for (auto _ : state) {
    ++i;
    pipe.process(f.frames[i % kFrames], static_cast<std::int64_t>(i), out);
    benchmark::DoNotOptimize(out.count);
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs_now() - a0) / static_cast<double>(state.iterations());
  state.counters["obstacles"] = out.count;
}

// In-memory source so the driver step is measured without disk or device I/O.
class MemorySource final : public camera::FrameSource {
 public:
  explicit MemorySource(const std::vector<cv::Mat>& frames) : frames_(frames) {}
  bool open() override { return true; }
  void close() override {}
  camera::GrabStatus grab(camera::Frame& out) override {
    out.image = frames_[i_ % frames_.size()];  // header copy, no pixel copy (like a grabber's buffer)
    out.index = ++i_;
    out.stamp_ns = static_cast<std::int64_t>(i_) * 33'333'333;
    return camera::GrabStatus::kFrame;
  }
  [[nodiscard]] bool live() const override { return true; }
  [[nodiscard]] const std::string& describe() const override { return name_; }

 private:
  const std::vector<cv::Mat>& frames_;
  std::size_t i_{0};
  std::string name_{"memory"};
};

struct CountSink final : driver_common::RecordSink<core::ObstacleFrame> {
  std::uint64_t n{0};
  bool try_push(const core::ObstacleFrame&) noexcept override {
    ++n;
    return true;
  }
};

void BM_CameraDriverStep(benchmark::State& state) {
  auto& f = fx();
  std::vector<cv::Mat> all = f.bg_frames;
  CountSink sink;
  driver_common::DriverStatus status;
  camera::CameraDriver driver;
  if (!driver.init(f.params, f.cam, std::make_unique<MemorySource>(f.frames), sink, status).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  learn(driver.pipeline());
  driver.step();  // open
  driver.step();  // first frame
  const std::uint64_t a0 = allocs_now();
  for (auto _ : state) {
    benchmark::DoNotOptimize(driver.step());
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs_now() - a0) / static_cast<double>(state.iterations());
  if (status.health() != driver_common::DriverHealth::kOk) {
    state.SkipWithError("driver not healthy");
  }
}

void BM_SimRender1280x960(benchmark::State& state) {
  auto& f = fx();
  sim::CameraRenderer r;
  sim::CameraRenderOptions ro;
  ro.noise_sigma = state.range(0) != 0 ? 2.0 : 0.0;
  if (!r.init(f.cam, ro).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  cv::Mat img;
  double t = 0;
  r.render(cell_scene(f.cam, t), img);
  const std::uint64_t a0 = allocs_now();
  for (auto _ : state) {
    const auto scene = cell_scene(f.cam, t += 0.01);
    benchmark::DoNotOptimize(r.render(scene, img));
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs_now() - a0) / static_cast<double>(state.iterations());
}

void BM_ShmWriteRead1280x960(benchmark::State& state) {
  auto& f = fx();
  const std::string name = "cgbench_vision_" + std::to_string(::getpid());
  driver_common::ShmFrameWriter w;
  driver_common::ShmFrameReader rd;
  if (w.create(name.c_str(), 4, kW * kH) != driver_common::ShmError::kOk ||
      rd.open(name.c_str()) != driver_common::ShmError::kOk) {
    state.SkipWithError("shm");
    return;
  }
  std::vector<unsigned char> dst(kW * kH);
  driver_common::FrameInfo info{};
  std::uint64_t last = 0;
  const std::uint64_t a0 = allocs_now();
  for (auto _ : state) {
    (void)w.write({kW, kH, driver_common::PixelFormat::kGray8, 0, 0}, f.frames[0].data, f.frames[0].total());
    (void)rd.read_latest(last, dst.data(), dst.size(), info);
    last = info.seq;
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs_now() - a0) / static_cast<double>(state.iterations());
}

BENCHMARK(BM_BareOpenCvChain)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_VisionPipeline)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_CameraDriverStep)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_SimRender1280x960)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ShmWriteRead1280x960)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

// Out-of-line wrappers so callgrind attributes each side's instructions to one symbol.
[[gnu::noinline]] std::size_t timed_bare_chain(BareChain& chain, const cv::Mat& frame, const cv::Mat& bg) {
  return chain.run(frame, bg);
}
[[gnu::noinline]] void timed_pipeline(camera::VisionPipeline& pipe, const cv::Mat& frame, std::int64_t t,
                                      core::ObstacleFrame& out) {
  pipe.process(frame, t, out);
}

// Interleaved side-by-side: alternating one bare-chain frame and one pipeline frame, so both
// see the same machine state (this VM's noise hits both alike); prints medians and the ratio.
void side_by_side(int frames) {
  auto& f = fx();
  camera::VisionPipeline pipe;
  if (!pipe.init(f.params, f.cam).ok()) {
    return;
  }
  learn(pipe);
  BareChain chain;
  core::ObstacleFrame out{};
  const int kN = frames;
  std::vector<double> bare;
  std::vector<double> ours;
  bare.reserve(static_cast<std::size_t>(kN));
  ours.reserve(static_cast<std::size_t>(kN));
  using clk = std::chrono::steady_clock;
  for (int i = 0; i < kN + 20; ++i) {
    const cv::Mat& frame = f.frames[static_cast<std::size_t>(i) % kFrames];
    const auto t0 = clk::now();
    benchmark::DoNotOptimize(timed_bare_chain(chain, frame, f.background_half));
    const auto t1 = clk::now();
    timed_pipeline(pipe, frame, i, out);
    const auto t2 = clk::now();
    if (i >= 20) {  // warm-up
      bare.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      ours.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double mb = median(bare);
  const double mo = median(ours);
  std::printf("\nheap counting: %s (%s)\n", cellguard::rt::alloc::mechanism(),
              cellguard::rt::alloc::active() ? "active" : "INACTIVE: allocs_per_frame are not measured");
  std::printf("side by side, 1280x960 grey, %d interleaved frames, OpenCV threads: %d\n", kN, cv::getNumThreads());
  std::printf("  bare OpenCV chain  median %8.1f us\n", mb);
  std::printf("  cellguard pipeline median %8.1f us   ratio %.2f (target <= 1.30), %s 1 ms target\n", mo, mo / mb,
              mo <= 1000.0 ? "within" : "OVER");
  std::printf("  obstacles in the last frame: %u (threshold %.0f)\n", out.count, out.threshold);
}

}  // namespace

// CELLGUARD_BENCH_SIDE_BY_SIDE_ONLY=N: only the interleaved harness, N frames. For
// instruction counts that do not depend on this VM's load:
//   CELLGUARD_BENCH_SIDE_BY_SIDE_ONLY=50 valgrind --tool=callgrind cellguard-bench-vision
//   callgrind_annotate --inclusive=yes callgrind.out.* | grep -E 'BareChain::run|VisionPipeline::process'
int main(int argc, char** argv) {
  // Instruction budget of one camera frame (toolchain/budgets.yaml, symbol timed_pipeline): the
  // pipeline on the 4 rendered cell frames in turn, background learnt, one warm-up frame.
  if (const long n = cellguard::bench::callgrind_units(argc, argv); n > 0) {
    auto& f = fx();
    camera::VisionPipeline pipe;
    if (!pipe.init(f.params, f.cam).ok()) return 1;
    learn(pipe);
    core::ObstacleFrame out{};
    timed_pipeline(pipe, f.frames[0], 1, out);
    cellguard::bench::callgrind_start();
    for (long i = 0; i < n; ++i) {
      timed_pipeline(pipe, f.frames[static_cast<std::size_t>(i) % kFrames], i + 2, out);
    }
    cellguard::bench::callgrind_stop();
    std::printf("ran %ld camera frames (1280x960, %u obstacles in the last)\n", n, out.count);
    return 0;
  }
  if (const char* only = std::getenv("CELLGUARD_BENCH_SIDE_BY_SIDE_ONLY")) {
    fx();
    side_by_side(std::max(1, std::atoi(only)));
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  fx();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  side_by_side(400);
  return 0;
}
