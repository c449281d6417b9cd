// Dataset folder -> TrainingData (the Dataset format of DESIGN.md, read with models' npy.hpp).
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/npy.hpp"
#include "procspace/train/training_data.hpp"

namespace procspace::train {
namespace {

RowMatrixF to_matrix(const NpyArray& a) {
  return Eigen::Map<const RowMatrixF>(a.data.data(), static_cast<Eigen::Index>(a.rows),
                                      static_cast<Eigen::Index>(a.cols));
}

}  // namespace

TrainingData read_training_data(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) throw IoError(fmt::format("dataset '{}' is not a directory", dir));
  const std::string manifest_path = dir + "/manifest.json";
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(read_file(manifest_path));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(fmt::format("{} is not valid JSON ({})", manifest_path, e.what()));
  }
  TrainingData data;
  for (const char* key : {"model", "spec_hash"}) {
    if (!m.contains(key) || !m.at(key).is_string())
      throw FormatError(fmt::format("{}: missing string field '{}'", manifest_path, key));
  }
  data.model = m.at("model").get<std::string>();
  data.spec_hash = m.at("spec_hash").get<std::string>();
  data.params = to_matrix(read_npy(dir + "/params.npy", NpyValues::kFinite));
  data.features = to_matrix(read_npy(dir + "/features.npy", NpyValues::kFinite));
  try {
    data.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("dataset '{}': {}", dir, e.what()));
  }
  return data;
}

}  // namespace procspace::train
