// The training set written by `procspace sample`: a folder with manifest.json, params.npy (normalized params,
// rows x P, float32) and features.npy (rows x F, float32); docs/FORMATS.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/models/npy.hpp"
#include "procspace/sampling/sampler.hpp"

namespace procspace {

struct Dataset {
  static constexpr int kVersion = 2;  // 2 added "feature_options"; 1 is still read
  std::string model;
  std::string spec_hash;                // ParamSpec::hash() of the model when sampled
  uint64_t seed = 0;                    // master seed of the sampler
  std::vector<uint64_t> sample_seeds;   // per row: the pool draw of this seed (make_pool_draw) regenerates it
  std::string prior = "uniform";        // the pool's prior (ProceduralModel::random); older datasets: uniform
  double kde_fraction = 0.0;            // share of pool draws from the KDE of kde_landmarks
  std::string kde_landmarks;            // landmark store the KDE draws came from (empty: none)
  std::vector<double> energies;         // E_t per iteration (eq. 3); iterations = energies.size()
  double w = 0.5;                       // eq. 2 weight used
  bool converged = false;               // eq. 2 held (false: stopped at the iteration cap)
  size_t pool_size = 0;                 // samples drawn in all (pool indices run below it)
  FeatureSource feature_source;         // layout and options of the feature columns
  std::string ctree_newick;             // last C-tree (N kept + last batch); leaf labels are pool indices
  std::vector<size_t> selected_leaves;  // per row: its pool index (leaf label in ctree_newick)
  NpyArray params;                      // rows x P in [0, 1]
  NpyArray features;                    // rows x F

  size_t rows() const { return params.rows; }
  size_t iterations() const { return energies.size(); }
  // Throws ValidationError naming the field: row counts, NaN, params outside [0,1], a feature source that
  // does not fit the features (FeatureSource::validate), selected leaves outside the pool, an unreadable
  // C-tree.
  void validate() const;
};

// The selected samples of a sampler run as a Dataset (ctree labels are pool indices already).
Dataset make_dataset(const SamplerResult& result, const SamplerOptions& options, const std::string& model,
                     const std::string& spec_hash, const FeatureSource& features);

// Writes `dir` atomically (built beside it, then renamed). Throws ValidationError or IoError.
void save_dataset(const Dataset& dataset, const std::string& dir);
// Throws IoError for missing files, FormatError naming the file and field for a bad version, shape, NaN or
// type, and ParamError when expected_spec_hash is given and differs. A version 1 manifest has no feature
// options: they are FeatureOptions{} (what every version 1 writer used) when those give its layout, else
// unset.
Dataset load_dataset(const std::string& dir, const std::string& expected_spec_hash = "");

}  // namespace procspace
