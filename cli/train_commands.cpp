// train, encode, decode, cv: the autoencoder commands (train/ library).
#include "train_commands.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "commands.hpp"
#include "procspace/features/image.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/mesh_io.hpp"
#include "procspace/models/params_io.hpp"
#include "procspace/train/latent_quality.hpp"
#include "procspace/train/pipeline.hpp"
#include "procspace/train/plot.hpp"
#include "procspace/train/shards.hpp"
#include "progress.hpp"

namespace procspace::cli {

using namespace procspace::train;

namespace {

// Stage, epoch, loss, ETA of a training run.
std::string training_line(const TrainProgress& p) {
  constexpr int kWidth = 24;
  const int filled = p.epochs > 0 ? p.epoch * kWidth / p.epochs : kWidth;
  return fmt::format("[{}/{} {:<8}] [{}{}] epoch {:>4}/{:<4} loss {:.5f}  ETA {}", p.stage_index,
                     p.stage_count, p.stage, std::string(static_cast<size_t>(filled), '#'),
                     std::string(static_cast<size_t>(kWidth - filled), '.'), p.epoch, p.epochs, p.loss,
                     format_duration(p.eta_s));
}

// Where each training stage ended (its last epoch against its cap) over independent trainings, a cv's or a c
// search's: what early stopping saved, and the evidence for their epoch caps. Thread safe.
class StageEnds {
 public:
  void record(const TrainProgress& p) {
    if (!p.stopped && p.epoch != p.epochs) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    Ends& e = stages_[p.stage_index];
    e.name = p.stage, e.cap = p.epochs, e.sum += p.epoch, ++e.count;
    if (p.stopped) ++e.stopped;
  }
  // "layer1 27.5/30 (4 of 40 stopped early), ...", or "" when nothing was trained here.
  std::string summary() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> parts;
    for (const auto& [index, e] : stages_)
      parts.push_back(fmt::format("{} {:.1f}/{} ({} of {} stopped early)", e.name,
                                  static_cast<double>(e.sum) / e.count, e.cap, e.stopped, e.count));
    return fmt::format("{}", fmt::join(parts, ", "));
  }

