// eval, grid: measures and pictures of trained latent spaces, ours against the params-only baseline.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "commands.hpp"
#include "procspace/features/image.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/train/dissimilarity.hpp"
#include "procspace/train/latent_quality.hpp"
#include "procspace/train/latent_sheet.hpp"
#include "procspace/train/plot.hpp"
#include "progress.hpp"
#include "train_commands.hpp"

namespace procspace::cli {

using namespace procspace::train;

namespace {

// Issue 12: round trip and reach per preset, variety of the grid, for each bundle (shared preset, uniform
// and prior features); prints the table and writes the reach sheets, ours above the baseline's.
nlohmann::json latent_quality_and_print(const std::vector<std::pair<std::string, const Bundle*>>& bundles,
                                        const FeatureOptions& features, const EvalArgs& a) {
  LatentQualityOptions o;
  o.features = features, o.grid = a.grid, o.yardstick = a.yardstick, o.threads = a.threads;
  o.prior_draws = a.yardstick;
  o.uniform_reach_shapes =
      static_cast<int>(std::pow(a.grid, bundles.front().second->architecture.code));  // as many as the grid
  o.validate();
  Progress line;
  const LatentQualityProgress progress = [&](const std::string& stage, size_t done, size_t total) {
    check_cancel("eval");
    const std::string text = fmt::format("latent quality: {} {}/{}", stage, done, total);
    if (done == total)
      line.finish(text);
    else
      line.update(text);
  };
  const LatentQualityReference reference =
      latent_quality_reference(bundles.front().second->model, o, progress);
  std::vector<LatentQuality> q;
  for (const auto& [name, b] : bundles) q.push_back(latent_quality(*b, reference, o, progress));

  fmt::print(
      "latent-space quality: {}^{} grid; round trip and reach in units of the median distance from the "
      "preset to {} uniform shapes\n",
      a.grid, bundles.front().second->architecture.code, a.yardstick);
  size_t w = 8;  // preset column
  for (const std::string& name : reference.preset_names) w = std::max(w, name.size());
  std::string header = fmt::format("{:<{}} {:>13}", "preset", w, "uniform reach");
  for (const auto& [name, b] : bundles)
    header += fmt::format(" {:>14} {:>10}", name + " trip", name + " reach");
  fmt::print("{}\n", header);
  for (size_t i = 0; i < reference.preset_names.size(); ++i) {
    std::string row =
        fmt::format("{:<{}} {:>13.3f}", reference.preset_names[i], w, reference.uniform_reach[i]);
    for (const LatentQuality& r : q)
      row += fmt::format(" {:>14.3f} {:>10.3f}", r.presets[i].round_trip, r.presets[i].reach);
    fmt::print("{}\n", row);
  }
  std::string mean = fmt::format("{:<{}} {:>13.3f}", "mean", w, q.front().mean_uniform_reach()),
              worst = fmt::format("{:<{}} {:>13}", "max", w, ""),
              variety = fmt::format("{:<{}}", "variety", w + 14);
  for (const LatentQuality& r : q) {
    mean += fmt::format(" {:>14.3f} {:>10.3f}", r.mean_round_trip(), r.mean_reach());
    worst += fmt::format(" {:>14.3f} {:>10.3f}", r.max_round_trip(), r.max_reach());
    variety += fmt::format(" {:>25}", fmt::format("{:.3f} ({:.3f} / {:.3f})", r.variety_ratio(),
                                                  r.grid_variety, r.prior_variety));
  }
  fmt::print("{}\n{}\n{}  (grid / prior draws)\n", mean, worst, variety);

  nlohmann::json out{{"grid", a.grid},
                     {"yardstick", a.yardstick},
                     {"prior_draws", o.prior_draws},
                     {"distance", "|f_a - f_b| (Euclidean, as eq. 7)"},
                     {"round_trip", "d(preset, decode(encode(preset))) / median d(preset, uniform shape)"},
                     {"reach", "min over grid shapes d(preset, shape) / median d(preset, uniform shape)"},
                     {"uniform_reach", "the same over as many uniform random shapes as the grid has"},
                     {"variety", "median pairwise d of the grid shapes / that of the prior's draws"}};
  for (size_t k = 0; k < bundles.size(); ++k) out[bundles[k].first] = q[k].to_json();

  if (!a.reach_sheet.empty()) {
    auto renderer = make_offscreen_renderer();
    std::vector<Image> sheets;
    for (size_t k = 0; k < bundles.size(); ++k)
      sheets.push_back(render_reach_sheet(*bundles[k].second, q[k], 128, *renderer));
    write_png(concatenate_images(sheets, true), a.reach_sheet);
    fmt::print("wrote {} (per preset: the preset, its round trip, its nearest grid shape{})\n", a.reach_sheet,
               bundles.size() > 1 ? "; ours above the baseline" : "");
  }
  return out;
}

void run_eval(const EvalArgs& a) {
  const CancelScope cancel;
  check_outputs({{"bundle", a.bundle}, {"--baseline", a.baseline}},
                {{"--json", a.json, OutputKind::kFile, {".json"}},
                 {"--plot", a.plot, OutputKind::kFile, {".png"}},
                 {"--reach-sheet", a.reach_sheet, OutputKind::kFile, {".png"}}});
  const Bundle ours = read_bundle(a.bundle);
  if (a.baseline.empty()) return void(eval_and_write(ours, nullptr, a));
  const Bundle base = read_bundle(a.baseline);
  eval_and_write(ours, &base, a);
}

// One bundle's shapes at `latent` points, rendered, on a labelled sheet (train/latent_sheet.hpp).
Image render_latent_sheet(const Bundle& b, const RowMatrixF& latent, int size, const std::string& name,
                          const LatentSheetLabels& labels, Renderer& renderer) {
  const ProceduralModel& m = model(b.model);
  const std::vector<Params> designs = decode_designs(b, latent);
  std::vector<Image> tiles;
  Progress line;
  for (size_t i = 0; i < designs.size(); ++i) {
    check_cancel("grid");
    line.update(fmt::format("grid: rendering {} {}/{}", name, i + 1, designs.size()));
    tiles.push_back(renderer.shaded(m.generate(designs[i]), three_quarter_view(), size, size));
  }
  line.finish();
  return compose_latent_sheet(tiles, latent, labels);
}

void run_grid(const GridArgs& a) {
  const CancelScope cancel;
  check_outputs({{"bundle", a.bundle}, {"--baseline", a.baseline}},
                {{"--out", a.out, OutputKind::kFile, {".png"}}});
  const Bundle ours = read_bundle(a.bundle);
  if (a.baseline.empty()) return grid_and_write(ours, nullptr, a);
  const Bundle base = read_bundle(a.baseline);
  grid_and_write(ours, &base, a);
}

}  // namespace

// eq. 7 and Figure 6: D of the bundle and of the params-only baseline per density, D_N = D / D_baseline;
// also the grid's shape variety (spread) and D per neighbour pair relative to it, which eq. 7 leaves out.
nlohmann::json eval_and_write(const Bundle& ours, const Bundle* base, const EvalArgs& a) {
  if (base && ours.model != base->model)
    throw Error(fmt::format("bundles are for '{}' and '{}'", ours.model, base->model));
  // eq. 7 compares both spaces with the features ours was trained on.
  const FeatureOptions features =
      ours.architecture.feature_dim > 0 ? feature_options_for_encode(ours) : FeatureOptions{};
  nlohmann::json rows = nlohmann::json::array();
  Series dn{"D_N (eq. 7)", {}, {}, {200, 40, 40}};
  Series rn{"D_N at equal variety", {}, {}, {40, 80, 200}};
  for (const int n : base ? a.densities : std::vector<int>{}) {
    check_cancel("eval");
    const DissimilarityComparison c = compare_dissimilarity(ours, *base, features, n, a.threads);
    fmt::print(
        "density {:>2} ({} shapes): D {:.4f}, D_baseline {:.4f}, D_N {:.4f}; spread {:.4f} vs {:.4f}, "
        "D_N at equal variety {:.4f}\n",
        n, c.ours.samples, c.ours.d, c.baseline.d, c.d_n(), c.ours.spread, c.baseline.spread,
        c.d_n_relative());
    rows.push_back(c.to_json());
    dn.x.push_back(n), dn.y.push_back(c.d_n());
    rn.x.push_back(n), rn.y.push_back(c.d_n_relative());
  }
  std::vector<std::pair<std::string, const Bundle*>> bundles{{"ours", &ours}};
  if (base) bundles.emplace_back("baseline", base);
  nlohmann::json out{
      {"bundle", a.bundle},
      {"baseline", a.baseline},
      {"equation", "D = sum_i sum_{j in N_i} |f_i - f_j|"},
      {"relative", "D / (number of neighbour terms) / (mean |f_i - f_j| over all pairs of grid shapes)"},
      {"densities", rows},
      {"latent_quality", latent_quality_and_print(bundles, features, a)}};
  if (!a.json.empty()) write_file_atomically(a.json, out.dump(2) + "\n");
  if (!a.plot.empty() && base)
    write_png(plot_lines({dn, rn}, {640, 400, false, false, "D_N vs sampling density (1 = baseline)"}),
              a.plot);
  return out;
}

void grid_and_write(const Bundle& ours, const Bundle* base, const GridArgs& a) {
  if (a.size < 32 || a.size > 512) throw Error(fmt::format("--size {} is outside [32, 512]", a.size));
  if (base && base->model != ours.model)
    throw Error(fmt::format("bundles are for '{}' and '{}'", ours.model, base->model));
  auto renderer = make_offscreen_renderer();
  std::vector<Image> sheets;
  const bool line = !a.direction.empty();
  const int count = a.count > 0 ? a.count : (line ? 8 : 5);
  if (count > 24) throw Error(fmt::format("--count {} is above 24", count));
  for (const Bundle* b : {&ours, base}) {
    if (!b) continue;
    const std::string name = b == &ours ? "ours" : "baseline";
    if (line) {
      const std::vector<float> d = finite_values(a.direction);
      const RowMatrixF latent = latent_line(*b, std::vector<double>(d.begin(), d.end()), count);
      const LatentSheetLabels labels{
          fmt::format("{}: a line through the latent box along ({})", name, a.direction), -1, -1, count};
      sheets.push_back(render_latent_sheet(*b, latent, a.size, name, labels, *renderer));
    } else {
      if (a.axes.size() != 2) throw Error("--axes takes two latent axes, e.g. 0,1");
      const RowMatrixF latent = latent_slice(*b, a.axes[0], a.axes[1], count);
      const LatentSheetLabels labels{fmt::format("{}: latent slice, other axes at the box centre", name),
                                     a.axes[0], a.axes[1], count};
      sheets.push_back(render_latent_sheet(*b, latent, a.size, name, labels, *renderer));
    }
  }
  // A line: ours above the baseline; a slice: side by side.
  write_png(concatenate_images(sheets, line, a.size / 4), a.out);
  fmt::print("wrote {} ({} {}{})\n", a.out, line ? "line of" : "slice of", count,
             base ? ", ours then the baseline" : "");
}

void add_eval_commands(CLI::App& app) {
  auto eval_args = std::make_shared<EvalArgs>();
  CLI::App* eval = add_command(
      app, "eval",
      "cumulative dissimilarity D_N against a params-only baseline (eq. 7) and latent-space quality "
      "(preset round trip and reach, grid variety)",
      [eval_args] { run_eval(*eval_args); });
  eval->add_option("bundle", eval_args->bundle, "bundle folder (params+features)")->required();
  eval->add_option("--baseline", eval_args->baseline,
                   "baseline bundle folder (params only); without it only the latent quality of the bundle");
  add_densities_option(eval, eval_args->densities, "grid points per latent axis, e.g. 3,4,5");
  eval->add_option("--json", eval_args->json, "output JSON");
  eval->add_option("--plot", eval_args->plot, "output PNG of D_N against density");
  eval->add_option("--threads", eval_args->threads, "feature extraction workers")
      ->check(whole(1, kMaxThreads));
  eval->add_option("--grid", eval_args->grid, "latent quality: grid points per latent axis")
      ->capture_default_str()
      ->check(whole(2, kMaxDensity));
  eval->add_option("--yardstick", eval_args->yardstick,
                   "latent quality: uniform random shapes whose median distance to a preset is the unit (and "
                   "prior draws the grid's variety is compared with)")
      ->capture_default_str()
      ->check(whole(2, 100000));
  eval->add_option("--reach-sheet", eval_args->reach_sheet,
                   "output PNG: per preset the preset, its round trip and its nearest grid shape");

  auto grid_args = std::make_shared<GridArgs>();
  CLI::App* grid = add_command(app, "grid",
                               "shapes along a latent line or over a latent slice, ours beside the baseline "
                               "(Figures 9-10)",
                               [grid_args] { run_grid(*grid_args); });
  grid->add_option("bundle", grid_args->bundle, "bundle folder")->required();
  grid->add_option("--out", grid_args->out, "output PNG")->required();
  grid->add_option("--baseline", grid_args->baseline, "baseline bundle shown beside (params only)");
  grid->add_option("--direction", grid_args->direction,
                   "latent line direction a,b,c through the box centre (default: a slice)")
      ->check(finite_list(-1e6, 1e6, 2, 3));
  add_whole_list_option(grid, "--axes", grid_args->axes, 0, 2, 2, 2, "the slice's two latent axes");
  grid->add_option("--count", grid_args->count, "shapes on the line (8) or per slice axis (5)")
      ->check(whole(2, 24));
  grid->add_option("--size", grid_args->size, "tile size in pixels")->check(whole(32, 512));
}

}  // namespace procspace::cli
