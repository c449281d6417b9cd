#include "procspace/train/autoencoder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "common/random_bundle.hpp"
#include "procspace/models/error.hpp"
#include "procspace/train/bundle.hpp"
#include "procspace/train/evaluation.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;

TrainOptions tiny_options() {
  TrainOptions o;
  o.pretrain_epochs = 10;
  o.finetune_epochs = 30;
  o.batch_size = 16;
  o.learning_rate = 3e-3;
  o.seed = 7;
  return o;
}

// One small bundle trained once for the suite.
class TrainedBundle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new TrainingData(make_synthetic_data(80, 6, 10, 3));
    bundle_ = new Bundle(train_autoencoder(*data_, tiny_options()));
  }
  static void TearDownTestSuite() {
    delete bundle_;
    delete data_;
  }
  static fs::path temp_dir(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("procspace_train_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    return dir;
  }
  static TrainingData* data_;
  static Bundle* bundle_;
};
TrainingData* TrainedBundle::data_ = nullptr;
Bundle* TrainedBundle::bundle_ = nullptr;

TEST(Architecture, SizesFollowTheDocumentedRule) {
  const Architecture a = Architecture::from_input(72, 600);
  EXPECT_EQ(a.input_dim(), 672);
  EXPECT_EQ(a.h1, 336);
  EXPECT_EQ(a.h2, 84);
  EXPECT_EQ(a.code, 3);
  const Architecture small = Architecture::from_input(4, 0, 2);
  EXPECT_EQ(small.h1, 16);
  EXPECT_EQ(small.h2, 8);
  EXPECT_EQ(small.code, 2);
  EXPECT_THROW(Architecture::from_input(4, 0, 4), ValidationError);
}

TEST(Architecture, TorchModulesRegisterEveryLayerWithItsShape) {
  const Architecture a = Architecture::from_input(72, 600);
  std::map<std::string, std::vector<int64_t>> shapes;
  for (const auto& s : torch_parameter_shapes(a)) shapes[s.name] = s.shape;
  const std::map<std::string, std::vector<int64_t>> expected{
      {"encoder.input_to_h1.weight", {336, 672}},  {"encoder.input_to_h1.bias", {336}},
      {"encoder.h1_to_h2.weight", {84, 336}},      {"encoder.h1_to_h2.bias", {84}},
      {"encoder.h2_to_code.weight", {3, 84}},      {"encoder.h2_to_code.bias", {3}},
      {"decoder.code_to_h2.weight", {84, 3}},      {"decoder.code_to_h2.bias", {84}},
      {"decoder.h2_to_h1.weight", {336, 84}},      {"decoder.h2_to_h1.bias", {336}},
      {"decoder.h1_to_output.weight", {672, 336}}, {"decoder.h1_to_output.bias", {672}},
  };
  EXPECT_EQ(shapes, expected);
}

TEST(Loss, WeightsAndErrorFollowEquationFiveOnAHandExample) {
  // |p| = 2, |f| = 4, c = 3: w = (1, 1, 1.5, 1.5, 1.5, 1.5).
  const Eigen::VectorXf w = output_weights(2, 4, 3.0);
  ASSERT_EQ(w.size(), 6);
  EXPECT_FLOAT_EQ(w(0), 1.0f);
  EXPECT_FLOAT_EQ(w(1), 1.0f);
  for (int n = 2; n < 6; ++n) EXPECT_FLOAT_EQ(w(n), 1.5f);
  RowMatrixF t(2, 6), r(2, 6);
  t << 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1;
  r << 1, 0, 2, 0, 0, 0, 1, 3, 1, 1, 1, 0;
  // eq. 5 per output n (I = 2): E_0 = 1/2 * 1 * 1, E_1 = 1/2 * 1 * 4, E_2 = 1/2 * 1.5 * 4, E_5 = 1/2 * 1.5
  // * 1.
  const double expected = 0.5 + 2.0 + 3.0 + 0.75;  // eq. 6: the sum over outputs
  EXPECT_NEAR(weighted_reconstruction_error(t, r, w), expected, 1e-6);
  EXPECT_THROW(weighted_reconstruction_error(t, r, Eigen::VectorXf::Ones(5)), Error);
}

