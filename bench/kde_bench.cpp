// KDE baseline speed: density evaluation and sampling for N = 100, 1000 landmarks in 72-D.
// Run: build-*/bin/kde_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>

#include "procspace/sampling/kde/density.hpp"

namespace {

using procspace::kde::KdeOptions;
using procspace::kde::KernelDensity;
using procspace::kde::Rng;

constexpr int kDim = 72;

Eigen::MatrixXd landmarks(int n) {
  Rng rng(17);
  Eigen::MatrixXd centres(8, kDim), x(n, kDim);
  for (int c = 0; c < 8; ++c)
    for (int s = 0; s < kDim; ++s) centres(c, s) = procspace::kde::uniform01(rng);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < kDim; ++s)
      x(i, s) = std::clamp(centres(i % 8, s) + 0.08 * procspace::kde::standard_normal(rng), 0.0, 1.0);
  return x;
}

const KernelDensity& density(int n, bool diagonal) {
  static std::map<std::pair<int, bool>, std::unique_ptr<KernelDensity>> cache;
  auto& f = cache[{n, diagonal}];
  KdeOptions o;
  o.diagonal = diagonal;
  if (!f) f = std::make_unique<KernelDensity>(landmarks(n), o);
  return *f;
}

void BM_Build(benchmark::State& state) {
  KdeOptions o;
  o.diagonal = state.range(1) != 0;
  const Eigen::MatrixXd x = landmarks(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(KernelDensity(x, o).size());
}

void BM_LogDensity(benchmark::State& state) {
  const KernelDensity& f = density(static_cast<int>(state.range(0)), state.range(1) != 0);
  Rng rng(1);
  const Eigen::VectorXd x = f.sample(rng);
  for (auto _ : state) benchmark::DoNotOptimize(f.log_density(x));
}

void BM_Sample(benchmark::State& state) {
  const KernelDensity& f = density(static_cast<int>(state.range(0)), state.range(1) != 0);
  Rng rng(2);
  for (auto _ : state) benchmark::DoNotOptimize(f.sample(rng));
}

void BM_SampleLocal(benchmark::State& state) {
  const KernelDensity& f = density(static_cast<int>(state.range(0)), state.range(1) != 0);
  Rng rng(3);
  const procspace::kde::Kernel s0 = f.local_kernel(f.landmarks().row(0).transpose(), 0.5);
  for (auto _ : state) benchmark::DoNotOptimize(f.sample_local(s0, rng));
}

void BM_SampleConstrained(benchmark::State& state) {
  const KernelDensity& f = density(static_cast<int>(state.range(0)), state.range(1) != 0);
  Rng rng(4);
  const procspace::kde::Constraints c{{0, 0.5}, {10, 0.3}, {40, 0.7}};
  for (auto _ : state) benchmark::DoNotOptimize(f.sample_constrained(c, rng));
}

// Args: {N, diagonal (lambda = 1 fast path)}.
BENCHMARK(BM_Build)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_LogDensity)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sample)->Args({100, 0})->Args({100, 1})->Args({1000, 0})->Args({1000, 1})->Unit(
    benchmark::kMicrosecond);
BENCHMARK(BM_SampleLocal)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SampleConstrained)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
