// Shape features: shapes/s for Containers and Trees at default settings, split into generate / render /
// describe (wall time: llvmpipe renders on its own threads), the whole batch with 1 and 2 threads, and the
// 200-trial neighbour test the issue asks for.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <random>

#include "procspace/features/feature_extractor.hpp"

namespace procspace {
namespace {

const char* model_name(int64_t index) {
  return index == 0 ? "containers" : "trees";
}

constexpr int kShapes = 8;

const std::vector<Mesh>& meshes(int64_t index) {
  static std::vector<Mesh> cache[2];
  if (cache[index].empty())
    for (int s = 0; s < kShapes; ++s)
      cache[index].push_back(model(model_name(index)).generate(model(model_name(index)).random(s)));
  return cache[index];
}

void BM_Generate(benchmark::State& state) {
  const ProceduralModel& m = model(model_name(state.range(0)));
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(m.generate(m.random(seed++ % kShapes)));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(m.name());
}

void BM_Render(benchmark::State& state) {
  auto e = make_feature_extractor(model_name(state.range(0)), {});
  const auto& shapes = meshes(state.range(0));
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(e->render(shapes[i++ % shapes.size()]));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(e->model());
}

void BM_Describe(benchmark::State& state) {
  auto e = make_feature_extractor(model_name(state.range(0)), {});
  std::vector<FeatureImages> images;
  for (const Mesh& m : meshes(state.range(0))) images.push_back(e->render(m));
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(e->describe(images[i++ % images.size()]));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(e->model());
}

// Generate + render + describe through extract_features (the CLI's path), range(1) threads.
void BM_Batch(benchmark::State& state) {
  const ProceduralModel& m = model(model_name(state.range(0)));
  make_feature_extractor(m.name(), {});  // learns or reads the texton dictionary outside the timing
  std::vector<Params> raw;
  for (int s = 0; s < 16; ++s) raw.push_back(m.random(100 + s));
  for (auto _ : state)
    benchmark::DoNotOptimize(extract_features(m, raw, {}, static_cast<int>(state.range(1))));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(raw.size()));
  state.SetLabel(fmt::format("{} threads={}", m.name(), state.range(1)));
}

// denormalize() can round past a bound (max * 1.0000000000000002): clamp to the spec's range.
Params step_params(const ParamSpec& spec, const std::vector<double>& unit) {
  Params raw = spec.denormalize(unit);
  for (size_t i = 0; i < raw.size(); ++i) raw[i] = std::clamp(raw[i], spec[i].min, spec[i].max);
  return raw;
}

// d(f(p), f(p + step)) < d(f(p), f(q)) over 200 trials; step 0.01 per normalized parameter, random signs.
void BM_NeighbourTest(benchmark::State& state) {
  const ProceduralModel& m = model(model_name(state.range(0)));
  auto e = make_feature_extractor(m.name(), {});
  const int trials = 200;
  double passed = 0;
  for (auto _ : state) {
    std::mt19937_64 rng(12345);
    std::uniform_int_distribution<int> sign(0, 1);
    passed = 0;
    for (int t = 0; t < trials; ++t) {
      const Params p = m.random(5000 + 2 * t), q = m.random(5001 + 2 * t);
      std::vector<double> unit = m.spec().normalize(p);
      for (double& u : unit) u = std::clamp(u + (sign(rng) ? 0.01 : -0.01), 0.0, 1.0);
      const auto fp = e->extract(m.generate(p));
      const float near = e->distance(fp, e->extract(m.generate(step_params(m.spec(), unit))));
      const float far = e->distance(fp, e->extract(m.generate(q)));
      if (near < far) ++passed;
    }
  }
  state.counters["pass_rate"] = passed / trials;
  state.SetLabel(m.name());
}

BENCHMARK(BM_Generate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Describe)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Batch)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_NeighbourTest)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace procspace

BENCHMARK_MAIN();
