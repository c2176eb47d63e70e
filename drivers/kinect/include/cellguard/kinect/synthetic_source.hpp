#pragma once
// Synthetic depth frames (cellguard::kinect_sim, the simulator's half of the Kinect): a
// SceneProvider says what the cell looks like at a time, the DepthRenderer turns it into a
// Kinect-like raw 11-bit frame. The HIL rig drives scenes through it (in-process, or rendered
// into shared memory for a separate controller process). make_cell_depth_source() adds
// `kinect.source.kind: synthetic` to make_depth_source(). Linked by what uses the simulator
// (the apps, the HIL rig, tests), never by the production Kinect library.
#include <memory>
#include <string>

#include <cstdint>
#include <mutex>

#include "cellguard/kinect/depth_renderer.hpp"
#include "cellguard/kinect/depth_source.hpp"
#include "cellguard/kinect/params.hpp"
#include "cellguard/sim/scene.hpp"

namespace cellguard::kinect {

/// What the synthetic source renders. Called from the source's (driver) thread.
class SceneProvider {
 public:
  SceneProvider() = default;
  SceneProvider(const SceneProvider&) = delete;
  SceneProvider& operator=(const SceneProvider&) = delete;
  virtual ~SceneProvider() = default;
  /// Fills out with the scene at stamp_ns (CLOCK_MONOTONIC). false = no more scenes (the
  /// source then reports the end of the stream).
  virtual bool scene_at(std::int64_t stamp_ns, sim::Scene& out) = 0;
};

/// The latest scene set by another thread (set() copies under a mutex; never the loop thread).
class LatestSceneProvider final : public SceneProvider {
 public:
  void set(const sim::Scene& s) {
    const std::lock_guard<std::mutex> lock(m_);
    scene_ = s;
  }
  /// Makes scene_at() return false from now on (end of the run).
  void finish() {
    const std::lock_guard<std::mutex> lock(m_);
    finished_ = true;
  }
  bool scene_at(std::int64_t /*stamp_ns*/, sim::Scene& out) override {
    const std::lock_guard<std::mutex> lock(m_);
    if (finished_) {
      return false;
    }
    out = scene_;
    return true;
  }

 private:
  std::mutex m_;
  sim::Scene scene_{};  // until the first set(): the empty cell (floor only)
  bool finished_{false};
};

class SyntheticDepthSource final : public DepthSource {
 public:
  /// realtime: frames come at kinect.synthetic.period_ms on CLOCK_MONOTONIC (the HIL);
  /// otherwise as fast as read() is called, stamped period apart from start_ns (tests).
  SyntheticDepthSource(const KinectParams& p, SceneProvider& provider, bool realtime = true,
                       std::int64_t start_ns = 0)
      : p_(p), provider_(provider), realtime_(realtime), start_ns_(start_ns) {}

  /// Initialises the renderer (validates the parameters). Not real-time.
  [[nodiscard]] bool open() override;
  /// Next frame: waits for its time (realtime) up to timeout_ns, renders it. kEnd when the
  /// provider has no more scenes.
  [[nodiscard]] ReadStatus read(DepthFrame& out, std::int64_t timeout_ns) override;
  void close() override { open_ = false; }
  [[nodiscard]] bool live() const noexcept override { return true; }
  [[nodiscard]] const char* name() const noexcept override { return "synthetic"; }

 private:
  KinectParams p_;
  SceneProvider& provider_;
  bool realtime_;
  std::int64_t start_ns_;
  DepthRenderer renderer_{};
  sim::Scene scene_{};
  std::int64_t next_ns_{0};
  std::uint64_t seq_{0};
  bool open_{false};
};

/// The cell's depth source from kinect.source.kind: synthetic renders provider's scenes in real
/// time; any other kind is make_depth_source(p). nullptr with a reason when there is none.
std::unique_ptr<DepthSource> make_cell_depth_source(const KinectParams& p, SceneProvider& provider,
                                                    std::string& error);

}  // namespace cellguard::kinect
