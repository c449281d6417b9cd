#include "procspace/features/textons.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>
#include <utility>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "textons_reference.hpp"

namespace procspace {
namespace {

// Zero mean, unit L1 norm (derivative filters, LoG): responses do not depend on the kernel size.
cv::Mat zero_mean_unit_l1(cv::Mat k) {
  k -= cv::mean(k)[0];
  return k / cv::norm(k, cv::NORM_L1);
}

// Derivative `order` (1 or 2) across a Gaussian of sigma across and 3 sigma along direction `angle`
// (radians).
cv::Mat oriented_derivative(double sigma, double angle, int order) {
  const double along = 3.0 * sigma;
  const int radius = static_cast<int>(std::ceil(3.0 * along));
  cv::Mat k(2 * radius + 1, 2 * radius + 1, CV_32F);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x) {
      const double u = x * c + y * s, v = -x * s + y * c;  // u along the filter, v across it
      const double g = std::exp(-0.5 * (u * u / (along * along) + v * v / (sigma * sigma)));
      const double d = order == 1 ? -v / (sigma * sigma) : (v * v - sigma * sigma) / std::pow(sigma, 4);
      k.at<float>(y + radius, x + radius) = static_cast<float>(g * d);
    }
  return zero_mean_unit_l1(k);
}

cv::Mat laplacian_of_gaussian(double sigma) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  cv::Mat k(2 * radius + 1, 2 * radius + 1, CV_32F);
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x) {
      const double r2 = x * x + y * y;
      k.at<float>(y + radius, x + radius) =
          static_cast<float>((r2 - 2.0 * sigma * sigma) * std::exp(-0.5 * r2 / (sigma * sigma)));
    }
  return zero_mean_unit_l1(k);
}

cv::Mat gaussian(double sigma) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  cv::Mat k(2 * radius + 1, 2 * radius + 1, CV_32F);
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x)
      k.at<float>(y + radius, x + radius) =
          static_cast<float>(std::exp(-0.5 * (x * x + y * y) / (sigma * sigma)));
  return k / cv::sum(k)[0];
}

const std::vector<cv::Mat>& filter_bank() {
  static const std::vector<cv::Mat> bank = [] {
    std::vector<cv::Mat> b;
    for (double sigma : {1.0, 2.0})
      for (int order : {1, 2})
        for (int o = 0; o < 4; ++o)
          b.push_back(oriented_derivative(sigma, o * std::numbers::pi / 4.0, order));
    for (double sigma : {1.0, 2.0, 4.0}) b.push_back(laplacian_of_gaussian(sigma));
    b.push_back(gaussian(2.0));
    return b;
  }();
  return bank;
}

// cv::filter2D (OpenCV 4.x built without IPP and HAL filters) correlates a CV_32F image with a kernel of at
// least this many taps by DFT (its crossCorr), else directly.
bool filter2d_uses_dft(cv::Size kernel) {
  static const int taps = cv::checkHardwareSupport(CV_CPU_SSE3) ? 130 : 50;
  return kernel.area() >= taps;
}

// crossCorr's tiling of an image for a kernel: block (output tile) and DFT sizes.
struct DftTiles {
  cv::Size block, dft;
};

DftTiles dft_tiles(cv::Size image, cv::Size kernel) {
  constexpr double kBlockScale = 4.5;
  constexpr int kMinBlockSize = 256;
  DftTiles t;
  t.block.width =
      std::min(std::max(cvRound(kernel.width * kBlockScale), kMinBlockSize - kernel.width + 1), image.width);
  t.block.height = std::min(std::max(cvRound(kernel.height * kBlockScale), kMinBlockSize - kernel.height + 1),
                            image.height);
  t.dft.width = std::max(cv::getOptimalDFTSize(t.block.width + kernel.width - 1), 2);
  t.dft.height = cv::getOptimalDFTSize(t.block.height + kernel.height - 1);
  t.block.width = std::min(t.dft.width - kernel.width + 1, image.width);
  t.block.height = std::min(t.dft.height - kernel.height + 1, image.height);
  return t;
}

// Spectrum (double, CCS packed) of filter f zero-padded to `dft`, as crossCorr computes it; made once.
cv::Mat kernel_spectrum(int f, cv::Size dft) {
  static std::mutex mutex;
  static std::map<std::tuple<int, int, int>, cv::Mat> spectra;
  std::lock_guard lock(mutex);
  cv::Mat& spectrum = spectra[{f, dft.width, dft.height}];
  if (spectrum.empty()) {
    const cv::Mat& kernel = filter_bank()[f];
    spectrum = cv::Mat::zeros(dft, CV_64F);
    kernel.convertTo(spectrum(cv::Rect(0, 0, kernel.cols, kernel.rows)), CV_64F);
    cv::dft(spectrum, spectrum, 0, kernel.rows);
  }
  return spectrum;
}

