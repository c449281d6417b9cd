// train, encode, decode, cv: the autoencoder commands (train/ library).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/image.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/mesh_io.hpp"
#include "procspace/models/params_io.hpp"
#include "procspace/train/autoencoder.hpp"
#include "procspace/train/dissimilarity.hpp"
#include "procspace/train/evaluation.hpp"
#include "procspace/train/plot.hpp"

namespace procspace::cli {
namespace {

using namespace procspace::train;

std::string format_duration(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

// One stderr line rewritten in place: stage, epoch, loss, ETA.
void print_progress(const TrainProgress& p) {
  constexpr int kWidth = 24;
  const int filled = p.epochs > 0 ? p.epoch * kWidth / p.epochs : kWidth;
  fmt::print(stderr, "\r[{}/{} {:<8}] [{}{}] epoch {:>4}/{:<4} loss {:.5f}  ETA {}", p.stage_index,
             p.stage_count, p.stage, std::string(static_cast<size_t>(filled), '#'),
             std::string(static_cast<size_t>(kWidth - filled), '.'), p.epoch, p.epochs, p.loss,
             format_duration(p.eta_s));
  if (p.stage_index == p.stage_count && p.epoch == p.epochs) fmt::print(stderr, "\n");
}

std::vector<float> parse_floats(const std::string& text, const std::string& what) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      out.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error(fmt::format("{}: '{}' is not a number", what, item));
    }
  }
  return out;
}

std::string sibling(const std::string& bundle_dir, const std::string& suffix) {
  std::string base = bundle_dir;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  return base + suffix;
}

struct TrainArgs {
  std::string dataset, out, c = "auto", denoise = "features", inputs = "params+features";
  int epochs = 200, pretrain_epochs = -1, search_epochs = 100, code = 3, threads = 1, batch = 32;
  uint64_t seed = 1;
};

TrainOptions options_from(const TrainArgs& a) {
  TrainOptions o;
  o.inputs = parse_input_mode(a.inputs);
  o.denoise = parse_denoise_mode(a.denoise);
  o.finetune_epochs = a.epochs;
  o.pretrain_epochs = a.pretrain_epochs >= 0 ? a.pretrain_epochs : a.epochs / 2;
  o.code = a.code;
  o.threads = a.threads;
  o.batch_size = a.batch;
  o.seed = a.seed;
  o.validation_fraction = 0.1;
  return o;
}

void run_train(const TrainArgs& a) {
  const TrainingData data = read_training_data(a.dataset);
  TrainOptions o = options_from(a);
  std::vector<std::pair<double, double>> steps;
  if (o.inputs == InputMode::kParams) {
    o.c = 0.0;  // no feature outputs: c has no effect
  } else if (a.c == "auto") {
    TrainOptions search = o;
    search.finetune_epochs = a.search_epochs;
    search.pretrain_epochs = a.search_epochs / 2;
    fmt::print(
        "c search ({} fine-tuning epochs per candidate), objective = param MSE + feature MSE on 20% held "
        "out\n",
        a.search_epochs);
    const CSearchResult r = search_c(data, search, {}, [&](const CSearchStep& s) {
      fmt::print("  c = {:<8.4g} objective {:.5f} (params {:.5f}, features {:.5f})\n", s.c, s.objective,
                 s.param_mse, s.feature_mse);
    });
    for (const auto& s : r.steps) steps.emplace_back(s.c, s.objective);
    o.c = r.best_c;
    fmt::print("chosen c = {:.4g}\n", o.c);
    write_png(plot_c_search(steps), sibling(a.out, ".c_search.png"));
  } else {
    o.c = parse_floats(a.c, "--c").at(0);
  }
  Bundle b = train_autoencoder(data, o, print_progress);
  b.c_search = steps;
  write_bundle(b, a.out);
  write_png(plot_history(b), sibling(a.out, ".loss.png"));
  const ReconstructionErrors e = reconstruction_errors(b, data);
  fmt::print(
      "wrote {} ({}-{}-{}-{}, c = {:.4g}, denoise {}); training error: param MSE {:.5f}, feature MSE "
      "{:.5f}\n",
      a.out, b.architecture.input_dim(), b.architecture.h1, b.architecture.h2, b.architecture.code, b.c,
      to_string(b.denoise), e.param_mse, e.feature_mse);
  fmt::print("loss curve: {}\n", sibling(a.out, ".loss.png"));
}

