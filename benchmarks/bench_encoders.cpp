// Benchmarks of the encoder plugins, loaded through the PluginLoader from
// build/lib/skillab/plugins:
//   - IncSFA: one update per sample at I = 15000 (two 75 x 100 eye images), K = 10, J = 1, float
//   and double
//     (target: at least 20,000 updates/s on one core, i.e. at most 50 µs a sample);
//   - the same update's I-dimensional arithmetic as plain Eigen expressions, one per line, and the
//     least any update must do (two passes over the eigenvectors), for the ratio to the limit;
//   - IncSFA encode (a frozen module applied to one sample);
//   - batch SFA: one fit over 5000 samples of 1000 dimensions (feeding them, then the refit), and
//   one fit of
//     a 1000-sample window of 15000 dimensions.
// Build the plugins first: cmake --build <build> --target skillab_encoder_incsfa
// skillab_encoder_batch_sfa
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 false positive inside avx512fintrin.h for Eigen reductions under -march=native.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace {

skillab::PluginLoader& loader() {
  static skillab::PluginLoader l;
  return l;
}

std::shared_ptr<skillab::Encoder> make(const std::string& name, const std::string& yaml) {
  const skillab::ConfigNode cfg = skillab::ConfigNode::parse(yaml, "bench.yaml");
  skillab::PluginArgs args;
  args.config = &cfg;
  args.section = "encoder";
  args.seed = 1;
  return loader().create<skillab::Encoder>(name, args);
}

/// A pool of image-like samples: a slowly moving bright blob over a noisy background, values in [0,
/// 1].
std::vector<Eigen::VectorXf> samples(int dim, int count, std::uint64_t seed) {
  skillab::Rng rng(seed);
  std::vector<Eigen::VectorXf> out;
  out.reserve(count);
  for (int t = 0; t < count; ++t) {
    Eigen::VectorXf x(dim);
    const double centre = 0.5 + 0.4 * std::sin(0.05 * t);
    for (int i = 0; i < dim; ++i) {
      const double p = double(i) / dim - centre;
      x(i) =
          float(std::clamp(0.3 + 0.5 * std::exp(-p * p * 400.0) + 0.05 * rng.normal(), 0.0, 1.0));
    }
    out.push_back(std::move(x));
  }
  return out;
}

void BM_IncSfaUpdate(benchmark::State& state, const char* precision) {
  const int dim = static_cast<int>(state.range(0));
  auto enc =
      make("incsfa", std::string("max_whitening_dim: 10\noutput_dim: 1\nprecision: ") + precision);
  enc->initialize(dim);
  const auto pool = samples(dim, 256, 7);
  for (int t = 0; t < 300; ++t)
    enc->update(pool[t % pool.size()], t > 0);  // all components started
  std::size_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(enc->update(pool[t % pool.size()], true));
    ++t;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK_CAPTURE(BM_IncSfaUpdate, float, "float")->Arg(15000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IncSfaUpdate, double, "double")->Arg(15000)->Unit(benchmark::kMicrosecond);

// The flop-bound limit of one IncSFA update at I = state.range(0), K = 10, J = 1, float: the same
// I-dimensional arithmetic as the plugin's update written as plain Eigen expressions, without its
// K x K bookkeeping (CCIPCA coefficients, MCA, the choice of whitened dimensions), which does not
// grow with I. Per sample: the running mean and the centred input u with ‖u‖² and Σu, p = Vᵀu,
// the CCIPCA step V' = V A + u bᵀ, the slow feature w = V' s, its output wᵀu, ‖w − w_old‖² and
// ‖w‖₁. bench_e2e.py prints BM_IncSfaUpdate/float over this as "ratio to the limit".
void BM_IncSfaReference(benchmark::State& state) {
  const int dim = static_cast<int>(state.range(0));
  constexpr int K = 10;
  const auto pool = samples(dim, 256, 7);
  skillab::Rng rng(5);
  Eigen::VectorXf mean = Eigen::VectorXf::Zero(dim), u(dim), w = Eigen::VectorXf::Zero(dim),
                  w_old = Eigen::VectorXf::Zero(dim), p(K);
  Eigen::MatrixXf V(dim, K), Vn(dim, K);
  for (Eigen::Index i = 0; i < V.size(); ++i) V.data()[i] = static_cast<float>(0.01 * rng.normal());
  // A near-identity step, so V stays bounded over millions of iterations.
  Eigen::MatrixXf A = Eigen::MatrixXf::Identity(K, K) * 0.999f;
  Eigen::VectorXf b = Eigen::VectorXf::Constant(K, 1e-4f), s = Eigen::VectorXf::Constant(K, 0.1f);
  std::size_t t = 0;
  for (auto _ : state) {
    const Eigen::VectorXf& x = pool[t++ % pool.size()];
    mean += 0.01f * (x - mean);
    u = x - mean;
    const float uu = u.squaredNorm(), su = u.sum();
    p.noalias() = V.transpose() * u;
    Vn.noalias() = V * A;
    Vn.noalias() += u * b.transpose();
    w_old.swap(w);
    w.noalias() = Vn * s;
    const float y = w.dot(u), dw = (w - w_old).squaredNorm(), l1 = w.lpNorm<1>();
    V.swap(Vn);
    benchmark::DoNotOptimize(uu + su + p(0) + y + dw + l1);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_IncSfaReference)->Arg(15000)->Unit(benchmark::kMicrosecond);

// The least any IncSFA update has to do at I = state.range(0), K = 10: read the eigenvectors once
// for p = Vᵀu (the CCIPCA step needs all of p before it can change V) and once more to write them,
// V += u bᵀ. Two passes over the I x K matrix, as two Eigen expressions.
void BM_IncSfaTwoPassLimit(benchmark::State& state) {
  const int dim = static_cast<int>(state.range(0));
  constexpr int K = 10;
  const auto pool = samples(dim, 256, 7);
  skillab::Rng rng(5);
  Eigen::MatrixXf V(dim, K);
  for (Eigen::Index i = 0; i < V.size(); ++i) V.data()[i] = static_cast<float>(0.01 * rng.normal());
  Eigen::VectorXf p(K), b = Eigen::VectorXf::Constant(K, 1e-6f);
  std::size_t t = 0;
  for (auto _ : state) {
    const Eigen::VectorXf& u = pool[t++ % pool.size()];
    p.noalias() = V.transpose() * u;
    V.noalias() += u * b.transpose();
    benchmark::DoNotOptimize(p(0));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_IncSfaTwoPassLimit)->Arg(15000)->Unit(benchmark::kMicrosecond);

void BM_IncSfaEncode(benchmark::State& state, const char* precision) {
  const int dim = static_cast<int>(state.range(0));
  auto enc = make("incsfa", std::string("precision: ") + precision);
  enc->initialize(dim);
  const auto pool = samples(dim, 64, 8);
  for (int t = 0; t < 300; ++t) enc->update(pool[t % pool.size()], t > 0);
  std::size_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(enc->encode(pool[t++ % pool.size()]));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK_CAPTURE(BM_IncSfaEncode, float, "float")->Arg(15000)->Unit(benchmark::kMicrosecond);

void BM_BatchSfaFit(benchmark::State& state, const char* window) {
  const int dim = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const auto pool = samples(dim, n, 9);
  for (auto _ : state) {
    auto enc =
        make("batch_sfa", std::string("window: ") + window + "\nrefit_every: " + std::to_string(n));
    enc->initialize(dim);
    for (int t = 0; t < n; ++t)
      benchmark::DoNotOptimize(enc->update(pool[t], t > 0));  // refit at t = n
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * n);
}
// All data seen (moment matrices) and a sliding window as long as the data (the window buffer).
BENCHMARK_CAPTURE(BM_BatchSfaFit, all_data, "0")
    ->Args({1000, 5000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_BatchSfaFit, window5000, "5000")
    ->Args({1000, 5000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
// The swap for incsfa on the eye images: a 1000-sample window of 15000-dimensional input (Gram
// formulation).
BENCHMARK_CAPTURE(BM_BatchSfaFit, window1000, "1000")
    ->Args({15000, 1000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
