// kde logpdf, kde sample, map: the KDE baseline of Talton et al. (procspace/sampling/kde) on the command
// line.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "procspace/features/image.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/csv.hpp"
#include "procspace/sampling/kde/density.hpp"
#include "procspace/sampling/kde/design_map.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"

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
kde::Constraints parse_fix(const std::string& text, size_t dim) {
  kde::Constraints out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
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
    std::string landmarks, near, fix, out;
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
  sub->add_option("--fix", a->fix, "constraints INDEX=VALUE,... (0-based, normalized, 2009 §6.2)");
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

Eigen::Vector2d parse_centre(const std::string& text) {
  const auto comma = text.find(',');
  try {
    size_t used_x = 0, used_y = 0;
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
    const Eigen::Vector2d c(std::stod(xs, &used_x), std::stod(ys, &used_y));
    if (used_x != xs.size() || used_y != ys.size() || !c.allFinite()) throw std::invalid_argument("junk");
    return c;
  } catch (const std::logic_error&) {
    throw ParamError(fmt::format("--center '{}' is not X,Y (coordinates on the map plane)", text));
  }
}

void add_map(CLI::App& app) {
  struct Args {
    std::string model, out, centre, landmarks;
    double zoom = 1.0;
    int width = 800, height = 600, icon_px = 96;
    size_t icons = 12;
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      add_command(app, "map", "the KDE design-space map (Talton et al. 2008 §5) with icons, as PNG", [a] {
        const ProceduralModel& m = model(a->model);
        // The landmark store is read and, seeded with the presets, written: it is no output to refuse.
        check_outputs({{"--landmarks", a->landmarks}}, {{"--out", a->out, OutputKind::kFile, {".png"}}});
        const std::optional<Eigen::Vector2d> centre_arg =
            a->centre.empty() ? std::nullopt : std::optional<Eigen::Vector2d>(parse_centre(a->centre));
        if (a->icon_px < 16 || a->icon_px > std::min(a->width, a->height))
          throw ParamError(fmt::format("--icon-px {} is outside [16, min(width, height)]", a->icon_px));
        Eigen::MatrixXd landmarks;
        if (!a->landmarks.empty()) {
          kde::LandmarkStore store(a->landmarks);
          if (store.count(m.name()) == 0) store.seed_presets(m);
          landmarks = store.normalized(m);
        } else {
          landmarks.resize(static_cast<Eigen::Index>(m.presets().size()),
                           static_cast<Eigen::Index>(m.spec().size()));
          for (size_t i = 0; i < m.presets().size(); ++i) {
            const std::vector<double> unit = m.spec().normalize(m.preset(m.presets()[i].name));
            landmarks.row(static_cast<Eigen::Index>(i)) =
                Eigen::Map<const Eigen::RowVectorXd>(unit.data(), static_cast<Eigen::Index>(unit.size()));
          }
        }
        if (landmarks.rows() == 0) throw ParamError(fmt::format("model '{}' has no landmarks", m.name()));
        kde::MapOptions options;
        options.icon_px = a->icon_px;
        options.target_icons = a->icons;
        options.seed = a->seed;
        kde::DesignMap map(std::make_shared<const kde::KernelDensity>(landmarks), options);
        Eigen::Vector2d lo = map.landmarks()[0].position, hi = lo;
        for (size_t i = 0; i < map.permanent_count(); ++i) {
          lo = lo.cwiseMin(map.landmarks()[i].position);
          hi = hi.cwiseMax(map.landmarks()[i].position);
        }
        const Eigen::Vector2d centre = centre_arg ? *centre_arg : Eigen::Vector2d(0.5 * (lo + hi));
        const kde::Viewport viewport{static_cast<double>(a->width), static_cast<double>(a->height)};
        const std::vector<kde::MapIcon> icons = map.visible_icons(centre, a->zoom, viewport);
        Image image(a->width, a->height, 3, 255);
        for (const kde::MapLandmark& l : map.landmarks())
          draw_dot(image, map.to_screen(l.position, centre, a->zoom, viewport), l.transient ? 170 : 90);
        auto renderer = make_offscreen_renderer();
        for (size_t i = 0; i < icons.size(); ++i) {
          fmt::print(stderr, "\rmap: rendering icon {}/{}", i + 1, icons.size());
          const std::vector<double> unit(icons[i].params.data(),
                                         icons[i].params.data() + icons[i].params.size());
          const Image icon = renderer->shaded(m.generate(m.spec().denormalize(unit)), three_quarter_view(),
                                              a->icon_px, a->icon_px);
          blit_icon(image, icon, static_cast<int>(std::lround(icons[i].screen.x())),
                    static_cast<int>(std::lround(icons[i].screen.y())), icons[i].transient ? 150 : 40);
        }
        fmt::print(stderr, "\n");
        write_png(image, a->out);
        fmt::print("{} landmarks ({} transient), {} icons -> {}\n", map.landmarks().size(),
                   map.landmarks().size() - map.permanent_count(), icons.size(), a->out);
      });
  sub->add_option("model", a->model, "model name (containers, trees)")->required();
  sub->add_option("--out", a->out, "output PNG")->required();
  sub->add_option("--center", a->centre, "view centre X,Y on the map plane (default: the landmarks' centre)");
  sub->add_option("--zoom", a->zoom, "zoom; 1 shows every landmark")
      ->capture_default_str()
      ->check(finite(1e-3, 1e4));
  sub->add_option(
      "--landmarks", a->landmarks,
      "landmark store (SQLite); seeded with the presets if it holds none of MODEL (default: presets)");
  sub->add_option("--width", a->width, "image width in pixels")
      ->capture_default_str()
      ->check(whole(64, 4096));
  sub->add_option("--height", a->height, "image height in pixels")
      ->capture_default_str()
      ->check(whole(64, 4096));
  sub->add_option("--icon-px", a->icon_px, "icon side in pixels")
      ->capture_default_str()
      ->check(whole(16, 4096));
  sub->add_option("--icons", a->icons, "target number of icons")
      ->capture_default_str()
      ->check(whole(0, 1000));
  sub->add_option("--seed", a->seed, "seed of the transient landmarks")->capture_default_str()->check(seed());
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