// cv::filter2D(input, r, CV_32F, filter_bank()[f], (-1, -1), 0, BORDER_REPLICATE) for every f of `filters`,
// kernels of one size that filter2D correlates by DFT: its crossCorr step for step (tiles, DFT sizes, double
// precision, conjugate product, inverse), bit for bit, but with each tile's forward DFT done once for all
// the filters and the kernels' spectra kept.
std::vector<cv::Mat> correlate_by_dft(const cv::Mat& input, const std::vector<int>& filters) {
  const cv::Size ksize = filter_bank()[filters.front()].size();
  const cv::Point anchor(ksize.width / 2, ksize.height / 2);
  const DftTiles tiles = dft_tiles(input.size(), ksize);
  std::vector<cv::Mat> spectra, out;
  for (int f : filters) {
    spectra.push_back(kernel_spectrum(f, tiles.dft));
    out.emplace_back(input.size(), CV_32F);
  }
  cv::Mat image(tiles.dft, CV_64F), product(tiles.dft, CV_64F);
  const int tiles_x = (input.cols + tiles.block.width - 1) / tiles.block.width;
  const int tiles_y = (input.rows + tiles.block.height - 1) / tiles.block.height;
  for (int i = 0; i < tiles_x * tiles_y; ++i) {
    const int x = (i % tiles_x) * tiles.block.width, y = (i / tiles_x) * tiles.block.height;
    const cv::Size block(std::min(tiles.block.width, input.cols - x),
                         std::min(tiles.block.height, input.rows - y));
    const cv::Size padded(block.width + ksize.width - 1, block.height + ksize.height - 1);
    const int x0 = x - anchor.x, y0 = y - anchor.y;
    const int x1 = std::max(0, x0), y1 = std::max(0, y0);
    const int x2 = std::min(input.cols, x0 + padded.width), y2 = std::min(input.rows, y0 + padded.height);
    image = cv::Scalar::all(0);
    cv::Mat dst(image, cv::Rect(0, 0, padded.width, padded.height));
    cv::Mat dst1(image, cv::Rect(x1 - x0, y1 - y0, x2 - x1, y2 - y1));
    input(cv::Range(y1, y2), cv::Range(x1, x2)).convertTo(dst1, CV_64F);
    if (x2 - x1 < padded.width || y2 - y1 < padded.height)
      cv::copyMakeBorder(dst1, dst, y1 - y0, dst.rows - dst1.rows - (y1 - y0), x1 - x0,
                         dst.cols - dst1.cols - (x1 - x0), cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    cv::dft(image, image, 0, padded.height);
    for (size_t k = 0; k < filters.size(); ++k) {
      cv::mulSpectrums(image, spectra[k], product, 0, true);
      cv::dft(product, product, cv::DFT_INVERSE + cv::DFT_SCALE, block.height);
      product(cv::Rect(0, 0, block.width, block.height))
          .convertTo(out[k](cv::Rect(x, y, block.width, block.height)), CV_32F, 1, 0);
    }
  }
  return out;
}

void check_grey(const Image& image, const char* what) {
  if (image.empty() || image.channels != 1)
    throw Error(fmt::format("textons need a non-empty 1-channel {} image, got {}x{}x{}", what, image.width,
                            image.height, image.channels));
}

// Responses of every filter, contrast normalized; with `one_by_one`, a cv::filter2D call a filter.
std::vector<float> compute_responses(const Image& grey, bool one_by_one) {
  check_grey(grey, "grey");
  const cv::Mat view(grey.height, grey.width, CV_8UC1, const_cast<uint8_t*>(grey.pixels.data()));
  cv::Mat input;
  view.convertTo(input, CV_32F, 1.0 / 255.0);
  const size_t pixels = size_t(grey.width) * grey.height;
  std::vector<float> out(pixels * kFilterCount);
  const auto store = [&](int f, const cv::Mat& response) {
    for (int y = 0; y < grey.height; ++y) {
      const float* row = response.ptr<float>(y);
      for (int x = 0; x < grey.width; ++x) out[(size_t(y) * grey.width + x) * kFilterCount + f] = row[x];
    }
  };
  const std::vector<cv::Mat>& bank = filter_bank();
  std::vector<int> by_dft;
  cv::Mat response;
  for (int f = 0; f < kFilterCount; ++f) {
    if (!one_by_one && filter2d_uses_dft(bank[f].size())) {
      by_dft.push_back(f);
      continue;
    }
    cv::filter2D(input, response, CV_32F, bank[f], cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
    store(f, response);
  }
  // Filters of one size share the image's tiles and their spectra.
  std::vector<bool> done(kFilterCount, false);
  for (size_t a = 0; a < by_dft.size(); ++a) {
    if (done[by_dft[a]]) continue;
    std::vector<int> group;
    for (size_t b = a; b < by_dft.size(); ++b)
      if (bank[by_dft[b]].size() == bank[by_dft[a]].size())
        group.push_back(by_dft[b]), done[by_dft[b]] = true;
    const std::vector<cv::Mat> responses = correlate_by_dft(input, group);
    for (size_t i = 0; i < group.size(); ++i) store(group[i], responses[i]);
  }
  for (size_t p = 0; p < pixels; ++p) {
    float* r = &out[p * kFilterCount];
    double norm2 = 0.0;
    for (int f = 0; f < kFilterCount; ++f) norm2 += double(r[f]) * r[f];
    const double norm = std::sqrt(norm2);
    if (norm > 0.0) {
      const float scale = static_cast<float>(std::log1p(norm / 0.03) / norm);
      for (int f = 0; f < kFilterCount; ++f) r[f] *= scale;
    }
  }
  return out;
}

}  // namespace

std::vector<float> filter_responses(const Image& grey) {
  return compute_responses(grey, false);
}

std::vector<float> filter_responses_by_filter2d(const Image& grey) {
  return compute_responses(grey, true);
}

void TextonDictionary::validate() const {
  if (filter_bank != kFilterBankName)
    throw ValidationError(
        fmt::format("texton dictionary uses filter bank '{}', expected '{}'", filter_bank, kFilterBankName));
  if (filters != kFilterCount)
    throw ValidationError(
        fmt::format("texton dictionary has {} filters, expected {}", filters, kFilterCount));
  if (centers.empty() || centers.size() % size_t(filters) != 0)
    throw ValidationError(fmt::format("texton dictionary has {} center values, not a positive multiple of {}",
                                      centers.size(), filters));
  for (size_t i = 0; i < centers.size(); ++i)
    if (!std::isfinite(centers[i]))
      throw ValidationError(fmt::format("texton {} has a non-finite response {}", i / filters, i % filters));
}

void TextonOptions::validate() const {
  if (textons < 1) throw Error(fmt::format("texton count must be positive, got {}", textons));
  if (pixels_per_image < 1)
    throw Error(fmt::format("pixels per image must be positive, got {}", pixels_per_image));
  if (attempts < 1) throw Error(fmt::format("k-means attempts must be positive, got {}", attempts));
  if (threshold < 1 || threshold > 255)
    throw Error(fmt::format("texton mask threshold must be in [1, 255], got {}", threshold));
}

TextonDictionary learn_textons(const std::vector<Image>& greys, const std::vector<Image>& masks,
                               const TextonOptions& options, const std::string& source) {
  options.validate();
  if (greys.size() != masks.size())
    throw Error(fmt::format("learn_textons got {} grey images and {} masks", greys.size(), masks.size()));
  std::vector<float> samples;
  std::mt19937_64 rng(options.seed);
  for (size_t i = 0; i < greys.size(); ++i) {
    check_grey(masks[i], "mask");
    if (masks[i].width != greys[i].width || masks[i].height != greys[i].height)
      throw Error(fmt::format("training image {} and its mask differ in size", i));
    const std::vector<float> responses = filter_responses(greys[i]);
    std::vector<size_t> inside;
    for (size_t p = 0; p < masks[i].pixels.size(); ++p)
      if (masks[i].pixels[p] >= options.threshold) inside.push_back(p);
    std::shuffle(inside.begin(), inside.end(), rng);
    inside.resize(std::min<size_t>(inside.size(), options.pixels_per_image));
    for (size_t p : inside)
      samples.insert(samples.end(), &responses[p * kFilterCount], &responses[(p + 1) * kFilterCount]);
  }
  const int rows = static_cast<int>(samples.size() / kFilterCount);
  if (rows < options.textons)
    throw Error(fmt::format("learning {} textons needs at least as many shape pixels, got {}",
                            options.textons, rows));

  const cv::Mat data(rows, kFilterCount, CV_32F, samples.data());
  cv::Mat labels, centers;
  const uint64_t saved = cv::theRNG().state;
  cv::theRNG().state = options.seed;
  cv::kmeans(data, options.textons, labels,
             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-5), options.attempts,
             cv::KMEANS_PP_CENTERS, centers);
  cv::theRNG().state = saved;

  TextonDictionary dictionary;
  dictionary.source = source;
  dictionary.centers.assign(centers.ptr<float>(0),
                            centers.ptr<float>(0) + size_t(options.textons) * kFilterCount);
  dictionary.validate();
  return dictionary;
}