TEST(Denoising, CorruptsOnlyTheChosenBlock) {
  const int p = 5, f = 7;
  const RowMatrixF x = RowMatrixF::Constant(200, p + f, 2.0f);
  auto changed = [&](DenoiseMode mode, int begin, int end) {
    const RowMatrixF y = corrupt_inputs(x, p, mode, 0.3, 11);
    int count = 0;
    for (Eigen::Index i = 0; i < y.rows(); ++i)
      for (int j = begin; j < end; ++j) {
        EXPECT_TRUE(y(i, j) == 2.0f || y(i, j) == 0.0f);
        count += y(i, j) != 2.0f;
      }
    return count;
  };
  EXPECT_EQ(changed(DenoiseMode::kFeatures, 0, p), 0);
  EXPECT_NEAR(changed(DenoiseMode::kFeatures, p, p + f) / (200.0 * f), 0.3, 0.05);
  EXPECT_EQ(changed(DenoiseMode::kParams, p, p + f), 0);
  EXPECT_NEAR(changed(DenoiseMode::kParams, 0, p) / (200.0 * p), 0.3, 0.05);
  EXPECT_GT(changed(DenoiseMode::kBoth, 0, p), 0);
  EXPECT_GT(changed(DenoiseMode::kBoth, p, p + f), 0);
  EXPECT_EQ(changed(DenoiseMode::kNone, 0, p + f), 0);
}

TEST(Training, TinySyntheticDatasetLowersItsLoss) {
  const TrainingData data = make_synthetic_data(80, 6, 10, 5);
  TrainOptions o = tiny_options();
  o.validation_fraction = 0.2;
  int calls = 0;
  double elapsed = 0.0, last_eta = -1.0;
  const int total = 3 * o.pretrain_epochs + o.finetune_epochs;
  const Bundle b = train_autoencoder(data, o, [&](const TrainProgress& p) {
    ++calls;
    // The ETA is the mean epoch time so far times the epochs left, so it is 0 after the last one.
    EXPECT_GE(p.elapsed_s, elapsed);
    EXPECT_NEAR(p.eta_s, p.elapsed_s / calls * (total - calls), 1e-9 * (1.0 + p.elapsed_s * total));
    elapsed = p.elapsed_s, last_eta = p.eta_s;
  });
  EXPECT_EQ(calls, total);
  EXPECT_EQ(last_eta, 0.0);
  double first = -1, last = -1;
  for (const auto& h : b.history)
    if (h.stage == "finetune") (first < 0 ? first : last) = h.train_loss, last = h.train_loss;
  // The first fine-tuning epoch starts from pre-trained layers; fine-tuning must still cut the loss by 20%.
  ASSERT_GT(first, 0.0);
  EXPECT_LT(last, 0.8 * first);
  // Against the untrained baseline: predicting the mean everywhere costs eq. 6 = |p| + c |p| (unit
  // variances).
  const ReconstructionErrors e = reconstruction_errors(b, data);
  EXPECT_LT(e.e_total, 0.5 * (6 + o.c * 6));
  for (Eigen::Index k = 0; k < b.latent_min.size(); ++k) EXPECT_LT(b.latent_min(k), b.latent_max(k));
}

TEST(Training, SameSeedGivesTheSameNetwork) {
  const TrainingData data = make_synthetic_data(40, 4, 6, 9);
  TrainOptions o = tiny_options();
  o.pretrain_epochs = 2;
  o.finetune_epochs = 3;
  const Bundle a = train_autoencoder(data, o), b = train_autoencoder(data, o);
  EXPECT_LT((a.decoder[2].weight - b.decoder[2].weight).cwiseAbs().maxCoeff(), 1e-6f);
  o.seed = 8;
  const Bundle c = train_autoencoder(data, o);
  EXPECT_GT((a.decoder[2].weight - c.decoder[2].weight).cwiseAbs().maxCoeff(), 1e-4f);
}

