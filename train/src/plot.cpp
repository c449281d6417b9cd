#include "procspace/train/plot.hpp"

#include <fmt/format.h>
#include <plplot.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// cmap0 slots: 0 background, 1 text and axes, 2 grid, then one per series and reference line.
constexpr PLINT kBackground = 0, kInk = 1, kGrid = 2, kFirstColour = 3;

// PLplot's escape character is '#': a literal one is "##".
std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '#' ? std::string("##") : std::string(1, c);
  return out;
}

bool bars(const Figure& f) {
  return !f.categories.empty();
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  // Widened by `margin` of its length on each side (a unit range around a single value).
  Range padded(double margin) const {
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) return {lo - 0.5, hi + 0.5};
    const double m = margin * (hi - lo);
    return {lo - m, hi + m};
  }
};

// World coordinates (log10 on log axes) of the data, error bars and reference lines.
std::pair<Range, Range> world(const Figure& f) {
  auto tx = [&](double x) { return f.log_x ? std::log10(x) : x; };
  auto ty = [&](double y) { return f.log_y ? std::log10(y) : y; };
  Range x, y;
  if (bars(f)) x = {0.0, double(f.categories.size())};
  if (bars(f) || f.y_from_zero) y.add(0.0);
  for (const Series& s : f.series)
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double e = s.error.empty() || !std::isfinite(s.error[i]) ? 0.0 : s.error[i];
      if (!bars(f)) {
        if (!std::isfinite(tx(s.x[i])) || !std::isfinite(ty(s.y[i]))) continue;
        x.add(tx(s.x[i]));
      }
      y.add(ty(s.y[i] + e)), y.add(ty(s.y[i] - e));
    }
  for (const ReferenceLine& r : f.references)
    (r.vertical ? x : y).add(r.vertical ? tx(r.value) : ty(r.value));
  if (!bars(f)) x = x.padded(0.04);
  Range yp = y.padded(0.06);
  if ((bars(f) || f.y_from_zero) && y.lo >= 0.0) yp.lo = 0.0;  // bars stand on the axis
  return {x, yp};
}

// Tick positions (log10) on a log axis over [lo, hi]: the decades, or 1-2-5, or 1..9 per decade, the first
// of these that puts at least three ticks on the axis.
std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> out;
  for (const std::vector<double>& mantissas : {std::vector<double>{1}, std::vector<double>{1, 2, 5},
                                               std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}}) {
    out.clear();
    for (int k = int(std::floor(lo)) - 1; k <= int(std::ceil(hi)); ++k)
      for (double m : mantissas) {
        const double v = std::log10(m) + k;
        if (v >= lo - 1e-9 && v <= hi + 1e-9) out.push_back(v);
      }
    if (out.size() >= 3) break;
  }
  return out;
}

// Category names that do not fit side by side are written vertically, under a taller bottom margin.
size_t longest_category(const Figure& f) {
  size_t n = 0;
  for (const std::string& c : f.categories) n = std::max(n, c.size());
  return n;
}
bool vertical_categories(const Figure& f) {
  return double(longest_category(f) * f.categories.size()) * 9.5 > 0.55 * f.width;
}
double bottom_margin(const Figure& f) {
  if (!bars(f)) return 0.13;
  if (!vertical_categories(f)) return 0.17;
  return std::min(0.5, 0.1 + 8.5 * double(longest_category(f)) / f.height);
}

void set_colour(PLINT index, const Rgb& c) {
  plscol0(index, c[0], c[1], c[2]);
}

