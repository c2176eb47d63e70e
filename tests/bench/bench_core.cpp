// cellguard-bench-core: cost of one supervisor step with the full input (16 obstacles, 2 persons
// of 15 joints) and of the Kalman update of all their joints. Target on the dev VM: <= 10 us
// mean per full step. `--callgrind-steps N` runs N full steps outside the benchmark framework
// for `valgrind --tool=callgrind` (see tests/bench/callgrind_core.sh): repeatable instruction
// counts, unlike the wall-clock figures on a shared VM. `--callgrind-plan N --scene S` runs N
// re-plans (core::plan_path) of scene S (enclosed | maze) for the planner's worst case
// (tests/bench/callgrind_planner.sh).
#include <benchmark/benchmark.h>

#include "cellguard/core/planner.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core_scene.hpp"

namespace {

using namespace cgbench;

/// A supervisor that has been running: active, persons tracked, every strategy evaluated.
struct Warm {
  Supervisor sup;
  FullScene scene;
  std::int64_t now_ns{10'000'000'000};
  std::int64_t i{0};
  Warm() {
    SupervisorParams p;
    p.recovery_holdoff_ns = 0;
    if (!sup.init(p).ok()) std::abort();
    for (int k = 0; k < 1000; ++k) step(true);
    if (step(true).state.mode == SafetyMode::kProtectiveStop) {
      std::fputs("bench-core: warm supervisor is in protective stop; the figures would be meaningless\n", stderr);
      std::abort();
    }
  }
  TickOutputs step(bool new_frames) {
    TickInputs in;
    in.health = healthy();
    scene.fill(i, now_ns);
    if (new_frames) {
      in.camera = &scene.camera;
      in.kinect = &scene.skeletons;
      in.kinect_count = 1;
    }
    in.robot = &scene.robot;
    const TickOutputs o = sup.step(in, now_ns);
    now_ns += 1'000'000;
    ++i;
    return o;
  }
};

void BM_SupervisorStep_FullInputs_NewFrames(benchmark::State& state) {
  Warm w;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.step(true));
  }
  state.SetLabel("16 obstacles + 2x15 joints ingested and decided");
}
BENCHMARK(BM_SupervisorStep_FullInputs_NewFrames);

void BM_SupervisorStep_FullInputs_30HzFramesAt1kHz(benchmark::State& state) {
  Warm w;
  std::int64_t k = 0;
  std::int64_t stops = 0;
  for (auto _ : state) {
    const TickOutputs o = w.step(++k % 33 == 0);
    stops += o.state.mode == SafetyMode::kProtectiveStop ? 1 : 0;
    benchmark::DoNotOptimize(o);
  }
  if (stops > 0) state.SkipWithError("supervisor fell into protective stop during the run");
  state.SetLabel("realistic mix: new frames every 33rd tick, predict + decide on the others");
}
BENCHMARK(BM_SupervisorStep_FullInputs_30HzFramesAt1kHz);

/// The SSM worst case (WorstScene): every constraint capacity.hpp allows, none pruned.
struct WarmWorst {
  Supervisor sup;
  WorstScene scene;
  std::int64_t now_ns{10'000'000'000};
  std::int64_t i{0};
  explicit WarmWorst(bool hands_unseen = false) {
    scene.hands_unseen = hands_unseen;
    SupervisorParams p;
    p.recovery_holdoff_ns = 0;
    if (!sup.init(p).ok()) std::abort();
    for (int k = 0; k < 1000; ++k) step();
    const TickOutputs o = step();
    if (o.state.mode == SafetyMode::kProtectiveStop || (o.state.reasons & kReasonUnknownHuman) == 0U) {
      std::fputs("bench-core: the worst-case scene is not active with unknown humans\n", stderr);
      std::abort();
    }
  }
  TickOutputs step() {
    TickInputs in;
    in.health = healthy();
    in.health.stream[static_cast<std::size_t>(StreamId::kExternalSkeleton)] = StreamHealth::kOk;
    scene.fill(i, now_ns);
    in.camera = &scene.camera;
    in.kinect = &scene.skeletons;
    in.kinect_count = 1;
    in.external = &scene.unknown;
    in.external_count = 1;
    in.robot = &scene.robot;
    const TickOutputs o = sup.step(in, now_ns);
    now_ns += 1'000'000;
    ++i;
    return o;
  }
};

void BM_SupervisorStep_SsmWorstCase(benchmark::State& state) {
  WarmWorst w;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.step());
  }
  state.SetLabel("4 tracked + 4 unknown persons x 15 joints, 16 human blobs, 8 link capsules");
}
BENCHMARK(BM_SupervisorStep_SsmWorstCase);

void BM_KalmanUpdate_AllJointsTwoPersons(benchmark::State& state) {
  PersonTracker t;
  t.configure(TrackerParams{}, LimitParams{});
  FullScene scene;
  std::int64_t now = 10'000'000'000;
  std::int64_t i = 0;
  for (auto _ : state) {
    scene.fill(i++, now);
    now += 33'000'000;
    benchmark::DoNotOptimize(t.ingest(scene.skeletons));
  }
  state.SetLabel("association + gating + 2x15x3 axis updates");
}
BENCHMARK(BM_KalmanUpdate_AllJointsTwoPersons);

