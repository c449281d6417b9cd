#include "procspace/train/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "procspace/models/error.hpp"
#include "procspace/models/parallel_for.hpp"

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

// The options of one of several independent trainings (search_c, cross_validate) on `rows` rows: one intra-op
// thread each when they run side by side; held-out rows only for early stopping (the caller measures on its
// own rows), which is off where they would hold out no row.
TrainOptions independent_training(const TrainOptions& options, Eigen::Index rows) {
  TrainOptions o = options;
  if (o.parallel_trainings > 1) o.threads = 1;
  if (std::floor(o.validation_fraction * static_cast<double>(rows)) < 1.0) o.patience = 0;
  if (o.patience == 0) o.validation_fraction = 0.0;
  return o;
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

namespace {

// The c search's seeded split of data: (training rows, held-out rows). Throws Error for bad options.
std::pair<TrainingData, TrainingData> c_search_split(const TrainingData& data, const TrainOptions& options,
                                                     const CSearchOptions& search) {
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
  return {select_rows(data, train_rows), select_rows(data, held_rows)};
}

ReconstructionErrors candidate_errors(const TrainingData& train_data, const TrainingData& held_data,
                                      const TrainOptions& options, const CSearchOptions& search, double c,
                                      const ProgressCallback& progress) {
  TrainOptions o = independent_training(options, train_data.size());
  o.c = c;
  return reconstruction_errors(
      search.train ? search.train(train_data, o, progress) : train_autoencoder(train_data, o, progress),
      held_data);
}

}  // namespace

ReconstructionErrors c_candidate_errors(const TrainingData& data, const TrainOptions& options,
                                        const CSearchOptions& search, double c,
                                        const ProgressCallback& progress) {
  const auto [train_data, held_data] = c_search_split(data, options, search);
  return candidate_errors(train_data, held_data, options, search, c, progress);
}

CSearchResult search_c(const TrainingData& data, const TrainOptions& options, const CSearchOptions& search,
                       const std::function<void(const CSearchStep&)>& on_step,
                       const ProgressCallback& progress) {
  // A pair, not a structured binding: clang 14 (scripts/sanitize) cannot capture bindings in the lambda.
  const std::pair<TrainingData, TrainingData> split = c_search_split(data, options, search);
  const int lookahead = search.lookahead >= 0 ? search.lookahead : (options.parallel_trainings > 1 ? 1 : 0);
  const auto train_batch = [&](const std::vector<double>& cs) {
    if (search.train_batch) return search.train_batch(cs);
    std::vector<ReconstructionErrors> errors(cs.size());
    parallel_for(static_cast<Eigen::Index>(cs.size()), options.parallel_trainings, [&](Eigen::Index i) {
      errors[static_cast<size_t>(i)] =
          candidate_errors(split.first, split.second, options, search, cs[static_cast<size_t>(i)], progress);
    });
    return errors;
  };

  CSearchResult result;
  std::map<double, ReconstructionErrors> trained;  // also candidates trained ahead that the search skips
  std::map<double, double> tried;                  // the steps taken
  auto budget_left = [&] { return static_cast<int>(result.steps.size()) < search.max_steps; };
  // The objective at c as the greedy search visits it. Beside c train up to `lookahead` of `next` (the
  // candidates the search tries next if c improves), within the budget: the same steps and result.
  auto evaluate_c = [&](double c, const std::vector<double>& next) {
    if (auto it = tried.find(c); it != tried.end()) return it->second;
    if (!trained.count(c)) {
      std::vector<double> batch{c};
      const size_t width = std::min(static_cast<size_t>(lookahead) + 1,
                                    static_cast<size_t>(search.max_steps) - result.steps.size());
      for (double guess : next)
        if (batch.size() < width && !trained.count(guess) && !tried.count(guess) &&
            std::find(batch.begin(), batch.end(), guess) == batch.end())
          batch.push_back(guess);
      const std::vector<ReconstructionErrors> errors = train_batch(batch);
      if (errors.size() != batch.size())
        throw Error(fmt::format("c search: {} results for {} candidates", errors.size(), batch.size()));
      for (size_t i = 0; i < batch.size(); ++i) trained[batch[i]] = errors[i];
    }
    const ReconstructionErrors& e = trained.at(c);
    const CSearchStep step{c, e.block_sum(), e.param_mse, e.feature_mse};
    result.steps.push_back(step);
    if (on_step) on_step(step);
    tried[c] = step.objective;
    return step.objective;
  };
  // c * dir, c * dir^2, ...: the walk's next candidates.
  const auto walk = [&](double c, double dir) {
    std::vector<double> cs;
    for (int k = 0; k < lookahead; ++k) cs.push_back(c *= dir);
    return cs;
  };

  std::vector<double> first;  // up and down from the start, alternating, as the walk multiplies
  for (double up = search.start, down = search.start; static_cast<int>(first.size()) < lookahead;)
    first.insert(first.end(), {up *= search.factor, down *= 1.0 / search.factor});
  double best = search.start, best_value = evaluate_c(best, first);
  // Greedy: pick the improving direction, walk while the objective drops.
  for (double dir : {search.factor, 1.0 / search.factor}) {
    bool moved = false;
    while (budget_left()) {
      const double next = best * dir;
      const double value = evaluate_c(next, walk(next, dir));
      if (value >= best_value) break;
      best = next, best_value = value, moved = true;
    }
    if (moved) break;
  }
  // Refine: the two sqrt(factor) neighbours of the greedy optimum.
  const double center = best, step = std::sqrt(search.factor);
  for (double dir : {step, 1.0 / step}) {
    if (!budget_left()) break;
    const double next = center * dir;
    const double value = evaluate_c(next, {center / dir});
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

namespace {

// The folds' seeded row order: row order[i] is held out in fold i % folds.
std::vector<Eigen::Index> fold_order(const TrainingData& data, const TrainOptions& options, int folds) {
  data.validate();
  if (folds < 2 || folds > data.size())
    throw Error(fmt::format("cross-validation: {} folds for {} samples (need 2 <= folds <= samples)", folds,
                            data.size()));
  return split_rows(data.size(), static_cast<size_t>(data.size()), options.seed ^ 0xf01d5ull).first;
}

ReconstructionErrors fold_errors(const TrainingData& data, const std::vector<Eigen::Index>& order,
                                 const TrainOptions& options, int folds, DenoiseMode mode, int fold,
                                 const ProgressCallback& progress) {
  std::vector<Eigen::Index> test_rows, train_rows;
  for (size_t i = 0; i < order.size(); ++i)
    (static_cast<int>(i % static_cast<size_t>(folds)) == fold ? test_rows : train_rows).push_back(order[i]);
  TrainOptions o = independent_training(options, static_cast<Eigen::Index>(train_rows.size()));
  o.denoise = mode;
  return reconstruction_errors(train_autoencoder(select_rows(data, train_rows), o, progress),
                               select_rows(data, test_rows));
}

}  // namespace

ReconstructionErrors cross_validate_fold(const TrainingData& data, const TrainOptions& options, int folds,
                                         DenoiseMode mode, int fold, const ProgressCallback& progress) {
  const std::vector<Eigen::Index> order = fold_order(data, options, folds);
  if (fold < 0 || fold >= folds)
    throw Error(fmt::format("cross-validation: fold {} of {} (folds count from 0)", fold, folds));
  return fold_errors(data, order, options, folds, mode, fold, progress);
}

CrossValidationResult merge_cross_validation(int folds, const std::vector<ReconstructionErrors>& errors) {
  const std::vector<DenoiseMode>& modes = kCrossValidationModes;
  if (folds < 1 || errors.size() != modes.size() * static_cast<size_t>(folds))
    throw Error(fmt::format("cross-validation: {} results for {} folds x {} modes", errors.size(), folds,
                            modes.size()));
  CrossValidationResult result;
  result.folds = folds;
  for (size_t m = 0; m < modes.size(); ++m) {
    ReconstructionErrors sum;
    std::vector<double> per_fold;
    for (int k = 0; k < folds; ++k) {
      const ReconstructionErrors& e = errors[m * static_cast<size_t>(folds) + static_cast<size_t>(k)];
      sum.param_mse += e.param_mse / folds;
      sum.feature_mse += e.feature_mse / folds;
      sum.e_total += e.e_total / folds;
      per_fold.push_back(e.e_total);
    }
    result.modes.emplace_back(modes[m], sum);
    result.fold_e_total.emplace_back(modes[m], std::move(per_fold));
  }
  const double reference = result.modes[1].second.e_total;  // params denoising (Table 1 normalization)
  for (const auto& [mode, e] : result.modes)
    result.normalized.emplace_back(mode, reference > 0 ? e.e_total / reference : 0.0);
  return result;
}

CrossValidationResult cross_validate(const TrainingData& data, const TrainOptions& options, int folds,
                                     const std::function<void(const std::string&)>& log,
                                     const ProgressCallback& progress) {
  const std::vector<Eigen::Index> order = fold_order(data, options, folds);
  const std::vector<DenoiseMode>& modes = kCrossValidationModes;
  // Every (mode, fold) training is independent: parallel_trainings at a time, summed in a fixed order.
  std::vector<ReconstructionErrors> errors(modes.size() * static_cast<size_t>(folds));
  std::mutex log_mutex;
  parallel_for(static_cast<Eigen::Index>(errors.size()), options.parallel_trainings, [&](Eigen::Index task) {
    const DenoiseMode mode = modes[static_cast<size_t>(task) / static_cast<size_t>(folds)];
    const int k = static_cast<int>(task % folds);
    const ReconstructionErrors e = fold_errors(data, order, options, folds, mode, k, progress);
    errors[static_cast<size_t>(task)] = e;
    const std::lock_guard<std::mutex> lock(log_mutex);
    if (log) log(fmt::format("cv {} fold {}/{}: e_total {:.5f}", to_string(mode), k + 1, folds, e.e_total));
  });
  return merge_cross_validation(folds, errors);
}

}  // namespace procspace::train
