// Shards of the pipeline's parallel stages (docs/SCALING.md): one cv (mode, fold) training or one c search
// candidate, each a pure function of the data and its options, in a JSON file of its own with the key of what
// computed it. Whoever computes a shard (this process, a Slurm array task, any scheduler running `procspace
// cv
// --fold`), the file is the same, and a rerun keeps every shard whose file holds its key.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "procspace/train/evaluation.hpp"

namespace procspace::train {

// A cv shard: the training of `mode` on every fold but `fold` (0-based).
struct CvShard {
  DenoiseMode mode = DenoiseMode::kFeatures;
  int fold = 0;
};
// Every shard of a `folds`-fold cross-validation, in merge_cross_validation's order.
std::vector<CvShard> cv_shards(int folds);

// A shard's file in `dir`: DIR/cv-FOLD-of-FOLDS-MODE.json (fold from 1), DIR/c-C.json (C exactly).
std::string cv_shard_path(const std::string& dir, int folds, const CvShard& shard);
std::string c_shard_path(const std::string& dir, double c);

// What a shard's result depends on, as one line: the data's fingerprint and every option that changes it
// (not threads or parallel_trainings, which change only how fast it runs).
std::string cv_shard_key(const TrainingData& data, const TrainOptions& options, int folds,
                         const CvShard& shard);
std::string c_shard_key(const TrainingData& data, const TrainOptions& options, const CSearchOptions& search,
                        double c);

// The errors in a shard file when it holds `key`; nullopt when it is missing, unreadable or of another key.
std::optional<ReconstructionErrors> read_shard(const std::string& path, const std::string& key);
// {"format": "procspace-shard", "version": 1, "key": KEY, "errors": {...}}, written atomically. Throws
// IoError.
void write_shard(const std::string& path, const std::string& key, const ReconstructionErrors& errors);

// cross_validate_fold and c_candidate_errors as shards: the file's errors when it holds the key, else
// computed and written. Throws what they throw and IoError.
ReconstructionErrors run_cv_shard(const std::string& dir, const TrainingData& data,
                                  const TrainOptions& options, int folds, const CvShard& shard,
                                  const ProgressCallback& progress = {});
ReconstructionErrors run_c_shard(const std::string& dir, const TrainingData& data,
                                 const TrainOptions& options, const CSearchOptions& search, double c,
                                 const ProgressCallback& progress = {});

// cross_validate from the shard files in `dir`; throws Error naming the shards whose file lacks their key.
CrossValidationResult merge_cv_shards(const std::string& dir, const TrainingData& data,
                                      const TrainOptions& options, int folds);

}  // namespace procspace::train