void run_decode(const std::string& bundle_dir, const std::string& latent_text, const std::string& out) {
  const Bundle b = read_bundle(bundle_dir);
  const std::vector<float> z = parse_floats(latent_text, "--latent");
  const Eigen::VectorXf unit =
      decode_params(b, Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(z.data(), Eigen::Index(z.size()))));
  const ProceduralModel& m = model(b.model);
  const Params raw = m.spec().denormalize(std::vector<double>(unit.data(), unit.data() + unit.size()));
  if (std::filesystem::path(out).extension() == ".json")
    write_params_json(m, raw, out);
  else
    write_mesh(m.generate(raw), out);
  fmt::print("wrote {}\n", out);
}

void run_encode(const std::string& bundle_dir, const std::string& params_path) {
  const Bundle b = read_bundle(bundle_dir);
  const NamedParams named = read_params_json(params_path);
  if (named.model != b.model)
    throw Error(
        fmt::format("'{}' holds '{}' params, the bundle is for '{}'", params_path, named.model, b.model));
  const ProceduralModel& m = model(b.model);
  const std::vector<double> unit = m.spec().normalize(named.values);
  RowMatrixF p(1, Eigen::Index(unit.size()));
  for (size_t j = 0; j < unit.size(); ++j) p(0, Eigen::Index(j)) = static_cast<float>(unit[j]);
  RowMatrixF f;
  if (b.architecture.feature_dim > 0) {
    // The features are computed as the training dataset's were (the bundle's feature source).
    const auto extractor = make_feature_extractor(b.model, feature_options_for_encode(b));
    check_feature_layout(b, extractor->layout());
    const std::vector<float> features = extractor->extract(m.generate(named.values));
    f = Eigen::Map<const RowMatrixF>(features.data(), 1, Eigen::Index(features.size()));
  }
  const RowMatrixF z = encode(b, p, f);
  std::vector<float> values(z.data(), z.data() + z.size());
  fmt::print("{}\n", fmt::join(values, ","));
}

void run_cv(const TrainArgs& a, int folds, const std::string& json_path) {
  const TrainingData data = read_training_data(a.dataset);
  TrainOptions o = options_from(a);
  o.validation_fraction = 0.0;
  o.c = a.c == "auto" ? 3.1 : parse_floats(a.c, "--c").at(0);
  const auto start = std::chrono::steady_clock::now();
  const CrossValidationResult r = cross_validate(data, o, folds, [&](const std::string& line) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print(stderr, "[{}] {}\n", format_duration(s), line);
  });
  write_file_atomically(json_path, r.to_json() + "\n");
  for (const auto& [mode, v] : r.normalized) fmt::print("{:<9} {:.3f}\n", to_string(mode), v);
  fmt::print("wrote {}\n", json_path);
}

struct EvalArgs {
  std::string bundle, baseline, densities = "3,4,5", json, plot;
  int threads = 1;
};

// eq. 7 and Figure 6: D of the bundle and of the params-only baseline per density, D_N = D / D_baseline.
void run_eval(const EvalArgs& a) {
  const Bundle ours = read_bundle(a.bundle), base = read_bundle(a.baseline);
  if (ours.model != base.model)
    throw Error(fmt::format("bundles are for '{}' and '{}'", ours.model, base.model));
  // eq. 7 compares both spaces with the features ours was trained on.
  const FeatureOptions features =
      ours.architecture.feature_dim > 0 ? feature_options_for_encode(ours) : FeatureOptions{};
  nlohmann::json rows = nlohmann::json::array();
  Series series{"D_N", {}, {}, {200, 40, 40}};
  for (const float density : parse_floats(a.densities, "--densities")) {
    const int n = static_cast<int>(density);
    const DissimilarityResult d = cumulative_dissimilarity(ours, features, n, a.threads);
    const DissimilarityResult b = cumulative_dissimilarity(base, features, n, a.threads);
    const double dn = b.d > 0 ? d.d / b.d : 0.0;
    fmt::print("density {:>2} ({} shapes): D {:.4f}, D_baseline {:.4f}, D_N {:.4f}\n", n, d.samples, d.d, b.d,
               dn);
    rows.push_back({{"density", n}, {"samples", d.samples}, {"D", d.d}, {"D_baseline", b.d}, {"D_N", dn}});
    series.x.push_back(n), series.y.push_back(dn);
  }
  const nlohmann::json out{{"bundle", a.bundle},
                           {"baseline", a.baseline},
                           {"equation", "D = sum_i sum_{j in N_i} |f_i - f_j|"},
                           {"densities", rows}};
  if (!a.json.empty()) write_file_atomically(a.json, out.dump(2) + "\n");
  if (!a.plot.empty())
    write_png(plot_lines({series}, {640, 400, false, false, "D_N vs sampling density"}), a.plot);
}

}  // namespace