 private:
  struct Ends {
    std::string name;
    int cap = 0, count = 0, stopped = 0;
    long sum = 0;
  };
  mutable std::mutex mutex_;
  std::map<int, Ends> stages_;
};

std::string sibling(const std::string& bundle_dir, const std::string& suffix) {
  std::string base = bundle_dir;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  return base + suffix;
}

// Where `train --c-candidate` and `cv --fold` write their one shard (--shards), and what they print.
struct ShardArgs {
  std::string dir, candidate, mode, c_from;  // --shards, --c-candidate, --mode, --c-from
  int fold = 0;                              // --fold, from 1 (0: not a shard)
};

// A --c-candidate value: exactly the double its text names (the c search's candidates print exactly).
double candidate_value(const std::string& text) {
  return std::strtod(text.c_str(), nullptr);
}

void run_train(const TrainArgs& a, const ShardArgs& shard) {
  const CancelScope cancel;
  options_from(a).validate();
  if (!shard.candidate.empty()) {
    if (shard.dir.empty()) throw Error("--c-candidate needs --shards, the folder its shard goes into");
    check_outputs({{"dataset", a.dataset}}, {});
    create_output_folder("--shards", shard.dir);
    const double c = candidate_value(shard.candidate);
    const ReconstructionErrors e =
        run_c_shard(shard.dir, read_training_data(a.dataset), search_options(a), {}, c,
                    [](const TrainProgress&) { check_cancel("c candidate"); });
    fmt::print("c = {}: objective {:.5f} (params {:.5f}, features {:.5f}) -> {}\n", c, e.block_sum(),
               e.param_mse, e.feature_mse, c_shard_path(shard.dir, c));
    return;
  }
  if (a.out.empty()) throw Error("--out is required (or --c-candidate with --shards)");
  check_outputs({{"dataset", a.dataset}},
                {{"--out", a.out, OutputKind::kFolder},
                 {"--out", sibling(a.out, ".loss.png"), OutputKind::kFile, {".png"}},
                 {"--out", sibling(a.out, ".c_search.png"), OutputKind::kFile, {".png"}}});
  const Shards shards =
      make_shards(shard.dir, "train", a.dataset, a, {"--search-epochs", std::to_string(a.search_epochs)},
                  local_executor(a.parallel));
  if (!shard.dir.empty()) create_output_folder("--shards", shard.dir);
  train_and_write(read_training_data(a.dataset), a, a.out, sibling(a.out, ".loss.png"),
                  sibling(a.out, ".c_search.png"), shard.dir.empty() ? nullptr : &shards);
}

void run_decode(const std::string& bundle_dir, const std::string& latent_text, const std::string& out) {
  check_outputs(
      {{"bundle", bundle_dir}},
      {{"--out", out, OutputKind::kFile, {".obj", ".ply", ".glb", ".json"}}, material_output("--out", out)});
  const Bundle b = read_bundle(bundle_dir);
  const std::vector<float> z = finite_values(latent_text);
  const ProceduralModel& m = model(b.model);
  const Params raw =
      decode_design(b, Eigen::Map<const Eigen::VectorXf>(z.data(), static_cast<Eigen::Index>(z.size())));
  if (std::filesystem::path(out).extension() == ".json")
    write_params_json(m, raw, out);
  else
    write_mesh(m.generate(raw), out);
  fmt::print("wrote {}\n", out);
}

void run_encode(const std::string& bundle_dir, const std::string& params_path) {
  const Bundle b = read_bundle(bundle_dir);
  const NamedParams named = read_params_json(params_path);
  if (named.model != b.model)
    throw Error(
        fmt::format("'{}' holds '{}' params, the bundle is for '{}'", params_path, named.model, b.model));
  const RowMatrixF z = encode_shapes(b, {named.values});
  std::vector<float> values(z.data(), z.data() + z.size());
  fmt::print("{}\n", fmt::join(values, ","));
}

// The c of --c-from: a bundle folder's, or a c search JSON file's (exactly as chosen: the bundle records it
// so).
double c_from(const std::string& path) {
  if (std::filesystem::is_regular_file(path)) return read_c_search(path).best_c;
  return read_bundle(path).c;
}

void run_cv(const TrainArgs& a, int folds, const std::string& json_path, const ShardArgs& shard) {
  const CancelScope cancel;
  const double c = !shard.c_from.empty() ? c_from(shard.c_from) : a.c == "auto" ? 3.1 : c_value(a.c);
  const TrainOptions o = cv_options(a, c);
  o.validate();
  if (shard.fold > 0) {
    if (shard.dir.empty() || shard.mode.empty())
      throw Error("--fold needs --mode and --shards, the folder its shard goes into");
    if (shard.fold > folds) throw Error(fmt::format("--fold {} is above --folds {}", shard.fold, folds));
    check_outputs({{"dataset", a.dataset}}, {});
    create_output_folder("--shards", shard.dir);
    const CvShard s{parse_denoise_mode(shard.mode), shard.fold - 1};
    const ReconstructionErrors e = run_cv_shard(shard.dir, read_training_data(a.dataset), o, folds, s,
                                                [](const TrainProgress&) { check_cancel("cv shard"); });
    fmt::print("cv {} fold {}/{}: e_total {:.5f} -> {}\n", shard.mode, shard.fold, folds, e.e_total,
               cv_shard_path(shard.dir, folds, s));
    return;
  }
  if (json_path.empty()) throw Error("--json is required (or --fold with --mode and --shards)");
  check_outputs({{"dataset", a.dataset}}, {{"--json", json_path, OutputKind::kFile, {".json"}}});
  const Shards shards = make_shards(shard.dir, "cv", a.dataset, a,
                                    shard.c_from.empty() ? std::vector<std::string>{"--c", a.c}
                                                         : std::vector<std::string>{"--c-from", shard.c_from},
                                    local_executor(a.parallel));
  if (!shard.dir.empty()) create_output_folder("--shards", shard.dir);
  cv_and_write(read_training_data(a.dataset), o, folds, json_path, shard.dir.empty() ? nullptr : &shards);
}

}  // namespace

