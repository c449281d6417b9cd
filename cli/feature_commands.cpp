// features, silhouettes: shape feature vectors (light field / shape context / textons) on the command line.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>

#include "commands.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/light_field.hpp"
#include "procspace/features/params_csv.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/npy.hpp"
#include "procspace/models/params_io.hpp"
#include "progress.hpp"

namespace procspace::cli {
namespace {

TreeFeatures parse_tree_features(const std::string& s) {
  if (s == "front") return TreeFeatures::kFrontRender;
  if (s == "light-field") return TreeFeatures::kLightField;
  throw Error(fmt::format("--tree-features must be 'front' or 'light-field', got '{}'", s));
}

struct FeatureArgs {
  std::string model, params_csv, out, tree_features = "front", textons;
  int views = 10, size = 128;
  int front_supersample = FeatureOptions{}.front_supersample, front_points = FeatureOptions{}.front_points;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

FeatureOptions options_from(const FeatureArgs& a) {
  FeatureOptions o;
  o.views = a.views;
  o.size = a.size;
  o.tree_features = parse_tree_features(a.tree_features);
  o.front_supersample = a.front_supersample;
  o.front_points = a.front_points;
  o.texton_dictionary = a.textons;
  o.validate();
  return o;
}

void run_features(const FeatureArgs& a) {
  const ProceduralModel& m = model(a.model);
  const FeatureOptions options = options_from(a);
  // A texton dictionary that does not exist yet is learned and written.
  const bool textons_exist = !a.textons.empty() && std::filesystem::exists(a.textons);
  check_outputs({{"--params-csv", a.params_csv}, {"--textons", textons_exist ? a.textons : ""}},
                {{"--out", a.out, OutputKind::kFile, {".npy"}},
                 {"--textons", textons_exist ? "" : a.textons, OutputKind::kFile, {".json"}}});
  const std::vector<Params> rows = read_params_csv(m, a.params_csv);
  const auto start = std::chrono::steady_clock::now();
  Progress line;
  auto report = [&](size_t done, size_t total) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string text = fmt::format("features {}: {}/{} shapes, {:.1f} shapes/s", a.model, done, total,
                                         seconds > 0.0 ? done / seconds : 0.0);
    if (done == total)
      line.finish(text);
    else
      line.update(text);
  };
  std::vector<std::vector<float>> features;
  try {
    features = extract_features(m, rows, options, a.threads, report);
  } catch (const FeatureBatchError& e) {
    throw ParamError(fmt::format("'{}' row {}: {}", a.params_csv, e.index + 1, e.reason));
  }
  NpyArray array;
  array.rows = features.size();
  array.cols = features.front().size();
  for (const auto& f : features) array.data.insert(array.data.end(), f.begin(), f.end());
  write_npy(array, a.out);
  fmt::print(stderr, "wrote {} ({} x {} float32)\n", a.out, array.rows, array.cols);
}

struct SilhouetteArgs {
  std::string model, params, out;
  int views = 10, size = 128;
};

void run_silhouettes(const SilhouetteArgs& a) {
  const ProceduralModel& m = model(a.model);
  check_outputs({{"--params", a.params}}, {{"--out", a.out, OutputKind::kFolderInto}});
  const NamedParams named = read_params_json(a.params);
  if (named.model != m.name())
    throw ParamError(
        fmt::format("'{}' holds parameters of model '{}', not '{}'", a.params, named.model, m.name()));
  const Mesh mesh = m.generate(named.values);
  if (mesh.empty()) throw ParamError(fmt::format("'{}': the parameters give an empty mesh", a.params));
  auto renderer = make_offscreen_renderer();
  std::vector<std::pair<std::string, Image>> images;
  const std::vector<Image> views = light_field_silhouettes(*renderer, mesh, a.views, a.size);
  for (size_t v = 0; v < views.size(); ++v) images.emplace_back(fmt::format("view_{:02}.png", v), views[v]);
  if (m.frontal()) {
    images.emplace_back("front_silhouette.png", renderer->silhouette(mesh, front_view(), a.size));
    images.emplace_back("front_render.png",
                        front_render(*renderer, mesh, a.size, FeatureOptions{}.front_supersample));
  }
  create_output_folder("--out", a.out);
  for (const auto& [name, image] : images) write_png(image, (std::filesystem::path(a.out) / name).string());
  fmt::print(stderr, "wrote {} images to {}\n", images.size(), a.out);
}

}  // namespace

void add_feature_commands(CLI::App& app) {
  auto features = std::make_shared<FeatureArgs>();
  CLI::App* f =
      add_command(app, "features", "Shape feature vectors of the shapes in a CSV, to a float32 .npy",
                  [features] { run_features(*features); });
  add_model_argument(f, features->model);
  f->add_option("--params-csv", features->params_csv,
                "header of parameter names, one shape per row of raw values")
      ->required();
  f->add_option("--out", features->out, "output .npy (rows x feature size, float32)")->required();
  f->add_option("--views", features->views, "light-field views (1..10)")
      ->capture_default_str()
      ->check(whole(1, kLightFieldViews));
  f->add_option("--size", features->size, "silhouette / render size in pixels (16..256)")
      ->capture_default_str()
      ->check(whole(16, kMaxLightFieldSize));
  f->add_option("--threads", features->threads, "worker threads, one renderer each")
      ->capture_default_str()
      ->check(whole(1, kMaxThreads));
  f->add_option("--tree-features", features->tree_features,
                "trees: 'front' (2D render, paper) or 'light-field'")
      ->capture_default_str();
  f->add_option("--front-supersample", features->front_supersample,
                "trees front render: anti-aliasing factor (1 = none, as before 2026-12-17)")
      ->capture_default_str()
      ->check(whole(1, 4));
  f->add_option("--front-points", features->front_points,
                "trees front silhouette: shape-context contour points (100 before 2026-12-17)")
      ->capture_default_str()
      ->check(whole(2, 10000));
  f->add_option("--textons", features->textons,
                "trees texton dictionary JSON (read, or learned and written)");

  auto silhouettes = std::make_shared<SilhouetteArgs>();
  CLI::App* s =
      add_command(app, "silhouettes", "Writes the light-field silhouettes (and Trees front render) as PNGs",
                  [silhouettes] { run_silhouettes(*silhouettes); });
  add_model_argument(s, silhouettes->model);
  s->add_option("--params", silhouettes->params, "params JSON")->required();
  s->add_option("--out", silhouettes->out, "output folder")->required();
  s->add_option("--views", silhouettes->views, "light-field views (1..10)")
      ->capture_default_str()
      ->check(whole(1, kLightFieldViews));
  s->add_option("--size", silhouettes->size, "image size in pixels")
      ->capture_default_str()
      ->check(whole(16, kMaxLightFieldSize));
}

}  // namespace procspace::cli
