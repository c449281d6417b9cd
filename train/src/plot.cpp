#include "procspace/train/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

void set_pixel(Image& im, int x, int y, const std::array<uint8_t, 3>& color) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  for (int c = 0; c < 3; ++c) im.at(x, y, c) = color[static_cast<size_t>(c)];
}

// Bresenham line, `thickness` pixels wide.
void draw_line(Image& im, int x0, int y0, int x1, int y1, const std::array<uint8_t, 3>& color,
               int thickness = 1) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    for (int t = 0; t < thickness; ++t) {
      set_pixel(im, x0 + (dx > -dy ? 0 : t), y0 + (dx > -dy ? t : 0), color);
    }
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

std::string format_value(double v, bool log_axis) {
  return log_axis ? fmt::format("{:.3g}", std::pow(10.0, v)) : fmt::format("{:.3g}", v);
}

}  // namespace

Image plot_lines(const std::vector<Series>& series, const PlotOptions& options) {
  auto tx = [&](double x) { return options.log_x ? std::log10(x) : x; };
  auto ty = [&](double y) { return options.log_y ? std::log10(y) : y; };
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, y_min = x_min, y_max = -x_min;
  for (const Series& s : series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      const double x = tx(s.x[i]), y = ty(s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x_min = std::min(x_min, x), x_max = std::max(x_max, x), y_min = std::min(y_min, y),
      y_max = std::max(y_max, y);
    }
  if (!std::isfinite(x_min))
    throw Error("plot: no series has a finite point (on log axes values must be > 0)");
  if (x_max - x_min < 1e-12) x_min -= 0.5, x_max += 0.5;
  if (y_max - y_min < 1e-12) y_min -= 0.5, y_max += 0.5;

  const std::array<uint8_t, 3> black{30, 30, 30}, grid{225, 225, 225};
  Image im(options.width, options.height, 3, 255);
  const int left = 30, right = options.width - 15, top = 15, bottom = options.height - 25;
  auto px = [&](double x) {
    return left + static_cast<int>(std::lround((x - x_min) / (x_max - x_min) * (right - left)));
  };
  auto py = [&](double y) {
    return bottom - static_cast<int>(std::lround((y - y_min) / (y_max - y_min) * (bottom - top)));
  };
  constexpr int kTicks = 5;
  for (int k = 0; k <= kTicks; ++k) {
    const int gx = left + k * (right - left) / kTicks, gy = bottom - k * (bottom - top) / kTicks;
    draw_line(im, gx, top, gx, bottom, grid);
    draw_line(im, left, gy, right, gy, grid);
    draw_line(im, gx, bottom, gx, bottom + 6, black);
    draw_line(im, left - 6, gy, left, gy, black);
  }
  draw_line(im, left, bottom, right, bottom, black, 2);
  draw_line(im, left, top, left, bottom, black, 2);
  std::string caption = options.title.empty() ? "" : options.title + ": ";
  for (const Series& s : series) {
    int last_x = -1, last_y = -1;
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      const double x = tx(s.x[i]), y = ty(s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      const int cx = px(x), cy = py(y);
      if (last_x >= 0) draw_line(im, last_x, last_y, cx, cy, s.color, 2);
      if (n <= 40)
        for (int d = -3; d <= 3; ++d) draw_line(im, cx - 3, cy + d, cx + 3, cy + d, s.color);
      last_x = cx, last_y = cy;
    }
    caption += fmt::format("{} = rgb({},{},{}); ", s.label, s.color[0], s.color[1], s.color[2]);
  }
  caption += fmt::format("x {}..{}{}, y {}..{}{}", format_value(x_min, options.log_x),
                         format_value(x_max, options.log_x), options.log_x ? " (log)" : "",
                         format_value(y_min, options.log_y), format_value(y_max, options.log_y),
                         options.log_y ? " (log)" : "");
  // compose_sheet writes the caption under the plot.
  return compose_sheet({im}, {caption}, 1);
}

}  // namespace procspace::train
