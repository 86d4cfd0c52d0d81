// Samples per second of encoder chains against plain `incsfa`, one online update per sample at
// I = 15000 (two 75 x 100 eye images), through Components as a run makes them:
//   - incsfa (K = 10, J = 1), the plain encoder;
//   - chain(incsfa), a chain of one (the chain's own overhead);
//   - chain(histogram,incsfa): 32 bins per eye, then IncSFA on the 64 shares;
//   - chain(histogram,incsfa,kurtosis_select): IncSFA with J = 3, then the lowest-kurtosis output.
//   - histogram alone.
// Build the plugins first (building this program does).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/components.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/rng.hpp"

namespace {

constexpr int kDim = 15000;

std::vector<Eigen::VectorXf> samples(int count, std::uint64_t seed) {
  skillab::Rng rng(seed);
  std::vector<Eigen::VectorXf> out;
  for (int t = 0; t < count; ++t) {
    Eigen::VectorXf x(kDim);
    const double centre = 0.5 + 0.4 * std::sin(0.05 * t);
    for (int i = 0; i < kDim; ++i) {
      const double p = double(i % 7500) / 7500 - centre;
      x(i) =
          float(std::clamp(0.3 + 0.5 * std::exp(-p * p * 400.0) + 0.05 * rng.normal(), 0.0, 1.0));
    }
    out.push_back(std::move(x));
  }
  return out;
}

const std::vector<Eigen::VectorXf>& pool() {
  static const auto p = samples(256, 5);
  return p;
}

void run(benchmark::State& state, const std::string& yaml) {
  const skillab::ConfigNode root = skillab::ConfigNode::parse(yaml, "bench.yaml");
  skillab::Components comps(root, 1, std::filesystem::temp_directory_path());
  auto enc = comps.make<skillab::Encoder>("bench");
  enc->initialize(kDim);
  const auto& xs = pool();
  // Past the start-up of CCIPCA, so every component is updated.
  for (int t = 0; t < 300; ++t) enc->update(xs[t % xs.size()], t > 0);
  std::size_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(enc->update(xs[t % xs.size()], true));
    ++t;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel(comps.plugin_name(skillab::PluginKind::Encoder));
}

void BM_Incsfa(benchmark::State& s) { run(s, "encoder: {plugin: incsfa}"); }
void BM_ChainOfOne(benchmark::State& s) { run(s, "encoder: {plugin: chain, stages: [incsfa]}"); }
void BM_Histogram(benchmark::State& s) { run(s, "encoder: {plugin: histogram}"); }
void BM_HistogramIncsfa(benchmark::State& s) {
  run(s, "encoder: {plugin: chain, stages: [histogram, incsfa]}");
}
void BM_HistogramIncsfa3Kurtosis(benchmark::State& s) {
  run(s,
      "encoder: {plugin: chain, stages: [histogram, incsfa, kurtosis_select], "
      "incsfa: {output_dim: 3}}");
}

}  // namespace

BENCHMARK(BM_Incsfa)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ChainOfOne)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Histogram)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HistogramIncsfa)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HistogramIncsfa3Kurtosis)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
