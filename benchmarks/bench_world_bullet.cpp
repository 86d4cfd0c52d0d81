// Control steps per second of simulator `bullet` (one random action and its physics substeps),
// alone and with the `osmesa` renderer drawing both eyes after every step, and the render alone on
// the same scene, so the split between physics and rendering can be read off. Target: 1,000 control
// steps/s with both. Plugins are loaded through the PluginLoader; the osmesa cases are skipped when
// its plugin is absent.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "dls_ik.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/simulator.hpp"

namespace {

using namespace skillab;

PluginLoader& loader() {
  static PluginLoader l;
  return l;
}

// Simulator settings under test: `--sim '<yaml map>'` on the command line (default: none, the
// shipped defaults), e.g. --sim '{solver_iterations: 5}' to see what a setting costs.
std::string& sim_yaml() {
  static std::string s = "{}";
  return s;
}

std::shared_ptr<Simulator> make_sim() {
  static const ConfigNode cfg = ConfigNode::parse(sim_yaml(), "--sim");
  static Roadmap roadmap;
  PluginArgs args;
  args.config = &cfg;
  args.section = "simulator";
  args.seed = 1;
  auto sim = loader().create<Simulator>("bullet", args);
  if (roadmap.nodes.empty()) roadmap = testing::ik_roadmap(sim->kinematics());
  sim->set_roadmap(roadmap);
  sim->reset({0, 2});
  return sim;
}

std::shared_ptr<Renderer> make_renderer(benchmark::State& state) {
  try {
    loader().resolve(PluginKind::Renderer, "osmesa");
  } catch (const PluginError&) {
    state.SkipWithError("renderer plugin skillab_renderer_osmesa.so not found: case skipped");
    return nullptr;
  }
  static const ConfigNode cfg = ConfigNode::parse("{}", "bench");
  PluginArgs args;
  args.config = &cfg;
  args.section = "renderer";
  args.seed = 1;
  return loader().create<Renderer>("osmesa", args);
}

void rate_counters(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations());
  // Fraction of the 1,000 control steps/s target reached (1.0 = on target).
  state.counters["of_target"] = benchmark::Counter(static_cast<double>(state.iterations()) / 1000.0,
                                                   benchmark::Counter::kIsRate);
}

// Physics only: one random action (its 16 substeps of 1/240 s by default) per iteration.
void BM_BulletPhysics(benchmark::State& state) {
  auto sim = make_sim();
  Rng rng(3);
  for (auto _ : state) sim->step(static_cast<Action>(rng.below(kNumActions)));
  rate_counters(state);
}
BENCHMARK(BM_BulletPhysics)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

// Scene extraction and both eye renders of the bullet scene, without stepping (the render share).
void BM_BulletSceneRender(benchmark::State& state) {
  auto renderer = make_renderer(state);
  if (!renderer) return;
  auto sim = make_sim();
  SceneView view;
  Eigen::VectorXf x(renderer->spec().size());
  for (auto _ : state) {
    sim->scene(view);
    renderer->render(view, x);
    benchmark::DoNotOptimize(x.data());
  }
  rate_counters(state);
}
BENCHMARK(BM_BulletSceneRender)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// The full control step: action, physics, scene, both eye renders.
void BM_BulletPlusOsmesa(benchmark::State& state) {
  auto renderer = make_renderer(state);
  if (!renderer) return;
  auto sim = make_sim();
  Rng rng(3);
  SceneView view;
  Eigen::VectorXf x(renderer->spec().size());
  for (auto _ : state) {
    sim->step(static_cast<Action>(rng.below(kNumActions)));
    sim->scene(view);
    renderer->render(view, x);
    benchmark::DoNotOptimize(x.data());
  }
  rate_counters(state);
}
BENCHMARK(BM_BulletPlusOsmesa)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "0", 0);  // llvmpipe on the calling thread: faster for small images
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) != "--sim") continue;
    sim_yaml() = argv[i + 1];
    for (int j = i; j + 2 <= argc; ++j) argv[j] = argv[j + 2];
    argc -= 2;
    break;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