std::vector<float> texton_histogram(const Image& grey, const Image& mask, const TextonDictionary& dictionary,
                                    int threshold) {
  dictionary.validate();
  check_grey(grey, "grey");
  check_grey(mask, "mask");
  if (mask.width != grey.width || mask.height != grey.height)
    throw Error(fmt::format("texton mask is {}x{}, image is {}x{}", mask.width, mask.height, grey.width,
                            grey.height));
  const int k = dictionary.count();
  std::vector<float> histogram(k, 0.0f);
  const std::vector<float> responses = filter_responses(grey);
  // Centres filter by filter: each distance is summed over the filters in order, as one texton at a time,
  // while the loop over textons vectorizes.
  std::vector<float> centers(dictionary.centers.size()), d(k);
  for (int t = 0; t < k; ++t)
    for (int f = 0; f < kFilterCount; ++f)
      centers[size_t(f) * k + t] = dictionary.centers[size_t(t) * kFilterCount + f];
  size_t inside = 0;
  for (size_t p = 0; p < mask.pixels.size(); ++p) {
    if (mask.pixels[p] < threshold) continue;
    const float* r = &responses[p * kFilterCount];
    std::fill(d.begin(), d.end(), 0.0f);
    for (int f = 0; f < kFilterCount; ++f) {
      const float* c = &centers[size_t(f) * k];
      for (int t = 0; t < k; ++t) d[t] += (r[f] - c[t]) * (r[f] - c[t]);
    }
    int best = 0;
    float best_d = std::numeric_limits<float>::infinity();
    for (int t = 0; t < k; ++t)
      if (d[t] < best_d) best_d = d[t], best = t;
    histogram[best] += 1.0f;
    ++inside;
  }
  if (inside > 0)
    for (float& h : histogram) h /= static_cast<float>(inside);
  return histogram;
}

