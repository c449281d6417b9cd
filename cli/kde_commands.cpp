// kde logpdf, kde sample, map: the KDE baseline of Talton et al. (procspace/sampling/kde) on the command
// line.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/image.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/csv.hpp"
#include "procspace/sampling/kde/density.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "procspace/sampling/kde/map_session.hpp"
#include "procspace/sampling/kde/map_zoom.hpp"
#include "procspace/train/plot.hpp"
#include "progress.hpp"

namespace procspace::cli {
namespace {

using kde::Bandwidth;
using kde::KdeOptions;

// Bandwidth choice shared by `kde logpdf` and `kde sample`; adaptive (2009 §5) unless --fixed.
struct DensityArgs {
  bool fixed = false, adaptive = false, diagonal = false;
  double c = 0.0;      // 0: Silverman's rule (density.hpp)
  double alpha = 1.0;  // default alpha of 2009 §5.1 (docs/FORMATS.md, KDE CSV)
  int k = 0;           // 0: k = n, the dimension, as in the paper
};

void add_density_options(CLI::App* sub, DensityArgs& a) {
  auto* fixed = sub->add_flag("--fixed", a.fixed, "fixed bandwidth, Sigma_kk = c var_k (2008 §4)");
  auto* adaptive = sub->add_flag("--adaptive", a.adaptive, "adaptive shrunk bandwidth (2009 §5, default)");
  auto* c = sub->add_option("--c", a.c, "fixed: bandwidth scale c (default: Silverman's rule)")
                ->check(finite(0.0, 1e6));
  auto* alpha = sub->add_option("--alpha", a.alpha, "adaptive: bandwidth smoothing alpha")
                    ->capture_default_str()
                    ->check(finite(0.0, 1e6, true));
  auto* k =
      sub->add_option("--k", a.k, "adaptive: k-th neighbour of the weights (default k = n, the dimension)")
          ->check(whole(0, 1000000));
  sub->add_flag("--diagonal", a.diagonal, "adaptive: lambda = 1 diagonal fast path (2009 Appendix A)");
  fixed->excludes(adaptive);
  c->needs(fixed);
  alpha->excludes(fixed);
  k->excludes(fixed);
}

KdeOptions density_options(const DensityArgs& a) {
  KdeOptions o;
  o.bandwidth = a.fixed ? Bandwidth::kFixed : Bandwidth::kAdaptive;
  if (a.fixed && a.c < 0.0)
    throw ParamError(fmt::format("--c {} must be positive (or 0 for Silverman)", a.c));
  if (!a.fixed && !(a.alpha > 0.0)) throw ParamError(fmt::format("--alpha {} must be positive", a.alpha));
  if (a.k < 0) throw ParamError(fmt::format("--k {} must be positive (or 0 for k = n)", a.k));
  o.c = a.c;
  o.alpha = a.alpha;
  o.k = a.k;
  o.diagonal = a.diagonal;
  return o;
}

// "3=0.5,7=1" -> constraints on normalized parameters 3 and 7 (0-based).
kde::Constraints parse_fix(const std::vector<std::string>& items, size_t dim) {
  kde::Constraints out;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    size_t used = 0;
    kde::Constraint c;
    try {
      if (eq == std::string::npos) throw std::invalid_argument("no '='");
      const std::string index = item.substr(0, eq), value = item.substr(eq + 1);
      const long i = std::stol(index, &used);
      if (used != index.size() || i < 0) throw std::invalid_argument("index");
      c.index = static_cast<size_t>(i);
      c.value = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument("value");
    } catch (const std::logic_error&) {
      throw ParamError(fmt::format("--fix: '{}' is not INDEX=VALUE (0-based index, normalized value)", item));
    }
    if (c.index >= dim)
      throw ParamError(
          fmt::format("--fix: parameter index {} out of range (landmarks have {})", c.index, dim));
    if (!(c.value >= 0.0 && c.value <= 1.0))
      throw ParamError(fmt::format("--fix: value {} of parameter {} is outside [0,1]", c.value, c.index));
    out.push_back(c);
  }
  return out;
}

void add_logpdf(CLI::App& kde_app) {
  struct Args {
    std::string landmarks, query, out;
    DensityArgs density;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = add_command(kde_app, "logpdf", "log f^(x) of each query row under the landmarks' KDE", [a] {
    check_outputs({{"--landmarks", a->landmarks}, {"--query", a->query}}, {{"--out", a->out}});
    const Eigen::MatrixXd landmarks = kde::read_kde_csv(a->landmarks);
    const Eigen::MatrixXd query = kde::read_kde_csv(a->query, {landmarks.cols(), true});
    const kde::KernelDensity f(landmarks, density_options(a->density));
    Eigen::MatrixXd out(query.rows(), 1);
    for (Eigen::Index i = 0; i < query.rows(); ++i) out(i, 0) = f.log_density(query.row(i).transpose());
    kde::write_kde_csv(a->out, out);
    fmt::print("{} landmarks in {}-D, {} queries -> {}\n", landmarks.rows(), landmarks.cols(), query.rows(),
               a->out);
  });
  sub->add_option("--landmarks", a->landmarks, "landmark CSV (normalized rows)")->required();
  sub->add_option("--query", a->query, "query CSV, normalized rows with the landmarks' columns")->required();
  sub->add_option("--out", a->out, "output CSV, one log-density per query row")->required();
  add_density_options(sub, a->density);
}

void add_kde_sample(CLI::App& kde_app) {
  struct Args {
    std::string landmarks, near, out;
    std::vector<std::string> fix;  // INDEX=VALUE items
    long n = 0;
    uint64_t seed = 1;
    double sigma0 = 0.0, local_alpha = 1.0;
    DensityArgs density;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      add_command(kde_app, "sample", "draws from f^, near a point (2009 §6.1), constrained (§6.2)", [a] {
        check_outputs({{"--landmarks", a->landmarks}, {"--near", a->near}}, {{"--out", a->out}});
        const Eigen::MatrixXd landmarks = kde::read_kde_csv(a->landmarks);
        const kde::KernelDensity f(landmarks, density_options(a->density));
        const kde::Constraints fix = parse_fix(a->fix, f.dim());
        kde::Rng rng(a->seed);
        std::unique_ptr<kde::Kernel> sigma0;
        if (!a->near.empty()) {
          const Eigen::MatrixXd x0 = kde::read_kde_csv(a->near, {landmarks.cols(), true});
          if (x0.rows() != 1)
            throw FormatError(fmt::format("{}: holds {} rows, --near needs one", a->near, x0.rows()));
          if (a->sigma0 > 0.0) {
            // Sigma0 = sigma0^2 I, an isotropic neighbourhood of x0.
            sigma0 = std::make_unique<kde::Kernel>(kde::make_diagonal_kernel(
                x0.row(0).transpose(), Eigen::VectorXd::Constant(x0.cols(), a->sigma0 * a->sigma0), 0.0));
          } else {
            // Sigma0 from §5.1 with k = 10 n (2009 §6.1).
            sigma0 = std::make_unique<kde::Kernel>(f.local_kernel(x0.row(0).transpose(), a->local_alpha));
          }
        } else if (a->sigma0 != 0.0) {
          throw ParamError("--sigma0 needs --near");
        }
        // One kernel choice for every draw near x0, as sample_local would compute it each time.
        std::optional<kde::LocalSampler> local;
        if (sigma0) local.emplace(f, *sigma0, fix);
        Eigen::MatrixXd out(a->n, f.dim());
        for (Eigen::Index i = 0; i < a->n; ++i)
          out.row(i) = (local ? local->draw(rng) : f.sample_constrained(fix, rng)).transpose();
        kde::write_kde_csv(a->out, out);
        fmt::print("{} samples ({}{}) -> {}\n", a->n, sigma0 ? "local" : "global",
                   fix.empty() ? "" : ", constrained", a->out);
      });
  sub->add_option("--landmarks", a->landmarks, "landmark CSV (normalized rows)")->required();
  sub->add_option("--n", a->n, "number of samples")->required()->check(whole(1, 10'000'000));
  sub->add_option("--seed", a->seed, "random seed")->capture_default_str()->check(seed());
  sub->add_option("--near", a->near, "CSV with one row x0: sample near it (2009 §6.1)");
  sub->add_option("--sigma0", a->sigma0,
                  "with --near: isotropic Sigma0 = sigma0^2 I (default: §5.1's Sigma0)")
      ->check(finite(0.0, 1e3));
  sub->add_option("--local-alpha", a->local_alpha, "with --near and no --sigma0: alpha of Sigma0")
      ->capture_default_str()
      ->check(finite(0.0, 1e6, true));
  sub->add_option_function<std::string>(
      "--fix", [a](const std::string& list) { a->fix = split_commas(list); },
      "constraints INDEX=VALUE,... (0-based, normalized, 2009 §6.2)");
  sub->add_option("--out", a->out, "output CSV, one sample per row")->required();
  add_density_options(sub, a->density);
}

// Copies an icon into the map centred at (cx, cy), clipped, with a 1-pixel frame of the given grey.
void blit_icon(Image& map, const Image& icon, int cx, int cy, uint8_t frame) {
  const int x0 = cx - icon.width / 2, y0 = cy - icon.height / 2;
  for (int y = 0; y < icon.height; ++y)
    for (int x = 0; x < icon.width; ++x) {
      const int mx = x0 + x, my = y0 + y;
      if (mx < 0 || my < 0 || mx >= map.width || my >= map.height) continue;
      const bool border = x == 0 || y == 0 || x == icon.width - 1 || y == icon.height - 1;
      for (int ch = 0; ch < 3; ++ch) map.at(mx, my, ch) = border ? frame : icon.at(x, y, ch);
    }
}

void draw_dot(Image& map, const Eigen::Vector2d& p, uint8_t grey) {
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = static_cast<int>(std::lround(p.x())) + dx, y = static_cast<int>(std::lround(p.y())) + dy;
      if (x < 0 || y < 0 || x >= map.width || y >= map.height || dx * dx + dy * dy > 5) continue;
      for (int ch = 0; ch < 3; ++ch) map.at(x, y, ch) = grey;
    }
}

// "X,Y" -> a point of the map plane; none when text is not two finite numbers.
std::optional<Eigen::Vector2d> map_point(const std::string& text) {
  const auto comma = text.find(',');
  try {
    size_t used_x = 0, used_y = 0;
    if (comma == std::string::npos) return std::nullopt;
    const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
    const Eigen::Vector2d c(std::stod(xs, &used_x), std::stod(ys, &used_y));
    if (used_x != xs.size() || used_y != ys.size() || !c.allFinite()) return std::nullopt;
    return c;
  } catch (const std::logic_error&) {
    return std::nullopt;
  }
}

std::string not_a_point(const std::string& text) {
  return fmt::format("'{}' is not X,Y (coordinates on the map plane)", text);
}

// map_point, or ParamError "OPTION 'TEXT' is not X,Y ..." (`option` names the flag).
Eigen::Vector2d parse_point(const std::string& text, const std::string& option) {
  if (const auto point = map_point(text)) return *point;
  throw ParamError(option + " " + not_a_point(text));
}

// "I:X,Y" -> landmark index I (0-based, oldest first) and its map position.
std::pair<size_t, Eigen::Vector2d> parse_move(const std::string& text) {
  const auto colon = text.find(':');
  size_t used = 0;
  long i = -1;
  try {
    if (colon != std::string::npos) i = std::stol(text.substr(0, colon), &used);
  } catch (const std::logic_error&) {
  }
  if (colon == std::string::npos || used != colon || i < 0)
    throw ParamError(fmt::format("--move '{}' is not I:X,Y (landmark index, map position)", text));
  return {static_cast<size_t>(i), parse_point(text.substr(colon + 1), "--move")};
}

// The map session of the explorer's Design map tab: the store's landmarks (seeded with the presets if it
// holds none of the model) at their layout positions, after applying the --move edits to the store; without a
// store, the presets.
std::unique_ptr<kde::MapSession> open_map(const ProceduralModel& m, const std::string& store_path,
                                          const std::vector<std::string>& moves,
                                          const kde::MapOptions& options) {
  if (store_path.empty()) {
    if (!moves.empty())
      throw ParamError("--move needs --landmarks: the layout is kept in the landmark store");
    Eigen::MatrixXd landmarks(static_cast<Eigen::Index>(m.presets().size()),
                              static_cast<Eigen::Index>(m.spec().size()));
    for (size_t i = 0; i < m.presets().size(); ++i) {
      const std::vector<double> unit = m.spec().normalize(m.preset(m.presets()[i].name));
      landmarks.row(static_cast<Eigen::Index>(i)) =
          Eigen::Map<const Eigen::RowVectorXd>(unit.data(), static_cast<Eigen::Index>(unit.size()));
    }
    if (landmarks.rows() == 0) throw ParamError(fmt::format("model '{}' has no landmarks", m.name()));
    return std::make_unique<kde::MapSession>(landmarks, options);
  }
  kde::LandmarkStore store(store_path);
  if (store.count(m.name()) == 0) store.seed_presets(m);
  const std::vector<kde::StoredLandmark> rows = store.list(m);
  for (const std::string& move : moves) {
    const auto [i, position] = parse_move(move);
    if (i >= rows.size())
      throw ParamError(fmt::format("--move {}: the map has {} landmarks", move, rows.size()));
    store.set_layout(rows[i].id, position);
    fmt::print("layout: landmark {} (id {}) moved to {:.4g},{:.4g}\n", i, rows[i].id, position.x(),
               position.y());
  }
  return kde::MapSession::open(store, m, options);
}

// The map as the explorer's Design map tab draws it: landmark dots (transient ones light), then the icons
// rendered from their params at the three-quarter view, framed dark (landmarks) or light (transient).
Image draw_map(const kde::MapSession& session, const kde::MapRefresh& refresh, const ProceduralModel& m,
               int icon_px) {
  const kde::Viewport& viewport = session.viewport();
  Image image(static_cast<int>(viewport.width_px), static_cast<int>(viewport.height_px), 3, 255);
  for (const kde::MapLandmark& l : session.map().landmarks())
    draw_dot(image, session.to_screen(l.position), l.transient ? 170 : 90);
  auto renderer = make_offscreen_renderer();
  Progress line;
  for (size_t i = 0; i < refresh.icons.size(); ++i) {
    const kde::MapIcon& icon = refresh.icons[i];
    line.update(fmt::format("map: rendering icon {}/{}", i + 1, refresh.icons.size()));
    const std::vector<double> unit(icon.params.data(), icon.params.data() + icon.params.size());
    const Image thumb =
        renderer->shaded(m.generate(m.spec().denormalize(unit)), three_quarter_view(), icon_px, icon_px);
    blit_icon(image, thumb, static_cast<int>(std::lround(icon.screen.x())),
              static_cast<int>(std::lround(icon.screen.y())), icon.transient ? 150 : 40);
  }
  line.finish();
  return image;
}

nlohmann::json refresh_json(const kde::MapSession& session, const kde::MapRefresh& r) {
  nlohmann::json icons = nlohmann::json::array();
  for (const kde::MapIcon& icon : r.icons)
    icons.push_back(
        {{"landmark", icon.landmark},
         {"transient", icon.transient},
         {"map", {icon.position.x(), icon.position.y()}},
         {"screen", {icon.screen.x(), icon.screen.y()}},
         {"params", std::vector<double>(icon.params.data(), icon.params.data() + icon.params.size())}});
  return {{"centre", {session.centre().x(), session.centre().y()}},
          {"zoom", session.zoom()},
          {"viewport", {session.viewport().width_px, session.viewport().height_px}},
          {"landmarks", session.map().permanent_count()},
          {"transient", session.map().landmarks().size() - session.map().permanent_count()},
          {"target", r.target},
          {"refined", r.refined},
          {"sampled", r.sampled},
          {"failed_rounds", r.rounds},
          {"exhausted", r.exhausted()},
          {"icons", icons}};
}

// STEM.csv, STEM.json and STEM.png: mean feature distance of the icons to M(centre) at zoom 1, 2, 4, 8.
void write_distance_vs_zoom(const std::string& stem, kde::MapSession& session, const ProceduralModel& m) {
  auto extractor = make_feature_extractor(m.name(), FeatureOptions{});
  const std::vector<kde::ZoomDistance> rows = kde::distance_vs_zoom(session, m, *extractor, {1, 2, 4, 8});
  std::string csv =
      "zoom,icons,transient,mean_feature_distance,sd_feature_distance,mean_param_distance,exhausted\n";
  nlohmann::json json = nlohmann::json::array();
  train::Series series{"mean chi-square feature distance to M(centre)", {}, {}, {40, 90, 200}};
  for (const kde::ZoomDistance& z : rows) {
    csv += fmt::format("{},{},{},{:.6f},{:.6f},{:.6f},{}\n", z.zoom, z.icons, z.transient, z.mean, z.sd,
                       z.mean_params, z.exhausted ? 1 : 0);
    json.push_back({{"zoom", z.zoom},
                    {"icons", z.icons},
                    {"transient", z.transient},
                    {"mean_feature_distance", z.mean},
                    {"sd_feature_distance", z.sd},
                    {"mean_param_distance", z.mean_params},
                    {"exhausted", z.exhausted}});
    series.x.push_back(z.zoom);
    series.y.push_back(z.mean);
    fmt::print("zoom {:g}: {} icons ({} transient), mean feature distance {:.4f} (sd {:.4f}){}\n", z.zoom,
               z.icons, z.transient, z.mean, z.sd, z.exhausted ? ", placement rounds ran out" : "");
  }
  write_file_atomically(stem + ".csv", csv);
  write_file_atomically(
      stem + ".json",
      nlohmann::json(
          {{"model", m.name()}, {"centre", {session.centre().x(), session.centre().y()}}, {"rows", json}})
              .dump(2) +
          "\n");
  train::PlotOptions plot;
  plot.log_x = true;
  plot.title = fmt::format("{} design map: icons vs the model at the view centre, by zoom", m.name());
  write_png(train::plot_lines({series}, plot), stem + ".png");
}

void add_map(CLI::App& app) {
  struct Args {
    std::string model, out, centre, landmarks, json, distances;
    std::vector<std::string> moves;
    long at = -1;
    double zoom = 1.0;
    int width = 800, height = 600, icon_px = 96;
    size_t icons = 0;
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = add_command(
      app, "map", "the KDE design-space map (Talton et al. 2008 §5, 2009 §4) with icons, as PNG", [a] {
        const ProceduralModel& m = model(a->model);
        // The landmark store is read and, seeded with the presets, written: it is no output to refuse.
        check_outputs({{"--landmarks", a->landmarks}},
                      {{"--out", a->out, OutputKind::kFile, {".png"}},
                       {"--json", a->json, OutputKind::kFile, {".json"}},
                       {"--distance-vs-zoom", a->distances.empty() ? "" : a->distances + ".csv"},
                       {"--distance-vs-zoom", a->distances.empty() ? "" : a->distances + ".json"},
                       {"--distance-vs-zoom", a->distances.empty() ? "" : a->distances + ".png"}});
        if (a->icon_px < 16 || a->icon_px > std::min(a->width, a->height))
          throw ParamError(fmt::format("--icon-px {} is outside [16, min(width, height)]", a->icon_px));
        kde::MapOptions options;
        options.icon_px = a->icon_px;
        options.target_icons = a->icons;
        options.seed = a->seed;
        // The explorer's map for the same landmarks and seed (kde::MapSession, as its Design map tab).
        std::vector<std::string> moves = a->moves;
        auto session = [&] {
          auto s = open_map(m, a->landmarks, moves, options);
          moves.clear();  // stored once
          s->set_viewport(a->width, a->height);
          if (a->at >= 0) {
            if (static_cast<size_t>(a->at) >= s->map().permanent_count())
              throw ParamError(
                  fmt::format("--at {}: the map has {} landmarks", a->at, s->map().permanent_count()));
            s->set_view(s->map().landmarks()[static_cast<size_t>(a->at)].position, a->zoom);
          } else {
            s->set_view(a->centre.empty() ? s->centre() : parse_point(a->centre, "--center"), a->zoom);
          }
          return s;
        };
        const auto map = session();
        const kde::MapRefresh refresh = map->refresh();
        write_png(draw_map(*map, refresh, m, a->icon_px), a->out);
        if (!a->json.empty()) write_file_atomically(a->json, refresh_json(*map, refresh).dump(2) + "\n");
        fmt::print("{} landmarks ({} transient), {} icons of target {}{} -> {}\n",
                   map->map().landmarks().size(),
                   map->map().landmarks().size() - map->map().permanent_count(), refresh.icons.size(),
                   refresh.target, refresh.exhausted() ? " (placement rounds ran out)" : "", a->out);
        if (!a->distances.empty()) write_distance_vs_zoom(a->distances, *session(), m);
      });
  add_model_argument(sub, a->model);
  sub->add_option("--out", a->out, "output PNG")->required();
  auto* centre =
      sub->add_option("--center", a->centre,
                      "view centre X,Y on the map plane (default: the landmarks' centre)")
          ->check(CLI::Validator([](std::string& s) { return map_point(s) ? std::string() : not_a_point(s); },
                                 "X,Y"));
  sub->add_option("--at", a->at, "centre the view on landmark I (0-based, oldest first)")
      ->check(whole(0, 1000000))
      ->excludes(centre);
  sub->add_option("--zoom", a->zoom, "zoom; 1 shows every landmark")
      ->capture_default_str()
      ->check(finite(kde::MapSession::kMinZoom, kde::MapSession::kMaxZoom));
  sub->add_option(
      "--landmarks", a->landmarks,
      "landmark store, an SQLite file or a postgresql:// URI; seeded with the presets if it holds none of "
      "MODEL (default: presets)");
  sub->add_option("--width", a->width, "image width in pixels")
      ->capture_default_str()
      ->check(whole(64, 4096));
  sub->add_option("--height", a->height, "image height in pixels")
      ->capture_default_str()
      ->check(whole(64, 4096));
  sub->add_option("--icon-px", a->icon_px, "icon side in pixels")
      ->capture_default_str()
      ->check(whole(16, 4096));
  sub->add_option("--icons", a->icons, "target number of icons (0: as many as fit 1.2 icons apart)")
      ->capture_default_str()
      ->check(whole(0, 1000));
  sub->add_option("--seed", a->seed, "seed of the transient landmarks")->capture_default_str()->check(seed());
  sub->add_option("--move", a->moves,
                  "layout mode (2009 §4.1): store landmark I at map position X,Y (I:X,Y, repeatable; needs "
                  "--landmarks)");
  sub->add_option("--json", a->json, "also write the view's icons, target and placement report as JSON");
  sub->add_option("--distance-vs-zoom", a->distances,
                  "also write STEM.csv/.json/.png: mean feature distance of the icons to the centre model at "
                  "zoom 1, 2, 4, 8 (a fresh session)");
}

}  // namespace

void add_kde_commands(CLI::App& app) {
  CLI::App* kde_app =
      app.add_subcommand("kde", "the KDE baseline (Talton et al. 2009): log-densities, samples");
  kde_app->require_subcommand(1);
  add_logpdf(*kde_app);
  add_kde_sample(*kde_app);
  add_map(app);
}

}  // namespace procspace::cli
