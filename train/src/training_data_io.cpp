// Dataset folder (sampling/dataset.hpp, written by `procspace sample`) -> TrainingData.
#include <fmt/format.h>

#include "procspace/models/error.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/train/training_data.hpp"

namespace procspace::train {
namespace {

RowMatrixF to_matrix(const NpyArray& a) {
  return Eigen::Map<const RowMatrixF>(a.data.data(), static_cast<Eigen::Index>(a.rows),
                                      static_cast<Eigen::Index>(a.cols));
}

}  // namespace

TrainingData read_training_data(const std::string& dir) {
  const Dataset dataset = load_dataset(dir);
  TrainingData data{dataset.model, dataset.spec_hash, to_matrix(dataset.params), to_matrix(dataset.features),
                    dataset.feature_source};
  try {
    data.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("dataset '{}': {}", dir, e.what()));
  }
  return data;
}

}  // namespace procspace::train
