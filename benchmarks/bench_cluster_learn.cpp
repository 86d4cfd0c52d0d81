// Benchmarks of the clusterer and learner plugins, loaded through the PluginLoader from
// build/lib/skillab/plugins:
//   - ROC and online k-means: one update on a J-dimensional slow-feature output (J = 1, 2, 8);
//   - LSPI and value iteration: one solve of a random 100-state x 6-action MDP (the size of the 50
//   x 2
//     augmented pose grid) and of the paper's 2-state stay/switch internal MDP (eq. 5).
// Build the plugins first: cmake --build <build> --target skillab_clusterer_roc
//   skillab_clusterer_online_kmeans skillab_learner_lspi skillab_learner_value_iteration
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 false positive inside avx512fintrin.h for Eigen reductions under -march=native.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/clusterer.hpp"
#include "skillab/config.hpp"
#include "skillab/learner.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace {

skillab::PluginLoader& loader() {
  static skillab::PluginLoader l;
  return l;
}

template <class Interface>
std::shared_ptr<Interface> make(const std::string& name, const std::string& section) {
  const skillab::ConfigNode cfg = skillab::ConfigNode::map();
  skillab::PluginArgs args;
  args.config = &cfg;
  args.section = section;
  args.seed = 1;
  return loader().create<Interface>(name, args);
}

// A two-state step signal with noise, like a learned slow feature.
std::vector<Eigen::VectorXd> stream(int dim, int count) {
  skillab::Rng rng(5);
  std::vector<Eigen::VectorXd> out;
  for (int t = 0; t < count; ++t) {
    Eigen::VectorXd y(dim);
    const double level = (t / 200) % 2 ? 1.0 : -1.0;
    for (int k = 0; k < dim; ++k) y(k) = level + 0.05 * rng.normal();
    out.push_back(y);
  }
  return out;
}

void cluster_update(benchmark::State& state, const std::string& name) {
  const int dim = static_cast<int>(state.range(0));
  auto c = make<skillab::Clusterer>(name, "clusterer");
  c->initialize(dim);
  const auto ys = stream(dim, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c->update(ys[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_RocUpdate(benchmark::State& s) { cluster_update(s, "roc"); }
void BM_OnlineKMeansUpdate(benchmark::State& s) { cluster_update(s, "online_kmeans"); }
BENCHMARK(BM_RocUpdate)->Arg(1)->Arg(2)->Arg(8);
BENCHMARK(BM_OnlineKMeansUpdate)->Arg(1)->Arg(2)->Arg(8);

skillab::FiniteMdp random_mdp(int S, int A, double gamma) {
  skillab::Rng rng(1);
  auto m = skillab::FiniteMdp::zeros(S, A, gamma);
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < A; ++a) {
      const int k = rng.integer(1, 5);
      std::vector<std::pair<int, double>> succ;
      double sum = 0;
      for (int i = 0; i < k; ++i) {
        succ.emplace_back(rng.integer(0, S - 1), rng.uniform(0.05, 1.0));
        sum += succ.back().second;
      }
      for (const auto& [s2, w] : succ) m.p(s, a, s2) += w / sum;
      m.r(s, a) = rng.uniform(-1, 1);
    }
  return m;
}

skillab::FiniteMdp internal_mdp() {
  auto m = skillab::FiniteMdp::zeros(2, 2, 0.9);
  m.p(0, 0, 0) = m.p(1, 0, 1) = m.p(0, 1, 1) = m.p(1, 1, 0) = 1.0;
  m.r(0, 0) = 1.0;
  m.r(1, 1) = 0.5;
  return m;
}

void solve(benchmark::State& state, const std::string& name, const skillab::FiniteMdp& m) {
  auto l = make<skillab::Learner>(name, "learner");
  int iterations = 0;
  for (auto _ : state) {
    const auto sol = l->solve(m);
    iterations = sol.iterations;
    benchmark::DoNotOptimize(sol.q.data());
  }
  state.counters["iterations"] = iterations;
}
void BM_LspiRandom100x6(benchmark::State& s) { solve(s, "lspi", random_mdp(100, 6, 0.9)); }
void BM_ValueIterationRandom100x6(benchmark::State& s) {
  solve(s, "value_iteration", random_mdp(100, 6, 0.9));
}
void BM_LspiInternal2x2(benchmark::State& s) { solve(s, "lspi", internal_mdp()); }
void BM_ValueIterationInternal2x2(benchmark::State& s) {
  solve(s, "value_iteration", internal_mdp());
}
BENCHMARK(BM_LspiRandom100x6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValueIterationRandom100x6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LspiInternal2x2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValueIterationInternal2x2)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
