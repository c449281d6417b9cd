#include "procspace/features/feature_extractor.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "procspace/features/light_field.hpp"
#include "procspace/features/renderer.hpp"

namespace procspace {
namespace {

// Pixels of the grey front render that are not background: the tree, for the texton histogram.
Image foreground_mask(const Image& front) {
  Image mask(front.width, front.height, 1, 0);
  for (size_t p = 0; p < front.pixels.size(); ++p)
    if (front.pixels[p] != kShadedBackground) mask.pixels[p] = 255;
  return mask;
}

void check_mask(const Image& image, int size, const char* what) {
  if (image.channels != 1 || image.width != size || image.height != size)
    throw Error(fmt::format("{} is {}x{}x{}, expected {}x{}x1", what, image.width, image.height,
                            image.channels, size, size));
}

std::string texton_source(const FeatureOptions& o) {
  return fmt::format(
      "trees spec {}, {} front renders {}px{} of seeds {}.., {} textons, {} px/image, {} attempts",
      model("trees").spec().hash(), o.texton_training_shapes, o.size,
      o.front_supersample == 1 ? "" : fmt::format(" ({}x supersampled)", o.front_supersample), o.textons.seed,
      o.textons.textons, o.textons.pixels_per_image, o.textons.attempts);
}

class Extractor : public FeatureExtractor {
 public:
  Extractor(std::string model, const FeatureOptions& options, bool light_field,
            std::shared_ptr<const TextonDictionary> dictionary)
      : model_(std::move(model)),
        options_(options),
        light_field_(light_field),
        dictionary_(std::move(dictionary)),
        layout_(feature_layout(model_, options_)),
        shape_context_(options_.shape_context) {
    if (!light_field_) shape_context_.points = options_.front_points;
  }

  const std::string& model() const override { return model_; }
  const std::vector<FeatureBlock>& layout() const override { return layout_; }

  FeatureImages render(const Mesh& mesh) override {
    if (mesh.empty())
      throw ValidationError(
          fmt::format("cannot compute {} features of an empty mesh (no triangles)", model_));
    Renderer& r = renderer();
    FeatureImages images;
    if (light_field_) {
      images.silhouettes = light_field_silhouettes(r, mesh, options_.views, options_.size);
    } else {
      images.silhouettes.push_back(r.silhouette(mesh, front_view(), options_.size));
      images.front = front_render(r, mesh, options_.size, options_.front_supersample);
    }
    return images;
  }

  std::vector<float> describe(const FeatureImages& images) const override {
    std::vector<float> f;
    f.reserve(size());
    const size_t expected_views = light_field_ ? static_cast<size_t>(options_.views) : 1;
    if (images.silhouettes.size() != expected_views)
      throw Error(fmt::format("{} features need {} silhouettes, got {}", model_, expected_views,
                              images.silhouettes.size()));
    for (const Image& s : images.silhouettes) {
      check_mask(s, options_.size, "silhouette");
      const std::vector<float> h = shape_context(s, shape_context_);
      f.insert(f.end(), h.begin(), h.end());
    }
    if (!light_field_) {
      check_mask(images.front, options_.size, "front render");
      const std::vector<float> h =
          texton_histogram(images.front, foreground_mask(images.front), *dictionary_);
      f.insert(f.end(), h.begin(), h.end());
    }
    if (f.size() != size())
      throw Error(fmt::format("{} features have {} values, layout says {}", model_, f.size(), size()));
    for (size_t i = 0; i < f.size(); ++i)
      if (!std::isfinite(f[i])) throw Error(fmt::format("{} feature {} is not finite", model_, i));
    return f;
  }

  Renderer& renderer() {
    if (!renderer_) renderer_ = make_offscreen_renderer();
    return *renderer_;
  }

  const FeatureOptions& options() const { return options_; }
  bool light_field() const { return light_field_; }
  const std::shared_ptr<const TextonDictionary>& dictionary() const { return dictionary_; }
  void set_dictionary(std::shared_ptr<const TextonDictionary> d) { dictionary_ = std::move(d); }

