#include "procspace/train/shards.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"

namespace procspace::train {
namespace {

// FNV-1a (64 bit) of the data's model, spec hash, shapes and matrix bytes.
std::string data_fingerprint(const TrainingData& data) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto mix = [&](const void* bytes, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(bytes)[i]) * 0x100000001b3ull;
  };
  const std::string header = fmt::format("{} {} {}x{} {}", data.model, data.spec_hash, data.params.rows(),
                                         data.params.cols(), data.features.cols());
  mix(header.data(), header.size());
  mix(data.params.data(), sizeof(float) * static_cast<size_t>(data.params.size()));
  mix(data.features.data(), sizeof(float) * static_cast<size_t>(data.features.size()));
  return fmt::format("{:016x}", h);
}

// The options that change a training's result ({} prints doubles exactly: shortest round trip).
std::string training_key(const TrainOptions& o) {
  return fmt::format(
      "inputs={} denoise={} noise={} code_noise={} c={} code={} pretrain_epochs={} epochs={} batch={} "
      "learning_rate={} validation={} patience={} seed={}",
      to_string(o.inputs), to_string(o.denoise), o.noise_fraction, o.code_noise, o.c, o.code,
      o.pretrain_epochs, o.finetune_epochs, o.batch_size, o.learning_rate, o.validation_fraction, o.patience,
      o.seed);
}

std::string in_dir(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

std::vector<CvShard> cv_shards(int folds) {
  std::vector<CvShard> shards;
  for (DenoiseMode mode : kCrossValidationModes)
    for (int k = 0; k < folds; ++k) shards.push_back({mode, k});
  return shards;
}

std::string cv_shard_path(const std::string& dir, int folds, const CvShard& shard) {
  return in_dir(dir, fmt::format("cv-{}-of-{}-{}.json", shard.fold + 1, folds, to_string(shard.mode)));
}

std::string c_shard_path(const std::string& dir, double c) {
  return in_dir(dir, fmt::format("c-{}.json", c));
}

std::string cv_shard_key(const TrainingData& data, const TrainOptions& options, int folds,
                         const CvShard& shard) {
  TrainOptions o = options;
  o.denoise = shard.mode;
  return fmt::format("cv data={} folds={} fold={} {}", data_fingerprint(data), folds, shard.fold + 1,
                     training_key(o));
}

std::string c_shard_key(const TrainingData& data, const TrainOptions& options, const CSearchOptions& search,
                        double c) {
  TrainOptions o = options;
  o.c = c;
  return fmt::format("c-search data={} held_out={} {}", data_fingerprint(data), search.validation_fraction,
                     training_key(o));
}

std::optional<ReconstructionErrors> read_shard(const std::string& path, const std::string& key) {
  if (!std::filesystem::is_regular_file(path)) return std::nullopt;
  try {
    const nlohmann::json j = parse_json(read_file(path), path);
    if (j.value("format", "") != "procspace-shard" || j.value("version", 0) != 1 || j.value("key", "") != key)
      return std::nullopt;
    const nlohmann::json& e = j.at("errors");
    ReconstructionErrors errors;
    errors.param_mse = e.at("param_mse").get<double>();
    errors.feature_mse = e.at("feature_mse").get<double>();
    errors.e_total = e.at("e_total").get<double>();
    if (!std::isfinite(errors.param_mse) || !std::isfinite(errors.feature_mse) ||
        !std::isfinite(errors.e_total))
      return std::nullopt;
    return errors;
  } catch (const std::exception&) {
    return std::nullopt;  // damaged: computed again
  }
}

void write_shard(const std::string& path, const std::string& key, const ReconstructionErrors& errors) {
  const nlohmann::json j{
      {"format", "procspace-shard"},
      {"version", 1},
      {"key", key},
      {"errors",
       {{"param_mse", errors.param_mse}, {"feature_mse", errors.feature_mse}, {"e_total", errors.e_total}}}};
  write_file_atomically(path, j.dump(2) + "\n");
}

ReconstructionErrors run_cv_shard(const std::string& dir, const TrainingData& data,
                                  const TrainOptions& options, int folds, const CvShard& shard,
                                  const ProgressCallback& progress) {
  const std::string path = cv_shard_path(dir, folds, shard), key = cv_shard_key(data, options, folds, shard);
  if (const auto kept = read_shard(path, key)) return *kept;
  const ReconstructionErrors e = cross_validate_fold(data, options, folds, shard.mode, shard.fold, progress);
  write_shard(path, key, e);
  return e;
}

ReconstructionErrors run_c_shard(const std::string& dir, const TrainingData& data,
                                 const TrainOptions& options, const CSearchOptions& search, double c,
                                 const ProgressCallback& progress) {
  const std::string path = c_shard_path(dir, c), key = c_shard_key(data, options, search, c);
  if (const auto kept = read_shard(path, key)) return *kept;
  const ReconstructionErrors e = c_candidate_errors(data, options, search, c, progress);
  write_shard(path, key, e);
  return e;
}

CrossValidationResult merge_cv_shards(const std::string& dir, const TrainingData& data,
                                      const TrainOptions& options, int folds) {
  std::vector<ReconstructionErrors> errors;
  std::vector<std::string> missing;
  for (const CvShard& shard : cv_shards(folds)) {
    const std::string path = cv_shard_path(dir, folds, shard);
    if (const auto e = read_shard(path, cv_shard_key(data, options, folds, shard)))
      errors.push_back(*e);
    else
      missing.push_back(path);
  }
  if (!missing.empty())
    throw Error(fmt::format("cross-validation: {} of {} shards missing or computed with other options: {}",
                            missing.size(), kCrossValidationModes.size() * static_cast<size_t>(folds),
                            fmt::join(missing, ", ")));
  return merge_cross_validation(folds, errors);
}

}  // namespace procspace::train