void draw(const Figure& f) {
  const auto [xr, yr] = world(f);
  const size_t n_series = f.series.size(), n_refs = f.references.size();
  plscmap0n(PLINT(std::max<size_t>(16, kFirstColour + n_series + n_refs)));
  set_colour(kBackground, {255, 255, 255});
  set_colour(kInk, {25, 25, 25});
  set_colour(kGrid, {220, 220, 220});
  for (size_t s = 0; s < n_series; ++s) set_colour(PLINT(kFirstColour + s), f.series[s].color);
  for (size_t r = 0; r < n_refs; ++r) set_colour(PLINT(kFirstColour + n_series + r), f.references[r].color);
  plfontld(1);
  pladv(0);
  // The plot on the left 72%, the legend in the margin on its right.
  plvpor(0.10, 0.66, bottom_margin(f), 0.90);
  plwind(xr.lo, xr.hi, yr.lo, yr.hi);
  plschr(0.0, 1.0);
  // Log axes get their own ticks and labels: PLplot labels only the decades.
  plcol0(kGrid);
  plwidth(1.0);
  plbox(bars(f) || f.log_x ? "" : "g", 0, 0, f.log_y ? "" : "g", 0, 0);
  const std::vector<double> x_ticks = f.log_x ? log_ticks(xr.lo, xr.hi) : std::vector<double>{},
                            y_ticks = f.log_y ? log_ticks(yr.lo, yr.hi) : std::vector<double>{};
  for (double v : x_ticks) pljoin(v, yr.lo, v, yr.hi);
  for (double v : y_ticks) pljoin(xr.lo, v, xr.hi, v);
  plcol0(kInk);
  plbox(bars(f) ? "bc" : (f.log_x ? "bcstl" : "bcnst"), 0, 0, f.log_y ? "bcstl" : "bcnstv", 0, 0);
  for (double v : x_ticks)
    plmtex("b", 1.6, (v - xr.lo) / (xr.hi - xr.lo), 0.5, fmt::format("{:g}", std::pow(10.0, v)).c_str());
  for (double v : y_ticks)
    plmtex("lv", 0.8, (v - yr.lo) / (yr.hi - yr.lo), 1.0, fmt::format("{:g}", std::pow(10.0, v)).c_str());
  auto tx = [&](double x) { return f.log_x ? std::log10(x) : x; };
  auto ty = [&](double y) { return f.log_y ? std::log10(y) : y; };

  // Legend entries: series first, then reference lines.
  std::vector<PLINT> opts, colours, styles, symbol_numbers;
  std::vector<PLFLT> widths, symbol_scales, box_scales;
  std::vector<std::string> texts, symbols;

  if (bars(f)) {
    const size_t k_count = f.categories.size();
    const double group = 0.8, width = group / double(std::max<size_t>(1, n_series));
    for (size_t s = 0; s < n_series; ++s) {
      const Series& series = f.series[s];
      for (size_t k = 0; k < k_count; ++k) {
        const double v = series.y[k];
        if (!std::isfinite(v)) continue;
        const double x0 = double(k) + (1.0 - group) / 2 + width * double(s), x1 = x0 + width * 0.92;
        PLFLT px[4] = {x0, x1, x1, x0}, py[4] = {0.0, 0.0, v, v};
        plcol0(PLINT(kFirstColour + s));
        plfill(4, px, py);
        plcol0(kInk);
        plwidth(0.6);
        plline(4, px, py);
        if (!series.error.empty() && std::isfinite(series.error[k])) {
          PLFLT xm = (x0 + x1) / 2, lo = v - series.error[k], hi = v + series.error[k];
          plwidth(1.4);
          plerry(1, &xm, &lo, &hi);
        }
      }
      opts.push_back(PL_LEGEND_COLOR_BOX);
      colours.push_back(PLINT(kFirstColour + s));
      styles.push_back(1), widths.push_back(1.0), symbol_numbers.push_back(0), symbol_scales.push_back(1.0);
      box_scales.push_back(0.9), texts.push_back(escaped(series.label)), symbols.push_back("");
    }
    plcol0(kInk);
    plschr(0.0, 0.95);
    for (size_t k = 0; k < k_count; ++k)
      plmtex(vertical_categories(f) ? "bv" : "b", vertical_categories(f) ? 0.8 : 1.4,
             (double(k) + 0.5) / double(k_count), vertical_categories(f) ? 1.0 : 0.5,
             escaped(f.categories[k]).c_str());
    plschr(0.0, 1.0);
  } else {
    for (size_t s = 0; s < n_series; ++s) {
      const Series& series = f.series[s];
      std::vector<PLFLT> x, y, lo, hi, ex;
      for (size_t i = 0; i < series.y.size(); ++i) {
        const double a = tx(series.x[i]), b = ty(series.y[i]);
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        x.push_back(a), y.push_back(b);
        if (!series.error.empty() && std::isfinite(series.error[i]) && series.error[i] > 0)
          ex.push_back(a), lo.push_back(ty(series.y[i] - series.error[i])),
              hi.push_back(ty(series.y[i] + series.error[i]));
      }
      plcol0(PLINT(kFirstColour + s));
      if (!ex.empty()) {
        plwidth(1.2);
        plerry(PLINT(ex.size()), ex.data(), lo.data(), hi.data());
      }
      if (series.line && x.size() > 1) {
        pllsty(series.dashed ? 3 : 1);
        plwidth(2.0);
        plline(PLINT(x.size()), x.data(), y.data());
        pllsty(1);
      }
      const double marker = series.marker_size * (x.size() > 60 ? 0.45 : 0.8);
      if (series.markers && !x.empty()) {
        plschr(0.0, marker);
        plstring(PLINT(x.size()), x.data(), y.data(), "●");
        plschr(0.0, 1.0);
      }
      PLINT opt = 0;
      if (series.line) opt |= PL_LEGEND_LINE;
      if (series.markers) opt |= PL_LEGEND_SYMBOL;
      opts.push_back(opt);
      colours.push_back(PLINT(kFirstColour + s));
      styles.push_back(series.dashed ? 3 : 1), widths.push_back(2.0), symbol_numbers.push_back(1);
      symbol_scales.push_back(marker), box_scales.push_back(1.0);
      texts.push_back(escaped(series.label)), symbols.push_back("●");
    }
  }
  for (size_t r = 0; r < n_refs; ++r) {
    const ReferenceLine& ref = f.references[r];
    const double v = ref.vertical ? tx(ref.value) : ty(ref.value);
    PLFLT x[2] = {xr.lo, xr.hi}, y[2] = {v, v};
    if (ref.vertical) x[0] = x[1] = v, y[0] = yr.lo, y[1] = yr.hi;
    plcol0(PLINT(kFirstColour + n_series + r));
    pllsty(2);
    plwidth(1.6);
    plline(2, x, y);
    pllsty(1);
    opts.push_back(PL_LEGEND_LINE);
    colours.push_back(PLINT(kFirstColour + n_series + r));
    styles.push_back(2), widths.push_back(1.6), symbol_numbers.push_back(0), symbol_scales.push_back(1.0);
    box_scales.push_back(1.0), texts.push_back(escaped(ref.label)), symbols.push_back("");
  }
  plwidth(1.0);
  plcol0(kInk);
  plschr(0.0, 1.25);
  plmtex("t", 1.6, 0.5, 0.5, escaped(f.title).c_str());
  plschr(0.0, 1.05);
  // The x label under the tick labels (vertical category names: at the foot of the figure).
  PLFLT default_height = 0, height = 0, page_x0 = 0, page_x1 = 0, page_y0 = 0, page_y1 = 0;
  plgchr(&default_height, &height);  // mm
  plgspa(&page_x0, &page_x1, &page_y0, &page_y1);
  const double foot = bottom_margin(f) * (page_y1 - page_y0) / std::max(1e-6, height) - 0.8;
  plmtex("b", vertical_categories(f) ? foot : (bars(f) ? 4.2 : 3.0), 0.5, 0.5, escaped(f.x_label).c_str());
  plmtex("l", 4.6, 0.5, 0.5, escaped(f.y_label).c_str());
  if (opts.empty()) return;
  std::vector<const char*> text_ptrs, symbol_ptrs;
  for (const std::string& t : texts) text_ptrs.push_back(t.c_str());
  for (const std::string& s : symbols) symbol_ptrs.push_back(s.c_str());
  const std::vector<PLINT> text_colours(opts.size(), kInk), patterns(opts.size(), 0);
  PLFLT legend_w = 0, legend_h = 0;
  plschr(0.0, 0.95);
  pllegend(&legend_w, &legend_h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, 0.025, 0.0, 0.06, kBackground, kGrid, 1, 0, 0,
           PLINT(opts.size()), opts.data(), 0.8, 0.8, 1.9, 0.0, text_colours.data(), text_ptrs.data(),
           colours.data(), patterns.data(), box_scales.data(), widths.data(), colours.data(), styles.data(),
           widths.data(), colours.data(), symbol_scales.data(), symbol_numbers.data(), symbol_ptrs.data());
}

