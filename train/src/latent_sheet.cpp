#include "procspace/train/latent_sheet.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "procspace/models/error.hpp"

namespace procspace::train {

RowMatrixF latent_line(const Bundle& bundle, const std::vector<double>& direction, int count) {
  const int code = bundle.architecture.code;
  if (count < 2) throw Error(fmt::format("latent line: {} points (need at least 2)", count));
  if (static_cast<int>(direction.size()) != code)
    throw Error(
        fmt::format("latent line: direction has {} components, the latent space {}", direction.size(), code));
  Eigen::VectorXd d(code), lo(code), hi(code);
  for (int k = 0; k < code; ++k) {
    d(k) = direction[static_cast<size_t>(k)];
    lo(k) = bundle.latent_min(k), hi(k) = bundle.latent_max(k);
  }
  if (!d.allFinite() || d.norm() == 0.0)
    throw Error("latent line: the direction must be finite and non-zero");
  d.normalize();
  const Eigen::VectorXd centre = (lo + hi) / 2;
  // Largest t with centre +- t d inside the box (the box is symmetric about its centre).
  double t_max = std::numeric_limits<double>::infinity();
  for (int k = 0; k < code; ++k)
    if (std::abs(d(k)) > 1e-12) t_max = std::min(t_max, (hi(k) - lo(k)) / 2 / std::abs(d(k)));
  RowMatrixF points(count, code);
  for (int i = 0; i < count; ++i) {
    const double t = -t_max + 2 * t_max * i / (count - 1);
    points.row(i) = (centre + t * d).cast<float>().transpose();
  }
  return points;
}

RowMatrixF latent_slice(const Bundle& bundle, int axis_u, int axis_v, int count) {
  const int code = bundle.architecture.code;
  if (count < 2) throw Error(fmt::format("latent slice: {} points per axis (need at least 2)", count));
  if (axis_u < 0 || axis_u >= code || axis_v < 0 || axis_v >= code || axis_u == axis_v)
    throw Error(fmt::format("latent slice: axes {} and {} must be two different axes in [0, {})", axis_u,
                            axis_v, code));
  RowMatrixF points(count * count, code);
  for (int k = 0; k < code; ++k) points.col(k).setConstant((bundle.latent_min(k) + bundle.latent_max(k)) / 2);
  auto at = [&](int axis, int i) {
    return bundle.latent_min(axis) +
           (bundle.latent_max(axis) - bundle.latent_min(axis)) * static_cast<float>(i) / (count - 1);
  };
  for (int v = 0; v < count; ++v)
    for (int u = 0; u < count; ++u) {
      points(v * count + u, axis_u) = at(axis_u, u);
      points(v * count + u, axis_v) = at(axis_v, v);
    }
  return points;
}

namespace {

const cv::Scalar kInk(40, 40, 40);

// Text centred on (x, y) (its baseline below y by half its height), shrunk to at most `width` pixels.
void centred_text(cv::Mat& m, const std::string& text, int x, int y, double scale, int width) {
  int baseline = 0;
  cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  if (size.width > width) scale *= double(width) / size.width;
  size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  cv::putText(m, text, cv::Point(x - size.width / 2, y + size.height / 2), cv::FONT_HERSHEY_SIMPLEX, scale,
              kInk, scale > 0.8 ? 2 : 1, cv::LINE_AA);
}

cv::Mat rgb_tile(const Image& t) {
  cv::Mat m(t.height, t.width, t.channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(t.pixels.data()));
  cv::Mat out;
  if (t.channels == 1)
    cv::cvtColor(m, out, cv::COLOR_GRAY2RGB);
  else
    out = m.clone();
  return out;
}

}  // namespace

Image compose_latent_sheet(const std::vector<Image>& tiles, const RowMatrixF& latent,
                           const LatentSheetLabels& labels) {
  if (tiles.empty()) throw Error("latent sheet: no tiles");
  if (Eigen::Index(tiles.size()) != latent.rows())
    throw Error(fmt::format("latent sheet: {} tiles for {} latent points", tiles.size(), latent.rows()));
  const int w = tiles[0].width, h = tiles[0].height;
  for (const Image& t : tiles)
    if (t.width != w || t.height != h || (t.channels != 1 && t.channels != 3))
      throw Error(fmt::format("latent sheet: a {}x{} tile among {}x{} ones", t.width, t.height, w, h));
  const bool slice = labels.axis_u >= 0 && labels.axis_v >= 0;
  const int n = int(tiles.size());
  const int count = slice ? int(std::lround(std::sqrt(double(n)))) : 0;
  if (slice && count * count != n)
    throw Error(fmt::format("latent sheet: {} slice points are not a square", n));
  if (slice && (labels.axis_u >= latent.cols() || labels.axis_v >= latent.cols()))
    throw Error("latent sheet: slice axes outside the latent space");
  const int cols = slice ? count : std::clamp(labels.columns, 1, n), rows = (n + cols - 1) / cols;
  const double scale = std::max(0.45, w / 190.0);  // text about a seventh of a tile high
  const int line = int(32 * scale), title_h = int(44 * scale);
  const int left = slice ? int(140 * scale) : 0, top = title_h + (slice ? line : 0),
            label_h = slice ? 0 : line;
  cv::Mat sheet(top + rows * (h + label_h), left + cols * w, CV_8UC3, cv::Scalar(255, 255, 255));
  centred_text(sheet, labels.title, sheet.cols / 2, title_h / 2, scale * 1.15, sheet.cols - 8);
  for (int i = 0; i < n; ++i) {
    // A slice's row-major points have z_v rising with the row: draw the last row at the top.
    const int col = i % cols, row = slice ? count - 1 - i / cols : i / cols;
    const int x = left + col * w, y = top + row * (h + label_h);
    rgb_tile(tiles[size_t(i)]).copyTo(sheet(cv::Rect(x, y, w, h)));
    if (slice) continue;
    std::vector<std::string> z;
    for (Eigen::Index k = 0; k < latent.cols(); ++k) z.push_back(fmt::format("{:.2f}", latent(i, k)));
    centred_text(sheet, fmt::format("({})", fmt::join(z, ", ")), x + w / 2, y + h + label_h / 2, scale * 0.8,
                 w - 6);
  }
  if (slice) {
    const std::string u = fmt::format("z{}", labels.axis_u), v = fmt::format("z{}", labels.axis_v);
    for (int c = 0; c < count; ++c)
      centred_text(sheet, fmt::format("{} = {:.2f}", u, latent(c, labels.axis_u)), left + c * w + w / 2,
                   title_h + line / 2, scale * 0.8, w - 6);
    for (int r = 0; r < count; ++r)
      centred_text(sheet, fmt::format("{} = {:.2f}", v, latent(r * count, labels.axis_v)), left / 2,
                   top + (count - 1 - r) * h + h / 2, scale * 0.8, left - 6);
  }
  Image out(sheet.cols, sheet.rows, 3);
  std::copy_n(sheet.ptr<uint8_t>(0), out.pixels.size(), out.pixels.data());
  return out;
}

}  // namespace procspace::train
