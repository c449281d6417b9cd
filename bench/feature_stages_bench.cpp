// Where feature extraction spends its time (issue 15, part 3): generate / render / describe per shape, wall
// and process CPU (llvmpipe's rasterizer threads included), the fixed cost of a frame (clear, flush, read
// back: a one-triangle mesh), the whole batch with 1 and 2 threads, and hashes of the silhouettes and
// features, so that two builds run side by side must print the same hashes. Usage: feature_stages_bench
// [SHAPES [ROUNDS]] (default 24 shapes, 3 rounds; each figure the best round). Trees' texton filter
// responses are also timed against filter_responses_by_filter2d, the plain path they must equal.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "../features/src/textons_reference.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/light_field.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/features/shape_context.hpp"
#include "procspace/features/textons.hpp"

namespace procspace {
namespace {

struct Cost {
  double wall_ms = 1e300, cpu_ms = 1e300;  // per item, best round
};

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Best of `rounds` runs of fn, which handles `items` items.
Cost measure(int rounds, size_t items, const std::function<void()>& fn) {
  Cost best;
  for (int r = 0; r < rounds; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu = process_cpu_s();
    fn();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best.wall_ms = std::min(best.wall_ms, 1e3 * wall / double(items));
    best.cpu_ms = std::min(best.cpu_ms, 1e3 * (process_cpu_s() - cpu) / double(items));
  }
  return best;
}

// FNV-1a over bytes.
uint64_t fnv(uint64_t h, const void* data, size_t size) {
  for (size_t i = 0; i < size; ++i) h = (h ^ static_cast<const uint8_t*>(data)[i]) * 0x100000001b3ull;
  return h;
}
constexpr uint64_t kFnvBasis = 0xcbf29ce484222325ull;

void row(const std::string& what, const Cost& c) {
  fmt::print("  {:<34} {:8.2f} ms wall {:8.2f} ms CPU   ({:6.1f} /s wall)\n", what, c.wall_ms, c.cpu_ms,
             1e3 / c.wall_ms);
}

void bench_model(const std::string& name, int shapes, int rounds) {
  const ProceduralModel& m = model(name);
  std::vector<Params> raw;
  for (int s = 0; s < shapes; ++s) raw.push_back(m.random(1000 + s));
  auto extractor = make_feature_extractor(name, {});  // texton dictionary learned or read outside the timing
  std::vector<Mesh> meshes(raw.size());
  std::vector<FeatureImages> images(raw.size());
  std::vector<std::vector<float>> features(raw.size());

  fmt::print("{} ({} shapes, best of {} rounds)\n", name, shapes, rounds);
  row("generate", measure(rounds, raw.size(), [&] {
        for (size_t i = 0; i < raw.size(); ++i) meshes[i] = m.generate(raw[i]);
      }));
  size_t triangles = 0;
  for (const Mesh& mesh : meshes) triangles += mesh.triangle_count();
  row("render (FeatureExtractor::render)", measure(rounds, raw.size(), [&] {
        for (size_t i = 0; i < raw.size(); ++i) images[i] = extractor->render(meshes[i]);
      }));
  auto renderer = make_offscreen_renderer();
  const FeatureOptions options;
  if (m.frontal()) {
    row("  of which the front silhouette", measure(rounds, raw.size(), [&] {
          for (const Mesh& mesh : meshes) renderer->silhouette(mesh, front_view(), options.size);
        }));
    row("  of which the shaded front render", measure(rounds, raw.size(), [&] {
          for (const Mesh& mesh : meshes) front_render(*renderer, mesh, options.size);
        }));
  }
  row("describe (FeatureExtractor::describe)", measure(rounds, raw.size(), [&] {
        for (size_t i = 0; i < raw.size(); ++i) features[i] = extractor->describe(images[i]);
      }));
  if (m.frontal()) {
    // Same images, same process: the shared-DFT path against a cv::filter2D call a filter.
    row("  of which texton filter responses", measure(rounds, raw.size(), [&] {
          for (const FeatureImages& im : images) filter_responses(im.front);
        }));
    row("    the same, a filter2D call a filter", measure(rounds, raw.size(), [&] {
          for (const FeatureImages& im : images) filter_responses_by_filter2d(im.front);
        }));
  }
  const ShapeContextOptions sc;
  size_t masks = 0;
  for (const FeatureImages& im : images) masks += im.silhouettes.size();
  row("  of which shape context, per mask", measure(rounds, masks, [&] {
        for (const FeatureImages& im : images)
          for (const Image& s : im.silhouettes) shape_context(s, sc);
      }));

  // The fixed cost of the frames of one shape: the same views of a single small triangle.
  Mesh tiny;
  tiny.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tiny.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  tiny.triangles = {{0, 1, 2}};
  tiny.parts = {Part::kBody};
  row("render, one-triangle mesh (frames)", measure(rounds, raw.size(), [&] {
        for (size_t i = 0; i < raw.size(); ++i) extractor->render(tiny);
      }));
  for (int threads : {1, 2})
    row(fmt::format("extract_features, {} thread{}", threads, threads > 1 ? "s" : ""),
        measure(rounds, raw.size(), [&] { extract_features(m, raw, {}, threads); }));

  uint64_t mask_hash = kFnvBasis, front_hash = kFnvBasis, feature_hash = kFnvBasis;
  for (size_t i = 0; i < raw.size(); ++i) {
    for (const Image& s : images[i].silhouettes) mask_hash = fnv(mask_hash, s.pixels.data(), s.pixels.size());
    front_hash = fnv(front_hash, images[i].front.pixels.data(), images[i].front.pixels.size());
    feature_hash = fnv(feature_hash, features[i].data(), features[i].size() * sizeof(float));
  }
  fmt::print(
      "  {:.0f} triangles a shape; hashes: silhouettes {:016x}, front renders {:016x}, features {:016x}\n",
      double(triangles) / double(raw.size()), mask_hash, front_hash, feature_hash);
}

}  // namespace
}  // namespace procspace

int main(int argc, char** argv) {
  const int shapes = argc > 1 ? std::atoi(argv[1]) : 24, rounds = argc > 2 ? std::atoi(argv[2]) : 3;
  if (shapes < 1 || rounds < 1) {
    fmt::print(stderr, "usage: feature_stages_bench [SHAPES [ROUNDS]] (positive)\n");
    return 2;
  }
  for (const char* name : {"containers", "trees"}) procspace::bench_model(name, shapes, rounds);
  return 0;
}