TrainOptions options_from(const TrainArgs& a) {
  TrainOptions o;
  o.inputs = parse_input_mode(a.inputs);
  o.denoise = parse_denoise_mode(a.denoise);
  o.finetune_epochs = a.epochs;
  o.pretrain_epochs = a.pretrain_epochs >= 0 ? a.pretrain_epochs : a.epochs / 2;
  o.code = a.code;
  o.threads = a.threads;
  o.batch_size = a.batch;
  o.seed = a.seed;
  o.validation_fraction = 0.1;
  o.patience = a.final_patience;
  o.parallel_trainings = a.parallel;
  o.noise_fraction = a.noise;
  o.code_noise = a.code_noise;
  return o;
}

TrainOptions search_options(const TrainArgs& a) {
  TrainOptions o = options_from(a);
  o.finetune_epochs = a.search_epochs;
  o.pretrain_epochs = a.search_epochs / 2;
  o.patience = a.patience;
  return o;
}

TrainOptions cv_options(const TrainArgs& a, double c) {
  TrainOptions o = options_from(a);
  o.patience = a.patience;
  o.c = c;
  return o;
}

std::vector<std::string> training_arguments(const TrainArgs& a) {
  std::vector<std::string> args{"--inputs",         a.inputs,
                                "--denoise",        a.denoise,
                                "--epochs",         std::to_string(a.epochs),
                                "--code",           std::to_string(a.code),
                                "--batch",          std::to_string(a.batch),
                                "--threads",        std::to_string(a.threads),
                                "--patience",       std::to_string(a.patience),
                                "--final-patience", std::to_string(a.final_patience),
                                "--seed",           std::to_string(a.seed),
                                "--noise",          fmt::format("{}", a.noise),
                                "--code-noise",     fmt::format("{}", a.code_noise)};
  if (a.pretrain_epochs >= 0)
    args.insert(args.end(), {"--pretrain-epochs", std::to_string(a.pretrain_epochs)});
  return args;
}

Shards make_shards(const std::string& dir, const std::string& command, const std::string& dataset,
                   const TrainArgs& a, const std::vector<std::string>& extra,
                   std::shared_ptr<ShardExecutor> executor) {
  Shards s{dir, {command, dataset}, std::move(executor)};
  for (const std::string& arg : training_arguments(a)) s.command.push_back(arg);
  s.command.insert(s.command.end(), extra.begin(), extra.end());
  return s;
}

double c_value(const std::string& text) {
  return std::strtof(text.c_str(), nullptr);
}

