// qmc, sample, ctree-plot: thin wrappers over procspace::sampling.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <map>
#include <memory>

#include "commands.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/ctree.hpp"
#include "procspace/sampling/ctree_plot.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/sampling/qmc.hpp"
#include "procspace/sampling/sampler.hpp"

namespace procspace::cli {
namespace {

std::atomic<bool> g_cancel{false};

extern "C" void on_sigint(int) {
  g_cancel.store(true);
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

void add_sample(CLI::App& app) {
  struct Args {
    std::string model, out;
    size_t target = 0, max_iter = 12, batch = 0;
    uint64_t seed = 1;
    double w = 0.5;
    int threads = 2;
    std::string rule = "energy";
    double probability_power = 0.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub =
      add_command(app, "sample", "C-tree sampling of a model's shape space into a dataset folder", [args] {
        const ProceduralModel& model = procspace::model(args->model);
        check_outputs({}, {{"--out", args->out, OutputKind::kFolder}});
        FeatureOptions feature_options;
        std::unique_ptr<FeatureExtractor> extractor = make_feature_extractor(args->model, feature_options);
        SamplerOptions options;
        options.dimension = model.spec().size();
        options.target = args->target;
        options.batch = args->batch;
        options.seed = args->seed;
        options.w = args->w;
        options.max_iterations = args->max_iter;
        options.rule =
            args->rule == "probability" ? SubsampleRule::kProbability : SubsampleRule::kEnergyThinning;
        options.probability_power = args->probability_power;
        g_cancel.store(false);
        const auto previous = std::signal(SIGINT, on_sigint);
        const FeatureFn features = [&](const std::vector<std::vector<double>>& unit) {
          std::vector<FeatureVector> out;
          constexpr size_t kChunk = 64;  // check Ctrl-C between chunks
          for (size_t start = 0; start < unit.size(); start += kChunk) {
            if (g_cancel.load()) throw CancelledError("sampling cancelled (Ctrl-C); no dataset written");
            std::vector<Params> raw;
            for (size_t i = start; i < std::min(unit.size(), start + kChunk); ++i)
              raw.push_back(model.spec().denormalize(unit[i]));
            for (auto& f : extract_features(model, raw, feature_options, args->threads))
              out.push_back(std::move(f));
            fmt::print(stderr, "\r  features {}/{}", std::min(unit.size(), start + kChunk), unit.size());
          }
          fmt::print(stderr, "\n");
          return out;
        };
        const FeatureDistanceFn distance = [&](const FeatureVector& a, const FeatureVector& b) {
          return double(extractor->distance(a, b));
        };
        const ProgressFn progress = [](const SamplerProgress& p) {
          const std::string tree =
              p.quartets > 0 ? fmt::format(", C-tree of {} with {} quartets", p.ctree_size, p.quartets)
                             : fmt::format(", {} shapes thinned", p.ctree_size);
          fmt::print(stderr, "iteration {}: pool {}{}, E = {:.6g}, {:.1f} s elapsed, ETA <= {:.0f} s\n",
                     p.iteration, p.pool_size, tree, p.energy, p.elapsed_seconds, p.eta_seconds);
          if (!p.message.empty()) fmt::print(stderr, "{}\n", p.message);
        };
        SamplerResult result;
        try {
          result = run_ctree_sampler(options, features, distance, progress, &g_cancel);
        } catch (const CancelledError&) {
          std::signal(SIGINT, previous);
          throw CancelledError("sampling cancelled (Ctrl-C); no dataset written");
        }
        std::signal(SIGINT, previous);
        save_dataset(make_dataset(result, options, model.name(), model.spec().hash(), extractor->layout()),
                     args->out);
        fmt::print("{} samples from a pool of {} in {} iterations{} -> {}\n", result.selected.size(),
                   result.pool_seeds.size(), result.iterations(),
                   result.converged ? "" : " (iteration cap, eq. 2 not met)", args->out);
        fmt::print(
            "spread: selected E = {:.6g}, nn CV = {:.3f}; uniform parameters (first {} drawn) E = {:.6g}, "
            "nn CV = {:.3f}\n",
            result.selected_spread.energy, result.selected_spread.nn_cv, result.selected.size(),
            result.uniform_spread.energy, result.uniform_spread.nn_cv);
      });
  sub->add_option("model", args->model, "model name (containers, trees)")->required();
  sub->add_option("--target", args->target, "samples in the dataset (N)")
      ->required()
      ->check(whole(4, kMaxSamples));
  sub->add_option("--out", args->out, "dataset folder")->required();
  sub->add_option("--seed", args->seed, "master seed")->check(seed());
  sub->add_option("--w", args->w, "eq. 2 weight, 0 < w < 1")->check(finite(0.0, 0.999, true));
  sub->add_option("--max-iter", args->max_iter, "iteration cap")->check(whole(1, 1000));
  sub->add_option("--batch", args->batch, "new samples per iteration (default target / 2)")
      ->check(whole(1, kMaxSamples));
  sub->add_option("--threads", args->threads, "feature extraction threads")->check(whole(1, kMaxThreads));
  sub->add_option("--rule", args->rule, "subsampling: energy (eq. 4 thinning) or probability (eq. 1 draws)")
      ->check(CLI::IsMember({"energy", "probability"}));
  sub->add_option("--probability-power", args->probability_power,
                  "energy rule: exponent of m P_i (eq. 1) beside e_i (eq. 4); 0 = energy alone")
      ->check(finite(0.0, 100.0));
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
        // Thumbnails: leaf labels are pool indices, and pool sample k is sample_seed(dataset seed, k).
        const ProceduralModel& model = procspace::model(dataset.model);
        std::unique_ptr<Renderer> renderer = args->thumbnails > 0 ? make_offscreen_renderer() : nullptr;
        const View view = dataset.model == "trees" ? front_view() : three_quarter_view();
        const LeafThumbnailFn thumbnail = [&](size_t leaf) {
          const uint64_t seed = sample_seed(dataset.seed, std::stoull(tree.labels[leaf]));
          const Mesh mesh =
              model.generate(model.spec().denormalize(unit_params_from_seed(seed, model.spec().size())));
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

void add_sampling_commands(CLI::App& app) {
  add_qmc(app);
  add_sample(app);
  add_ctree_plot(app);
}

}  // namespace procspace::cli