void add_train_commands(CLI::App& app) {
  auto train_args = std::make_shared<TrainArgs>();
  auto add_training_options = [&](CLI::App* sub) {
    sub->add_option("--c", train_args->c, "eq. 5 feature weight: auto (greedy search) or a value");
    sub->add_option("--denoise", train_args->denoise, "masking noise on: features|params|both|none");
    sub->add_option("--inputs", train_args->inputs, "params+features or params (the baseline)");
    sub->add_option("--epochs", train_args->epochs,
                    "fine-tuning epochs (layer-wise stages: half unless set)");
    sub->add_option("--pretrain-epochs", train_args->pretrain_epochs, "epochs of each layer-wise stage");
    sub->add_option("--code", train_args->code, "bottleneck size (2 or 3)");
    sub->add_option("--batch", train_args->batch, "minibatch size");
    sub->add_option("--threads", train_args->threads, "LibTorch / OpenBLAS threads");
    sub->add_option("--seed", train_args->seed, "random seed (reproducible runs)");
  };
  CLI::App* train = add_command(app, "train", "train the autoencoder on a dataset and write a bundle",
                                [train_args] { run_train(*train_args); });
  train->add_option("dataset", train_args->dataset, "dataset folder")->required();
  train->add_option("--out", train_args->out, "bundle folder to write")->required();
  train->add_option("--search-epochs", train_args->search_epochs, "fine-tuning epochs per c candidate");
  add_training_options(train);

  auto decode_args = std::make_shared<std::array<std::string, 3>>();
  CLI::App* decode =
      add_command(app, "decode", "decode a latent point to a mesh (.obj/.ply/.glb) or params .json",
                  [decode_args] { run_decode((*decode_args)[0], (*decode_args)[1], (*decode_args)[2]); });
  decode->add_option("bundle", (*decode_args)[0], "bundle folder")->required();
  decode->add_option("--latent", (*decode_args)[1], "latent point x,y,z")->required();
  decode->add_option("--out", (*decode_args)[2], "output FILE.{obj,ply,glb,json}")->required();

  auto encode_args = std::make_shared<std::array<std::string, 2>>();
  CLI::App* encode = add_command(app, "encode", "print the latent point of a params JSON",
                                 [encode_args] { run_encode((*encode_args)[0], (*encode_args)[1]); });
  encode->add_option("bundle", (*encode_args)[0], "bundle folder")->required();
  encode->add_option("--params", (*encode_args)[1], "params JSON")->required();

  auto cv_folds = std::make_shared<int>(10);
  auto cv_json = std::make_shared<std::string>();
  CLI::App* cv = add_command(app, "cv", "k-fold cross-validation of the four denoising modes (Table 1)",
                             [train_args, cv_folds, cv_json] { run_cv(*train_args, *cv_folds, *cv_json); });
  cv->add_option("dataset", train_args->dataset, "dataset folder")->required();
  cv->add_option("--folds", *cv_folds, "folds");
  cv->add_option("--json", *cv_json, "output JSON")->required();
  add_training_options(cv);

  auto eval_args = std::make_shared<EvalArgs>();
  CLI::App* eval =
      add_command(app, "eval", "cumulative dissimilarity D_N against a params-only baseline (eq. 7)",
                  [eval_args] { run_eval(*eval_args); });
  eval->add_option("bundle", eval_args->bundle, "bundle folder (params+features)")->required();
  eval->add_option("--baseline", eval_args->baseline, "baseline bundle folder (params only)")->required();
  eval->add_option("--densities", eval_args->densities, "grid points per latent axis, e.g. 3,4,5");
  eval->add_option("--json", eval_args->json, "output JSON");
  eval->add_option("--plot", eval_args->plot, "output PNG of D_N against density");
  eval->add_option("--threads", eval_args->threads, "feature extraction workers");
}

}  // namespace procspace::cli
