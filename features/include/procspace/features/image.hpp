// 8-bit images passed between renderer, descriptors and PNG output, and the labelled sheet of shapes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace procspace {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;             // 1 (gray / mask) or 3 (RGB)
  std::vector<uint8_t> pixels;  // row-major, top row first, channels interleaved

  Image() = default;
  Image(int w, int h, int c, uint8_t fill = 0)
      : width(w), height(h), channels(c), pixels(size_t(w) * h * c, fill) {}
  uint8_t& at(int x, int y, int c = 0) { return pixels[(size_t(y) * width + x) * channels + c]; }
  uint8_t at(int x, int y, int c = 0) const { return pixels[(size_t(y) * width + x) * channels + c]; }
  bool empty() const { return pixels.empty(); }
};

void write_png(const Image& image, const std::string& path);  // atomic; throws IoError
Image read_png(const std::string& path);                      // throws IoError / FormatError

// Tiles (all the same size) in a grid of `columns`, each with its label drawn under it, on white.
Image compose_sheet(const std::vector<Image>& tiles, const std::vector<std::string>& labels, int columns);

}  // namespace procspace