CSearchResult search_c_and_plot(const TrainingData& data, const TrainArgs& a, const std::string& c_search_png,
                                const Shards* shards, const StageProgress& stage) {
  // The share done: the c search's steps, about kSearchSteps of them.
  constexpr double kSearchSteps = 6.0;
  const TrainOptions search = search_options(a);
  double search_steps = 0.0;
  StageEnds search_ends;
  CSearchOptions search_shards;
  if (shards) {
    search_shards.lookahead = shards->executor->width() - 1;
    search_shards.train_batch = [&](const std::vector<double>& cs) {
      std::vector<ShardTask> tasks;
      for (double c : cs) {
        ShardTask task{fmt::format("c candidate {}", c), shards->command, {}, {}};
        task.command.insert(task.command.end(),
                            {"--c-candidate", fmt::format("{}", c), "--shards", shards->dir});
        task.run = [&, c] {
          run_c_shard(shards->dir, data, search, search_shards, c, [&](const TrainProgress& p) {
            check_cancel("c search");
            search_ends.record(p);
          });
        };
        task.done = [&, c] {
          return read_shard(c_shard_path(shards->dir, c), c_shard_key(data, search, search_shards, c))
              .has_value();
        };
        tasks.push_back(std::move(task));
      }
      shards->executor->run("c-search", tasks);
      std::vector<ReconstructionErrors> errors;
      for (double c : cs)
        errors.push_back(
            *read_shard(c_shard_path(shards->dir, c), c_shard_key(data, search, search_shards, c)));
      return errors;
    };
  }
  fmt::print(
      "c search ({} fine-tuning epochs per candidate), objective = param MSE + feature MSE on 20% held "
      "out\n",
      a.search_epochs);
  const CSearchResult r = search_c(
      data, search, search_shards,
      [&](const CSearchStep& s) {
        ++search_steps;
        stage(std::min(1.0, search_steps / kSearchSteps));
        fmt::print("  c = {:<8.4g} objective {:.5f} (params {:.5f}, features {:.5f}){}\n", s.c, s.objective,
                   s.param_mse, s.feature_mse, stage.suffix());
        std::fflush(stdout);  // each step shows at once when stdout is a file or a pipe
        check_cancel("c search");
      },
      [&](const TrainProgress& p) {
        check_cancel("c search");
        search_ends.record(p);
      });
  fmt::print("chosen c = {:.4g}\n", r.best_c);
  if (const std::string ends = search_ends.summary(); !ends.empty())
    fmt::print("c search epochs per stage (mean last epoch / cap): {}\n", ends);
  write_png(plot_c_search(c_search_steps(r)), c_search_png);
  return r;
}

std::vector<std::pair<double, double>> c_search_steps(const CSearchResult& r) {
  std::vector<std::pair<double, double>> steps;
  for (const auto& s : r.steps) steps.emplace_back(s.c, s.objective);
  return steps;
}

void write_c_search(const CSearchResult& r, const std::string& path) {
  nlohmann::json steps = nlohmann::json::array();
  for (const CSearchStep& s : r.steps)
    steps.push_back(
        {{"c", s.c}, {"objective", s.objective}, {"param_mse", s.param_mse}, {"feature_mse", s.feature_mse}});
  write_file_atomically(
      path,
      nlohmann::json{{"format", "procspace-c-search"}, {"version", 1}, {"c", r.best_c}, {"steps", steps}}
              .dump(2) +
          "\n");
}

CSearchResult read_c_search(const std::string& path) {
  const nlohmann::json j = parse_json(read_file(path), path);
  if (j.value("format", "") != "procspace-c-search" || j.value("version", 0) != 1)
    throw FormatError(
        fmt::format("{} is no procspace c search (format procspace-c-search, version 1)", path));
  CSearchResult r;
  r.best_c = json_field<double>(j, "c", path);
  if (!std::isfinite(r.best_c) || r.best_c < 0.0)
    throw FormatError(fmt::format("{}: field 'c' is {}, not a finite c >= 0", path, r.best_c));
  const auto steps = json_field<std::vector<nlohmann::json>>(j, "steps", path);
  if (steps.empty()) throw FormatError(fmt::format("{}: field 'steps' is empty", path));
  for (size_t k = 0; k < steps.size(); ++k) {
    const std::string where = fmt::format("{} steps[{}]", path, k);
    CSearchStep step{
        json_field<double>(steps[k], "c", where), json_field<double>(steps[k], "objective", where),
        json_field<double>(steps[k], "param_mse", where), json_field<double>(steps[k], "feature_mse", where)};
    if (!std::isfinite(step.c) || !std::isfinite(step.objective) || !std::isfinite(step.param_mse) ||
        !std::isfinite(step.feature_mse))
      throw FormatError(fmt::format("{}: a value is not finite", where));
    r.steps.push_back(step);
  }
  return r;
}

