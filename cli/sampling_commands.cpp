// qmc, sample, ctree-plot: thin wrappers over procspace::sampling.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/ctree.hpp"
#include "procspace/sampling/ctree_plot.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "procspace/sampling/pool.hpp"
#include "procspace/sampling/qmc.hpp"
#include "procspace/sampling/sampler.hpp"
#include "progress.hpp"

namespace procspace::cli {
namespace {

// What a pool shard's features depend on: the model, the pool's draws and the feature options.
std::string pool_shard_key(const ProceduralModel& model, const SampleOptions& options) {
  return fmt::format("pool model={} spec={} seed={} prior={} kde_fraction={} kde_landmarks={} features={}",
                     model.name(), model.spec().hash(), options.sampler.seed, prior_name(options.pool.prior),
                     options.pool.kde_fraction, options.pool.landmarks_path,
                     to_json(options.features).dump());
}

// The draws of pool shard k of m: the first iteration's pool (`initial`, or 2 x target) in m parts.
std::pair<size_t, size_t> pool_shard_range(const SampleOptions& options, size_t k, size_t m) {
  const size_t pool = options.sampler.initial > 0 ? options.sampler.initial : 2 * options.sampler.target;
  return {(k - 1) * pool / m, k * pool / m};
}

// A pool shard file's rows (0 unless it holds `key` and fits the model) and their features by draw.
struct PoolShard {
  size_t rows = 0;
  KnownFeatures known;
};
PoolShard read_pool_shard(const std::string& path, const std::string& key, size_t dimension) {
  if (!std::filesystem::is_regular_file(path)) return {};
  try {
    const nlohmann::json j = parse_json(read_file(path), path);
    if (j.value("format", "") != "procspace-pool-shard" || j.value("version", 0) != 1 ||
        j.value("key", "") != key)
      return {};
    const auto params = j.at("params").get<std::vector<std::vector<double>>>();
    const auto features = j.at("features").get<std::vector<FeatureVector>>();
    if (params.size() != features.size()) return {};
    PoolShard shard{params.size(), {}};
    for (size_t i = 0; i < params.size(); ++i) {
      if (params[i].size() != dimension || features[i].size() != features[0].size()) return {};
      shard.known.emplace(params[i], features[i]);  // equal draws have equal features
    }
    return shard;
  } catch (const std::exception&) {
    return {};  // damaged: computed again
  }
}

void add_qmc(CLI::App& app) {
  struct Args {
    std::string quartets, out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = add_command(
      app, "qmc", "Quartets MaxCut: Newick tree from a quartet file ('a b c d [w]' = ab|cd)", [args] {
        check_outputs({{"--quartets", args->quartets}}, {{"--out", args->out}});
        const LabeledQuartets input = parse_quartets(read_file(args->quartets), args->quartets);
        const UnrootedTree tree = quartets_maxcut(input.labels.size(), input.quartets);
        write_file_atomically(args->out, to_newick(root_at_center(tree, input.labels)) + "\n");
        fmt::print("{} taxa, {} quartets -> {}\n", input.labels.size(), input.quartets.size(), args->out);
      });
  sub->add_option("--quartets", args->quartets, "quartet file")->required();
  sub->add_option("--out", args->out, "output Newick file")->required();
}

// The pool of a sampling run: prior, and a share of KDE draws from a landmark store.
}  // namespace

std::string pool_shard_path(const std::string& dir, size_t k, size_t m) {
  return (std::filesystem::path(dir) / fmt::format("pool-{}-of-{}.json", k, m)).string();
}

bool pool_shard_done(const ProceduralModel& model, const SampleOptions& options, const std::string& dir,
                     size_t k, size_t m) {
  const auto [first, end] = pool_shard_range(options, k, m);
  return read_pool_shard(pool_shard_path(dir, k, m), pool_shard_key(model, options), model.spec().size())
             .rows == end - first;
}

void run_pool_shard(const ProceduralModel& model, const SampleOptions& options, const std::string& dir,
                    size_t k, size_t m) {
  if (pool_shard_done(model, options, dir, k, m)) return;
  const auto [first, end] = pool_shard_range(options, k, m);
  nlohmann::json params = nlohmann::json::array(), features = nlohmann::json::array();
  const PoolFeatures computed = pool_features(model, options, first, end - first);
  for (size_t i = 0; i < computed.params.size(); ++i) {
    params.push_back(computed.params[i]);
    features.push_back(computed.features[i]);
  }
  const nlohmann::json j{{"format", "procspace-pool-shard"},
                         {"version", 1},
                         {"key", pool_shard_key(model, options)},
                         {"first", first},
                         {"params", params},
                         {"features", features}};
  write_file_atomically(pool_shard_path(dir, k, m), j.dump() + "\n");
}

KnownFeatures read_pool_shards(const ProceduralModel& model, const SampleOptions& options,
                               const std::string& dir) {
  KnownFeatures known;
  const std::string key = pool_shard_key(model, options);
  if (std::filesystem::is_directory(dir))
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      if (entry.path().filename().string().rfind("pool-", 0) == 0 && entry.path().extension() == ".json")
        known.merge(read_pool_shard(entry.path().string(), key, model.spec().size()).known);
  return known;
}

namespace {

PoolSource pool_source(const ProceduralModel& model, const std::string& prior, const std::string& landmarks,
                       double kde_fraction) {
  PoolSource pool;
  pool.prior = parse_prior(prior);
  pool.kde_fraction = kde_fraction;
  if (!landmarks.empty()) {
    pool.landmarks = kde::LandmarkStore(landmarks).normalized(model);
    pool.landmarks_path = landmarks;
  }
  if (kde_fraction > 0.0 && landmarks.empty()) throw Error("--kde-fraction needs --kde-landmarks FILE");
  return pool;
}

void add_sample(CLI::App& app) {
  struct Args {
    std::string model, out;
    size_t target = 0, max_iter = 12, batch = 0;
    uint64_t seed = 1;
    double w = 0.5;
    int threads = 2;
    std::string rule = "probability", prior = "design", landmarks;
    std::string pool_shard, shards;  // --pool-shard K/M into --shards, or the pool's features from --shards
    double probability_power = 0.0, kde_fraction = 0.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub =
      add_command(app, "sample", "C-tree sampling of a model's shape space into a dataset folder", [args] {
        const ProceduralModel& model = procspace::model(args->model);
        if (args->pool_shard.empty() && args->out.empty())
          throw Error("--out is required (or --pool-shard with --shards)");
        if (!args->pool_shard.empty() && args->shards.empty())
          throw Error("--pool-shard needs --shards, the folder its shard goes into");
        check_outputs({{"--kde-landmarks", args->landmarks}}, {{"--out", args->out, OutputKind::kFolder}});
        SampleOptions options;
        options.sampler.target = args->target;
        options.sampler.batch = args->batch;
        options.sampler.seed = args->seed;
        options.sampler.w = args->w;
        options.sampler.max_iterations = args->max_iter;
        options.sampler.rule = subsample_rule(args->rule);
        options.sampler.probability_power = args->probability_power;
        options.pool = pool_source(model, args->prior, args->landmarks, args->kde_fraction);
        options.threads = args->threads;
        const CancelScope cancel;
        if (!args->pool_shard.empty()) {
          const size_t slash = args->pool_shard.find('/');
          const size_t k = std::stoul(args->pool_shard.substr(0, slash)),
                       m = std::stoul(args->pool_shard.substr(slash + 1));
          create_output_folder("--shards", args->shards);
          run_pool_shard(model, options, args->shards, k, m);
          fmt::print("pool features {}/{} -> {}\n", k, m, pool_shard_path(args->shards, k, m));
          return;
        }
        const KnownFeatures known =
            args->shards.empty() ? KnownFeatures{} : read_pool_shards(model, options, args->shards);
        options.known_features = &known;
        const SampleResult sampled = sample_with_progress(model, options);
        const Dataset& dataset = sampled.dataset;
        save_dataset(dataset, args->out);
        fmt::print(
            "{} samples ({} prior{}) from a pool of {} in {} iterations{} -> {}\n", dataset.rows(),
            dataset.prior,
            dataset.kde_fraction > 0 ? fmt::format(", {:.0f}% KDE draws", 100 * dataset.kde_fraction) : "",
            dataset.pool_size, dataset.iterations(),
            dataset.converged ? "" : " (iteration cap, eq. 2 not met)", args->out);
        fmt::print(
            "spread: selected E = {:.6g}, nn CV = {:.3f}; pool draws (first {}) E = {:.6g}, nn CV = {:.3f}\n",
            sampled.selected_spread.energy, sampled.selected_spread.nn_cv, dataset.rows(),
            sampled.pool_spread.energy, sampled.pool_spread.nn_cv);
      });
  add_model_argument(sub, args->model);
  sub->add_option("--target", args->target, "samples in the dataset (N)")
      ->required()
      ->check(whole(4, kMaxSamples));
  sub->add_option("--out", args->out, "dataset folder (required unless --pool-shard)");
  sub->add_option("--shards", args->shards,
                  "pool feature shards: those in this folder with the same pool are not computed again");
  sub->add_option("--pool-shard", args->pool_shard,
                  "K/M: compute only part K of M of the first iteration's pool features, into --shards")
      ->check(CLI::Validator(
          [](std::string& text) {
            const size_t slash = text.find('/');
            const auto is_count = [](const std::string& t) {
              return !t.empty() && t.size() <= 6 && std::all_of(t.begin(), t.end(), ::isdigit) &&
                     std::stoul(t) > 0;
            };
            if (slash == std::string::npos || !is_count(text.substr(0, slash)) ||
                !is_count(text.substr(slash + 1)) ||
                std::stoul(text.substr(0, slash)) > std::stoul(text.substr(slash + 1)))
              return std::string("'" + text + "' is not K/M with 1 <= K <= M");
            return std::string();
          },
          "K/M"));
  sub->add_option("--seed", args->seed, "master seed")->check(seed());
  sub->add_option("--w", args->w, "eq. 2 weight, 0 < w < 1")->check(finite(0.0, 0.999, true));
  sub->add_option("--max-iter", args->max_iter, "iteration cap")->check(whole(1, 1000));
  sub->add_option("--batch", args->batch, "new samples per iteration (default target / 2)")
      ->check(whole(1, kMaxSamples));
  sub->add_option("--threads", args->threads, "feature extraction threads (and the C-trees' cut search)")
      ->check(whole(1, kMaxThreads));
  sub->add_option("--rule", args->rule, "subsampling: probability (eq. 1 draws) or energy (eq. 4 thinning)")
      ->check(CLI::IsMember({"energy", "probability"}))
      ->capture_default_str();
  sub->add_option("--probability-power", args->probability_power,
                  "energy rule: exponent of m P_i (eq. 1) beside e_i (eq. 4); 0 = energy alone")
      ->check(finite(0.0, 100.0));
  sub->add_option("--prior", args->prior, "pool draws: design (the model's design prior) or uniform")
      ->check(CLI::IsMember({"design", "uniform"}))
      ->capture_default_str();
  sub->add_option("--kde-landmarks", args->landmarks, "landmark store whose KDE adds draws to the pool")
      ->check(CLI::ExistingFile);
  sub->add_option("--kde-fraction", args->kde_fraction, "share of pool draws from the landmarks' KDE")
      ->check(finite(0.0, 1.0));
}

void add_ctree_plot(CLI::App& app) {
  struct Args {
    std::string dataset, out;
    int size = 1024;
    size_t thumbnails = 24;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub =
      add_command(app, "ctree-plot", "draw a dataset's C-tree radially, selected samples in red", [args] {
        check_outputs({{"dataset", args->dataset}}, {{"--out", args->out, OutputKind::kFile, {".png"}}});
        const Dataset dataset = load_dataset(args->dataset);
        const CTree tree = parse_newick(dataset.ctree_newick);
        std::vector<bool> selected(tree.n_leaves, false);
        std::map<std::string, size_t> leaf_of;
        for (size_t i = 0; i < tree.n_leaves; ++i) leaf_of[tree.labels[i]] = i;
        for (size_t pool_index : dataset.selected_leaves) {
          const auto it = leaf_of.find(std::to_string(pool_index));
          if (it == leaf_of.end())
            throw FormatError(
                fmt::format("{}: selected leaf {} is not in the C-tree", args->dataset, pool_index));
          selected[it->second] = true;
        }
        // Thumbnails: leaf labels are pool indices, and pool sample k is the draw of sample_seed(seed, k).
        const ProceduralModel& model = procspace::model(dataset.model);
        const DrawFn draw = make_pool_draw(
            model, pool_source(model, dataset.prior, dataset.kde_landmarks, dataset.kde_fraction));
        std::unique_ptr<Renderer> renderer = args->thumbnails > 0 ? make_offscreen_renderer() : nullptr;
        const View view = model.frontal() ? front_view() : three_quarter_view();
        const LeafThumbnailFn thumbnail = [&](size_t leaf) {
          const uint64_t seed = sample_seed(dataset.seed, std::stoull(tree.labels[leaf]));
          const Mesh mesh = model.generate(model.spec().denormalize(draw(seed)));
          return renderer->shaded(mesh, view, 96, 96);
        };
        write_png(plot_ctree(tree, selected, thumbnail, args->thumbnails, args->size), args->out);
        fmt::print("{} leaves, {} selected, {} thumbnails -> {}\n", tree.n_leaves, dataset.rows(),
                   std::min(args->thumbnails, tree.n_leaves), args->out);
      });
  sub->add_option("dataset", args->dataset, "dataset folder")->required();
  sub->add_option("--out", args->out, "PNG file")->required();
  sub->add_option("--size", args->size, "image side in pixels")->check(whole(64, 8192));
  sub->add_option("--thumbnails", args->thumbnails, "rendered shapes around the tree (0: none)")
      ->check(whole(0, 1000));
}

}  // namespace

SubsampleRule subsample_rule(const std::string& name) {
  return name == "energy" ? SubsampleRule::kEnergyThinning : SubsampleRule::kProbability;
}

SampleResult sample_with_progress(const ProceduralModel& model, const SampleOptions& options,
                                  const StageProgress& stage) {
  const ProgressFn progress = [&](const SamplerProgress& p) {
    const std::string tree = p.quartets > 0
                                 ? fmt::format(", C-tree of {} with {} quartets", p.ctree_size, p.quartets)
                                 : fmt::format(", {} shapes thinned", p.ctree_size);
    fmt::print(stderr, "iteration {}: pool {}{}, E = {:.6g}, {:.1f} s elapsed, ETA <= {:.0f} s{}\n",
               p.iteration, p.pool_size, tree, p.energy, p.elapsed_seconds, p.eta_seconds, stage.suffix());
    if (!p.message.empty()) fmt::print(stderr, "{}\n", p.message);
  };
  Progress line;
  // The stage's share done, by features extracted: the first pool is 2 N, each later iteration N / 2 more,
  // and a design-prior pool usually meets eq. 2 at about 3 N (docs/BENCHMARKS.md).
  size_t features_before = 0;
  const double expected = 3.0 * static_cast<double>(options.sampler.target);
  const BatchProgressFn batch = [&](size_t done, size_t total) {
    stage(std::min(0.95, static_cast<double>(features_before + done) / expected));
    const std::string text = fmt::format("  features {}/{}{}", done, total, stage.suffix());
    if (done == total) {
      line.finish(text);
      features_before += total;
    } else {
      line.update(text);
    }
  };
  try {
    return sample_dataset(model, options, progress, batch, &cancel_flag());
  } catch (const CancelledError&) {
    throw CancelledError("sampling cancelled (Ctrl-C); no dataset written");
  }
}

void add_sampling_commands(CLI::App& app) {
  add_qmc(app);
  add_sample(app);
  add_ctree_plot(app);
}

}  // namespace procspace::cli
