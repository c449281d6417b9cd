#include "procspace/train/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

// Seeded split of 0..n-1 into (first `held` rows, the rest).
std::pair<std::vector<Eigen::Index>, std::vector<Eigen::Index>> split_rows(Eigen::Index n, size_t held,
                                                                           uint64_t seed) {
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return {{order.begin(), order.begin() + static_cast<std::ptrdiff_t>(held)},
          {order.begin() + static_cast<std::ptrdiff_t>(held), order.end()}};
}

}  // namespace

ReconstructionErrors reconstruction_errors(const Bundle& bundle, const TrainingData& data) {
  const RowMatrixF x = standardize_inputs(bundle, data);
  const RowMatrixF r = reconstruct_standardized(bundle, x);
  const int p = bundle.architecture.param_dim, f = bundle.architecture.feature_dim;
  const RowMatrixF sq = (r - x).array().square();
  ReconstructionErrors e;
  e.param_mse = sq.leftCols(p).mean();
  e.feature_mse = f > 0 ? static_cast<double>(sq.rightCols(f).mean()) : 0.0;
  // eq. 6 = sum_n (1/I) w_n sum_i (t - r)^2 = |p| param_mse + c |p| / |f| * |f| feature_mse.
  e.e_total = p * e.param_mse + (f > 0 ? bundle.c * p * e.feature_mse : 0.0);
  return e;
}

CSearchResult search_c(const TrainingData& data, const TrainOptions& options, const CSearchOptions& search,
                       const std::function<void(const CSearchStep&)>& on_step,
                       const ProgressCallback& progress) {
  if (options.inputs != InputMode::kParamsAndFeatures)
    throw Error("the c search needs params+features inputs");
  if (!(search.start > 0.0 && search.factor > 1.0 && search.max_steps >= 1))
    throw Error("c search: start must be > 0, factor > 1, max_steps >= 1");
  data.validate();
  const auto held =
      static_cast<size_t>(std::lround(search.validation_fraction * static_cast<double>(data.size())));
  if (held < 1 || held + 2 > static_cast<size_t>(data.size()))
    throw Error(fmt::format("c search: {} samples cannot give a validation split of {}", data.size(),
                            search.validation_fraction));
  const auto [held_rows, train_rows] = split_rows(data.size(), held, options.seed ^ 0x5eedc0ffeeull);
  const TrainingData train_data = select_rows(data, train_rows), held_data = select_rows(data, held_rows);

  CSearchResult result;
  std::map<double, double> tried;
  auto evaluate_c = [&](double c) {
    if (auto it = tried.find(c); it != tried.end()) return it->second;
    TrainOptions o = options;
    o.c = c;
    o.validation_fraction = 0.0;
    const Bundle trained =
        search.train ? search.train(train_data, o, progress) : train_autoencoder(train_data, o, progress);
    const ReconstructionErrors e = reconstruction_errors(trained, held_data);
    const CSearchStep step{c, e.block_sum(), e.param_mse, e.feature_mse};
    result.steps.push_back(step);
    if (on_step) on_step(step);
    tried[c] = step.objective;
    return step.objective;
  };
  auto budget_left = [&] { return static_cast<int>(result.steps.size()) < search.max_steps; };

  double best = search.start, best_value = evaluate_c(best);
  // Greedy: pick the improving direction, walk while the objective drops.
  for (double dir : {search.factor, 1.0 / search.factor}) {
    bool moved = false;
    while (budget_left()) {
      const double next = best * dir;
      const double value = evaluate_c(next);
      if (value >= best_value) break;
      best = next, best_value = value, moved = true;
    }
    if (moved) break;
  }
  // Refine: the two sqrt(factor) neighbours of the greedy optimum.
  const double center = best;
  for (double dir : {std::sqrt(search.factor), 1.0 / std::sqrt(search.factor)}) {
    if (!budget_left()) break;
    const double next = center * dir;
    const double value = evaluate_c(next);
    if (value < best_value) best = next, best_value = value;
  }
  result.best_c = best;
  return result;
}

std::string CrossValidationResult::to_json() const {
  nlohmann::json raw = nlohmann::json::object(), norm = nlohmann::json::object();
  for (const auto& [mode, e] : modes)
    raw[to_string(mode)] = {
        {"e_total", e.e_total}, {"param_mse", e.param_mse}, {"feature_mse", e.feature_mse}};
  for (const auto& [mode, v] : normalized) norm[to_string(mode)] = v;
  nlohmann::json per_fold = nlohmann::json::object();
  for (const auto& [mode, v] : fold_e_total) per_fold[to_string(mode)] = v;
  return nlohmann::json{{"folds", folds},
                        {"error", "eq. 6 on the held-out fold (standardized units), mean over folds"},
                        {"normalized_by", "params"},
                        {"raw", raw},
                        {"normalized", norm},
                        {"fold_e_total", per_fold}}
      .dump(2);
}

CrossValidationResult cross_validate(const TrainingData& data, const TrainOptions& options, int folds,
                                     const std::function<void(const std::string&)>& log,
                                     const ProgressCallback& progress) {
  data.validate();
  if (folds < 2 || folds > data.size())
    throw Error(fmt::format("cross-validation: {} folds for {} samples (need 2 <= folds <= samples)", folds,
                            data.size()));
  const auto [order, unused] =
      split_rows(data.size(), static_cast<size_t>(data.size()), options.seed ^ 0xf01d5ull);
  (void)unused;
  CrossValidationResult result;
  result.folds = folds;
  for (DenoiseMode mode :
       {DenoiseMode::kFeatures, DenoiseMode::kParams, DenoiseMode::kBoth, DenoiseMode::kNone}) {
    ReconstructionErrors sum;
    std::vector<double> per_fold;
    for (int k = 0; k < folds; ++k) {
      std::vector<Eigen::Index> test_rows, train_rows;
      for (size_t i = 0; i < order.size(); ++i)
        (static_cast<int>(i % static_cast<size_t>(folds)) == k ? test_rows : train_rows).push_back(order[i]);
      TrainOptions o = options;
      o.denoise = mode;
      o.validation_fraction = 0.0;
      const ReconstructionErrors e = reconstruction_errors(
          train_autoencoder(select_rows(data, train_rows), o, progress), select_rows(data, test_rows));
      if (log) log(fmt::format("cv {} fold {}/{}: e_total {:.5f}", to_string(mode), k + 1, folds, e.e_total));
      sum.param_mse += e.param_mse / folds;
      sum.feature_mse += e.feature_mse / folds;
      sum.e_total += e.e_total / folds;
      per_fold.push_back(e.e_total);
    }
    result.modes.emplace_back(mode, sum);
    result.fold_e_total.emplace_back(mode, std::move(per_fold));
  }
  const double reference = result.modes[1].second.e_total;  // params denoising (Table 1 normalization)
  for (const auto& [mode, e] : result.modes)
    result.normalized.emplace_back(mode, reference > 0 ? e.e_total / reference : 0.0);
  return result;
}

}  // namespace procspace::train