Bundle train_with_c_and_write(const TrainingData& data, const TrainArgs& a, double c,
                              const std::vector<std::pair<double, double>>& c_search, const std::string& out,
                              const std::string& loss_png, const StageProgress& stage) {
  TrainOptions o = options_from(a);
  o.c = o.inputs == InputMode::kParams ? 0.0 : c;  // no feature outputs: c has no effect
  Progress line;
  Bundle b = train_autoencoder(data, o, [&](const TrainProgress& p) {
    check_cancel("training");
    if (p.elapsed_s + p.eta_s > 0.0) stage(p.elapsed_s / (p.elapsed_s + p.eta_s));
    if (p.stage_index == p.stage_count && (p.epoch == p.epochs || p.stopped))
      line.finish(stage.prefix() + training_line(p) + stage.suffix());
    else
      line.update(stage.prefix() + training_line(p) + stage.suffix());
  });
  b.c_search = c_search;
  write_bundle(b, out);
  write_png(plot_history(b), loss_png);
  const ReconstructionErrors e = reconstruction_errors(b, data);
  fmt::print(
      "wrote {} ({}-{}-{}-{}, c = {:.4g}, denoise {}); training error: param MSE {:.5f}, feature MSE "
      "{:.5f}\n",
      out, b.architecture.input_dim(), b.architecture.h1, b.architecture.h2, b.architecture.code, b.c,
      to_string(b.denoise), e.param_mse, e.feature_mse);
  fmt::print("loss curve: {}\n", loss_png);
  return b;
}

Bundle train_and_write(const TrainingData& data, const TrainArgs& a, const std::string& out,
                       const std::string& loss_png, const std::string& c_search_png, const Shards* shards,
                       const StageProgress& stage) {
  if (parse_input_mode(a.inputs) == InputMode::kParams || a.c != "auto")
    return train_with_c_and_write(data, a, a.c == "auto" ? 0.0 : c_value(a.c), {}, out, loss_png, stage);
  // The share done: the c search its first kSearchShare, then the training.
  constexpr double kSearchShare = 0.6;
  StageProgress search_part = stage, training_part = stage;
  search_part.fraction = [&stage](double f) { stage(kSearchShare * f); };
  training_part.fraction = [&stage](double f) { stage(kSearchShare + (1.0 - kSearchShare) * f); };
  const CSearchResult r = search_c_and_plot(data, a, c_search_png, shards, search_part);
  return train_with_c_and_write(data, a, r.best_c, c_search_steps(r), out, loss_png, training_part);
}