// 30 rows of 12 independent uniform params: a 3-neuron code memorizes the 15 training rows, so the loss on
// the 15 held-out rows falls, then rises.
TrainOptions overfitting_options() {
  TrainOptions o = tiny_options();
  o.pretrain_epochs = 0;
  o.finetune_epochs = 300;
  o.batch_size = 4;
  o.learning_rate = 1e-2;
  o.validation_fraction = 0.5;
  o.denoise = DenoiseMode::kNone;
  return o;
}

TEST(EarlyStopping, KeepsTheBestEpochWhenTheValidationLossRises) {
  const TrainingData data = make_synthetic_data(30, 12, 3, 4, 12);
  TrainOptions o = overfitting_options();
  o.patience = 15;
  const Bundle stopped = train_autoencoder(data, o);
  std::vector<double> held;
  for (const auto& h : stopped.history)
    if (h.stage == "finetune") held.push_back(h.validation_loss);
  ASSERT_FALSE(held.empty());
  const int kept = stopped.kept_epoch.at("finetune");
  const auto best = std::min_element(held.begin(), held.end());
  EXPECT_EQ(kept, static_cast<int>(best - held.begin()) + 1);
  // It stopped `patience` epochs after the best one, well before the cap, with the loss risen meanwhile.
  EXPECT_EQ(static_cast<int>(held.size()), kept + o.patience);
  EXPECT_LT(held.size(), static_cast<size_t>(o.finetune_epochs));
  EXPECT_GT(held.back(), *best * 1.01);
  EXPECT_EQ(stopped.patience, o.patience);

  // The weights are those of the kept epoch: training that many epochs without early stopping gives them.
  TrainOptions plain = o;
  plain.patience = 0;
  plain.finetune_epochs = kept;
  const Bundle reference = train_autoencoder(data, plain);
  EXPECT_EQ(reference.kept_epoch.at("finetune"), kept);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_LT((stopped.decoder[k].weight - reference.decoder[k].weight).cwiseAbs().maxCoeff(), 1e-6f) << k;
    EXPECT_LT((stopped.encoder[k].weight - reference.encoder[k].weight).cwiseAbs().maxCoeff(), 1e-6f) << k;
  }
}

TEST(EarlyStopping, NeedsHeldOutRows) {
  const TrainingData data = make_synthetic_data(20, 4, 6, 9);
  TrainOptions o = tiny_options();
  o.patience = 5;
  o.validation_fraction = 0.0;
  EXPECT_THROW(o.validate(), Error);
  o.validation_fraction = 0.01;  // floor(0.2 rows) = none
  EXPECT_THROW(train_autoencoder(data, o), ValidationError);
  o.patience = -1;
  EXPECT_THROW(o.validate(), Error);
}

