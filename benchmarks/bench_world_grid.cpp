// Control steps per second of the fast world: simulator `grid` + renderer `sketch` (one action, the
// scene, both eye renders), split into the step, the scene fill and the render, at several image
// sizes and with and without pixel noise. One thread. Needs the grid, grid_trm and sketch plugins
// built.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace {

using namespace skillab;

struct Fixture {
  PluginLoader loader;
  ConfigNode sim_cfg = ConfigNode::map();
  std::shared_ptr<Simulator> sim;
  std::shared_ptr<Renderer> renderer;
  Rng policy{1};

  Fixture(int width, int height, double noise) {
    PluginArgs a;
    a.config = &sim_cfg;
    a.section = "simulator";
    a.seed = 1;
    sim = loader.create<Simulator>("grid", a);
    ConfigNode empty = ConfigNode::map();
    a.config = &empty;
    a.section = "roadmap";
    sim->set_roadmap(loader.create<RoadmapBuilder>("grid_trm", a)->build(sim->kinematics(), ""));
    sim->reset({5, 2});
    ConfigNode rcfg = ConfigNode::parse("width: " + std::to_string(width) +
                                            "\nheight: " + std::to_string(height) +
                                            "\nnoise_stddev: " + std::to_string(noise),
                                        "bench");
    a.config = &rcfg;
    a.section = "renderer";
    renderer = loader.create<Renderer>("sketch", a);
  }
  Action next() { return static_cast<Action>(policy.below(kNumActions)); }
};

// One control step: action, scene, both eyes rendered (what the pipeline does every step).
void BM_GridSketchControlStep(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
            state.range(2) / 1000.0);
  SceneView sv;
  Eigen::VectorXf obs(f.renderer->spec().size());
  for (auto _ : state) {
    f.sim->step(f.next());
    f.sim->scene(sv);
    f.renderer->render(sv, obs);
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("steps/s = items_per_second");
}
BENCHMARK(BM_GridSketchControlStep)
    ->ArgNames({"width", "height", "noise_x1000"})
    ->Args({100, 75, 20})
    ->Args({100, 75, 0})
    ->Args({80, 60, 20})
    ->Args({64, 48, 20})
    ->Args({40, 30, 20});

// The ground truth the pipeline logs after every step (the cup_occluded ray casts included).
void BM_GridGroundTruth(benchmark::State& state) {
  Fixture f(100, 75, 0.02);
  for (auto _ : state) {
    f.sim->step(f.next());
    GroundTruth g = f.sim->ground_truth();
    benchmark::DoNotOptimize(g);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GridGroundTruth);

// The world alone: one action (no scene, no render).
void BM_GridStep(benchmark::State& state) {
  Fixture f(100, 75, 0.02);
  for (auto _ : state) {
    f.sim->step(f.next());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GridStep);

// Filling the SceneView (primitives and cameras).
void BM_GridScene(benchmark::State& state) {
  Fixture f(100, 75, 0.02);
  SceneView sv;
  for (auto _ : state) {
    f.sim->scene(sv);
    benchmark::DoNotOptimize(sv.primitives.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GridScene);

// Both eye renders of a fixed scene.
void BM_SketchRender(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
            state.range(2) / 1000.0);
  SceneView sv;
  f.sim->scene(sv);
  Eigen::VectorXf obs(f.renderer->spec().size());
  for (auto _ : state) {
    f.renderer->render(sv, obs);
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SketchRender)
    ->ArgNames({"width", "height", "noise_x1000"})
    ->Args({100, 75, 20})
    ->Args({100, 75, 0})
    ->Args({64, 48, 20});

}  // namespace

BENCHMARK_MAIN();
