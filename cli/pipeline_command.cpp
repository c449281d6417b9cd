// pipeline: sample -> c search -> train ours and the baseline, cv -> eval -> pictures, as resumable stages
// (train/pipeline.hpp) of the commands that do each step; stages whose inputs are done run at once, on
// --parallel cores.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "commands.hpp"
#include "procspace/features/image.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/train/pipeline.hpp"
#include "procspace/train/report.hpp"
#include "progress.hpp"
#include "shard_executor.hpp"
#include "train_commands.hpp"

namespace procspace::cli {
namespace {

using namespace procspace::train;

struct PipelineArgs {
  std::string model, out;
  size_t target = 400, max_iter = 12;  // as procspace sample
  uint64_t seed = 1;
  int threads = 2, parallel = 2, epochs = 200, search_epochs = 60, folds = 10, cv_epochs = 60, grid_count = 6,
      tile = 128;
  int patience = kDefaultPatience, final_patience = 0;  // c search and cv; the bundles' own trainings
  double code_noise = 0.0;                              // every training's fine-tuning
  int latent_grid = 10, yardstick = 200;                // eval's latent quality
  std::vector<int> densities{3, 4, 5, 6};
  std::string prior = "design", rule = "probability";  // the sampler's pool and step (3)
  std::string model_file;                              // --model-file, for the shard commands
  std::string executor = "local", partition;           // where the shards run; Slurm's partition
  int max_jobs = 0;                                    // Slurm array tasks at once (0: no limit)
};

nlohmann::json read_json_file(const std::string& path) {
  return parse_json(read_file(path), path);
}

void run_pipeline_command(const PipelineArgs& a) {
  const CancelScope cancel;
  const ProceduralModel& m = model(a.model);
  if (a.executor != "slurm" && (!a.partition.empty() || a.max_jobs > 0))
    throw Error("--partition and --max-jobs are options of --executor slurm");
  if (a.folds > static_cast<int>(a.target))
    throw Error(fmt::format("--folds {} is above --target {}", a.folds, a.target));
  check_outputs({}, {{"--out", a.out, OutputKind::kFolderInto}});
  create_output_folder("--out", a.out);
  const std::filesystem::path dir(a.out);
  const std::string dataset_dir = (dir / "dataset").string(), bundle_dir = (dir / "bundle").string(),
                    baseline_dir = (dir / "baseline").string(), cv_json = (dir / "cv.json").string(),
                    eval_json = (dir / "eval.json").string(),
                    c_search_json = (dir / "c-search.json").string();
  const std::string hash = m.spec().hash();
  auto png = [&](const std::string& name) { return (dir / name).string(); };
  // The c search's candidates and cv's folds x modes are shards (train/shards.hpp), in this process or as
  // Slurm array tasks running `procspace train --c-candidate` and `procspace cv --fold` (docs/SCALING.md).
  const std::filesystem::path shared = std::filesystem::absolute(dir);
  // The run's cores: --parallel slots, held by the stages that train or render themselves (one each) and by
  // each local shard task; stages whose inputs are done run at once on them (train/pipeline.hpp).
  SlotPool slots(a.parallel);
  std::shared_ptr<ShardExecutor> executor;
  if (a.executor == "slurm")
    executor = slurm_executor({a.partition, a.max_jobs, (shared / "slurm").string(),
                               std::filesystem::read_symlink("/proc/self/exe").string()});
  else
    executor = local_executor(a.parallel, &slots);

  // The run's ETA (run_pipeline tells it the plan and each stage's start and end; the stages their share
  // done). Stages running at once label their training lines.
  PipelineEta eta;
  const auto stage_progress = [&eta](const std::string& stage) {
    return StageProgress{[&eta, stage](double f) { eta.progress(stage, f); }, [&eta] { return eta.text(); },
                         stage};
  };

  // Stage outputs read by later stages, loaded on first use (by whichever stage comes first).
  std::mutex data_mutex;
  std::unique_ptr<TrainingData> data;
  auto training_data = [&]() -> const TrainingData& {
    const std::lock_guard<std::mutex> lock(data_mutex);
    if (!data) data = std::make_unique<TrainingData>(read_training_data(dataset_dir));
    return *data;
  };
  TrainArgs train;
  train.epochs = a.epochs, train.search_epochs = a.search_epochs, train.threads = 1, train.seed = a.seed;
  train.patience = a.patience, train.final_patience = a.final_patience, train.parallel = a.parallel;
  train.code_noise = a.code_noise;
  TrainArgs cv_train = train;
  cv_train.epochs = a.cv_epochs;
  const std::string shared_dataset = (shared / "dataset").string();
  const Shards c_search = make_shards((shared / "shards" / "c-search").string(), "train", shared_dataset,
                                      train, {"--search-epochs", std::to_string(a.search_epochs)}, executor);
  const Shards cv = make_shards((shared / "shards" / "cv").string(), "cv", shared_dataset, cv_train,
                                {"--c-from", (shared / "c-search.json").string()}, executor);
  // In the stage keys only when set, so the runs from before the option resume as they were.
  const std::string noise_key = a.code_noise > 0.0 ? fmt::format(" code_noise={}", a.code_noise) : "";
  EvalArgs eval;
  eval.bundle = bundle_dir, eval.baseline = baseline_dir, eval.densities = a.densities, eval.json = eval_json;
  // eval's feature workers: as many as the slots it holds.
  const int eval_slots = std::min(a.threads, a.parallel);
  eval.plot = png("dn.png"), eval.reach_sheet = png("reach.png"), eval.threads = eval_slots;
  eval.grid = a.latent_grid, eval.yardstick = a.yardstick;
  const std::vector<double> figure10_direction{std::sqrt(.25), std::sqrt(.40), std::sqrt(.35)};

  // On Slurm, the features of the sampler's first pool (2 x target draws) are shards of 50 draws, computed
  // by `procspace sample --pool-shard` tasks; here the sampler extracts them itself, with the same numbers.
  const auto pool_features_on = [&](const SampleOptions& options) {
    if (a.executor != "slurm") return KnownFeatures{};
    constexpr size_t kDrawsPerShard = 50;
    const std::string pool_dir = (shared / "shards" / "pool").string();
    std::filesystem::create_directories(pool_dir);
    const size_t parts = (2 * a.target + kDrawsPerShard - 1) / kDrawsPerShard;
    std::vector<std::string> head{"sample"};
    if (a.model_file.empty())
      head.push_back(a.model);
    else
      head.insert(head.end(), {"--model-file", std::filesystem::absolute(a.model_file).string()});
    head.insert(head.end(), {"--target", std::to_string(a.target), "--seed", std::to_string(a.seed),
                             "--prior", a.prior, "--threads", "1", "--shards", pool_dir});
    std::vector<ShardTask> tasks;
    for (size_t k = 1; k <= parts; ++k) {
      ShardTask task{fmt::format("pool features {}/{}", k, parts), head, {}, {}};
      task.command.insert(task.command.end(), {"--pool-shard", fmt::format("{}/{}", k, parts)});
      task.run = [&, k] { run_pool_shard(m, options, pool_dir, k, parts); };
      task.done = [&, k] { return pool_shard_done(m, options, pool_dir, k, parts); };
      tasks.push_back(std::move(task));
    }
    executor->run("pool", tasks);
    return read_pool_shards(m, options, pool_dir);
  };

  std::vector<PipelineStage> stages;
  stages.push_back({"dataset",
                    fmt::format("model={} spec={} target={} max_iter={} seed={} prior={} rule={}", a.model,
                                hash, a.target, a.max_iter, a.seed, a.prior, a.rule),
                    {},
                    [&] {
                      const Dataset d = load_dataset(dataset_dir, hash);
                      if (d.model != a.model || d.rows() != a.target)
                        throw FormatError(fmt::format("{} holds {} rows of '{}', not {} of '{}'", dataset_dir,
                                                      d.rows(), d.model, a.target, a.model));
                    },
                    [&] {
                      data.reset();
                      SampleOptions options;
                      options.sampler.target = a.target;
                      options.sampler.seed = a.seed;
                      options.sampler.max_iterations = a.max_iter;
                      options.sampler.rule = subsample_rule(a.rule);
                      options.pool.prior = parse_prior(a.prior);
                      options.threads = a.threads;
                      const KnownFeatures known = pool_features_on(options);
                      options.known_features = &known;
                      const Dataset d = sample_with_progress(m, options, stage_progress("dataset")).dataset;
                      save_dataset(d, dataset_dir);
                      return fmt::format("{} rows from a pool of {} in {} iterations{}", d.rows(),
                                         d.pool_size, d.iterations(), d.converged ? "" : " (cap)");
                    }});
  auto check_bundle = [&](const std::string& bdir, InputMode inputs) {
    const Bundle b = read_bundle(bdir, hash);
    const TrainingData& t = training_data();
    if (b.inputs != inputs || b.architecture.param_dim != t.params.cols() ||
        (inputs == InputMode::kParamsAndFeatures && b.architecture.feature_dim != t.features.cols()))
      throw FormatError(fmt::format("{} does not fit the dataset ({} inputs, {} params, {} features)", bdir,
                                    to_string(b.inputs), b.architecture.param_dim,
                                    b.architecture.feature_dim));
    return b;
  };
  // The c search's chosen c is what the bundle and cv read (cv needs no bundle): they and the baseline train
  // at once.
  stages.push_back(
      {"c-search",
       fmt::format("search_epochs={} seed={} patience={}{}", a.search_epochs, a.seed, a.patience, noise_key),
       {"dataset"},
       [&] {
         read_c_search(c_search_json);
         read_png(png("c-search.png"));
       },
       [&] {
         std::filesystem::create_directories(c_search.dir);
         const CSearchResult r = search_c_and_plot(training_data(), train, png("c-search.png"), &c_search,
                                                   stage_progress("c-search"));
         write_c_search(r, c_search_json);
         return fmt::format("c = {:.3g} ({} steps)", r.best_c, r.steps.size());
       }});
  stages.push_back(
      {"bundle",
       fmt::format("epochs={} seed={} final_patience={}{}", a.epochs, a.seed, a.final_patience, noise_key),
       {"dataset", "c-search"},
       [&] {
         check_bundle(bundle_dir, InputMode::kParamsAndFeatures);
         read_png(png("loss.png"));
       },
       [&] {
         const CSearchResult r = read_c_search(c_search_json);
         const Bundle b = train_with_c_and_write(training_data(), train, r.best_c, c_search_steps(r),
                                                 bundle_dir, png("loss.png"), stage_progress("bundle"));
         const ReconstructionErrors e = reconstruction_errors(b, training_data());
         return fmt::format("c = {:.3g}; training param MSE {:.3f}, feature MSE {:.3f}", b.c, e.param_mse,
                            e.feature_mse);
       }});
  stages.push_back(
      {"baseline",
       fmt::format("epochs={} seed={} final_patience={}{}", a.epochs, a.seed, a.final_patience, noise_key),
       {"dataset"},
       [&] {
         check_bundle(baseline_dir, InputMode::kParams);
         read_png(png("baseline-loss.png"));
       },
       [&] {
         TrainArgs base = train;
         base.inputs = "params";
         const Bundle b = train_with_c_and_write(training_data(), base, 0.0, {}, baseline_dir,
                                                 png("baseline-loss.png"), stage_progress("baseline"));
         return fmt::format("training param MSE {:.3f}", reconstruction_errors(b, training_data()).param_mse);
       }});
  stages.push_back(
      {"cv",
       fmt::format("folds={} epochs={} patience={}{}", a.folds, a.cv_epochs, a.patience, noise_key),
       {"dataset", "c-search"},
       [&] {
         const nlohmann::json j = read_json_file(cv_json);
         if (j.at("folds").get<int>() != a.folds)
           throw FormatError(
               fmt::format("{} has {} folds, not {}", cv_json, j.at("folds").get<int>(), a.folds));
         for (const char* mode : {"features", "params", "both", "none"})
           if (!std::isfinite(j.at("normalized").at(mode).get<double>()))
             throw FormatError(fmt::format("{}: normalized.{} is not finite", cv_json, mode));
       },
       [&] {
         // The c search's c: exactly our bundle's.
         const TrainOptions o = cv_options(cv_train, read_c_search(c_search_json).best_c);
         std::filesystem::create_directories(cv.dir);
         const CrossValidationResult r =
             cv_and_write(training_data(), o, a.folds, cv_json, &cv, stage_progress("cv"));
         std::string line;
         for (const auto& [mode, v] : r.normalized) line += fmt::format("{} {:.3f}  ", to_string(mode), v);
         return line;
       }});
  stages.push_back({"eval",
                    fmt::format("densities={} latent_grid={} yardstick={}", fmt::join(a.densities, ","),
                                eval.grid, eval.yardstick),
                    {"bundle", "baseline"},
                    [&] {
                      const nlohmann::json j = read_json_file(eval_json);
                      std::vector<int> got;
                      for (const auto& row : j.at("densities")) got.push_back(row.at("density").get<int>());
                      if (got != a.densities)
                        throw FormatError(fmt::format("{}: other densities", eval_json));
                      if (!j.contains("latent_quality"))
                        throw FormatError(fmt::format("{}: no latent_quality", eval_json));
                      read_png(png("dn.png"));
                      read_png(png("reach.png"));
                    },
                    [&] {
                      const Bundle base = read_bundle(baseline_dir, hash);
                      const nlohmann::json j = eval_and_write(read_bundle(bundle_dir, hash), &base, eval);
                      std::string line = "D_N";
                      for (const auto& row : j.at("densities"))
                        line += fmt::format(" {:.2f}", row.at("D_N").get<double>());
                      line += "; at equal variety";
                      for (const auto& row : j.at("densities"))
                        line += fmt::format(" {:.2f}", row.at("D_N_relative").get<double>());
                      return line;
                    }});
  stages.push_back({"grids",
                    fmt::format("count={} tile={}", a.grid_count, a.tile),
                    {"bundle", "baseline"},
                    [&] {
                      read_png(png("grid-slice.png"));
                      read_png(png("grid-line.png"));
                    },
                    [&] {
                      const Bundle ours = read_bundle(bundle_dir, hash),
                                   base = read_bundle(baseline_dir, hash);
                      GridArgs g;
                      g.count = a.grid_count, g.size = a.tile, g.out = png("grid-slice.png");
                      grid_and_write(ours, &base, g);
                      g.count = 2 * a.grid_count, g.out = png("grid-line.png");
                      g.direction = fmt::format("{},{},{}", figure10_direction[0], figure10_direction[1],
                                                figure10_direction[2]);
                      if (ours.architecture.code != 3) g.direction = "1,1";
                      grid_and_write(ours, &base, g);
                      return std::string("grid-slice.png, grid-line.png");
                    }});

  // The ETA's guess of each stage's work before it runs, in seconds of both cores at the defaults
  // (docs/BENCHMARKS.md, issue 15), scaled by the options that set how much work it does; the slots each
  // holds itself (0: its shard tasks take theirs).
  const double rows = static_cast<double>(a.target) / 1000.0;
  const std::map<std::string, std::pair<double, int>> weights{
      {"dataset", {70.0 * rows, std::min(a.threads, a.parallel)}},
      {"c-search", {20.0 * rows * a.search_epochs / 60.0, 0}},
      {"bundle", {15.0 * rows * a.epochs / 200.0, 1}},
      {"baseline", {3.0 * rows * a.epochs / 200.0, 1}},
      {"cv", {150.0 * rows * a.folds / 10.0 * a.cv_epochs / 60.0, 0}},
      {"eval", {37.0 * std::pow(a.latent_grid / 10.0, 3.0), eval_slots}},
      {"grids", {1.0, 1}}};
  for (PipelineStage& s : stages) {
    s.weight = std::max(1e-3, weights.at(s.name).first);
    s.slots = weights.at(s.name).second;
  }

  const auto start = std::chrono::steady_clock::now();
  const PipelineLog log{[](const std::string& line) {
                          fmt::print("{}\n", line);
                          std::fflush(stdout);  // stage lines show at once when stdout is a file or a pipe
                        },
                        [](const std::string& line) { fmt::print(stderr, "{}\n", line); }, &eta};
  // Lines from stages running at once: whole lines, never one redrawn in place.
  set_whole_progress_lines(true);
  struct WholeLinesOff {
    ~WholeLinesOff() { set_whole_progress_lines(false); }
  } whole_lines_off;
  const std::vector<StageReport> reports =
      run_pipeline(stages, (dir / "pipeline.json").string(), log, &slots);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print("\npipeline {} -> {} ({} wall)\n", a.model, a.out, format_duration(wall));
  fmt::print("{:<9} {:<5} {:>9}  {}\n", "stage", "", "time", "result");
  for (const StageReport& r : reports)
    fmt::print("{:<9} {:<5} {:>9}  {}\n", r.name, r.ran ? "ran" : "kept", format_duration(r.seconds),
               r.summary);
  fmt::print("report: {}\n", write_run_report(a.out));
}

}  // namespace

void add_pipeline_command(CLI::App& app) {
  auto pipe = std::make_shared<PipelineArgs>();
  CLI::App* pipeline = add_command(
      app, "pipeline", "sample -> c search -> train ours and the baseline, cv -> eval -> pictures, resumable",
      [pipe] { run_pipeline_command(*pipe); });
  add_model_argument(pipeline, pipe->model);
  pipeline->get_option("--model-file")->each([pipe](const std::string& path) { pipe->model_file = path; });
  pipeline->add_option("--out", pipe->out, "output folder")->required();
  pipeline->add_option("--target", pipe->target, "samples in the dataset")
      ->capture_default_str()
      ->check(whole(8, kMaxSamples));
  pipeline->add_option("--max-iter", pipe->max_iter, "sampler iteration cap")
      ->capture_default_str()
      ->check(whole(1, 1000));
  pipeline->add_option("--seed", pipe->seed, "master seed")->capture_default_str()->check(seed());
  pipeline->add_option("--prior", pipe->prior, "sampler pool: design (the model's design prior) or uniform")
      ->check(CLI::IsMember({"design", "uniform"}))
      ->capture_default_str();
  pipeline->add_option("--rule", pipe->rule, "sampler step (3): probability (eq. 1 draws) or energy (eq. 4)")
      ->check(CLI::IsMember({"energy", "probability"}))
      ->capture_default_str();
  pipeline->add_option("--threads", pipe->threads, "feature extraction workers (and the C-trees' cut search)")
      ->capture_default_str()
      ->check(whole(1, kMaxThreads));
  pipeline
      ->add_option(
          "--parallel", pipe->parallel,
          "cores the stages share: trainings at once (c candidates, cv folds and modes, the bundle and "
          "the baseline), one thread each")
      ->capture_default_str()
      ->check(whole(1, kMaxThreads));
  pipeline->add_option("--epochs", pipe->epochs, "fine-tuning epochs (layer-wise: half)")
      ->capture_default_str()
      ->check(whole(1, kMaxEpochs));
  pipeline->add_option("--search-epochs", pipe->search_epochs, "fine-tuning epochs per c candidate")
      ->capture_default_str()
      ->check(whole(1, kMaxEpochs));
  pipeline->add_option("--patience", pipe->patience, "early stopping of the c search and cv (0: off)")
      ->capture_default_str()
      ->check(whole(0, kMaxEpochs));
  pipeline
      ->add_option("--final-patience", pipe->final_patience,
                   "early stopping of the bundle's and baseline's own trainings (0: every epoch)")
      ->capture_default_str()
      ->check(whole(0, kMaxEpochs));
  pipeline
      ->add_option("--code-noise", pipe->code_noise,
                   "sd of normal noise on the code while fine-tuning, every training (0: none)")
      ->capture_default_str()
      ->check(finite(0.0, 1.0));
  pipeline->add_option("--folds", pipe->folds, "cross-validation folds")
      ->capture_default_str()
      ->check(whole(2, 1000));
  pipeline->add_option("--cv-epochs", pipe->cv_epochs, "fine-tuning epochs per fold")
      ->capture_default_str()
      ->check(whole(1, kMaxEpochs));
  add_densities_option(pipeline, pipe->densities, "eq. 7 grid densities")
      ->default_str(fmt::format("{}", fmt::join(pipe->densities, ",")));
  pipeline
      ->add_option("--latent-grid", pipe->latent_grid, "eval's latent quality: grid points per latent axis")
      ->capture_default_str()
      ->check(whole(2, kMaxDensity));
  pipeline->add_option("--yardstick", pipe->yardstick, "eval's latent quality: uniform shapes in the unit")
      ->capture_default_str()
      ->check(whole(2, 100000));
  pipeline
      ->add_option(
          "--executor", pipe->executor,
          "where the c search's candidates and cv's folds x modes run: local (this process) or slurm "
          "(job arrays; --out on a file system the nodes share)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  pipeline->add_option("--partition", pipe->partition, "Slurm partition (default: the cluster's)");
  pipeline->add_option("--max-jobs", pipe->max_jobs, "Slurm array tasks running at once (0: no limit)")
      ->capture_default_str()
      ->check(whole(0, 100000));
  pipeline->add_option("--grid-count", pipe->grid_count, "shapes per slice axis (twice as many on the line)")
      ->capture_default_str()
      ->check(whole(2, 12));
  pipeline->add_option("--tile", pipe->tile, "grid tile size in pixels")
      ->capture_default_str()
      ->check(whole(32, 512));
}

}  // namespace procspace::cli