 private:
  std::string model_;
  FeatureOptions options_;
  bool light_field_;
  std::shared_ptr<const TextonDictionary> dictionary_;
  std::vector<FeatureBlock> layout_;
  ShapeContextOptions shape_context_;  // the views', or the front silhouette's (front_points)
  std::unique_ptr<Renderer> renderer_;
};

std::unique_ptr<Extractor> make_extractor(const std::string& model_name, const FeatureOptions& options) {
  options.validate();
  model(model_name);  // throws ParamError naming the known models
  const bool light_field = !uses_front_render(model_name, options);
  if (light_field) return std::make_unique<Extractor>(model_name, options, true, nullptr);
  auto extractor = std::make_unique<Extractor>(model_name, options, false, nullptr);
  extractor->set_dictionary(
      std::make_shared<const TextonDictionary>(trees_texton_dictionary(options, extractor->renderer())));
  return extractor;
}

}  // namespace

TextonDictionary trees_texton_dictionary(const FeatureOptions& options, Renderer& renderer) {
  options.validate();
  const std::string path =
      options.texton_dictionary.empty() ? default_texton_dictionary_path(options) : options.texton_dictionary;
  const std::string source = texton_source(options);
  if (!options.write_texton_dictionary && !options.texton_dictionary.empty() &&
      !std::filesystem::exists(path))
    throw IoError(
        fmt::format("texton dictionary '{}' does not exist (it is read, never created, here)", path));
  if (std::filesystem::exists(path)) {
    TextonDictionary d = read_texton_dictionary(path);
    if (d.source == source && d.count() == options.textons.textons) return d;
    if (!options.texton_dictionary.empty())
      throw FormatError(fmt::format("texton dictionary '{}' was learned from '{}', these options need '{}'",
                                    path, d.source, source));
  }
  const ProceduralModel& trees = model("trees");
  std::vector<Image> greys, masks;
  for (int i = 0; i < options.texton_training_shapes; ++i) {
    // Uniform draws, as when the shipped dictionaries were learned: the design prior must not change
    // features.
    const Mesh mesh =
        trees.generate(trees.random(options.textons.seed + static_cast<uint64_t>(i), Prior::kUniform));
    if (mesh.empty()) continue;
    greys.push_back(front_render(renderer, mesh, options.size, options.front_supersample));
    masks.push_back(foreground_mask(greys.back()));
  }
  TextonDictionary d = learn_textons(greys, masks, options.textons, source);
  if (!options.write_texton_dictionary) return d;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  write_texton_dictionary(d, path);
  return d;
}

size_t FeatureExtractor::size() const {
  size_t n = 0;
  for (const FeatureBlock& b : layout()) n += b.size;
  return n;
}

std::vector<float> FeatureExtractor::extract(const Mesh& mesh) {
  return describe(render(mesh));
}

float FeatureExtractor::distance(const std::vector<float>& a, const std::vector<float>& b) const {
  if (a.size() != size() || b.size() != size())
    throw Error(fmt::format("{} feature distance needs two vectors of {} values, got {} and {}", model(),
                            size(), a.size(), b.size()));
  return chi_square_distance(a, b);
}

std::unique_ptr<FeatureExtractor> make_feature_extractor(const std::string& model_name,
                                                         const FeatureOptions& options) {
  return make_extractor(model_name, options);
}

FeatureBatchError::FeatureBatchError(size_t i, const std::string& why)
    : Error(fmt::format("shape {}: {}", i, why)), index(i), reason(why) {}

std::vector<std::vector<float>> extract_features(const ProceduralModel& model, const std::vector<Params>& raw,
                                                 const FeatureOptions& options, int threads,
                                                 const FeatureProgress& progress) {
  if (threads < 1) throw Error(fmt::format("feature extraction needs at least 1 thread, got {}", threads));
  threads = static_cast<int>(std::min<size_t>(threads, std::max<size_t>(raw.size(), 1)));
  // Made here, one after another: the first learns or reads the texton dictionary, the others share it.
  std::vector<std::unique_ptr<Extractor>> extractors;
  extractors.push_back(make_extractor(model.name(), options));
  for (int t = 1; t < threads; ++t)
    extractors.push_back(std::make_unique<Extractor>(model.name(), options, extractors[0]->light_field(),
                                                     extractors[0]->dictionary()));

  std::vector<std::vector<float>> rows(raw.size());
  std::vector<std::string> errors(raw.size());
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  size_t done = 0;
  auto work = [&](Extractor& extractor) {
    for (size_t i = next++; i < raw.size() && !failed; i = next++) {
      try {
        rows[i] = extractor.extract(model.generate(raw[i]));
      } catch (const std::exception& e) {
        errors[i] = e.what();
        failed = true;
        continue;
      }
      if (progress) {
        std::lock_guard lock(progress_mutex);
        progress(++done, raw.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, std::ref(*extractors[t]));
  work(*extractors[0]);
  for (std::thread& t : pool) t.join();
  for (size_t i = 0; i < raw.size(); ++i)
    if (!errors[i].empty()) throw FeatureBatchError(i, errors[i]);
  return rows;
}

}  // namespace procspace
