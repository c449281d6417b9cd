#include "procspace/features/image.hpp"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

cv::Mat to_mat(const Image& image) {
  const int type = image.channels == 1 ? CV_8UC1 : CV_8UC3;
  cv::Mat m(image.height, image.width, type, const_cast<uint8_t*>(image.pixels.data()));
  if (image.channels == 1) return m.clone();
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

void write_png(const Image& image, const std::string& path) {
  if (image.empty() || (image.channels != 1 && image.channels != 3))
    throw Error(fmt::format("cannot write '{}': image is empty or has {} channels", path, image.channels));
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", to_mat(image), bytes))
    throw IoError(fmt::format("cannot encode PNG for '{}'", path));
  write_file_atomically(path, std::string(bytes.begin(), bytes.end()));
}

Image read_png(const std::string& path) {
  const std::string bytes = read_file(path);
  cv::Mat m = cv::imdecode(std::vector<uint8_t>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw FormatError(fmt::format("'{}' is not a readable PNG", path));
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.depth() != CV_8U) throw FormatError(fmt::format("'{}' is not an 8-bit image", path));
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  Image out(m.cols, m.rows, m.channels());
  for (int y = 0; y < m.rows; ++y)
    std::copy_n(m.ptr<uint8_t>(y), size_t(m.cols) * m.channels(),
                &out.pixels[size_t(y) * m.cols * m.channels()]);
  return out;
}

Image compose_sheet(const std::vector<Image>& tiles, const std::vector<std::string>& labels, int columns) {
  if (tiles.empty() || columns <= 0) throw Error("sheet needs at least one tile and one column");
  const int w = tiles[0].width, h = tiles[0].height, label_h = labels.empty() ? 0 : std::max(20, h / 6);
  const int cols = std::min<int>(columns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat sheet(rows * (h + label_h), cols * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const Image& t = tiles[i];
    if (t.width != w || t.height != h)
      throw Error(fmt::format("sheet tile {} is {}x{}, not {}x{}", i, t.width, t.height, w, h));
    Image rgb = t;
    if (t.channels == 1) {
      rgb = Image(w, h, 3);
      for (size_t p = 0; p < t.pixels.size(); ++p)
        rgb.pixels[3 * p] = rgb.pixels[3 * p + 1] = rgb.pixels[3 * p + 2] = t.pixels[p];
    }
    const int x = static_cast<int>(i % cols) * w, y = static_cast<int>(i / cols) * (h + label_h);
    to_mat(rgb).copyTo(sheet(cv::Rect(x, y, w, h)));
    if (i < labels.size()) {  // anti-aliased, as large as the strip allows, shrunk to fit the tile's width
      double scale = label_h / 34.0;
      int baseline = 0;
      const cv::Size text = cv::getTextSize(labels[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
      if (text.width > w - 6) scale *= double(w - 6) / text.width;
      const cv::Size fitted = cv::getTextSize(labels[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
      cv::putText(sheet, labels[i],
                  cv::Point(x + (w - fitted.width) / 2, y + h + (label_h + fitted.height) / 2),
                  cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(40, 40, 40), scale > 0.9 ? 2 : 1, cv::LINE_AA);
    }
  }
  cv::cvtColor(sheet, sheet, cv::COLOR_BGR2RGB);
  Image out(sheet.cols, sheet.rows, 3);
  std::copy_n(sheet.ptr<uint8_t>(0), out.pixels.size(), out.pixels.data());
  return out;
}

}  // namespace procspace