// PLplot keeps global state: one figure at a time.
std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

// Starts a new PLplot stream on `device`, draws the figure and ends the stream.
void render_with(const Figure& f, const char* device, const std::function<void()>& output) {
  const std::lock_guard lock(plplot_mutex());
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev(device);
  output();
  plsetopt("geometry", fmt::format("{}x{}", f.width, f.height).c_str());
  plscolbg(255, 255, 255);
  plinit();
  draw(f);
  plend1();
}

std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "";
}

std::string csv_text(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

void Figure::validate() const {
  if (width < 200 || height < 150 || width > 8000 || height > 8000)
    throw Error(
        fmt::format("figure '{}': {}x{} pixels is outside 200x150 .. 8000x8000", title, width, height));
  for (const Series& s : series) {
    const size_t n = bars(*this) ? categories.size() : s.x.size();
    if (s.y.size() != n)
      throw Error(fmt::format("figure '{}': series '{}' has {} values for {} {}", title, s.label, s.y.size(),
                              n, bars(*this) ? "categories" : "x values"));
    if (!s.error.empty() && s.error.size() != s.y.size())
      throw Error(fmt::format("figure '{}': series '{}' has {} error bars for {} values", title, s.label,
                              s.error.size(), s.y.size()));
  }
  if (bars(*this) && (log_x || log_y)) throw Error(fmt::format("figure '{}': bars need linear axes", title));
  const auto [x, y] = world(*this);
  if (x.empty() || y.empty())
    throw Error(
        fmt::format("figure '{}': no finite point{}", title, log_x || log_y ? " (log axes need > 0)" : ""));
}

Image render_figure(const Figure& figure) {
  figure.validate();
  Image image(figure.width, figure.height, 3, 255);
  render_with(figure, "memcairo", [&] { plsmem(figure.width, figure.height, image.pixels.data()); });
  return image;
}

std::string figure_svg(const Figure& figure) {
  figure.validate();
  namespace fs = std::filesystem;
  const fs::path tmp =
      fs::temp_directory_path() / fmt::format("procspace-figure-{}-{}.svg", ::getpid(), fmt::ptr(&figure));
  render_with(figure, "svgcairo", [&] { plsfnam(tmp.c_str()); });
  std::string svg;
  try {
    svg = read_file(tmp.string());
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::remove(tmp);
  return svg;
}

std::string figure_csv(const Figure& figure) {
  figure.validate();
  std::string out = "series,x,y,error\n";
  for (const Series& s : figure.series)
    for (size_t i = 0; i < s.y.size(); ++i)
      out += fmt::format("{},{},{},{}\n", csv_text(s.label),
                         bars(figure) ? csv_text(figure.categories[i]) : number(s.x[i]), number(s.y[i]),
                         s.error.empty() ? "" : number(s.error[i]));
  return out;
}

void write_figure(const Figure& figure, const std::string& png_path) {
  const std::filesystem::path png(png_path);
  if (png.extension() != ".png") throw Error(fmt::format("figure path '{}' does not end in .png", png_path));
  write_png(render_figure(figure), png_path);
  write_file_atomically(std::filesystem::path(png).replace_extension(".svg").string(), figure_svg(figure));
  write_file_atomically(std::filesystem::path(png).replace_extension(".csv").string(), figure_csv(figure));
}

Figure line_figure(std::string title, std::string x_label, std::string y_label, std::vector<Series> series) {
  Figure f;
  f.title = std::move(title), f.x_label = std::move(x_label), f.y_label = std::move(y_label);
  f.series = std::move(series);
  return f;
}

Rgb palette(size_t i) {
  static constexpr std::array<Rgb, 7> kWong{{{213, 94, 0},
                                             {0, 114, 178},
                                             {0, 158, 115},
                                             {204, 121, 167},
                                             {230, 159, 0},
                                             {86, 180, 233},
                                             {120, 120, 120}}};
  return kWong[i % kWong.size()];
}

}  // namespace procspace::train

#include "procspace/train/bundle.hpp"

namespace procspace::train {

Figure loss_figure(const Bundle& bundle, const std::string& title) {
  Figure f;
  f.title = title;
  f.x_label = "epoch (stages end to end)";
  f.y_label = "loss, eq. 6 (standardized units)";
  f.log_y = true;
  int offset = 0, kept_x = -1;
  double kept_y = kNaN;
  size_t colour = 0;
  for (const char* stage : {"layer1", "layer2", "layer3", "finetune"}) {
    Series train{fmt::format("{} train", stage), {}, {}, palette(colour)};
    Series validation{fmt::format("{} validation", stage), {}, {}, palette(colour)};
    train.markers = validation.markers = false;
    validation.dashed = true;
    int epochs = 0;
    for (const HistoryEntry& h : bundle.history) {
      if (h.stage != stage) continue;
      train.x.push_back(offset + h.epoch), train.y.push_back(h.train_loss);
      if (h.validation_loss >= 0)
        validation.x.push_back(offset + h.epoch), validation.y.push_back(h.validation_loss);
      kept_x = offset + h.epoch, kept_y = h.validation_loss >= 0 ? h.validation_loss : h.train_loss;
      epochs = std::max(epochs, h.epoch);
    }
    offset += epochs;
    if (train.x.empty()) continue;
    ++colour;
    f.series.push_back(std::move(train));
    if (!validation.x.empty()) f.series.push_back(std::move(validation));
  }
  if (kept_x >= 0) {
    Series kept{fmt::format("kept weights (epoch {})", kept_x), {double(kept_x)}, {kept_y}, {20, 20, 20}};
    kept.line = false, kept.marker_size = 1.5;
    f.series.push_back(std::move(kept));
  }
  return f;
}

Figure c_search_figure(const std::vector<std::pair<double, double>>& steps, double chosen_c, double paper_c) {
  std::vector<std::pair<double, double>> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  Series s{"objective per candidate c", {}, {}, palette(1)};
  for (const auto& [c, objective] : sorted) s.x.push_back(c), s.y.push_back(objective);
  Figure f;
  f.title = "c search (eq. 5 feature weight)";
  f.x_label = "c (log scale)";
  f.y_label = "param MSE + feature MSE, held out";
  f.log_x = true;
  f.series.push_back(std::move(s));
  f.references.push_back({chosen_c, true, fmt::format("chosen c = {:.3g}", chosen_c), palette(0)});
  if (paper_c > 0)
    f.references.push_back({paper_c, true, fmt::format("paper's c = {:.3g}", paper_c), {120, 120, 120}});
  return f;
}

Image plot_history(const Bundle& bundle) {
  return render_figure(loss_figure(bundle));
}

Image plot_c_search(const std::vector<std::pair<double, double>>& steps) {
  if (steps.empty()) throw Error("c search plot: no candidates");
  const auto best = std::min_element(steps.begin(), steps.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  return render_figure(c_search_figure(steps, best->first));
}

Image plot_lines(const std::vector<Series>& series, const PlotOptions& options) {
  Figure f = line_figure(options.title, options.x_label, options.y_label, series);
  f.width = options.width, f.height = options.height, f.log_x = options.log_x, f.log_y = options.log_y;
  return render_figure(f);
}

Image concatenate_images(const std::vector<Image>& images, bool vertical, int gap) {
  if (images.empty()) throw Error("concatenate_images: no images");
  int width = 0, height = 0;
  for (const Image& im : images) {
    if (vertical)
      width = std::max(width, im.width), height += im.height;
    else
      width += im.width, height = std::max(height, im.height);
  }
  const int gaps = gap * static_cast<int>(images.size() - 1);
  Image out(vertical ? width : width + gaps, vertical ? height + gaps : height, 3, 255);
  int offset = 0;
  for (const Image& im : images) {
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        for (int c = 0; c < 3; ++c)
          out.at(vertical ? x : offset + x, vertical ? offset + y : y, c) =
              im.at(x, y, im.channels == 3 ? c : 0);
    offset += (vertical ? im.height : im.width) + gap;
  }
  return out;
}

}  // namespace procspace::train
