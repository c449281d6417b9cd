// Figures for papers and reports, drawn with PLplot (cairo): titled, labelled axes with ticks, a legend,
// line / point series with error bars or grouped bars, reference lines; written as PNG, SVG and CSV.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "procspace/features/image.hpp"

namespace procspace::train {

using Rgb = std::array<uint8_t, 3>;

struct Series {
  std::string label;  // the legend entry
  std::vector<double> x;
  std::vector<double> y;
  Rgb color{200, 40, 40};
  std::vector<double> error{};  // empty, or one per point: an error bar from y - error to y + error
  bool line = true;             // a polyline through the points (lines figures)
  bool markers = true;          // a marker at each point (lines figures)
  bool dashed = false;
  double marker_size = 1.0;  // relative
};

struct ReferenceLine {
  double value = 0.0;
  bool vertical = false;  // false: the line y = value; true: x = value
  std::string label;      // the legend entry
  Rgb color{90, 90, 90};
};

struct Figure {
  std::string title;
  std::string x_label;  // with the unit, e.g. "time (min)"
  std::string y_label;
  std::vector<Series> series;
  // Non-empty: grouped bars; series[s].y[k] is the bar of series s in category k (x unused), NaN: no bar.
  std::vector<std::string> categories{};
  std::vector<ReferenceLine> references{};
  bool log_x = false;
  bool log_y = false;
  bool y_from_zero = false;  // the y range includes 0 (bars always start at 0)
  int width = 960;           // PNG pixels
  int height = 540;

  // Throws Error naming what is wrong: sizes of x, y and error, bars with log axes or a value that does not
  // fit a log axis, no finite point at all, size below 200x150.
  void validate() const;
};

// The figure's pixels (PNG rendering); throws Error as Figure::validate.
Image render_figure(const Figure& figure);
// The figure as an SVG document.
std::string figure_svg(const Figure& figure);
// Its data, one row per point or bar: "series,x,y,error" (x is the category for bars; error empty when none),
// numbers in the shortest form that reads back to the same double.
std::string figure_csv(const Figure& figure);
// Writes PATH (.png), and beside it the .svg and .csv of the same name, each atomically.
void write_figure(const Figure& figure, const std::string& png_path);

// A generic line plot (e.g. the KDE map's distance against zoom): one series per line, labelled axes.
Figure line_figure(std::string title, std::string x_label, std::string y_label, std::vector<Series> series);

// The palette of the project's figures (colour-blind safe, Wong 2011), cycled for series index i.
Rgb palette(size_t i);

}  // namespace procspace::train

namespace procspace::train {

struct Bundle;
// Training loss (eq. 6) per epoch, epochs end to end over the stages (layer1..3, finetune): the training
// loss solid and the validation loss dashed in one colour per stage, log y, the kept weights marked.
Figure loss_figure(const Bundle& bundle, const std::string& title = "training loss");
// The c search: objective against c (log x), the chosen c and, when given (> 0), the paper's c as lines.
Figure c_search_figure(const std::vector<std::pair<double, double>>& steps, double chosen_c,
                       double paper_c = 0.0);

// The PNG renderings of the two figures above (the chosen c: the candidate of least objective).
Image plot_history(const Bundle& bundle);
Image plot_c_search(const std::vector<std::pair<double, double>>& steps);

struct PlotOptions {
  int width = 640;
  int height = 400;
  bool log_x = false;
  bool log_y = false;
  std::string title;
  std::string x_label{};
  std::string y_label{};
};
// render_figure of the series with these options. Throws Error as Figure::validate.
Image plot_lines(const std::vector<Series>& series, const PlotOptions& options = {});

// Images (RGB or gray, converted to RGB) placed side by side (or stacked when `vertical`), `gap` white
// pixels apart, top / left aligned on white. Throws Error for an empty list.
Image concatenate_images(const std::vector<Image>& images, bool vertical, int gap = 16);

}  // namespace procspace::train
