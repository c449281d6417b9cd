// What the autoencoder commands (train, cv, eval, grid) share with `procspace pipeline`, which runs them as
// stages: their arguments and the functions that do their work and print their lines.
#pragma once
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "procspace/train/bundle.hpp"
#include "procspace/train/evaluation.hpp"
#include "progress.hpp"
#include "shard_executor.hpp"

namespace procspace::cli {

// Early stopping's default patience for the c search and cv: fine-tuning overfits held-out rows after ~70 of
// 200 epochs. A bundle's own training runs every epoch by default: stopped there, it reproduces the presets
// worse (docs/DESIGN_PRIOR.md, "Early stopping and the presets").
constexpr int kDefaultPatience = 20;

struct TrainArgs {
  std::string dataset, out, c = "auto", denoise = "features", inputs = "params+features";
  int epochs = 200, pretrain_epochs = -1, search_epochs = 100, code = 3, threads = 1, batch = 32;
  int patience = kDefaultPatience;  // early stopping of the c search's and cv's trainings
  int final_patience = 0;           // early stopping of the bundle's own training
  int parallel = 1;                 // trainings at once (c search, cv)
  double noise = 0.25;              // masking noise fraction
  double code_noise = 0.0;          // sd of the code noise while fine-tuning
  uint64_t seed = 1;
};

struct EvalArgs {
  std::string bundle, baseline, json, plot;
  std::vector<int> densities{3, 4, 5};
  int threads = 1;
  int grid = 10, yardstick = 200;  // latent quality: grid points per axis, uniform shapes in the unit
  std::string reach_sheet;         // PNG: each preset, its round trip, its nearest grid shape
};

struct GridArgs {
  std::string bundle, baseline, out, direction;
  int count = 0;  // shapes along the line, or per slice axis (0: 8 on a line, 5 per slice axis)
  int size = 128;
  std::vector<int> axes{0, 1};
};

// Where a command's shards go (train/shards.hpp): their folder, the `procspace` arguments of the command that
// a shard task extends (`cv DATASET ... --c-from BUNDLE`, `train DATASET ...`) and what computes them.
struct Shards {
  std::string dir;
  std::vector<std::string> command;
  std::shared_ptr<ShardExecutor> executor;
};
// Shards in `dir` whose tasks run `procspace COMMAND DATASET` with a's training options and `extra`.
Shards make_shards(const std::string& dir, const std::string& command, const std::string& dataset,
                   const TrainArgs& a, const std::vector<std::string>& extra,
                   std::shared_ptr<ShardExecutor> executor);

train::TrainOptions options_from(const TrainArgs& a);
// The options of the c search's candidates, and of cv's trainings with feature weight c.
train::TrainOptions search_options(const TrainArgs& a);
train::TrainOptions cv_options(const TrainArgs& a, double c);
// Command-line options that give `train` or `cv` a's training options (all but --c and --search-epochs).
std::vector<std::string> training_arguments(const TrainArgs& a);
// A --c value other than "auto" (checked by word_or_finite), rounded to float as it always was.
double c_value(const std::string& text);

// Trains (with the c search for --c auto, its candidates as `shards` where given), writes the bundle to
// `out`, its loss curve to `loss_png` and the c search plot to `c_search_png`; prints what it did.
train::Bundle train_and_write(const train::TrainingData& data, const TrainArgs& a, const std::string& out,
                              const std::string& loss_png, const std::string& c_search_png,
                              const Shards* shards = nullptr, const StageProgress& stage = {});
// The c search alone (--c auto, its candidates as `shards` where given): prints each step, writes the plot to
// `c_search_png` and returns the steps and the chosen c.
train::CSearchResult search_c_and_plot(const train::TrainingData& data, const TrainArgs& a,
                                       const std::string& c_search_png, const Shards* shards = nullptr,
                                       const StageProgress& stage = {});
// A search's (c, objective) steps, as a bundle records them.
std::vector<std::pair<double, double>> c_search_steps(const train::CSearchResult& r);
// A c search as JSON ({"format": "procspace-c-search", "version": 1, "c", "steps": [{"c", "objective",
// "param_mse", "feature_mse"}]}, every double as it round-trips), written atomically; read back exactly.
// read_c_search throws IoError, FormatError.
void write_c_search(const train::CSearchResult& r, const std::string& path);
train::CSearchResult read_c_search(const std::string& path);
// Trains a's bundle with feature weight c (0 for --inputs params), records `c_search` in it, writes it to
// `out` and its loss curve to `loss_png`; prints what it did. train_and_write is search_c_and_plot then this.
train::Bundle train_with_c_and_write(const train::TrainingData& data, const TrainArgs& a, double c,
                                     const std::vector<std::pair<double, double>>& c_search,
                                     const std::string& out, const std::string& loss_png,
                                     const StageProgress& stage = {});
// Table 1: cross-validation of the four denoising modes (its folds x modes as `shards` where given), written
// to `json_path` and printed.
train::CrossValidationResult cv_and_write(const train::TrainingData& data, const train::TrainOptions& options,
                                          int folds, const std::string& json_path,
                                          const Shards* shards = nullptr, const StageProgress& stage = {});
// eq. 7 against `base` per density (none without a baseline) and the latent quality of both; prints the
// tables, writes a.json, a.plot and a.reach_sheet where given, and returns the JSON.
nlohmann::json eval_and_write(const train::Bundle& ours, const train::Bundle* base, const EvalArgs& a);
// Figures 9-10: shapes along a latent line (a.direction) or over a latent slice, ours beside `base`.
void grid_and_write(const train::Bundle& ours, const train::Bundle* base, const GridArgs& a);

}  // namespace procspace::cli
