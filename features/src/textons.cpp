#include "procspace/features/textons.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"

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

void check_grey(const Image& image, const char* what) {
  if (image.empty() || image.channels != 1)
    throw Error(fmt::format("textons need a non-empty 1-channel {} image, got {}x{}x{}", what, image.width,
                            image.height, image.channels));
}

}  // namespace

std::vector<float> filter_responses(const Image& grey) {
  check_grey(grey, "grey");
  const cv::Mat view(grey.height, grey.width, CV_8UC1, const_cast<uint8_t*>(grey.pixels.data()));
  cv::Mat input;
  view.convertTo(input, CV_32F, 1.0 / 255.0);
  const size_t pixels = size_t(grey.width) * grey.height;
  std::vector<float> out(pixels * kFilterCount);
  const std::vector<cv::Mat>& bank = filter_bank();
  cv::Mat response;
  for (int f = 0; f < kFilterCount; ++f) {
    cv::filter2D(input, response, CV_32F, bank[f], cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
    for (int y = 0; y < grey.height; ++y) {
      const float* row = response.ptr<float>(y);
      for (int x = 0; x < grey.width; ++x) out[(size_t(y) * grey.width + x) * kFilterCount + f] = row[x];
    }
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
  size_t inside = 0;
  for (size_t p = 0; p < mask.pixels.size(); ++p) {
    if (mask.pixels[p] < threshold) continue;
    const float* r = &responses[p * kFilterCount];
    int best = 0;
    float best_d = std::numeric_limits<float>::infinity();
    for (int t = 0; t < k; ++t) {
      const float* c = &dictionary.centers[size_t(t) * kFilterCount];
      float d = 0.0f;
      for (int f = 0; f < kFilterCount; ++f) d += (r[f] - c[f]) * (r[f] - c[f]);
      if (d < best_d) best_d = d, best = t;
    }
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
