// C-tree construction (distances -> sampled quartets -> Quartets MaxCut -> center root) on synthetic
// features: points in 8-D drawn from a mixture of anisotropic clusters, Euclidean distance.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <random>

#include "procspace/sampling/ctree.hpp"

namespace {

Eigen::MatrixXf synthetic_distances(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  constexpr int kDim = 8, kClusters = 12;
  Eigen::MatrixXf centers = Eigen::MatrixXf::Random(kClusters, kDim) * 4.0f;
  Eigen::MatrixXf x(Eigen::Index(n), kDim);
  for (Eigen::Index i = 0; i < Eigen::Index(n); ++i) {
    const Eigen::Index c = Eigen::Index(rng() % kClusters);
    for (int k = 0; k < kDim; ++k) x(i, k) = centers(c, k) + normal(rng) * (0.2f + 0.1f * float(k));
  }
  const auto size = static_cast<Eigen::Index>(n);
  Eigen::MatrixXf d(size, size);
  for (Eigen::Index i = 0; i < Eigen::Index(n); ++i)
    for (Eigen::Index j = 0; j < Eigen::Index(n); ++j) d(i, j) = (x.row(i) - x.row(j)).norm();
  return d;
}

double max_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

void BM_CTreeConstruction(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  const Eigen::MatrixXf d = synthetic_distances(n, 7);
  procspace::CTreeOptions options;
  options.qmc.threads = int(state.range(1));  // the cut search's starts (the same tree for any count)
  procspace::CTreeBuild build;
  for (auto _ : state) {
    build = procspace::build_ctree(d, options);
    benchmark::DoNotOptimize(build.tree.root);
  }
  state.counters["quartets"] = double(build.quartet_count);
  state.counters["quartet_s"] = build.quartet_seconds;
  state.counters["qmc_s"] = build.qmc_seconds;
  state.counters["max_rss_MiB"] = max_rss_mib();
}
BENCHMARK(BM_CTreeConstruction)
    ->ArgNames({"n", "threads"})
    ->Args({250, 1})
    ->Args({500, 1})
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Args({2000, 1})
    ->Args({2000, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
