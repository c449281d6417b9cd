// Each cli/<area>_commands.cpp registers its subcommands on the app; main() parses and maps errors.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "procspace/models/output_check.hpp"
#include "procspace/sampling/pool.hpp"
#include "progress.hpp"

namespace procspace::cli {

// A subcommand's action; it throws procspace::Error for bad input (exit 2, one line).
using Action = std::function<void()>;

// Registers a subcommand whose callback runs `action` after parsing.
CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& description, Action action);

void add_model_commands(CLI::App& app);     // models, params, generate, sheet
void add_feature_commands(CLI::App& app);   // features, silhouettes
void add_sampling_commands(CLI::App& app);  // qmc, sample, ctree-plot
void add_train_commands(CLI::App& app);     // train, encode, decode, cv
void add_eval_commands(CLI::App& app);      // eval, grid
void add_pipeline_command(CLI::App& app);   // pipeline
void add_study_commands(CLI::App& app);     // study validate, default, simulate, report, export
void add_kde_commands(CLI::App& app);       // kde logpdf, kde sample, map
void add_report_command(CLI::App& app);     // report

// The model a command works on: its name (the positional `model`) or `--model-file FILE`, a model file
// (docs/FORMATS.md, "Model files") registered when parsed. One of the two is required.
void add_model_argument(CLI::App* sub, std::string& model);
// --model-file FILE alone: registers the model file when parsed, so that a bundle, dataset or study of its
// model opens (as $PROCSPACE_MODEL_PATH does), and sets *model to its name when model is not null.
CLI::Option* add_model_file_option(CLI::App* sub, std::string* model = nullptr,
                                   const std::string& description =
                                       "A model file (docs/FORMATS.md) that the "
                                       "bundle's or study's model comes from");

// Option checks CLI11 runs at parse time, before any work; a refusal reads "--opt: 'VALUE' is not ...".
// A whole number in [lo, hi]: digits with an optional sign, no fraction, exponent or overflow.
CLI::Validator whole(int64_t lo, int64_t hi);
// A seed: a whole number in [0, 2^64 - 1].
CLI::Validator seed();
// A finite number in [lo, hi], or (lo, hi] when lo_open (for "must be positive").
CLI::Validator finite(double lo, double hi, bool lo_open = false);
// The word (e.g. "auto") or a finite number in [lo, hi].
CLI::Validator word_or_finite(const std::string& word, double lo, double hi);
// Comma-separated finite numbers in [lo, hi], between min_count and max_count of them.
CLI::Validator finite_list(double lo, double hi, size_t min_count, size_t max_count);
// The numbers of a list finite_list accepted, as float.
std::vector<float> finite_values(const std::string& list);
// The items of a comma-separated list, empty ones kept ("1,,2": "1", "", "2"), for the validators to refuse:
// CLI11 2.1's delimiter drops them, so no option here uses it.
std::vector<std::string> split_commas(const std::string& list);
// An option NAME taking comma-separated whole numbers in [lo, hi], min_count to max_count of them, into
// values.
CLI::Option* add_whole_list_option(CLI::App* sub, const std::string& name, std::vector<int>& values,
                                   int64_t lo, int64_t hi, size_t min_count, size_t max_count,
                                   const std::string& description);
// --densities: eq. 7 grid points per latent axis, comma-separated, 1 to 16 of them.
CLI::Option* add_densities_option(CLI::App* sub, std::vector<int>& densities, const std::string& description);

// Creates the folder an option names (and its parents); throws IoError "OPTION 'PATH': cannot create ...".
void create_output_folder(const std::string& option, const std::string& path);

// "probability" (eq. 1 draws) or "energy" (eq. 4 thinning), as the --rule options accept.
SubsampleRule subsample_rule(const std::string& name);
// sample_dataset with `procspace sample`'s progress on stderr and Ctrl-C (inside a CancelScope) checked:
// throws CancelledError "sampling cancelled (Ctrl-C); no dataset written".
SampleResult sample_with_progress(const ProceduralModel& model, const SampleOptions& options,
                                  const StageProgress& stage = {});

// The first sampler iteration's pool features as shards (docs/SCALING.md): part k (from 1) of m in
// DIR/pool-K-of-M.json with the key of the pool and feature options; `sample --shards DIR` reads them.
std::string pool_shard_path(const std::string& dir, size_t k, size_t m);
bool pool_shard_done(const ProceduralModel& model, const SampleOptions& options, const std::string& dir,
                     size_t k, size_t m);
void run_pool_shard(const ProceduralModel& model, const SampleOptions& options, const std::string& dir,
                    size_t k,
                    size_t m);  // unless done; throws IoError
// The features of every pool shard in `dir` that holds `options`' pool (none: empty).
KnownFeatures read_pool_shards(const ProceduralModel& model, const SampleOptions& options,
                               const std::string& dir);

// The .mtl file write_obj writes beside an .obj output, as an output of its own (no path for others).
inline OutputPath material_output(const std::string& option, const std::string& out) {
  const std::string mtl = obj_material_path(out);
  return {option, mtl == out ? std::string() : mtl};
}

constexpr int64_t kMaxThreads = 256;    // worker / BLAS threads; more only slow a run down
constexpr int64_t kMaxSamples = 10000;  // sampler target: its pool of 2N shapes keeps (2N)^2 distances
constexpr int64_t kMaxEpochs = 100000;
constexpr int64_t kMaxDensity = 32;  // eq. 7 grid points per latent axis: density^code shapes are rendered

}  // namespace procspace::cli
