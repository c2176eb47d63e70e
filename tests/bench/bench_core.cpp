// cellguard-bench-core: cost of one supervisor step with the full input (16 obstacles, 2 persons
// of 15 joints) and of the Kalman update of all their joints. Target on the dev VM: <= 10 us
// mean per full step. `--callgrind-steps N` runs N full steps outside the benchmark framework
// for `valgrind --tool=callgrind` (see tests/bench/callgrind_core.sh): repeatable instruction
// counts, unlike the wall-clock figures on a shared VM.
#include <benchmark/benchmark.h>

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

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--callgrind-steps") == 0) {
    const long n = std::strtol(argv[2], nullptr, 10);
    Warm w;
    std::uint64_t sink = 0;
    for (long k = 0; k < n; ++k) sink += w.step(true).command.seq;
    std::printf("ran %ld full steps (checksum %llu)\n", n, static_cast<unsigned long long>(sink));
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