/// Planner scenes with every box slot used (kMaxPlanBoxes): "enclosed", the target inside a
/// closed ring of 8 overlapping boxes (no path: the search exhausts every reachable node);
/// "maze", 8 staggered walls between start and target (a path exists, many corners visible).
struct PlanScene {
  cellguard::core::PlanBoxes boxes;
  cellguard::core::PlanArea area;
  Eigen::Vector2d start{0.0, 0.0};
  Eigen::Vector2d target{0.0, 0.0};
  explicit PlanScene(bool enclosed) {
    using cellguard::core::Box2;
    area.reach_min_m = 0.15;
    area.reach_max_m = 1.3;
    if (enclosed) {
      start = {0.3, -0.9};
      target = {0.5, 0.3};
      const double c = 0.5;
      const double cy = 0.3;
      const double r = 0.25;
      const double w = 0.08;
      // Four sides, each of two overlapping halves.
      boxes.add(Box2{c - r - w, cy - r - w, c, cy - r + w});
      boxes.add(Box2{c - 0.01, cy - r - w, c + r + w, cy - r + w});
      boxes.add(Box2{c - r - w, cy + r - w, c, cy + r + w});
      boxes.add(Box2{c - 0.01, cy + r - w, c + r + w, cy + r + w});
      boxes.add(Box2{c - r - w, cy - r - w, c - r + w, cy});
      boxes.add(Box2{c - r - w, cy - 0.01, c - r + w, cy + r + w});
      boxes.add(Box2{c + r - w, cy - r - w, c + r + w, cy});
      boxes.add(Box2{c + r - w, cy - 0.01, c + r + w, cy + r + w});
    } else {
      start = {0.3, -1.0};
      target = {0.3, 1.0};
      for (int k = 0; k < 8; ++k) {
        const double y = -0.75 + 0.21 * k;
        const double x0 = (k % 2 == 0) ? -0.2 : 0.1;
        boxes.add(Box2{x0, y, x0 + 0.6, y + 0.06});
      }
    }
  }
};

void BM_PlanPath_Enclosed(benchmark::State& state) {
  const PlanScene sc(true);
  for (auto _ : state) {
    benchmark::DoNotOptimize(cellguard::core::plan_path(sc.start, sc.target, sc.boxes, sc.area));
  }
}
BENCHMARK(BM_PlanPath_Enclosed);

void BM_PlanPath_Maze(benchmark::State& state) {
  const PlanScene sc(false);
  for (auto _ : state) {
    benchmark::DoNotOptimize(cellguard::core::plan_path(sc.start, sc.target, sc.boxes, sc.area));
  }
}
BENCHMARK(BM_PlanPath_Maze);

}  // namespace

int main(int argc, char** argv) {
  if ((argc == 3 || argc == 5) && std::strcmp(argv[1], "--callgrind-steps") == 0) {
    const long n = std::strtol(argv[2], nullptr, 10);
    const bool scene = argc == 5 && std::strcmp(argv[3], "--scene") == 0;
    const bool hands = scene && std::strcmp(argv[4], "hands") == 0;
    const bool worst = hands || (scene && std::strcmp(argv[4], "worst") == 0);
    if (argc == 5 && !worst && std::strcmp(argv[4], "full") != 0) {
      std::fputs("bench-core: --scene full|worst|hands\n", stderr);
      return 2;
    }
    std::uint64_t sink = 0;
    if (worst) {
      WarmWorst w(hands);
      for (long k = 0; k < n; ++k) sink += w.step().command.seq;
    } else {
      Warm w;
      for (long k = 0; k < n; ++k) sink += w.step(true).command.seq;
    }
    std::printf("ran %ld %s steps (checksum %llu)\n", n, hands ? "unseen-hands" : (worst ? "worst-case" : "full"),
                static_cast<unsigned long long>(sink));
    return 0;
  }
  if (argc == 5 && std::strcmp(argv[1], "--callgrind-plan") == 0 && std::strcmp(argv[3], "--scene") == 0) {
    const long n = std::strtol(argv[2], nullptr, 10);
    const bool enclosed = std::strcmp(argv[4], "enclosed") == 0;
    if (!enclosed && std::strcmp(argv[4], "maze") != 0) {
      std::fputs("bench-core: --callgrind-plan N --scene enclosed|maze\n", stderr);
      return 2;
    }
    const PlanScene sc(enclosed);
    double sink = 0.0;
    int status = -1;
    std::size_t count = 0;
    for (long k = 0; k < n; ++k) {
      const auto r = cellguard::core::plan_path(sc.start, sc.target, sc.boxes, sc.area);
      sink += r.length_m;
      status = static_cast<int>(r.status);
      count = r.count;
    }
    std::printf("ran %ld plans of scene %s: status %d, %zu way points (checksum %.3f)\n", n, argv[4], status, count,
                sink);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
