// Renderer throughput: images per second of renderer `osmesa` drawing a 10-primitive lit scene (a
// table, a cup, an arm of boxes and cylinders, a sphere) at 100 x 75, two eye cameras, on the
// calling thread.
//
//     build/bin/bench_render [--benchmark_filter=...]
//
// "items_per_second" counts single-camera images (two per frame).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/plugin.hpp"
#include "skillab/renderer.hpp"
#include "skillab/scene.hpp"

namespace {

using skillab::Primitive;

Primitive prim(Primitive::Shape shape, Eigen::Vector3d pos, Eigen::Vector3d size, float shade,
               Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  Primitive p;
  p.shape = shape;
  p.position = pos;
  p.size = size;
  p.shade = shade;
  p.orientation = q;
  return p;
}

/// A table scene like the robot's: table top, cup, upper arm, forearm, hand, two fingers, a sphere
/// (shoulder), the torso and the interactor's arm. `t` moves the arm a little so frames differ.
skillab::SceneView scene(double t) {
  using S = Primitive::Shape;
  skillab::SceneView s;
  const Eigen::Quaterniond tilt(
      Eigen::AngleAxisd(0.3 + 0.2 * std::sin(t), Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d hand(0.35 + 0.05 * std::sin(t), -0.1 + 0.05 * std::cos(t), 0.08);
  s.primitives = {
      prim(S::Box, {0.45, 0, -0.02}, {0.3, 0.5, 0.02}, 0.5f),                   // table top
      prim(S::Cylinder, {0.45, -0.12, 0.05}, {0.035, 0.035, 0.05}, 0.9f),       // cup
      prim(S::Box, {-0.05, 0, 0.15}, {0.08, 0.12, 0.2}, 0.6f),                  // torso
      prim(S::Sphere, {0.0, -0.15, 0.3}, {0.05, 0.05, 0.05}, 0.7f),             // shoulder
      prim(S::Cylinder, {0.1, -0.15, 0.22}, {0.03, 0.03, 0.12}, 0.7f, tilt),    // upper arm
      prim(S::Cylinder, {0.25, -0.12, 0.12}, {0.025, 0.025, 0.1}, 0.7f, tilt),  // forearm
      prim(S::Box, hand, {0.04, 0.03, 0.01}, 0.8f),                             // hand
      prim(S::Box, hand + Eigen::Vector3d(0.04, 0.02, -0.02), {0.02, 0.005, 0.01}, 0.8f),  // finger
      prim(S::Box, hand + Eigen::Vector3d(0.04, -0.02, -0.02), {0.02, 0.005, 0.01},
           0.8f),  // finger
      prim(S::Cylinder, {0.7, 0.2, 0.1}, {0.03, 0.03, 0.15}, 0.3f,
           Eigen::Quaterniond(
               Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitX()))),  // interactor's arm
  };
  for (double y : {0.034, -0.034}) {
    skillab::Camera c;
    c.name = y > 0 ? "left_eye" : "right_eye";
    c.position = {0.0, y, 0.45};
    c.target = {0.45, 0.0, 0.0};
    c.fov_y_deg = 50.0;
    s.cameras.push_back(c);
  }
  return s;
}

void BM_OsmesaRender(benchmark::State& state) {
  skillab::PluginLoader loader;
  const std::string yaml = "width: 100\nheight: 75\ncameras: 2\nnoise_stddev: " +
                           std::to_string(state.range(0) / 1000.0) + "\n";
  const skillab::ConfigNode node = skillab::ConfigNode::parse(yaml, "bench_render");
  skillab::PluginArgs args;
  args.config = &node;
  args.section = "renderer";
  args.seed = 1;
  std::shared_ptr<skillab::Renderer> r;
  try {
    r = loader.create<skillab::Renderer>("osmesa", args);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  Eigen::VectorXf out(r->spec().size());
  // Precomputed scenes: measure the renderer, not the scene building.
  std::vector<skillab::SceneView> scenes;
  for (int i = 0; i < 64; ++i) scenes.push_back(scene(0.1 * i));
  std::size_t i = 0;
  for (auto _ : state) {
    r->render(scenes[i++ % scenes.size()], out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * r->spec().cameras);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Argument: noise standard deviation in thousandths (0 = no noise, 20 = 0.02).
BENCHMARK(BM_OsmesaRender)->Arg(0)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