// Noise on the code while fine-tuning: recorded, seeded, and the decoder changes less over a small latent
// step (what the grid steps of the explorer see).
TEST(CodeNoise, IsRecordedDeterministicAndSmoothsTheDecoder) {
  const TrainingData data = make_synthetic_data(60, 6, 8, 3);
  TrainOptions o = tiny_options();
  o.finetune_epochs = 60;
  const Bundle plain = train_autoencoder(data, o);
  o.code_noise = 0.3;
  const Bundle noisy = train_autoencoder(data, o), again = train_autoencoder(data, o);
  EXPECT_EQ(noisy.code_noise, 0.3);
  EXPECT_EQ(plain.code_noise, 0.0);
  EXPECT_LT((noisy.decoder[2].weight - again.decoder[2].weight).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_GT((noisy.decoder[2].weight - plain.decoder[2].weight).cwiseAbs().maxCoeff(), 1e-4f);
  auto step_change = [](const Bundle& b) {  // mean |decode(z + 0.1 e_k) - decode(z)| over a 5^3 grid
    RowMatrixF z(125, 3);
    for (int i = 0; i < 125; ++i)
      z.row(i) << -0.6f + 0.3f * static_cast<float>(i % 5), -0.6f + 0.3f * static_cast<float>(i / 5 % 5),
          -0.6f + 0.3f * static_cast<float>(i / 25);
    const RowMatrixF at = decode_params(b, z);
    double change = 0.0;
    for (int k = 0; k < 3; ++k) {
      RowMatrixF moved = z;
      moved.col(k).array() += 0.1f;
      change += (decode_params(b, moved) - at).cwiseAbs().mean();
    }
    return change;
  };
  EXPECT_LT(step_change(noisy), step_change(plain));
  const fs::path dir = fs::temp_directory_path() / ("procspace_code_noise_" + std::to_string(::getpid()));
  write_bundle(noisy, dir.string());
  EXPECT_EQ(read_bundle(dir.string()).code_noise, 0.3);
  fs::remove_all(dir);
  o.code_noise = -0.1;
  EXPECT_THROW(o.validate(), Error);
}

TEST(Training, ParamsOnlyBaselineIgnoresFeatures) {
  const TrainingData data = make_synthetic_data(40, 4, 6, 9);
  TrainOptions o = tiny_options();
  o.inputs = InputMode::kParams;
  o.pretrain_epochs = 2;
  o.finetune_epochs = 3;
  const Bundle b = train_autoencoder(data, o);
  EXPECT_EQ(b.architecture.feature_dim, 0);
  EXPECT_EQ(b.architecture.input_dim(), 4);
  EXPECT_EQ(encode(b, data.params).cols(), 3);
}

TEST_F(TrainedBundle, SaveLoadDecodesIdenticallyAndTorchAgreesWithEigen) {
  const fs::path dir = temp_dir("roundtrip");
  write_bundle(*bundle_, dir.string());
  const Bundle loaded = read_bundle(dir.string());
  EXPECT_EQ(loaded.model, bundle_->model);
  EXPECT_DOUBLE_EQ(loaded.c, bundle_->c);
  EXPECT_EQ(loaded.history.size(), bundle_->history.size());
  EXPECT_EQ(loaded.patience, bundle_->patience);
  EXPECT_EQ(loaded.kept_epoch, bundle_->kept_epoch);
  EXPECT_EQ(loaded.kept_epoch.at("finetune"), tiny_options().finetune_epochs);  // no early stopping: the last
  Bundle bad = *bundle_;
  bad.kept_epoch["finetune"] = 0;
  EXPECT_THROW(bad.validate(), ValidationError);
  RowMatrixF z(5, 3);
  for (Eigen::Index i = 0; i < z.rows(); ++i)
    for (Eigen::Index k = 0; k < 3; ++k)
      z(i, k) = bundle_->latent_min(k) + (bundle_->latent_max(k) - bundle_->latent_min(k)) * float(i) / 4.0f;
  const RowMatrixF before = decode_params(*bundle_, z), after = decode_params(loaded, z);
  EXPECT_EQ((before - after).cwiseAbs().maxCoeff(), 0.0f);
  const RowMatrixF torch_decoded = decode_params_with_torch(loaded, z);
  EXPECT_LT((torch_decoded - after).cwiseAbs().maxCoeff(), 1e-5f);
  const Eigen::VectorXf single = decode_params(loaded, Eigen::VectorXf(z.row(2).transpose()));
  EXPECT_LT((single.transpose() - after.row(2)).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_GE(after.minCoeff(), 0.0f);
  EXPECT_LE(after.maxCoeff(), 1.0f);
  EXPECT_THROW(read_bundle(dir.string(), "ffffffffffffffff"), FormatError);
  fs::remove_all(dir);
}

// Rewrites one manifest field, then expects read_bundle to fail with a message containing `needle`.
void expect_damage_named(const fs::path& dir, const std::function<void(const fs::path&)>& damage,
                         const std::string& needle) {
  damage(dir);
  try {
    read_bundle(dir.string());
    ADD_FAILURE() << "damaged bundle loaded; expected an error naming '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}
void replace_in(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = slurp(p);
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  spit(p, s.replace(at, from.size(), to));
}

TEST_F(TrainedBundle, DamagedBundlesGiveErrorsNamingTheField) {
  const fs::path dir = temp_dir("damaged");
  auto fresh = [&] {
    fs::remove_all(dir);
    write_bundle(*bundle_, dir.string());
  };
  fresh();
  expect_damage_named(
      dir,
      [](const fs::path& d) {
        const std::string w = slurp(d / "weights.bin");
        spit(d / "weights.bin", w.substr(0, w.size() / 2));
      },
      "truncated");
  fresh();
  expect_damage_named(
      dir,
      [](const fs::path& d) {
        std::string w = slurp(d / "weights.bin");
        w[w.size() / 3] = static_cast<char>(w[w.size() / 3] ^ 0x5a);
        spit(d / "weights.bin", w);
      },
      "checksum");
  fresh();
  expect_damage_named(
      dir, [](const fs::path& d) { fs::remove(d / "weights.bin"); }, "weights.bin");
  fresh();
  expect_damage_named(
      dir, [](const fs::path& d) { replace_in(d / "manifest.json", "\"h2\": ", "\"h2\": 1"); }, "shape");
  fresh();
  expect_damage_named(
      dir, [](const fs::path& d) { replace_in(d / "manifest.json", "\"code\": 3", "\"code\": 5"); },
      "code size");
  fresh();
  expect_damage_named(
      dir, [](const fs::path& d) { replace_in(d / "manifest.json", "\"c\": ", "\"c_\": "); }, "'c'");
  fresh();
  expect_damage_named(
      dir, [](const fs::path& d) { replace_in(d / "manifest.json", "\"scale\": [", "\"scale\": [NaN, "); },
      "manifest.json");
  fresh();
  expect_damage_named(
      dir,
      [](const fs::path& d) {
        const std::string w = slurp(d / "manifest.json");
        spit(d / "manifest.json", w.substr(0, w.size() / 2));
      },
      "not valid JSON");
  fs::remove_all(dir);

  // NaN in the weights is caught by validate() before anything is written.
  Bundle nan_bundle = *bundle_;
  nan_bundle.decoder[1].weight(0, 0) = std::nanf("");
  try {
    write_bundle(nan_bundle, dir.string());
    ADD_FAILURE() << "bundle with NaN was written";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("decoder.h2_to_h1.weight holds NaN"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(TrainedBundle, WrongSpecHashOfAKnownModelIsRejected) {
  const fs::path dir = temp_dir("spec_hash");
  Bundle b = *bundle_;
  b.model = "containers";
  b.spec_hash = "0123456789abcdef";
  write_bundle(b, dir.string());
  try {
    read_bundle(dir.string());
    ADD_FAILURE() << "bundle with a stale spec hash loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("spec_hash"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST_F(TrainedBundle, EncodeOfTrainingRowsLandsInTheLatentBox) {
  const RowMatrixF z = encode(*bundle_, data_->params, data_->features);
  ASSERT_EQ(z.cols(), 3);
  for (Eigen::Index k = 0; k < 3; ++k) {
    EXPECT_NEAR(z.col(k).minCoeff(), bundle_->latent_min(k), 1e-5f);
    EXPECT_NEAR(z.col(k).maxCoeff(), bundle_->latent_max(k), 1e-5f);
  }
}

TEST(Evaluation, CSearchAndCrossValidationRunAndNormalize) {
  const TrainingData data = make_synthetic_data(50, 4, 8, 2);
  TrainOptions o = tiny_options();
  o.pretrain_epochs = 2;
  o.finetune_epochs = 4;
  CSearchOptions s;
  s.max_steps = 3;
  const CSearchResult r = search_c(data, o, s);
  ASSERT_FALSE(r.steps.empty());
  EXPECT_LE(r.steps.size(), 3u);
  double best = 1e300;
  for (const auto& step : r.steps) {
    EXPECT_TRUE(std::isfinite(step.objective));
    EXPECT_NEAR(step.objective, step.param_mse + step.feature_mse, 1e-12);
    best = std::min(best, step.objective);
  }
  const auto chosen = std::find_if(r.steps.begin(), r.steps.end(),
                                   [&](const CSearchStep& step) { return step.c == r.best_c; });
  ASSERT_NE(chosen, r.steps.end()) << "best_c " << r.best_c << " is no candidate that was tried";
  EXPECT_DOUBLE_EQ(chosen->objective, best);

  const CrossValidationResult cv = cross_validate(data, o, 3);
  ASSERT_EQ(cv.normalized.size(), 4u);
  EXPECT_EQ(cv.normalized[1].first, DenoiseMode::kParams);
  EXPECT_DOUBLE_EQ(cv.normalized[1].second, 1.0);
  const std::string json = cv.to_json();
  EXPECT_NE(json.find("\"normalized\""), std::string::npos);
  EXPECT_NE(json.find("\"features\""), std::string::npos);
}

// A trainer whose bundle reconstructs every standardized input as 10 log2(c / optimum): the c search's
// objective is then smallest at c = optimum and grows with |log2(c / optimum)|.
CSearchOptions search_with_optimum(double optimum, std::vector<TrainOptions>* trained) {
  CSearchOptions s;
  s.train = [=](const TrainingData& data, const TrainOptions& o, const ProgressCallback&) {
    trained->push_back(o);
    Bundle b;
    b.model = data.model;
    b.spec_hash = data.spec_hash;
    b.architecture = Architecture::from_input(static_cast<int>(data.params.cols()),
                                              static_cast<int>(data.features.cols()), o.code);
    b.c = o.c;
    procspace::testing::fill_random_weights(b, 1);
    b.decoder[2].weight.setZero();
    b.decoder[2].bias.setConstant(static_cast<float>(10.0 * std::log2(o.c / optimum)));
    return b;
  };
  return s;
}

std::vector<double> tried(const CSearchResult& r) {
  std::vector<double> c;
  for (const CSearchStep& step : r.steps) c.push_back(step.c);
  return c;
}

TEST(Evaluation, CSearchWalksTowardsTheOptimumThenRefines) {
  const TrainingData data = make_synthetic_data(40, 4, 6, 2);
  std::vector<TrainOptions> trained;
  const CSearchResult up = search_c(data, tiny_options(), search_with_optimum(4.0, &trained));
  EXPECT_DOUBLE_EQ(up.best_c, 4.0);
  const double r2 = std::sqrt(2.0);
  const std::vector<double> up_tried{1, 2, 4, 8, 4 * r2, 4 / r2};
  ASSERT_EQ(tried(up).size(), up_tried.size());
  for (size_t k = 0; k < up_tried.size(); ++k) EXPECT_NEAR(tried(up)[k], up_tried[k], 1e-12) << k;
  // Each candidate trains on the 80% training rows with its c and no validation split of its own.
  ASSERT_EQ(trained.size(), up_tried.size());
  for (size_t k = 0; k < trained.size(); ++k) {
    EXPECT_DOUBLE_EQ(trained[k].c, up.steps[k].c);
    EXPECT_EQ(trained[k].validation_fraction, 0.0);
  }
  // Up from 1 is worse, so the walk goes down.
  trained.clear();
  const CSearchResult down = search_c(data, tiny_options(), search_with_optimum(0.25, &trained));
  EXPECT_DOUBLE_EQ(down.best_c, 0.25);
  const std::vector<double> down_tried{1, 2, 0.5, 0.25, 0.125, 0.25 * r2, 0.25 / r2};
  ASSERT_EQ(tried(down).size(), down_tried.size());
  for (size_t k = 0; k < down_tried.size(); ++k) EXPECT_NEAR(tried(down)[k], down_tried[k], 1e-12) << k;
  for (size_t k = 0; k < down.steps.size(); ++k)
    if (down.steps[k].c != down.best_c) {
      EXPECT_GT(down.steps[k].objective, down.steps[3].objective) << k;
    }
}

// Waves of candidates (the pipeline's executors: lookahead 3) take the steps one at a time takes, trained in
// fewer batches, never more at once than the budget left.
TEST(Evaluation, CSearchInWavesTakesTheSameSteps) {
  const TrainingData data = make_synthetic_data(40, 4, 6, 2);
  for (const double optimum : {4.0, 0.25, 1.0}) {
    std::vector<TrainOptions> trained;
    const CSearchResult alone = search_c(data, tiny_options(), search_with_optimum(optimum, &trained));
    CSearchOptions waves = search_with_optimum(optimum, &trained);
    waves.lookahead = 3;
    std::vector<size_t> batches;
    waves.train_batch = [&](const std::vector<double>& cs) {
      batches.push_back(cs.size());
      std::vector<ReconstructionErrors> errors;
      for (double c : cs) errors.push_back(c_candidate_errors(data, tiny_options(), waves, c));
      return errors;
    };
    const CSearchResult r = search_c(data, tiny_options(), waves);
    EXPECT_EQ(tried(r), tried(alone)) << optimum;
    EXPECT_EQ(r.best_c, alone.best_c) << optimum;
    EXPECT_LT(batches.size(), alone.steps.size()) << optimum;
    for (size_t b : batches) EXPECT_LE(b, 4u);
  }
}

TEST(Evaluation, CSearchStopsAtItsBudgetAndRefusesBadInputs) {
  const TrainingData data = make_synthetic_data(40, 4, 6, 2);
  std::vector<TrainOptions> trained;
  CSearchOptions s = search_with_optimum(4.0, &trained);
  s.max_steps = 2;
  const CSearchResult r = search_c(data, tiny_options(), s);
  EXPECT_EQ(tried(r), (std::vector<double>{1, 2}));
  EXPECT_DOUBLE_EQ(r.best_c, 2.0);
  s.factor = 1.0;
  EXPECT_THROW(search_c(data, tiny_options(), s), Error);
  TrainOptions params_only = tiny_options();
  params_only.inputs = InputMode::kParams;
  EXPECT_THROW(search_c(data, params_only, search_with_optimum(4.0, &trained)), Error);
}

// Trainings side by side (one intra-op thread each, own generators) give what one at a time gives, with
// early stopping on.
TEST(Evaluation, ParallelTrainingsGiveTheSameResultsAsOneAtATime) {
  const TrainingData data = make_synthetic_data(50, 4, 8, 2);
  TrainOptions o = tiny_options();
  o.pretrain_epochs = 2;
  o.finetune_epochs = 12;
  o.patience = 3;
  o.validation_fraction = 0.2;
  CSearchOptions s;
  s.max_steps = 5;
  TrainOptions two = o;
  two.parallel_trainings = 2;
  const CSearchResult serial = search_c(data, o, s), parallel = search_c(data, two, s);
  EXPECT_DOUBLE_EQ(parallel.best_c, serial.best_c);
  ASSERT_EQ(parallel.steps.size(), serial.steps.size());
  for (size_t i = 0; i < serial.steps.size(); ++i) {
    EXPECT_DOUBLE_EQ(parallel.steps[i].c, serial.steps[i].c);
    EXPECT_DOUBLE_EQ(parallel.steps[i].objective, serial.steps[i].objective);
  }
  const CrossValidationResult cv1 = cross_validate(data, o, 3), cv2 = cross_validate(data, two, 3);
  for (size_t m = 0; m < cv1.modes.size(); ++m) {
    EXPECT_EQ(cv2.modes[m].first, cv1.modes[m].first);
    EXPECT_DOUBLE_EQ(cv2.modes[m].second.e_total, cv1.modes[m].second.e_total);
    EXPECT_DOUBLE_EQ(cv2.modes[m].second.param_mse, cv1.modes[m].second.param_mse);
  }
}

}  // namespace
}  // namespace procspace::train