CrossValidationResult cv_and_write(const TrainingData& data, const TrainOptions& options, int folds,
                                   const std::string& json_path, const Shards* shards,
                                   const StageProgress& stage) {
  const auto start = std::chrono::steady_clock::now();
  // Each finished training's line: its result, how many are done and the ETA of the rest (by trainings done).
  const size_t total = kCrossValidationModes.size() * static_cast<size_t>(folds);
  size_t done = 0, fresh = 0;  // done: also the shards kept from an earlier run; fresh: this run's
  const auto log = [&](const std::string& line) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++done, ++fresh;
    stage(static_cast<double>(done) / static_cast<double>(total));
    const std::string left =
        done < total ? fmt::format(", ETA {}", format_duration(seconds / static_cast<double>(fresh) *
                                                               static_cast<double>(total - done)))
                     : "";
    fmt::print(stderr, "[{}] {} ({}/{}{}{})\n", format_duration(seconds), line, done, total, left,
               stage.suffix());
    check_cancel("cross-validation");
  };
  StageEnds ends;
  const ProgressCallback progress = [&ends](const TrainProgress& p) {
    check_cancel("cross-validation");
    ends.record(p);
  };
  CrossValidationResult r;
  if (shards) {
    std::vector<ShardTask> tasks;
    std::mutex log_mutex;
    for (const CvShard& s : cv_shards(folds)) {
      const std::string label = fmt::format("cv {} fold {}/{}", to_string(s.mode), s.fold + 1, folds);
      ShardTask task{label, shards->command, {}, {}};
      task.command.insert(task.command.end(),
                          {"--folds", std::to_string(folds), "--fold", std::to_string(s.fold + 1), "--mode",
                           to_string(s.mode), "--shards", shards->dir});
      task.run = [&, s, label] {
        const ReconstructionErrors e = run_cv_shard(shards->dir, data, options, folds, s, progress);
        const std::lock_guard<std::mutex> lock(log_mutex);
        log(fmt::format("{}: e_total {:.5f}", label, e.e_total));
      };
      task.done = [&, s] {
        return read_shard(cv_shard_path(shards->dir, folds, s), cv_shard_key(data, options, folds, s))
            .has_value();
      };
      if (task.done()) ++done;
      tasks.push_back(std::move(task));
    }
    shards->executor->run("cv", tasks);
    r = merge_cv_shards(shards->dir, data, options, folds);
  } else {
    r = cross_validate(data, options, folds, log, progress);
  }
  if (const std::string summary = ends.summary(); !summary.empty())
    fmt::print("cv epochs per stage (mean last epoch / cap): {}\n", summary);
  write_file_atomically(json_path, r.to_json() + "\n");
  for (const auto& [mode, e] : r.modes)
    fmt::print("{:<9} normalized {:.4f}  (held-out param MSE {:.4f}, feature MSE {:.4f})\n", to_string(mode),
               e.e_total / r.modes[1].second.e_total, e.param_mse, e.feature_mse);
  fmt::print("wrote {}\n", json_path);
  return r;
}

