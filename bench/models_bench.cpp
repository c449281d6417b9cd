// Generation time per model at the default parameters, each preset, and random parameters.
#include <benchmark/benchmark.h>

#include "procspace/models/procedural_model.hpp"

namespace {

void BM_Generate(benchmark::State& state, const std::string& name, const std::string& which) {
  const procspace::ProceduralModel& m = procspace::model(name);
  std::vector<procspace::Params> params;
  if (which == "default") params.push_back(m.spec().defaults());
  if (which == "random")
    for (uint64_t s = 0; s < 64; ++s) params.push_back(m.random(s));
  if (params.empty()) params.push_back(m.preset(which));
  size_t i = 0, triangles = 0;
  for (auto _ : state) {
    const procspace::Mesh mesh = m.generate(params[i++ % params.size()]);
    triangles += mesh.triangle_count();
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["triangles"] = benchmark::Counter(double(triangles) / double(state.iterations()));
}

void register_all() {
  for (const std::string& name : procspace::model_names()) {
    std::vector<std::string> cases = {"default", "random"};
    for (const procspace::Preset& p : procspace::model(name).presets())
      if (p.name != "default") cases.push_back(p.name);
    for (const std::string& c : cases)
      benchmark::RegisterBenchmark(("generate/" + name + "/" + c).c_str(), [name, c](benchmark::State& s) {
        BM_Generate(s, name, c);
      })->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