void write_texton_dictionary(const TextonDictionary& dictionary, const std::string& path) {
  dictionary.validate();
  nlohmann::json centers = nlohmann::json::array();
  for (int t = 0; t < dictionary.count(); ++t)
    centers.push_back(std::vector<float>(dictionary.centers.begin() + t * dictionary.filters,
                                         dictionary.centers.begin() + (t + 1) * dictionary.filters));
  const nlohmann::json j = {{"format", "procspace-textons"},
                            {"version", kTextonJsonVersion},
                            {"filter_bank", dictionary.filter_bank},
                            {"filters", dictionary.filters},
                            {"textons", dictionary.count()},
                            {"source", dictionary.source},
                            {"centers", centers}};
  write_file_atomically(path, j.dump(1) + "\n");
}

TextonDictionary read_texton_dictionary(const std::string& path) {
  const std::string text = read_file(path);
  try {
    const nlohmann::json j = parse_json(text, path);
    if (!j.is_object() || j.value("format", "") != "procspace-textons")
      throw FormatError(fmt::format("'{}' is not a procspace texton dictionary", path));
    if (json_integer<int64_t>(j.at("version"), "version", path) != kTextonJsonVersion)
      throw FormatError(fmt::format("'{}' has texton dictionary version {}, expected {}", path,
                                    j.at("version").dump(), kTextonJsonVersion));
    TextonDictionary d;
    d.filter_bank = j.at("filter_bank").get<std::string>();
    d.filters = json_integer<int>(j.at("filters"), "filters", path);
    d.source = j.value("source", "");
    const auto& centers = j.at("centers");
    if (!centers.is_array() ||
        std::cmp_not_equal(centers.size(), json_integer<int64_t>(j.at("textons"), "textons", path)))
      throw FormatError(fmt::format("'{}': 'centers' does not hold 'textons' rows", path));
    for (size_t t = 0; t < centers.size(); ++t) {
      if (!centers[t].is_array() || static_cast<int>(centers[t].size()) != d.filters)
        throw FormatError(fmt::format("'{}': texton {} does not have {} values", path, t, d.filters));
      for (const auto& v : centers[t]) {
        if (!v.is_number()) throw FormatError(fmt::format("'{}': texton {} holds a non-number", path, t));
        d.centers.push_back(v.get<float>());
      }
    }
    d.validate();
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(fmt::format("'{}' is not a valid texton dictionary: {}", path, e.what()));
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("'{}': {}", path, e.what()));
  }
}

}  // namespace procspace