void add_train_commands(CLI::App& app) {
  auto train_args = std::make_shared<TrainArgs>();
  auto add_training_options = [&](CLI::App* sub) {
    sub->add_option("--c", train_args->c, "eq. 5 feature weight: auto (greedy search) or a value")
        ->check(word_or_finite("auto", 0.0, 1e6));
    sub->add_option("--denoise", train_args->denoise, "masking noise on: features|params|both|none")
        ->check(CLI::IsMember({"features", "params", "both", "none"}));
    sub->add_option("--inputs", train_args->inputs, "params+features or params (the baseline)")
        ->check(CLI::IsMember({"params+features", "params"}));
    sub->add_option("--epochs", train_args->epochs, "fine-tuning epochs (layer-wise stages: half unless set)")
        ->check(whole(1, kMaxEpochs));
    sub->add_option("--pretrain-epochs", train_args->pretrain_epochs, "epochs of each layer-wise stage")
        ->check(whole(0, kMaxEpochs));
    sub->add_option("--code", train_args->code, "bottleneck size (2 or 3)")->check(whole(2, 3));
    sub->add_option("--batch", train_args->batch, "minibatch size")->check(whole(1, 100000));
    sub->add_option("--threads", train_args->threads, "LibTorch / OpenBLAS threads")
        ->check(whole(1, kMaxThreads));
    sub->add_option("--patience", train_args->patience,
                    "early stopping of the c search's and cv's trainings: a stage stops after this many "
                    "epochs without a lower loss on 10% held-out rows and keeps its best epoch (0: off)")
        ->capture_default_str()
        ->check(whole(0, kMaxEpochs));
    sub->add_option("--final-patience", train_args->final_patience,
                    "early stopping of the bundle's own training (0: every epoch)")
        ->capture_default_str()
        ->check(whole(0, kMaxEpochs));
    sub->add_option("--parallel", train_args->parallel,
                    "independent trainings at once (c candidates, cv folds and modes), one thread each")
        ->capture_default_str()
        ->check(whole(1, kMaxThreads));
    sub->add_option("--seed", train_args->seed, "random seed (reproducible runs)")->check(seed());
    sub->add_option("--noise", train_args->noise,
                    "masking noise: fraction of the noisy block set to its mean")
        ->check(finite(0.0, 0.99));
    sub->add_option("--code-noise", train_args->code_noise,
                    "sd of normal noise on the code while fine-tuning (tanh code in [-1, 1]; 0: none)")
        ->capture_default_str()
        ->check(finite(0.0, 1.0));
  };
  auto shard_args = std::make_shared<ShardArgs>();
  auto add_shards_option = [&](CLI::App* sub, const std::string& what) {
    sub->add_option("--shards", shard_args->dir,
                    what +
                        " as shard files in this folder (docs/SCALING.md): those already there with the same "
                        "options are kept");
  };
  CLI::App* train = add_command(app, "train", "train the autoencoder on a dataset and write a bundle",
                                [train_args, shard_args] { run_train(*train_args, *shard_args); });
  train->add_option("dataset", train_args->dataset, "dataset folder")->required();
  train->add_option("--out", train_args->out, "bundle folder to write (required unless --c-candidate)");
  add_shards_option(train, "the c search's candidates");
  train
      ->add_option("--c-candidate", shard_args->candidate,
                   "train only this c search candidate, into --shards (a shard of --c auto)")
      ->check(finite(0.0, 1e6, true));
  train->add_option("--search-epochs", train_args->search_epochs, "fine-tuning epochs per c candidate")
      ->check(whole(1, kMaxEpochs));
  add_training_options(train);

  auto decode_args = std::make_shared<std::array<std::string, 3>>();
  CLI::App* decode =
      add_command(app, "decode", "decode a latent point to a mesh (.obj/.ply/.glb) or params .json",
                  [decode_args] { run_decode((*decode_args)[0], (*decode_args)[1], (*decode_args)[2]); });
  decode->add_option("bundle", (*decode_args)[0], "bundle folder")->required();
  decode->add_option("--latent", (*decode_args)[1], "latent point x,y,z")
      ->required()
      ->check(finite_list(-1e6, 1e6, 1, 16));
  decode->add_option("--out", (*decode_args)[2], "output FILE.{obj,ply,glb,json}")->required();

  auto encode_args = std::make_shared<std::array<std::string, 2>>();
  CLI::App* encode = add_command(app, "encode", "print the latent point of a params JSON",
                                 [encode_args] { run_encode((*encode_args)[0], (*encode_args)[1]); });
  encode->add_option("bundle", (*encode_args)[0], "bundle folder")->required();
  encode->add_option("--params", (*encode_args)[1], "params JSON")->required();

  auto cv_folds = std::make_shared<int>(10);
  auto cv_json = std::make_shared<std::string>();
  CLI::App* cv = add_command(
      app, "cv", "k-fold cross-validation of the four denoising modes (Table 1)",
      [train_args, cv_folds, cv_json, shard_args] { run_cv(*train_args, *cv_folds, *cv_json, *shard_args); });
  cv->add_option("dataset", train_args->dataset, "dataset folder")->required();
  cv->add_option("--folds", *cv_folds, "folds")->check(whole(2, 1000));
  cv->add_option("--json", *cv_json, "output JSON (required unless --fold)");
  add_shards_option(cv, "the folds x modes");
  cv->add_option("--fold", shard_args->fold, "train only this fold (from 1) of --mode, into --shards")
      ->check(whole(1, 1000));
  cv->add_option("--mode", shard_args->mode, "the denoising mode of --fold: features|params|both|none")
      ->check(CLI::IsMember({"features", "params", "both", "none"}));
  cv->add_option(
      "--c-from", shard_args->c_from,
      "use the c of this bundle, or of this c search (the pipeline's c-search.json), instead of --c");
  add_training_options(cv);
}

}  // namespace procspace::cli
