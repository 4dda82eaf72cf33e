// The simulated world's costs on demo3_clutter: one 640x480 overhead frame (colour, and colour
// with depth; one sample a pixel and supersampled), one physics step, and building a world from
// its scene file.
#include <benchmark/benchmark.h>

#include <string>

#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"

namespace brickkit {
namespace {

SceneSpec Demo3() { return LoadSceneSpec(ProjectPath("scenes/demo3_clutter.yaml")); }

// Arguments: depth (0 or 1), samples per pixel side.
void BM_RenderDemo3(benchmark::State& state) {
  SceneSpec spec = Demo3();
  const int samples = int(state.range(1));
  spec.camera.supersample = samples;
  SimWorld sim(GenerateWorld(spec, 1));
  sim.Settle();
  OffscreenRenderer renderer(sim.model(), 640, 480, samples);
  cv::Mat bgr, depth;
  const bool with_depth = state.range(0) != 0;
  for (auto _ : state) {
    renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, with_depth ? &depth : nullptr);
    benchmark::DoNotOptimize(bgr.data);
  }
  state.SetLabel(std::string(with_depth ? "rgb+depth 640x480" : "rgb 640x480") + ", " +
                 std::to_string(samples * samples) + " samples a pixel");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderDemo3)
    ->ArgsProduct({{0, 1}, {1, 2, 4}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Physics with the arm holding its posture and every brick resting on the table: the steady
// state of a kitting run between moves.
void BM_PhysicsStepDemo3(benchmark::State& state) {
  SimWorld sim(GenerateWorld(Demo3(), 1));
  sim.Settle();
  for (auto _ : state) sim.Step(1);
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * sim.model()->opt.timestep,
                         benchmark::Counter::kIsRate);
  state.counters["bodies"] = sim.model()->nbody;
}
BENCHMARK(BM_PhysicsStepDemo3)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_BuildWorldDemo3(benchmark::State& state) {
  const SceneSpec spec = Demo3();
  uint64_t seed = 0;
  for (auto _ : state) {
    SimWorld sim(GenerateWorld(spec, seed++));
    benchmark::DoNotOptimize(sim.data());
  }
}
BENCHMARK(BM_BuildWorldDemo3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace brickkit
