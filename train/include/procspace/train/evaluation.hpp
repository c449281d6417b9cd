// Model selection and evaluation built on train_autoencoder: the greedy search for c (eq. 5), k-fold
// cross-validation of the denoising modes (Table 1), and reconstruction errors. Torch-free.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "procspace/train/autoencoder.hpp"

namespace procspace::train {

// Reconstruction errors on data, in the bundle's standardized units, with clean inputs.
struct ReconstructionErrors {
  double param_mse = 0.0;    // mean over rows and parameter outputs of (t - r)^2
  double feature_mse = 0.0;  // same over feature outputs (0 for a params-only bundle)
  double e_total = 0.0;      // eq. 6 with the bundle's c
  // Objective of the c search: param_mse + feature_mse. Each block is already normalized by its variance
  // (inputs are standardized per dimension), so c = 0 does not minimize it: features go unreconstructed.
  double block_sum() const { return param_mse + feature_mse; }
};
ReconstructionErrors reconstruction_errors(const Bundle& bundle, const TrainingData& data);

struct CSearchStep {
  double c = 0.0;
  double objective = 0.0;  // ReconstructionErrors::block_sum on the validation rows
  double param_mse = 0.0;
  double feature_mse = 0.0;
};
struct CSearchResult {
  double best_c = 0.0;
  std::vector<CSearchStep> steps;  // in the order tried
};
struct CSearchOptions {
  double start = 1.0;   // first candidate
  double factor = 2.0;  // greedy moves multiply or divide c by this, then by sqrt(factor) to refine
  int max_steps = 10;   // candidates at most
  double validation_fraction = 0.2;
  // Trains one candidate: train_autoencoder unless set (a test injects a trainer that needs no LibTorch).
  std::function<Bundle(const TrainingData&, const TrainOptions&, const ProgressCallback&)> train = {};
  // Candidates trained beside each one the search needs, those it would try next (-1: one with parallel
  // trainings, else none). The steps and the result never depend on it, only the wall time.
  int lookahead = -1;
  // Trains a batch of candidates and returns c_candidate_errors of each, in order: in this process,
  // options.parallel_trainings at a time, unless set (the pipeline's executors run them as shards).
  std::function<std::vector<ReconstructionErrors>(const std::vector<double>& cs)> train_batch = {};
};
// The errors on the c search's held-out rows of candidate c, trained on its training rows: one candidate of
// search_c, computed alone (a shard of the search, `procspace train --c-candidate`).
ReconstructionErrors c_candidate_errors(const TrainingData& data, const TrainOptions& options,
                                        const CSearchOptions& search, double c,
                                        const ProgressCallback& progress = {});

// Greedy search: from `start`, move up or down by `factor` while the objective drops, then try the two
// sqrt(factor) neighbours of the best. Each candidate trains with `options` (c replaced) on the training
// rows (early stopping on options.validation_fraction of them). With options.parallel_trainings > 1 the
// candidate the search would try next trains beside the current one: same steps and result, less wall time.
// `progress` reaches every candidate's training (it may throw, e.g. to cancel; with parallel trainings it is
// called from several threads at once).
CSearchResult search_c(const TrainingData& data, const TrainOptions& options,
                       const CSearchOptions& search = {},
                       const std::function<void(const CSearchStep&)>& on_step = {},
                       const ProgressCallback& progress = {});

struct CrossValidationResult {
  int folds = 0;
  // Per denoising mode ("features", "params", "both", "none"): mean over folds on the held-out fold.
  std::vector<std::pair<DenoiseMode, ReconstructionErrors>> modes;
  // e_total of each mode divided by the params-denoising e_total (Table 1 normalization).
  std::vector<std::pair<DenoiseMode, double>> normalized;
  std::vector<std::pair<DenoiseMode, std::vector<double>>> fold_e_total;  // per mode, each fold's e_total
  // {"folds", "raw": {...}, "normalized": {"features", "params": 1.0, ...}, "fold_e_total": {mode: [...]}}
  std::string to_json() const;
};
// The denoising modes cross_validate compares, in the order of its results.
inline const std::vector<DenoiseMode> kCrossValidationModes{DenoiseMode::kFeatures, DenoiseMode::kParams,
                                                            DenoiseMode::kBoth, DenoiseMode::kNone};
// One training of cross_validate: mode `mode` on every fold but `fold` (0-based), its errors on that fold.
// cross_validate is these folds x modes and merge_cross_validation; a scheduler runs them as shards.
ReconstructionErrors cross_validate_fold(const TrainingData& data, const TrainOptions& options, int folds,
                                         DenoiseMode mode, int fold, const ProgressCallback& progress = {});
// Table 1 from the errors of every (mode, fold): errors[m * folds + k] for mode kCrossValidationModes[m].
CrossValidationResult merge_cross_validation(int folds, const std::vector<ReconstructionErrors>& errors);

// k-fold cross-validation (seeded shuffle) of the four denoising modes, training with `options` (early
// stopping on options.validation_fraction of each fold's training rows, never on the held-out fold), up to
// options.parallel_trainings folds at once; the result does not depend on it. `progress` and `log` reach
// every fold's training (from several threads at once with parallel trainings; `log` one call at a time).
CrossValidationResult cross_validate(const TrainingData& data, const TrainOptions& options, int folds,
                                     const std::function<void(const std::string&)>& log = {},
                                     const ProgressCallback& progress = {});

}  // namespace procspace::train
